"""Figure panels mirroring Pu et al. (2016) Figs 1-8, plus the front and energy plots.

Every function takes input file paths and an output PNG path and also writes a PDF beside
it. Axes in metres with equal aspect; colour bars carry units.
"""

from __future__ import annotations

from pathlib import Path

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402
import numpy as np  # noqa: E402
import xarray as xr  # noqa: E402

from mfisph.analysis.measures import (  # noqa: E402
    HEAD_WINDOW,
    fluid_mask,
    frame_index,
    snapshot_times,
)
from mfisph.io.trajectory import open_trajectory  # noqa: E402

FLUID_COLOURS = ["#0072B2", "#E69F00", "#009E73", "#CC79A7", "#56B4E9"]
"""Okabe & Ito's colour-blind-safe palette, one colour per fluid (index order)."""
LINE_COLOUR = "k"  # lines over particles: in no fluid's colour
PANELS = "abcdefghijklmnopqrstuvwxyz"


def _letter(ax, i):
    """Panel letter (a), (b) ... in the top-left corner, outside the data."""
    ax.text(-0.07, 1.02, f"({PANELS[i]})", transform=ax.transAxes, fontsize=10,
            fontweight="bold", va="bottom", ha="right")


def save(fig, out, pdf=True):
    """Write ``fig`` to ``out`` (PNG, 150 dpi) and, for the paper figures, a PDF beside it;
    the folder is created and the figure closed. In the PDF the dense artists (gridded
    fields, particle clouds: ``rasterized=True``) are images at 300 dpi and the axes, text,
    lines and arrows stay vector: one path per grid cell or particle made the files 0.6-1 MB
    and their writing half of a figure's time."""
    out = Path(out)
    out.parent.mkdir(parents=True, exist_ok=True)
    fig.savefig(out, dpi=150, bbox_inches="tight")
    if pdf:
        fig.savefig(out.with_suffix(".pdf"), dpi=300, bbox_inches="tight")
    plt.close(fig)


def _label(ds):
    turb = "SPS on" if ds.attrs.get("turbulence_model", "none") != "none" else "no turbulence"
    return f"dx = {float(ds.attrs['dx']):g} m, {turb}"


def _walls(ax, ds):
    ax.scatter(ds["solid_x"].values, ds["solid_y"].values, s=0.6, c="0.55", lw=0,
               rasterized=True)


def _tank(ax, ds, ymax=None):
    ax.set_aspect("equal")
    ax.set_xlim(float(ds.attrs["tank_xmin"]), float(ds.attrs["tank_xmax"]))
    fy = ds["y"].values[0][fluid_mask(ds)]
    ax.set_ylim(float(ds.attrs["tank_ymin"]) * 0.3, ymax or float(fy.max()) * 1.35)
    ax.set_xlabel("x (m)")
    ax.set_ylabel("y (m)")


def _snapshots(path, times):
    """``times`` or, when None, the scene snapshot times the file records."""
    if times is not None:
        return tuple(times)
    with xr.open_dataset(path) as ds:
        return snapshot_times(ds)


def fig_interface_profiles(profile_files, out, times=None):
    """Fig 1: heavy-fluid interface profiles per resolution at the paper's times."""
    times = _snapshots(profile_files[0], times)
    fig, axs = plt.subplots(len(times), 1, figsize=(7.5, 2.4 * len(times)), sharex=True)
    axs = np.atleast_1d(axs)
    for f in profile_files:
        p = xr.open_dataset(f)
        for ax, t in zip(axs, times):
            k = frame_index(p, t)
            ax.plot(p["x"], p["interface_height"][k], lw=1.6,
                    label=f"dx = {float(p.attrs['dx']):g} m")
            ax.plot(p["x"], p["surface_height"][k], lw=0.8, ls=":", color=ax.lines[-1].get_color())
        p.close()
    for i, (ax, t) in enumerate(zip(axs, times)):
        _letter(ax, i)
        ax.set_title(f"t = {t:g} s (solid: interface, dotted: free surface)", fontsize=9)
        ax.set_ylabel("height (m)")
        ax.set_ylim(0, 0.3)
        ax.set_aspect("equal")
        ax.grid(alpha=0.3)
    axs[0].legend(fontsize=8, loc="upper right")
    axs[-1].set_xlabel("x (m)")
    save(fig, out)


def _field_panel(ax, fld, k, name, cmap, vmin=None, vmax=None, quiver=False, label=""):
    """One gridded field on a shared scale [vmin, vmax]; the colour bar carries an extend
    arrow on the side where the data exceed the scale, and a quiver key gives the arrows'
    scale."""
    X, Y = np.meshgrid(fld["x"].values, fld["y"].values)
    Z = fld[name].values[k]
    pc = ax.pcolormesh(X, Y, Z, cmap=cmap, vmin=vmin, vmax=vmax, shading="auto",
                       rasterized=True)
    if quiver:
        step = max(1, len(fld["x"]) // 40)
        q = ax.quiver(X[::step, ::step], Y[::step, ::step], fld["u"].values[k][::step, ::step],
                      fld["v"].values[k][::step, ::step], color="k", scale=8, width=0.002)
        ax.quiverkey(q, 0.9, 1.04, 0.2, "0.2 m/s", labelpos="E", coordinates="axes",
                     fontproperties={"size": 7})
    ax.set_aspect("equal")
    ax.set_xlabel("x (m)")
    ax.set_ylabel("y (m)")
    lo, hi = np.nanmin(Z), np.nanmax(Z)
    over = vmax is not None and hi > vmax
    under = vmin is not None and lo < vmin
    extend = "both" if over and under else "max" if over else "min" if under else "neither"
    cb = plt.colorbar(pc, ax=ax, shrink=0.8, pad=0.01, extend=extend)
    cb.set_label(label)
    return pc


def fig_velocity_fields(field_files, out, times=None):
    """Fig 2 (a, b, c): speed and velocity vectors per resolution at both times."""
    times = _snapshots(field_files[0], times)
    n = len(field_files)
    fig, axs = plt.subplots(n * len(times), 1, figsize=(7.5, 2.1 * n * len(times)))
    axs = np.atleast_1d(axs)
    i = 0
    for f in field_files:
        fld = xr.open_dataset(f)
        for t in times:
            k = frame_index(fld, t)
            _field_panel(axs[i], fld, k, "speed", "viridis", 0, 0.5, quiver=True,
                         label="speed (m/s)")
            _letter(axs[i], i)
            axs[i].set_title(f"dx = {float(fld.attrs['dx']):g} m, t = {t:g} s, "
                             f"max {np.nanmax(fld['speed'].values[k]):.2f} m/s", fontsize=9)
            i += 1
        fld.close()
    fig.tight_layout()
    save(fig, out)


def _interface_line(ax, prof_file, t, **kw):
    p = xr.open_dataset(prof_file)
    k = frame_index(p, t)
    ax.plot(p["x"], p["interface_height"][k], **({"color": "k", "lw": 1.8} | kw))
    p.close()


def _panels_per_time(path, times, width, height, trajectory=False):
    """Open a product (or a trajectory) and make one lettered panel per snapshot time
    (default: the scene's); returns (dataset, figure, [(axes, t, frame index)])."""
    times = _snapshots(path, times)
    fld = open_trajectory(path) if trajectory else xr.open_dataset(path)
    fig, axs = plt.subplots(len(times), 1, figsize=(width, height * len(times)))
    rows = []
    for i, (ax, t) in enumerate(zip(np.atleast_1d(axs), times)):
        _letter(ax, i)
        rows.append((ax, t, frame_index(fld, t)))
    return fld, fig, rows


def fig_pressure(field_file, profile_file, out, times=None):
    """Fig 3: p/(rho_w g) with the interface profile."""
    fld, fig, rows = _panels_per_time(field_file, times, 7.5, 2.3)
    for ax, t, k in rows:
        _field_panel(ax, fld, k, "p_norm", "cividis", 0, 0.33,
                     label=r"$p / (\rho_w g)$ (m)")
        X, Y = np.meshgrid(fld["x"].values, fld["y"].values)
        ax.contour(X, Y, fld["p_norm"].values[k], levels=np.arange(0.025, 0.35, 0.025),
                   colors="w", linewidths=0.5)
        _interface_line(ax, profile_file, t)
        ax.set_title(f"pressure, {_label(fld)}, t = {t:g} s", fontsize=9)
    fld.close()
    fig.tight_layout()
    save(fig, out)


def fig_eddy_viscosity(field_file, profile_file, out, times=None):
    """Fig 4: nu_T / nu."""
    fld, fig, rows = _panels_per_time(field_file, times, 7.5, 2.3)
    # one colour scale for both times, so their levels compare (the paper: half at 2.155 s)
    top = float(np.nanmax(fld["nu_ratio"].values[rows[0][2]])) if "nu_ratio" in fld else None
    for ax, t, k in rows:
        if "nu_ratio" in fld:
            _field_panel(ax, fld, k, "nu_ratio", "magma", 0, top, label=r"$\nu_T / \nu$")
            ax.set_title(f"eddy viscosity, {_label(fld)}, t = {t:g} s, max "
                         f"{np.nanmax(fld['nu_ratio'].values[k]):.0f}", fontsize=9)
        _interface_line(ax, profile_file, t, color="#56B4E9")
    fld.close()
    fig.tight_layout()
    save(fig, out)


def _particles(ax, ds, k, size=2.0):
    """The fluid particles of frame ``k`` coloured by fluid, and the walls; returns
    [(scatter, selection of the frame's particles)] per fluid, for an animation to move."""
    m = fluid_mask(ds)
    fl = ds["fluid"].values[m]
    names = ds["fluid"].attrs["flag_meanings"].split()
    dens = np.atleast_1d(ds.attrs.get("fluid_densities", [np.nan] * len(names)))
    clouds = []
    for f in np.unique(fl):
        s = np.flatnonzero(m)[fl == f]
        sc = ax.scatter(ds["x"].values[k][s], ds["y"].values[k][s], s=size, lw=0,
                        c=FLUID_COLOURS[int(f) % len(FLUID_COLOURS)], rasterized=True,
                        label=f"{names[int(f)]}, {float(dens[int(f)]):g} kg/m$^3$")
        clouds.append((sc, s))
    _walls(ax, ds)
    return clouds


def _legend_outside(ax):
    """The legend beside the axes, off the particles."""
    ax.legend(fontsize=7, loc="upper left", bbox_to_anchor=(1.01, 1.0), markerscale=4,
              frameon=False)


def fig_no_turbulence(traj_off, profile_on, out, times=None):
    """Fig 5: particle snapshots without turbulence, the turbulent interface overlaid."""
    ds, fig, rows = _panels_per_time(traj_off, times, 7.5, 2.3, trajectory=True)
    for ax, t, k in rows:
        _particles(ax, ds, k)
        _interface_line(ax, profile_on, t, color=LINE_COLOUR, lw=1.5,
                        label="interface, SPS on")
        _tank(ax, ds)
        ax.set_title(f"{_label(ds)}, t = {float(ds['time'].values[k]):.3f} s", fontsize=9)
    _legend_outside(rows[0][0])
    ds.close()
    fig.tight_layout()
    save(fig, out)


def fig_ramp_setup(traj, out):
    """Fig 6: the ramp tank and its three fluids at t = 0."""
    ds = open_trajectory(traj)
    fig, ax = plt.subplots(figsize=(9, 3.0))
    ax.scatter(ds["solid_x"].values, ds["solid_y"].values, s=1.2, c="0.35", lw=0,
               rasterized=True, marker="s", label="walls (solid particles)")
    m = fluid_mask(ds)
    x0, y0 = ds["x"].values[0][m], ds["y"].values[0][m]
    _particles(ax, ds, 0, size=1.5)
    _tank(ax, ds, ymax=0.7)
    half = 0.5 * float(ds.attrs["dx"])
    depth = float(y0.max()) + half
    lock = ds["fluid"].values[m] == 0
    L = float(x0.max()) + half
    ax.annotate("", xy=(0.0, depth + 0.06), xytext=(L, depth + 0.06),
                arrowprops={"arrowstyle": "<->", "lw": 0.8})
    ax.text(0.5 * L, depth + 0.075, f"{L:.2f} m", ha="center", fontsize=7)
    if lock.any():
        ll = float(x0[lock].max()) + half
        ax.annotate("", xy=(0.0, depth + 0.02), xytext=(ll, depth + 0.02),
                    arrowprops={"arrowstyle": "<->", "lw": 0.8})
        ax.text(0.5 * ll, depth + 0.03, f"lock {ll:.2f} m", ha="center", fontsize=7)
    ax.annotate("", xy=(L + 0.03, 0.0), xytext=(L + 0.03, depth),
                arrowprops={"arrowstyle": "<->", "lw": 0.8})
    ax.text(L + 0.045, 0.5 * depth, f"{depth:.2f} m", rotation=90, va="center", fontsize=7)
    ax.set_title(f"ramp set-up, {int(m.sum())} fluid particles, "
                 f"dx = {float(ds.attrs['dx']):g} m", fontsize=9)
    _legend_outside(ax)
    ds.close()
    save(fig, out)


def fig_ramp_snapshots(traj, out, times=None):
    """Fig 7: ramp particle snapshots."""
    ds, fig, rows = _panels_per_time(traj, times, 9, 2.6, trajectory=True)
    for ax, _, k in rows:
        _particles(ax, ds, k, size=1.5)
        _tank(ax, ds, ymax=0.7)
        ax.set_title(f"{_label(ds)}, t = {float(ds['time'].values[k]):.2f} s", fontsize=9)
    _legend_outside(rows[0][0])
    ds.close()
    fig.tight_layout()
    save(fig, out)


def fig_ramp_velocity(field_file, out, times=None):
    """Fig 8: ramp velocity fields."""
    fld, fig, rows = _panels_per_time(field_file, times, 9, 3.0)
    for ax, t, k in rows:
        _field_panel(ax, fld, k, "speed", "viridis", 0, 0.4, quiver=True, label="speed (m/s)")
        ax.set_title(f"ramp velocity, {_label(fld)}, t = {t:g} s", fontsize=9)
    fld.close()
    fig.tight_layout(h_pad=2.0)
    save(fig, out)


def fig_front(front_files, out):
    """Front position against time for every run, with the published front speeds."""
    fig, ax = plt.subplots(figsize=(6.5, 4))
    theory, far_wall, t_end, drifts = None, None, 0.0, []
    for f in front_files:
        d = xr.open_dataset(f)
        turb = "on" if d.attrs.get("turbulence_model", "none") != "none" else "off"
        ax.plot(d["time"], d["front_x"], lw=1.5,
                label=f"dx = {float(d.attrs['dx']):g} m, SPS {turb}: "
                      f"{float(d.attrs['head_speed_m_s']):.3f} m/s")
        theory = float(d.attrs["theory_head_speed_m_s"])
        drifts.append(float(d.attrs.get("free_surface_drift_m_s", 0.0)))
        x0 = float(d["front_x"].values[0])
        far_wall = float(d.attrs.get("fluid_x_end_m", np.nan))
        t_end = max(t_end, float(d["time"].values[-1]))
        d.close()
    if theory is not None:
        t = np.linspace(0, t_end, 50)
        ax.plot(t, x0 + theory * t, "k--", lw=0.8,
                label=f"two-layer theory (rigid lid): {theory:.3f} m/s")
        drift = float(np.nanmean(drifts))
        if drift != 0.0 and np.isfinite(drift):
            ax.plot(t, x0 + (theory + drift) * t, "k:", lw=0.8,
                    label=f"with the free surface's seiche: {theory + drift:.3f} m/s")
        ax.axvspan(*HEAD_WINDOW, color="0.9", zorder=0, label="head-speed fit window")
    if far_wall is not None and np.isfinite(far_wall):
        ax.axhline(far_wall, color="0.5", lw=0.8)
        ax.text(0.02, far_wall, "far wall", color="0.4", fontsize=7, va="bottom",
                transform=ax.get_yaxis_transform())
        ax.set_ylim(None, 1.05 * far_wall)
    ax.set_xlabel("t (s)")
    ax.set_ylabel("dense-front position (m)")
    ax.grid(alpha=0.3)
    ax.legend(fontsize=7)
    save(fig, out)


def fig_energy(energy_files, out):
    """Kinetic, potential and dissipated energy against time for every run."""
    fig, ax = plt.subplots(figsize=(6.5, 4))
    for f in energy_files:
        d = xr.open_dataset(f)
        lab = f"dx = {float(d.attrs['dx']):g} m"
        ln = ax.plot(d["time"], d["kinetic_energy"], lw=1.4, label=f"kinetic, {lab}")[0]
        ax.plot(d["time"], d["potential_energy"], lw=1.0, ls="--", color=ln.get_color())
        ax.plot(d["time"], d["dissipated_energy"], lw=1.0, ls=":", color=ln.get_color())
        d.close()
    ax.set_xlabel("t (s)")
    ax.set_ylabel("energy per unit width (J/m)")
    ax.set_title("solid: kinetic; dashed: potential - initial; dotted: dissipated", fontsize=9)
    ax.grid(alpha=0.3)
    ax.legend(fontsize=7)
    save(fig, out)


def animation(traj, out, fps=12):
    """GIF of the particles, coloured by fluid: the axes, walls and legend drawn once, each
    frame moves the particles and is rendered once (matplotlib's animation writers render
    every frame twice)."""
    from PIL import Image

    ds = open_trajectory(traj)
    fig, ax = plt.subplots(figsize=(7.5, 2.6), dpi=80)
    x, y, time = ds["x"].values, ds["y"].values, ds["time"].values
    clouds = _particles(ax, ds, 0)
    _tank(ax, ds)
    title = ax.set_title(f"{_label(ds)}, t = {float(time[0]):.2f} s", fontsize=9)
    ax.legend(fontsize=6, loc="upper right", markerscale=3, framealpha=0.8)
    fig.tight_layout()
    frames = []
    for k in range(ds.sizes["time"]):
        for sc, s in clouds:
            sc.set_offsets(np.column_stack([x[k][s], y[k][s]]))
        title.set_text(f"{_label(ds)}, t = {float(time[k]):.2f} s")
        fig.canvas.draw()
        frames.append(Image.fromarray(np.asarray(fig.canvas.buffer_rgba())).convert("RGB"))
    plt.close(fig)
    ds.close()
    out = Path(out)
    out.parent.mkdir(parents=True, exist_ok=True)
    frames[0].save(out, save_all=True, append_images=frames[1:], duration=round(1000 / fps),
                   loop=0)

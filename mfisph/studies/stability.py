"""The stability envelope: classify stress runs by checks, not by eye.

A run is *stable* when it reached its end time (the solver stops on NaN, escape, runaway
speed, PPE failure, a collapsing step or a fluid that lost more of its volume out of the
domain than the scene allows, naming the cause) and its record passes:
volume of each fluid within 1 %; no fluid particle beyond a wall face; total mechanical
energy never above its initial value by more than 1 % of the potential energy released
(still cases: of rho g H^2/2 per unit width); for still cases, a spurious speed below 5 % of
sqrt(g H).
"""

from __future__ import annotations

from pathlib import Path

import netCDF4
import numpy as np

from mfisph.analysis.measures import energy_budget, fluid_mask, fluid_volumes
from mfisph.io.tables import write_rows
from mfisph.io.trajectory import open_trajectory, partial_path


def classify(path, still=False):
    """Row of checks for one stress run (finished ``path`` or its ``.partial``); ``still``:
    the run starts at rest and should stay there (its depth H is read from the first frame)."""
    p = Path(path)
    src = p if p.exists() else partial_path(p)
    row = {"run": p.stem, "finished": p.exists()}
    if not src.exists():
        row.update(outcome="no output")
        return row
    with netCDF4.Dataset(src) as nc:
        row["failure"] = getattr(nc, "failure", "")
        row["dx"] = float(nc.dx)
        row["cfl"] = float(nc.numerics_cfl)
        row["jitter"] = float(nc.numerics_initial_jitter)
        row["density_ratio"] = float(max(nc.fluid_densities) / min(nc.fluid_densities)) \
            if np.size(nc.fluid_densities) > 1 else 1.0
        row["t_reached"] = float(nc["time"][:].max())
        row["t_end"] = float(nc.t_end)
        row["wall_corrections"] = int(getattr(nc, "n_wall_corrections", -1))
        row["deep_clamp_steps"] = int(getattr(nc, "n_deep_clamp_steps", -1))
        row["deep_negative_steps"] = int(getattr(nc, "n_deep_negative_steps", -1))
        row["lost_volume_fraction"] = float(np.max(getattr(nc, "lost_volume_fraction", 0.0)))
    ds = open_trajectory(src)
    vol = fluid_volumes(ds)
    row["volume_change"] = float(np.abs(vol - vol[0]).max() / vol[0].min())
    ek, ep, lost = energy_budget(ds)
    m = fluid_mask(ds)
    depth = float(ds["y"].values[0, m].max() + 0.5 * row["dx"] - ds.attrs["tank_ymin"])
    scale = max(-ep.min(), 1000 * 9.81 * depth ** 2 / 2 * 0.01 if still else 0, 1e-9)
    row["energy_excess"] = float((ek + ep).max() / scale)
    sp = np.hypot(ds["u"].values[-1, m], ds["v"].values[-1, m])
    row["max_speed_end"] = float(sp.max())
    ok = row["finished"] and row["volume_change"] <= 0.01 and row["energy_excess"] <= 0.01
    if still:
        ok = ok and row["max_speed_end"] < 0.05 * np.sqrt(9.81 * depth)
    row["outcome"] = "stable" if ok else ("diverged" if not row["finished"] else "failed checks")
    ds.close()
    return row


def summarise(files, out_csv, out_png, still=()):
    """Classify ``files`` (those also in ``still`` as cases at rest); write the table and the
    stability map. Returns the rows."""
    still = {Path(f).resolve() for f in still}
    rows = [classify(f, still=Path(f).resolve() in still) for f in files]
    for r, f in zip(rows, files):
        r["still"] = Path(f).resolve() in still
    write_rows(rows, out_csv, first="run")
    _plot(rows, out_png)
    return rows


def _mode(rows, key):
    vals = [r[key] for r in rows]
    return max(set(vals), key=vals.count) if vals else None


def _plot(rows, out):
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    colours = {"stable": "#38a169", "failed checks": "#d69e2e", "diverged": "#e53e3e",
               "no output": "0.6"}
    fig, axs = plt.subplots(1, 2, figsize=(10, 3.8))
    # each panel holds the runs that differ from the sweep's common setting in its own
    # parameter only: cfl and dx at the most common density ratio, the density ratio at the
    # most common cfl and dx (moving, unjittered runs planned to the sweep's common end, so
    # the long runs do not sit on top of a sweep point)
    moving = [r for r in rows if not r.get("still") and r.get("jitter", 0.0) == 0.0
              and "dx" in r]
    t_end0 = _mode(moving, "t_end")
    moving = [r for r in moving if r["t_end"] == t_end0]
    ratio0, cfl0, dx0 = (_mode(moving, k) for k in ("density_ratio", "cfl", "dx"))
    cfl = [r for r in moving if r["density_ratio"] == ratio0]
    for r in cfl:
        axs[0].scatter(r.get("dx", np.nan), r.get("cfl", np.nan), s=160,
                       c=colours[r["outcome"]], edgecolor="k")
        axs[0].annotate(f"{r.get('t_reached', 0):.2f} s, guard {r.get('wall_corrections', 0)}",
                        (r.get("dx", 0), r.get("cfl", 0)), fontsize=7, xytext=(6, 4),
                        textcoords="offset points")
    axs[0].margins(x=0.3, y=0.1)
    axs[0].set_xlabel("dx (m)")
    axs[0].set_ylabel("time-step factor cfl")
    axs[0].set_title("time-step sweep (label: time reached, wall-guard events)", fontsize=9)
    # the density ratio: every run reaches its end or says where it stopped; what grows with
    # the ratio is how often the safety nets and the negative deep pressures are needed
    rat = sorted((r for r in moving if r["cfl"] == cfl0 and r["dx"] == dx0),
                 key=lambda r: r.get("density_ratio", 0.0))
    ratio = [r.get("density_ratio", np.nan) for r in rat]
    for key, marker, label in (("wall_corrections", "o", "wall-guard events"),
                               ("deep_negative_steps", "s", "steps with a negative deep row")):
        axs[1].plot(ratio, [r.get(key, 0) for r in rat], "-", color="0.6", lw=1, zorder=1)
        axs[1].scatter(ratio, [r.get(key, 0) for r in rat], s=110 if marker == "o" else 60,
                       marker=marker, c=[colours[r["outcome"]] for r in rat], edgecolor="k",
                       zorder=2)
        axs[1].scatter([], [], marker=marker, s=60, facecolor="white", edgecolor="k",
                       label=label)
    for r in rat:
        if r["outcome"] != "stable":
            axs[1].annotate(f"stopped at {r.get('t_reached', 0):.2f} s",
                            (r.get("density_ratio", 0), r.get("wall_corrections", 0)),
                            fontsize=7, xytext=(6, 4), textcoords="offset points")
    axs[1].set_xscale("log")
    axs[1].set_yscale("symlog", linthresh=1)
    axs[1].set_ylim(bottom=0)
    axs[1].set_xlabel("density ratio rho_heavy / rho_light")
    axs[1].set_ylabel(f"count to t = {t_end0:g} s")
    axs[1].set_title(f"density-ratio sweep, dx = {dx0:g} m, cfl = {cfl0:g}", fontsize=9)
    for name, c in colours.items():
        axs[1].scatter([], [], c=c, s=80, edgecolor="k", label=name)
    axs[1].legend(fontsize=7)
    for ax in axs:
        ax.grid(alpha=0.3)
    fig.tight_layout()
    from mfisph.analysis.figures import save

    save(fig, out, pdf=False)

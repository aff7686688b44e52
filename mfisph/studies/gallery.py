"""The gallery of standard scenes beyond the paper's tanks (``snakemake -j2 gallery``).

Each case is a shipped scene (``config/scenes/<case>.yaml``) with a published or analytic
answer; :data:`CASES` maps the scene name to the object that measures a run against it
(``row``: one table row of figures; ``plot``: one figure of every resolution run). A run
that diverged is analysed up to where it stopped and says so in its row and legend.

- ``dam_break``: surge front on the bed against Martin & Moyce (1952) and Koshizuka & Oka
  (1996), with Ritter's shallow-water bound (:func:`mfisph.theory.ritter_front`).
- ``standing_wave``: first-mode sloshing period against linear theory
  (:func:`mfisph.theory.standing_wave_period`) over the first 2.25 periods, the amplitude
  lost per half period there (the scheme's numerical damping: viscous decay at nu = 1e-6 is
  1e-5 per period; a negative loss is energy created), and when the surface signal first
  exceeds 1.5 times its start (a breakdown).
- ``internal_seiche``: the first interfacial mode of two layers under a free surface (the
  paper's 1300 / 1000 kg/m3), its period against the two-layer linear theory
  (:func:`mfisph.theory.interfacial_wave_period`) and its damping, measured as for the
  standing wave.
- ``rayleigh_taylor``: heavy over light in a closed box (no free surface, the pressure level
  pinned): the early growth against linear theory, spike and bubble positions to t = 5 s.
- ``three_layer_rest``: three fluids stably stratified at rest against the exact piecewise-
  linear hydrostatic pressure (:meth:`ThreeLayerRest.exact`), the spurious speed, and how far
  each layer's mean height drifts.
"""

from __future__ import annotations

import math
from pathlib import Path

import numpy as np

from mfisph.analysis.measures import column_profile, fluid_mask, heavy_thickness
from mfisph.case.particles import Kind
from mfisph.io.tables import write_rows
from mfisph.io.trajectory import open_run
from mfisph.studies.reference_data import KOSHIZUKA_OKA_1996, MARTIN_MOYCE_1952
from mfisph.theory import (
    interfacial_wave_period,
    rayleigh_taylor_growth_rate,
    ritter_front,
    standing_wave_period,
)


def _coarse_first(paths):
    """The run outputs ordered by resolution, coarsest first (each opened once, closed)."""
    dxs = []
    for p in paths:
        ds, _, _ = open_run(p)
        dxs.append(float(ds.attrs["dx"]))
        ds.close()
    return [p for _, p in sorted(zip(dxs, paths), key=lambda c: -c[0])]


def _fluid(ds):
    m = fluid_mask(ds)
    if "flags" in ds:
        return m, (ds["flags"].values[:, m] & 4) > 0
    return m, np.zeros((ds.sizes["time"], int(m.sum())), dtype=bool)


def _span(ds):
    """(dx, fluid mask, lost flags, left end, length) of the fluid's starting lattice, m: its
    cells' outer faces, x_min - dx/2 to x_max + dx/2."""
    dx = float(ds.attrs["dx"])
    m, lost = _fluid(ds)
    x0 = ds["x"].values[0][m]
    lo = float(x0.min()) - 0.5 * dx
    return dx, m, lost, lo, float(x0.max()) + 0.5 * dx - lo


def _run_row(case, path, ds, finished, failure) -> dict:
    """The table columns every case has: which run, how it ended, what it lost and cost."""
    return {"case": case, "run": Path(path).stem, "dx": float(ds.attrs["dx"]),
            "finished": finished, "failure": failure,
            "n_lost_particles": int(np.sum(ds.attrs.get("n_lost_particles", 0))),
            "wall_time_s": float(ds.attrs.get("wall_time_s", np.nan))}


def _finish(fig, ax, out, xlabel, ylabel, title):
    """Labels, grid, the legend beside the axes, and the PNG."""
    from mfisph.analysis.figures import save

    ax.set_xlabel(xlabel)
    ax.set_ylabel(ylabel)
    ax.set_title(title, fontsize=9)
    ax.grid(alpha=0.3)
    ax.legend(fontsize=7, loc="upper left", bbox_to_anchor=(1.01, 1.0))
    save(fig, out, pdf=False)


class DamBreak:
    """Surge front z (m): the furthest fluid particle of the bottom two rows (y < 2 dx), plus
    dx/2, from the left wall; scaled Z = z/a, T = t sqrt(2 g/a), a the column width."""

    window = (2.5, 3.4)
    """T range compared with Martin & Moyce: after their gate's opening, whose lag the
    start of their record carries (the front of every simulation leads it there), and
    before the surge reaches the far wall at Z = 5."""
    tolerance = 0.10
    """Largest relative difference from Martin & Moyce in the window that counts as agreement
    (their record and Koshizuka & Oka's differ by about 5 % there)."""

    @staticmethod
    def series(ds):
        dx = float(ds.attrs["dx"])
        m, lost = _fluid(ds)
        x0 = ds["x"].values[0][m]
        a = float(x0.max() - x0.min()) + dx
        g = float(np.hypot(*np.atleast_1d(ds.attrs["gravity"]).astype(float)))
        xs, ys = ds["x"].values[:, m], ds["y"].values[:, m]
        bed = (ys < 2 * dx) & ~lost
        z = np.array([xs[k][bed[k]].max() if bed[k].any() else np.nan
                      for k in range(xs.shape[0])]) + 0.5 * dx - (x0.min() - 0.5 * dx)
        t = ds["time"].values
        return t * math.sqrt(2 * g / a), z / a, a

    def row(self, path) -> dict:
        ds, finished, failure = open_run(path)
        T, Z, a = self.series(ds)
        ref_t, ref_z = MARTIN_MOYCE_1952["T"], MARTIN_MOYCE_1952["Z"]
        sel = (ref_t >= self.window[0]) & (ref_t <= self.window[1]) & (ref_t <= T[-1])
        err = np.interp(ref_t[sel], T, Z) / ref_z[sel] - 1.0 if sel.any() else np.array([])
        dx = float(ds.attrs["dx"])
        row = _run_row("dam_break", path, ds, finished, failure) | {
               "T_reached": float(T[-1]),
               "column_width_m": a,
               "max_error_vs_martin_moyce": float(np.abs(err).max()) if err.size else np.nan,
               "errors_at_T": "; ".join(f"T={tt:.3f}: {100 * e:+.1f} %"
                                        for tt, e in zip(ref_t[sel], err)),
               "above_ritter_bound": float(np.nanmax(Z - ritter_front(T))),
               "n_wall_corrections": int(ds.attrs.get("n_wall_corrections", -1))}
        row["agrees"] = bool(finished and row["max_error_vs_martin_moyce"] <= self.tolerance
                             and row["above_ritter_bound"] <= dx / a)
        ds.close()
        return row

    @staticmethod
    def summary(row) -> str:
        return f"surge front vs Martin & Moyce {row['errors_at_T']}"

    def plot(self, paths, out):
        import matplotlib.pyplot as plt

        fig, ax = plt.subplots(figsize=(6.4, 4.2))
        tmax = 0.0
        far = None
        for p in _coarse_first(paths):
            ds, finished, failure = open_run(p)
            T, Z, a = self.series(ds)
            tmax = max(tmax, float(T[-1]))
            label = f"mfisph, dx = {float(ds.attrs['dx']):g} m"
            if not finished:
                label += f" (stopped at T = {T[-1]:.2f})"
            ax.plot(T, Z, lw=1.4, label=label)
            fluid = fluid_mask(ds)
            sx, sy = ds["solid_x"].values, ds["solid_y"].values
            walls = (ds["solid_kind"].values == Kind.WALL) & (sy > 0) \
                & (sx > ds["x"].values[0][fluid].max())
            if walls.any():
                x0 = ds["x"].values[0][fluid].min() - 0.5 * float(ds.attrs["dx"])
                far = (sx[walls].min() - 0.5 * float(ds.attrs["dx"]) - x0) / a
            ds.close()
        mm, ko = MARTIN_MOYCE_1952, KOSHIZUKA_OKA_1996
        ax.plot(mm["T"], mm["Z"], "ks", mfc="none", ms=6, label="Martin & Moyce (1952)")
        ax.plot(ko["T"], ko["Z"], "k^", mfc="none", ms=6, label="Koshizuka & Oka (1996)")
        tt = np.linspace(0, max(tmax, 4.0), 50)
        ax.plot(tt, ritter_front(tt), "k--", lw=0.8, label=r"Ritter: $Z = 1 + \sqrt{2}\,T$")
        ax.axvspan(*self.window, color="0.9", zorder=0, label="compared window")
        if far is not None:
            ax.axhline(far, color="0.4", lw=0.8, ls=":")
            ax.annotate("far wall", (0.1, far), xytext=(0, 3), textcoords="offset points",
                        fontsize=8, color="0.3")
        ax.set_xlim(0, max(tmax, 4.0))
        ax.set_ylim(0.8, (far or 6.0) + 0.6)
        _finish(fig, ax, out, r"$T = t\,\sqrt{2g/a}$", r"surge front $Z = z/a$",
                "dam break, square column (a = column width)")


def _oscillation(t, s, theory, periods):
    """Period and damping of an oscillating signal ``s(t)`` against the ``theory`` period (s).

    Least-squares fit of a damped cosine, s = a exp(-gamma t) cos(2 pi t / T + phi) + c, over
    the first ``periods`` theory periods (started from the theory: T, gamma = 0, phi = 0): its
    period T, and the amplitude it loses per half period, 1 - exp(-gamma T / 2) (negative:
    energy created); NaN for both when the fit finds no oscillation within a factor 2 of the
    theory period. A fit, not zero crossings, because a strongly damped signal crosses zero
    on its particle noise once its amplitude has gone. Also the first time |s - c| exceeds 1.5
    times its start (a breakdown; NaN if never)."""
    from scipy.optimize import curve_fit

    win = t <= periods * theory
    tw, sw = t[win], s[win]
    c0 = float(sw.mean())

    def model(tt, a, gamma, period, phi, c):
        return a * np.exp(-gamma * tt) * np.cos(2 * np.pi * tt / period + phi) + c

    try:
        (a, gamma, period, phi, c), _ = curve_fit(
            model, tw, sw, p0=[float(sw[0]) - c0, 0.0, theory, 0.0, c0], maxfev=20000)
        period = abs(float(period))
        loss = float(1.0 - np.exp(-gamma * period / 2.0))
    except (RuntimeError, ValueError, TypeError):  # no oscillation, or too few frames
        period, loss, c = np.nan, np.nan, c0
    if not (0.5 * theory < period < 2.0 * theory and -1.0 < loss < 1.0):
        period, loss = np.nan, np.nan  # the fit found no oscillation near the theory's
    dev = np.abs(s - c)
    bad = np.flatnonzero(dev > 1.5 * dev[0])
    return {"period_s": period, "theory_period_s": theory,
            "period_error": period / theory - 1.0, "amplitude_loss_per_half_period": loss,
            "breakdown_t_s": float(t[bad[0]]) if bad.size else np.nan}


class _Oscillation:
    """A gallery case that measures one oscillating signal against a linear-theory period.
    Subclasses give ``case``, ``title``, ``ylabel`` and ``series(ds) -> (t, signal, theory
    period, dict of the geometry)``."""

    tolerance = 0.03
    """Relative period error that counts as agreement."""
    damping_tolerance = 0.05
    """Amplitude lost per half period that counts as agreement (viscous decay of these
    cases is below 1e-4: what is lost is the scheme's)."""
    periods = 2.25
    """The period and the damping are measured over this many theory periods."""

    def row(self, path) -> dict:
        ds, finished, failure = open_run(path)
        t, s, theory, geometry = self.series(ds)
        row = (_run_row(self.case, path, ds, finished, failure)
               | {"t_reached": float(t[-1])} | geometry
               | _oscillation(t, s, theory, self.periods))
        row["agrees"] = bool(finished and abs(row["period_error"]) <= self.tolerance
                             and abs(row["amplitude_loss_per_half_period"])
                             <= self.damping_tolerance
                             and not np.isfinite(row["breakdown_t_s"]))
        ds.close()
        return row

    @staticmethod
    def summary(row) -> str:
        return (f"period {row['period_s']:.3f} s vs theory {row['theory_period_s']:.3f} s "
                f"({100 * row['period_error']:+.1f} %), amplitude lost per half period "
                f"{100 * row['amplitude_loss_per_half_period']:.1f} %, "
                + (f"breakdown at t = {row['breakdown_t_s']:.2f} s"
                   if np.isfinite(row["breakdown_t_s"]) else "no breakdown"))

    def plot(self, paths, out):
        import matplotlib.pyplot as plt

        fig, ax = plt.subplots(figsize=(6.8, 3.8))
        theory = None
        for p in _coarse_first(paths):
            ds, finished, failure = open_run(p)
            t, s, theory, _ = self.series(ds)
            s = s - s[t <= self.periods * theory].mean()
            label = f"mfisph, dx = {float(ds.attrs['dx']):g} m"
            if not finished:
                label += f" (diverged at t = {t[-1]:.2f} s)"
            ax.plot(t / theory, s, lw=1.2, label=label)
            a0 = s[0]
            ds.close()
        if theory is not None:
            tt = np.linspace(0, ax.get_xlim()[1], 400)
            ax.plot(tt, a0 * np.cos(2 * np.pi * tt), "k--", lw=0.8,
                    label=f"linear theory, period {theory:.3f} s")
            ax.axvspan(0, self.periods, color="0.93", zorder=0, label="measured window")
        _finish(fig, ax, out, r"$t / T_{\mathrm{theory}}$", self.ylabel, self.title)


class StandingWave(_Oscillation):
    """First-mode sloshing: the surface height in the first tenth of the tank minus that in
    the last tenth (column tops, :func:`mfisph.analysis.measures.column_profile`)."""

    case = "standing_wave"
    title = "standing wave, first mode"
    ylabel = r"$\eta_{\mathrm{left}} - \eta_{\mathrm{right}}$ (m)"

    @staticmethod
    def series(ds):
        dx, m, lost, lo, length = _span(ds)
        hi = lo + length
        edges = np.array([lo, lo + 0.1 * length, hi - 0.1 * length, hi])
        sig = []
        for k in range(ds.sizes["time"]):
            keep = m.copy()
            keep[m] = ~lost[k]
            top = column_profile(ds["x"].values[k], ds["y"].values[k], keep, edges, dx)
            sig.append(top[0] - top[2])
        top0 = column_profile(ds["x"].values[0], ds["y"].values[0], m,
                              np.linspace(lo, hi, 21), dx)
        depth = float(np.mean(top0))
        return (ds["time"].values, np.asarray(sig), standing_wave_period(length, depth),
                {"length_m": length, "depth_m": depth})


class InternalSeiche(_Oscillation):
    """First interfacial mode of two layers under a free surface: the amplitude of the
    cos(pi x / L) mode of the heavy layer's thickness (its particles' area per bin of 2 dx,
    :func:`mfisph.analysis.measures.heavy_thickness`, which a stray heavy particle in the light
    layer does not distort; projected on the mode, which filters the particle-scale noise),
    against :func:`mfisph.theory.interfacial_wave_period`."""

    case = "internal_seiche"
    title = "internal seiche, first interfacial mode"
    ylabel = r"interface mode amplitude $a_1$ (m)"

    @staticmethod
    def series(ds):
        dx, m, lost, lo, length = _span(ds)
        fl = ds["fluid"].values[m]
        dens = np.atleast_1d(ds.attrs["fluid_densities"]).astype(float)
        heavy = int(np.argmax(dens))
        light = int(np.argmin(dens))
        edges = np.linspace(lo, lo + length, max(int(round(length / (2 * dx))), 4) + 1)
        mode = np.cos(np.pi * (0.5 * (edges[1:] + edges[:-1]) - lo) / length)
        sig = []
        for k in range(ds.sizes["time"]):
            keep = ~lost[k]
            thick = heavy_thickness(ds["x"].values[k][m][keep], ds["y"].values[k][m][keep],
                                    fl[keep], np.zeros(int(keep.sum()), dtype=np.int8), heavy,
                                    edges, dx)
            sig.append(2.0 * np.mean((thick - thick.mean()) * mode))
        h_lower = float(np.count_nonzero(fl == heavy)) * dx * dx / length
        h_upper = float(np.count_nonzero(fl == light)) * dx * dx / length
        theory = interfacial_wave_period(length, h_lower, h_upper, float(dens[heavy]),
                                         float(dens[light]))
        return (ds["time"].values, np.asarray(sig), theory,
                {"length_m": length, "h_lower_m": h_lower, "h_upper_m": h_upper,
                 "rho_lower": float(dens[heavy]), "rho_upper": float(dens[light])})


class ThreeLayerRest:
    """Layers at rest: the pressure against the exact hydrostatic profile of the starting
    layers (each fluid's density between its starting bottom and top), the spurious speed
    against the long-wave speed sqrt(g H), and the drift of each layer's mean height."""

    pressure_tolerance = 0.01
    """Mean |p - p_exact| below 0.75 H, over the last five frames, as a fraction of the bed
    pressure, that counts as agreement (issue 9's bound; measured 0.30 / 0.27 % at dx = 0.02
    / 0.01 over the scene's 2 s)."""
    speed_tolerance = 0.02
    """Median fluid speed at the end, as a fraction of sqrt(g H), that counts as at rest."""

    @staticmethod
    def layers(ds):
        """[(bottom, top, density)] of the starting layers, bottom first, and the depth H."""
        dx = float(ds.attrs["dx"])
        m = fluid_mask(ds)
        fl = ds["fluid"].values[m]
        y0 = ds["y"].values[0][m]
        dens = np.atleast_1d(ds.attrs["fluid_densities"])
        lay = sorted((float(y0[fl == f].min()) - 0.5 * dx, float(y0[fl == f].max()) + 0.5 * dx,
                      float(dens[f])) for f in np.unique(fl))
        return lay, lay[-1][1]

    @staticmethod
    def exact(y, layers, g):
        """Hydrostatic pressure (Pa) at heights y (m) under the stacked layers."""
        y = np.asarray(y, dtype=float)
        p = np.zeros_like(y)
        for lo, hi, rho in layers:
            p += rho * g * np.clip(hi - np.maximum(y, lo), 0.0, hi - lo)
        return p

    def row(self, path) -> dict:
        ds, finished, failure = open_run(path)
        g = abs(float(np.atleast_1d(ds.attrs["gravity"])[-1]))
        layers, depth = self.layers(ds)
        m, lost = _fluid(ds)
        bed = float(self.exact([0.0], layers, g)[0])
        errs = []
        for k in range(max(ds.sizes["time"] - 5, 0), ds.sizes["time"]):
            y, p = ds["y"].values[k][m], ds["p"].values[k][m]
            sel = (y < 0.75 * depth) & ~lost[k]
            errs.append(np.abs(p[sel] - self.exact(y[sel], layers, g)).mean())
        speed = np.hypot(ds["u"].values[-1][m], ds["v"].values[-1][m])[~lost[-1]]
        fl = ds["fluid"].values[m]
        drift = max(abs(float(ds["y"].values[-1][m][fl == f].mean()
                              - ds["y"].values[0][m][fl == f].mean())) for f in np.unique(fl))
        c = math.sqrt(g * depth)
        row = _run_row("three_layer_rest", path, ds, finished, failure) | {
               "t_reached": float(ds["time"].values[-1]), "depth_m": depth,
               "bed_pressure_pa": bed, "pressure_error": float(np.mean(errs)) / bed,
               "median_speed_end_m_s": float(np.median(speed)),
               "max_speed_end_m_s": float(speed.max()),
               "layer_drift_m": drift}
        row["agrees"] = bool(finished and row["pressure_error"] <= self.pressure_tolerance
                             and row["median_speed_end_m_s"] <= self.speed_tolerance * c)
        ds.close()
        return row

    @staticmethod
    def summary(row) -> str:
        return (f"pressure error {100 * row['pressure_error']:.1f} % of the bed pressure, "
                f"speed at the end median {row['median_speed_end_m_s']:.3f} / max "
                f"{row['max_speed_end_m_s']:.3f} m/s, layer drift "
                f"{1000 * row['layer_drift_m']:.2f} mm")

    def plot(self, paths, out):
        import matplotlib.pyplot as plt

        from mfisph.analysis.figures import save

        fig, (ax, bx) = plt.subplots(1, 2, figsize=(9.0, 3.8))
        for p in _coarse_first(paths):
            ds, finished, _ = open_run(p)
            g = abs(float(np.atleast_1d(ds.attrs["gravity"])[-1]))
            layers, depth = self.layers(ds)
            m, lost = _fluid(ds)
            keep = ~lost[-1]
            y, pr = ds["y"].values[-1][m][keep], ds["p"].values[-1][m][keep]
            label = f"dx = {float(ds.attrs['dx']):g} m"
            if not finished:
                label += f" (stopped at t = {float(ds['time'].values[-1]):.2f} s)"
            pts = ax.scatter(pr, y, s=3, lw=0, alpha=0.6, label=label)
            sp = np.hypot(ds["u"].values[:, m], ds["v"].values[:, m])
            t = ds["time"].values
            bx.semilogy(t[1:], np.median(sp, axis=1)[1:], color=pts.get_facecolor()[0],
                        lw=1.3, label=f"{label}, median")
            bx.semilogy(t[1:], sp.max(axis=1)[1:], color=pts.get_facecolor()[0], lw=0.8,
                        ls=":", label=f"{label}, max")
            ds.close()
        yy = np.linspace(0.0, depth, 200)
        ax.plot(self.exact(yy, layers, g), yy, "k-", lw=1.0, label="exact hydrostatic")
        for lo, _, _ in layers[1:]:
            ax.axhline(lo, color="0.6", lw=0.6, ls="--")
        ax.set_xlabel("p (Pa)")
        ax.set_ylabel("y (m)")
        ax.set_title("(a) pressure at the end", fontsize=9)
        ax.grid(alpha=0.3)
        ax.legend(fontsize=7, loc="upper right", markerscale=4)
        bx.axhline(self.speed_tolerance * math.sqrt(g * depth), color="k", lw=0.8, ls="--",
                   label=r"2 % of $\sqrt{gH}$")
        bx.set_xlabel("t (s)")
        bx.set_ylabel("fluid speed (m/s)")
        bx.set_title("(b) spurious speed", fontsize=9)
        bx.grid(alpha=0.3, which="both")
        bx.legend(fontsize=6, loc="upper left", bbox_to_anchor=(1.01, 1.0))
        fig.suptitle("three layers at rest (1400 / 1200 / 1000 kg/m$^3$)", fontsize=10)
        fig.tight_layout()
        save(fig, out, pdf=False)


class RayleighTaylor:
    """Heavy over light in a closed box: the spike (the lowest heavy particle) and the bubble
    (the highest light particle) against time, and the early growth of their half distance
    a(t) against linear theory from rest, a0 cosh(n t)
    (:func:`mfisph.theory.rayleigh_taylor_growth_rate`, one wavelength across the box)."""

    linear_window = 0.5
    """s: while k a < 1.1 (a0 = 0.15 m gives k a0 = 0.94), the growth is compared with linear
    theory; later it saturates below it, as it must."""
    tolerance = 0.05
    """Largest relative difference of a(t) from a0 cosh(n t) in the linear window that counts
    as agreement."""
    times = (1.0, 2.0, 3.0, 4.0, 5.0)
    """s: the spike and bubble positions the table reports (Grenier et al. 2009 and Hu & Adams
    2007 plot these runs to t = 5)."""

    @staticmethod
    def series(ds):
        """t, spike y, bubble y (m), the growth rate n (1/s), the box width (m)."""
        _, m, lost, _, width = _span(ds)
        fl = ds["fluid"].values[m]
        dens = np.atleast_1d(ds.attrs["fluid_densities"]).astype(float)
        nu = float(np.max(np.atleast_1d(ds.attrs["fluid_viscosities"])))
        heavy, light = int(np.argmax(dens)), int(np.argmin(dens))
        g = float(np.hypot(*np.atleast_1d(ds.attrs["gravity"]).astype(float)))
        ys = ds["y"].values[:, m]
        spike = np.array([ys[k][(fl == heavy) & ~lost[k]].min() for k in range(ys.shape[0])])
        bubble = np.array([ys[k][(fl == light) & ~lost[k]].max() for k in range(ys.shape[0])])
        n = rayleigh_taylor_growth_rate(float(dens[heavy]), float(dens[light]),
                                        2 * np.pi / width, nu, g)
        return ds["time"].values, spike, bubble, n, width

    def row(self, path) -> dict:
        ds, finished, failure = open_run(path)
        t, spike, bubble, n, width = self.series(ds)
        a = 0.5 * (bubble - spike)
        win = t <= self.linear_window + 1e-9
        err = a[win] / (a[0] * np.cosh(n * t[win])) - 1.0
        at = [(s, int(np.argmin(np.abs(t - s)))) for s in self.times if s <= t[-1] + 1e-9]
        row = _run_row("rayleigh_taylor", path, ds, finished, failure) | {
               "t_reached": float(t[-1]), "width_m": width, "growth_rate_theory": n,
               "early_growth_error": float(np.abs(err).max()),
               "spike_y": "; ".join(f"t={s:g}: {spike[k]:.3f}" for s, k in at),
               "bubble_y": "; ".join(f"t={s:g}: {bubble[k]:.3f}" for s, k in at)}
        row["agrees"] = bool(finished and row["n_lost_particles"] == 0
                             and row["early_growth_error"] <= self.tolerance)
        ds.close()
        return row

    @staticmethod
    def summary(row) -> str:
        return (f"early growth within {100 * row['early_growth_error']:.1f} % of linear theory "
                f"(n = {row['growth_rate_theory']:.3f} 1/s); spike y {row['spike_y']}; "
                f"bubble y {row['bubble_y']}")

    def plot(self, paths, out):
        import matplotlib.pyplot as plt

        from mfisph.analysis.figures import FLUID_COLOURS, save

        ordered = _coarse_first(paths)
        fig = plt.figure(figsize=(10.0, 4.4))
        grid = fig.add_gridspec(1, 7, width_ratios=[2.6, 0.25] + [1] * 5)
        ax = fig.add_subplot(grid[0, 0])
        for p in ordered:
            ds, finished, _ = open_run(p)
            t, spike, bubble, n, _ = self.series(ds)
            label = f"dx = {float(ds.attrs['dx']):g} m"
            if not finished:
                label += f" (stopped at t = {t[-1]:.2f} s)"
            line, = ax.plot(t, spike, lw=1.3, label=f"spike, {label}")
            ax.plot(t, bubble, lw=1.3, ls="--", color=line.get_color(),
                    label=f"bubble, {label}")
            ds.close()
        mid, a0 = 0.5 * (spike[0] + bubble[0]), 0.5 * (bubble[0] - spike[0])
        tt = np.linspace(0.0, 2.0, 100)
        ax.plot(tt, mid - a0 * np.cosh(n * tt), "k:", lw=1.0,
                label=rf"linear theory, $n$ = {n:.2f} 1/s")
        ax.plot(tt, mid + a0 * np.cosh(n * tt), "k:", lw=1.0)
        ax.axvspan(0, self.linear_window, color="0.92", zorder=0, label="compared window")
        ax.set_ylim(0.0, 2.0)
        ax.set_xlabel("t (s)")
        ax.set_ylabel("y (m)")
        ax.set_title("(a) spike and bubble", fontsize=9)
        ax.grid(alpha=0.3)
        ax.legend(fontsize=6, loc="lower left")
        ds, _, _ = open_run(ordered[-1])
        finest = float(ds.attrs["dx"])
        m = fluid_mask(ds)
        fl = ds["fluid"].values[m]
        for i, s in enumerate(self.times):
            bx = fig.add_subplot(grid[0, 2 + i])
            k = int(np.argmin(np.abs(ds["time"].values - s)))
            bx.scatter(ds["x"].values[k][m], ds["y"].values[k][m], s=0.4, lw=0,
                       c=[FLUID_COLOURS[int(f) % len(FLUID_COLOURS)] for f in fl])
            bx.set_aspect("equal")
            bx.set_xlim(0, 1)
            bx.set_ylim(0, 2)
            bx.set_xticks([])
            bx.set_yticks([])
            bx.set_title(f"({chr(98 + i)}) t = {float(ds['time'].values[k]):g} s", fontsize=8)
        names = str(ds.attrs.get("fluid_names", "")).split(", ")
        bx.legend(handles=[plt.Line2D([], [], ls="", marker="o", ms=4,
                                      color=FLUID_COLOURS[f % len(FLUID_COLOURS)],
                                      label=names[f] if f < len(names) else f"fluid {f}")
                           for f in np.unique(fl)], fontsize=7, loc="upper left",
                  bbox_to_anchor=(1.02, 1.0))
        ds.close()
        fig.suptitle("Rayleigh-Taylor, 1800 over 1000 kg/m$^3$, g = 1 m/s$^2$, Re = 420 "
                     f"(snapshots at dx = {finest:g} m)", fontsize=9)
        fig.tight_layout()
        save(fig, out, pdf=False)


CASES = {"dam_break": DamBreak(), "standing_wave": StandingWave(),
         "internal_seiche": InternalSeiche(), "rayleigh_taylor": RayleighTaylor(),
         "three_layer_rest": ThreeLayerRest()}


def case_of(path) -> str:
    """The gallery case of a run output, from its scene attribute."""
    ds, _, _ = open_run(path)
    name = str(ds.attrs.get("scene", ""))
    ds.close()
    if name not in CASES:
        raise ValueError(f"{path}: scene {name!r} is not a gallery case "
                         f"({', '.join(CASES)})")
    return name


def summarise(paths, table, plot_dir):
    """One table row per run; one figure per case, ``<plot_dir>/<case>.png``."""
    import matplotlib

    matplotlib.use("Agg")
    by_case = {}
    for p in paths:
        by_case.setdefault(case_of(p), []).append(p)
    rows = []
    for case, ps in by_case.items():
        rows += [CASES[case].row(p) for p in ps]
        CASES[case].plot(ps, Path(plot_dir) / f"{case}.png")
    write_rows(rows, table, first="case")
    return rows

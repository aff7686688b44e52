"""How much one run's head speed means: the same lock exchange with only its output times moved
(the table and plot of ``snakemake -j2 spread``), for each scene of the config (the free
surface and the rigid lid).

The loop lands a step on every output time (``step_landing``: by default each interval
between two output times divided into equal steps), so moving the output interval changes the
step lengths by a few per cent and nothing else of the physics. The head speed's response
to that is the run-to-run spread of the measurement
(:func:`mfisph.analysis.measures.head_speed`, against the two-layer theory for the run's own
depth): two settings whose head speeds differ by less than the spread at their resolution
cannot be told apart from one run each. Each row is one run; the spread of a scene at a
resolution is the range of its rows, its central value their median.
"""

from __future__ import annotations

import numpy as np

from mfisph.analysis.measures import energy_gain, front_series, head_speed, theory_head_speed
from mfisph.io.tables import write_rows
from mfisph.io.trajectory import open_trajectory


def _run_row(path) -> dict:
    ds = open_trajectory(path)
    xf = front_series(ds)
    u = head_speed(ds, xf=xf)
    theory = theory_head_speed(ds)
    row = {"run": str(path), "scene": str(ds.attrs.get("scene", "")),
           "dx": float(ds.attrs["dx"]), "output_interval_s": float(ds.attrs["output_interval"]),
           "steps": int(ds.attrs["n_steps"]), "head_speed": u, "theory_speed": theory,
           "error": u / theory - 1.0, "energy_gain": energy_gain(ds)}
    ds.close()
    return row


def spread_by_case(rows) -> dict:
    """{(scene, dx): (median, min, max) of the rows' head-speed errors}, scenes in the order
    they first appear, coarse resolutions first (a row without ``scene`` belongs to "")."""
    scenes = list(dict.fromkeys(r.get("scene", "") for r in rows))
    out = {}
    for scene in scenes:
        mine = [r for r in rows if r.get("scene", "") == scene]
        for dx in sorted({r["dx"] for r in mine}, reverse=True):
            err = np.array([r["error"] for r in mine if r["dx"] == dx])
            out[scene, dx] = (float(np.median(err)), float(err.min()), float(err.max()))
    return out


def observed_order(stats) -> dict:
    """{(scene, dx): p} with p = ln(|e_c| / |e|) / ln(dx_c / dx), e the median head-speed
    error at dx and e_c at the next coarser dx_c of the same scene (``spread_by_case``'s
    medians): the observed order of the error against the theory between the two. Where the
    ranges of the two resolutions are as wide as their medians the order is not resolved;
    the table carries both."""
    out = {}
    scenes = list(dict.fromkeys(scene for scene, _ in stats))
    for scene in scenes:
        dxs = sorted((dx for sc, dx in stats if sc == scene), reverse=True)
        for coarse, fine in zip(dxs, dxs[1:]):
            ec, ef = abs(stats[scene, coarse][0]), abs(stats[scene, fine][0])
            out[scene, fine] = (float(np.log(ec / ef) / np.log(coarse / fine))
                                if ec > 0.0 and ef > 0.0 else float("nan"))
    return out


def summarise(files, out_csv, out_png):
    """One row per run, each with its scene's and resolution's median and range and the
    observed order of the median against the next coarser resolution; writes the CSV and the
    plot, returns the rows."""
    rows = [_run_row(f) for f in files]
    stats = spread_by_case(rows)
    orders = observed_order(stats)
    for r in rows:
        med, lo, hi = stats[r["scene"], r["dx"]]
        r |= {"median_error_at_dx": med, "spread_at_dx": hi - lo,
              "observed_order_at_dx": orders.get((r["scene"], r["dx"]), float("nan"))}
    order = list(dict.fromkeys(r["scene"] for r in rows))
    rows.sort(key=lambda r: (order.index(r["scene"]), -r["dx"], r["output_interval_s"]))
    write_rows(rows, out_csv, first="run")
    _plot(rows, stats, orders, out_png)
    return rows


def _plot(rows, stats, orders, out):
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    from mfisph.analysis.figures import save

    scenes = list(dict.fromkeys(scene for scene, _ in stats))
    fig, axes = plt.subplots(1, len(scenes), figsize=(6.2 * len(scenes), 4.6), sharey=True,
                             squeeze=False)
    for ax, scene in zip(axes[0], scenes):
        mine = [(dx, v) for (sc, dx), v in stats.items() if sc == scene]
        for (dx, (med, lo, hi)), colour in zip(mine, ("C0", "C1", "C2", "C3")):
            sel = [r for r in rows if r["scene"] == scene and r["dx"] == dx]
            iv = [r["output_interval_s"] for r in sel]
            p = orders.get((scene, dx))
            ax.plot(iv, [100 * r["error"] for r in sel], "o-", color=colour, ms=6,
                    label=f"dx = {dx:g} m: median {100 * med:+.1f} %, range "
                          f"{100 * (hi - lo):.1f} points"
                          + ("" if p is None else f", order {p:.1f} from the coarser"))
            ax.axhspan(100 * lo, 100 * hi, color=colour, alpha=0.12, lw=0)
            ax.axhline(100 * med, color=colour, ls="--", lw=1)
        ax.axhline(0.0, color="k", lw=0.8)
        ax.set_xlabel("output interval (s): only the step lengths move")
        ax.set_title(f"{scene}: one run's head-speed error and its spread", fontsize=9)
        ax.grid(alpha=0.3)
        ax.legend(fontsize=7, loc="upper center", bbox_to_anchor=(0.5, -0.15), ncol=1,
                  frameon=False)
    axes[0][0].set_ylabel("head speed against theory (%)")
    save(fig, out, pdf=False)

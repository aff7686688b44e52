"""How much one run's head speed means: the same lock exchange with only its output times moved
(the table and plot of ``snakemake -j2 spread``).

The loop lands a step on every output time (two even steps where fewer than two full ones
remain), so moving the output interval changes a few step lengths and nothing else of the
physics. The head speed's response to that is the run-to-run spread of the measurement
(:func:`mfisph.analysis.measures.head_speed`, against the two-layer theory for the run's own
depth): two settings whose head speeds differ by less than the spread at their resolution
cannot be told apart from one run each. Each row is one run; the spread of a resolution is the
range of its rows, its central value their median.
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
    row = {"run": str(path), "dx": float(ds.attrs["dx"]),
           "output_interval_s": float(ds.attrs["output_interval"]),
           "steps": int(ds.attrs["n_steps"]), "head_speed": u, "theory_speed": theory,
           "error": u / theory - 1.0, "energy_gain": energy_gain(ds)}
    ds.close()
    return row


def spread_by_dx(rows) -> dict:
    """{dx: (median, min, max) of the rows' head-speed errors}."""
    out = {}
    for dx in sorted({r["dx"] for r in rows}, reverse=True):
        err = np.array([r["error"] for r in rows if r["dx"] == dx])
        out[dx] = (float(np.median(err)), float(err.min()), float(err.max()))
    return out


def summarise(files, out_csv, out_png):
    """One row per run, each with its resolution's median and range; writes the CSV and the
    plot, returns the rows."""
    rows = [_run_row(f) for f in files]
    stats = spread_by_dx(rows)
    for r in rows:
        med, lo, hi = stats[r["dx"]]
        r |= {"median_error_at_dx": med, "spread_at_dx": hi - lo}
    rows.sort(key=lambda r: (-r["dx"], r["output_interval_s"]))
    write_rows(rows, out_csv, first="run")
    _plot(rows, stats, out_png)
    return rows


def _plot(rows, stats, out):
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    from mfisph.analysis.figures import save

    fig, ax = plt.subplots(figsize=(7.0, 3.8))
    for (dx, (med, lo, hi)), colour in zip(stats.items(), ("C0", "C1", "C2", "C3")):
        sel = [r for r in rows if r["dx"] == dx]
        iv = [r["output_interval_s"] for r in sel]
        ax.plot(iv, [100 * r["error"] for r in sel], "o-", color=colour, ms=6,
                label=f"dx = {dx:g} m: median {100 * med:+.1f} %, range {100 * (hi - lo):.1f} "
                      "points")
        ax.axhspan(100 * lo, 100 * hi, color=colour, alpha=0.12, lw=0)
        ax.axhline(100 * med, color=colour, ls="--", lw=1)
    ax.axhline(0.0, color="k", lw=0.8)
    ax.set_xlabel("output interval (s): only the steps that land on output times move")
    ax.set_ylabel("head speed against theory (%)")
    ax.set_title("lock exchange: one run's head-speed error and its spread", fontsize=9)
    ax.grid(alpha=0.3)
    ax.legend(fontsize=7, loc="best")
    save(fig, out, pdf=False)

"""Where the lock exchange's mechanical energy goes, step by step (``snakemake -j2 budget``):
the per-step energy budget of :mod:`mfisph.simulation.budget` summed over the run, per
resolution.

Each run writes its trajectory and, beside it, the budget of every step (``mfisph run ...
--energy-budget``; :func:`budget_path`). The table has one row per run: the energy the first
``settle`` seconds lost (the column settling onto its bed, which hides a creation of the same
size from the frames' energy) and, after it, the sums of the energy change, the viscous and
SPS work, and the pressure's work split as the budget splits it (``t_old`` against the last
velocity's divergence, ``t_new``, ``t_walls`` on the solid particles, ``w_p_other`` the part of
the gradient that is not the divergence's adjoint, the compact PPE's local base; ``w_update``
the position update's own term, 0 with the central one), each in J/m
and as a percentage of the potential energy the run released (from its frames). The plot
draws the running sums against time, one panel per resolution.
"""

from __future__ import annotations

import csv
from pathlib import Path

import numpy as np

from mfisph.analysis.measures import energy_budget
from mfisph.io.tables import write_rows
from mfisph.io.trajectory import open_run

TERMS = ("energy_change", "w_visc", "t_old", "t_new", "t_walls", "w_p_other", "w_update",
         "residual")
"""The budget's columns summed after the settling, J/m."""


def budget_path(trajectory) -> Path:
    """Where the budget of the run written to ``trajectory`` lies: ``<stem>.budget.csv``."""
    p = Path(trajectory)
    return p.with_name(p.stem + ".budget.csv")


def read_budget(path) -> dict:
    """The budget's columns as float arrays; a budget that does not start at the run's first
    step (a resumed run's) is refused, since its sums would miss the steps before."""
    with open(path, newline="") as fh:
        rows = list(csv.DictReader(fh))
    if not rows:
        raise ValueError(f"{path}: the budget has no steps")
    cols = {k: np.array([float(r[k]) for r in rows]) for k in rows[0]}
    if abs(cols["t"][0] - cols["dt"][0]) > 1e-9 * max(cols["dt"][0], 1e-300):
        raise ValueError(f"{path}: the budget starts at t = {cols['t'][0] - cols['dt'][0]:.4g} s, "
                         "not at 0 (a resumed run); rerun it with --no-resume")
    return cols


def run_row(path, settle: float) -> tuple[dict, dict]:
    """One run's row (module docstring) and its budget columns."""
    ds, finished, failure = open_run(path)
    _, ep, _ = energy_budget(ds)
    released = -float(ep.min())
    b = read_budget(budget_path(path))
    start = b["t"] - b["dt"]
    late = start >= settle - 1e-12
    row = {"run": str(path), "scene": str(ds.attrs.get("scene", "")), "dx": float(ds.attrs["dx"]),
           "finished": finished, "failure": failure, "t_end": float(b["t"][-1]),
           "steps": int(len(b["t"])), "released_pe": released, "settle_s": settle,
           "settling": float(b["energy_change"][~late].sum())}
    for k in TERMS:
        row[k] = float(b[k][late].sum())
    for k in ("settling",) + TERMS:
        row[f"{k}_pct"] = 100.0 * row[k] / released if released > 0 else np.nan
    ds.close()
    return row, b


def summarise(files, out_csv, out_png, settle: float = 0.1):
    """The table (rows by resolution, coarsest first) and the plot; returns the rows."""
    runs = [run_row(f, settle) for f in files]
    runs.sort(key=lambda rb: -rb[0]["dx"])
    rows = [r for r, _ in runs]
    write_rows(rows, out_csv, first="run")
    _plot(runs, out_png)
    return rows


_LABELS = {"energy_change": "energy change", "w_visc": "viscous + SPS work",
           "t_old": "pressure on the last velocity's divergence (t_old)",
           "t_new": "pressure on the new velocity's divergence (t_new)",
           "t_walls": "pressure at the walls (t_walls)",
           "w_p_other": "gradient beyond the divergence's adjoint (w_p_other)"}


def _plot(runs, out):
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    from mfisph.analysis.figures import save

    fig, axes = plt.subplots(1, len(runs), figsize=(4.6 * len(runs), 4.0), squeeze=False,
                             sharey=True)
    for ax, (r, b) in zip(axes[0], runs):
        t = b["t"]
        for i, k in enumerate(_LABELS):
            ax.plot(t, np.cumsum(b[k]), color=f"C{i}", lw=2.0 if k == "energy_change" else 1.2,
                    label=_LABELS[k])
        ax.axvline(r["settle_s"], color="0.6", lw=0.8, ls=":")
        ax.axhline(0.0, color="k", lw=0.6)
        ax.set_title(f"dx = {r['dx']:g} m, released PE {r['released_pe']:.1f} J/m\nafter "
                     f"{r['settle_s']:g} s: t_old {r['t_old']:+.2f}, w_p_other "
                     f"{r['w_p_other']:+.2f}, energy {r['energy_change']:+.2f} J/m", fontsize=8)
        ax.set_xlabel("t (s)")
        ax.grid(alpha=0.3)
    axes[0][0].set_ylabel("running sum since t = 0 (J/m)")
    axes[0][-1].legend(fontsize=6.5, loc="lower left")
    fig.suptitle(f"{runs[0][0]['scene']}: where the mechanical energy goes "
                 "(per-step budget; dotted: end of the settling)", fontsize=9)
    fig.subplots_adjust(top=0.80)
    save(fig, out, pdf=False)

"""Dense-front Froude number against the two-layer theory across density ratio, lock length
and lid: the table and plot of ``snakemake -j2 validate``.

Each run is a full-depth lock release (a lock-exchange scene with another heavy density, lock
length or a rigid lid); its head speed is :func:`mfisph.analysis.measures.head_speed` and its
reference the two-layer theory of :mod:`mfisph.theory` for the run's own densities and depth.
That theory has a rigid lid; under the scenes' free surface the release also drives the tank's
seiche, whose flow at the bed moves the front by an amount that depends on the lock and tank
lengths (:func:`mfisph.analysis.measures.free_surface_drift`, from the run's own heavy layer):
each row carries it and the error against theory plus drift as well. The Froude number is
referenced to the light fluid, Fr = U / sqrt(g'_l H) with g'_l = g (rho_h - rho_l) / rho_l,
the scaling of the dense front's Benjamin condition.
"""

from __future__ import annotations

import math

import numpy as np

from mfisph.analysis.measures import (
    fluid_mask,
    free_surface_drift,
    front_series,
    head_speed,
    theory_head_speed,
)
from mfisph.io.tables import write_rows
from mfisph.io.trajectory import open_trajectory
from mfisph.theory import G, lock_exchange_fronts


def _run_row(path):
    ds = open_trajectory(path)
    dens = np.atleast_1d(ds.attrs["fluid_densities"]).astype(float)
    rho_h, rho_l = float(dens[0]), float(dens.min())
    isf = fluid_mask(ds)
    heavy = isf & (ds["fluid"].values == 0)
    dx = float(ds.attrs["dx"])
    x0 = ds["x"].values[0]
    y0 = ds["y"].values[0]
    depth = float(y0[isf].max()) + 0.5 * dx
    lock = float(x0[heavy].max() - x0[isf].min()) + dx
    g = float(np.hypot(*np.atleast_1d(ds.attrs["gravity"]).astype(float)))
    xf = front_series(ds)
    u = head_speed(ds, xf=xf)
    theory = theory_head_speed(ds)
    drift = free_surface_drift(ds, xf=xf)
    scale = math.sqrt(g * (rho_h - rho_l) / rho_l * depth)
    lid = not int(ds.attrs.get("free_surface", 1))
    ds.close()
    return {"run": str(path), "lid": lid, "rho_heavy": rho_h, "rho_light": rho_l,
            "density_ratio": rho_l / rho_h, "lock_length_m": lock, "depth_m": depth, "dx": dx,
            "head_speed": u, "theory_speed": theory, "froude": u / scale,
            "froude_theory": theory / scale, "error": u / theory - 1.0,
            "free_surface_drift": drift, "froude_theory_free_surface": (theory + drift) / scale,
            "error_free_surface": u / (theory + drift) - 1.0}


def summarise(files, out_csv, out_png):
    """One row per run (see the module docstring); writes the CSV and the plot."""
    rows = [_run_row(f) for f in files]
    write_rows(rows, out_csv, first="run")
    _plot(rows, out_png)
    return rows


def _plot(rows, out):
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    from mfisph.analysis.figures import save

    fig, ax = plt.subplots(figsize=(8.2, 4.0))
    r = np.linspace(0.3, 0.995, 80)
    fr = [lock_exchange_fronts(1.0 / x, 1.0, 1.0).dense_speed / math.sqrt(G * (1.0 / x - 1.0))
          for x in r]
    ax.plot(r, fr, "k-", lw=1.2, label="two-layer theory (dense front)")
    ax.axhline(0.5, color="0.5", ls=":", lw=0.8, label="Fr = 1/2")
    groups = sorted({(round(row["lock_length_m"], 3), row["lid"]) for row in rows})
    for (lk, lid), marker, colour in zip(groups, "osD^v", ("C0", "C1", "C2", "C3", "C4")):
        sel = [row for row in rows if (round(row["lock_length_m"], 3), row["lid"]) == (lk, lid)]
        what = f"lock {lk:g} m, " + ("rigid lid" if lid else "free surface")
        r_sel = [row["density_ratio"] for row in sel]
        if not lid:
            ax.plot(r_sel, [row["froude_theory_free_surface"] for row in sel], marker, ms=4,
                    color=colour, alpha=0.45, label=f"theory + seiche drift, {what}")
        ax.plot(r_sel, [row["froude"] for row in sel], marker, ms=6, mfc="none", mew=1.5,
                color=colour, label=f"mfisph, {what}")
    dxs = sorted({row["dx"] for row in rows})
    ax.set_xlabel(r"density ratio $\rho_l / \rho_h$")
    ax.set_ylabel(r"$U / \sqrt{g'_l H}$")
    ax.set_title("dense-front Froude number, dx = " + ", ".join(f"{d:g}" for d in dxs) + " m",
                 fontsize=9)
    ax.set_ylim(0.3, 0.7)
    ax.grid(alpha=0.3)
    ax.legend(fontsize=7, loc="upper left", bbox_to_anchor=(1.01, 1.0), frameon=False)
    save(fig, out, pdf=False)

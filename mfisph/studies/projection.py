"""Two values of one numerical setting against each other, on states with a known answer and
on the lock exchange: the compact PPE against the exact projection (numerics ``projection``;
the table and plot of ``snakemake -j2 projection``) and P = 0 on the free surface against the
extrapolated surface rows (``free_surface_pressure``; ``snakemake -j2 surface``).

Each scene of the config runs at each resolution once per value, with everything else at the
defaults. A run of a scene named as a state at rest (config ``projection:
still``) is measured against its exact answer, u = 0: the peak fluid speed over the run, the
median at its end, and how far the fluid's mean height moved (a settling column). A release
(the lock exchange) is measured by the dense front's head speed against the two-layer theory
for its depth (:func:`mfisph.analysis.measures.head_speed`), the largest rise of the mechanical
energy above its start and the energy lost by t = 1 s (the frame nearest it), both as
fractions of the released potential energy.
Every row carries the safety nets' counts (wall-guard corrections, steps with a deep clamp).
"""

from __future__ import annotations

import numpy as np

from mfisph.analysis.measures import (
    energy_budget,
    energy_gain,
    fluid_mask,
    front_series,
    head_speed,
    theory_head_speed,
)
from mfisph.defaults import CHOICES, Numerics
from mfisph.io.tables import write_rows
from mfisph.io.trajectory import open_run

STILL_BOUND = 5e-3  # m/s: the peak spurious speed a state at rest may keep (issue bound)


def _speeds(ds):
    m = fluid_mask(ds)
    return np.hypot(ds["u"].values[:, m], ds["v"].values[:, m])


def _setting_value(ds, setting):
    """The run's value of ``setting``, from its attributes (a default-valued setting that acts
    is recorded; one that does not act is not, and reads as the default)."""
    return str(ds.attrs.get(f"numerics_{setting}", getattr(Numerics(), setting)))


def run_row(path, still_scenes=(), setting="projection") -> tuple[dict, tuple]:
    """One run's row of the table (finished run or its ``.partial``) and the series its plot
    draws, (t, peak speed per frame) or (t, energy change in % of the released PE); a run of a
    scene in ``still_scenes`` is measured as a state at rest, any other as a lock release. The
    row names the run's value of ``setting`` under that name."""
    ds, finished, failure = open_run(path)
    t = ds["time"].values
    row = {"run": str(path), "scene": str(ds.attrs.get("scene", "")),
           "dx": float(ds.attrs["dx"]),
           setting: _setting_value(ds, setting),
           "finished": finished, "failure": failure, "t_reached": float(t.max()),
           "steps": int(ds.attrs.get("n_steps", 0)),
           "wall_time_s": float(ds.attrs.get("wall_time_s", np.nan)),
           "wall_corrections": int(ds.attrs.get("n_wall_corrections", 0)),
           "deep_clamp_steps": int(ds.attrs.get("n_deep_clamp_steps", 0))}
    if row["scene"] in still_scenes:
        speed = _speeds(ds)
        m = fluid_mask(ds)
        y = ds["y"].values[:, m]
        row |= {"case": "still", "peak_speed": float(speed.max()),
                "median_speed_end": float(np.median(speed[-1])),
                "mean_height_change_m": float(y[-1].mean() - y[0].mean()),
                "still": bool(speed.max() < STILL_BOUND)}
        series = (t, speed.max(axis=1))
    else:
        ek, ep, _ = energy_budget(ds)
        released = -float(ep.min())
        k1 = int(np.argmin(np.abs(t - 1.0)))
        u = head_speed(ds, xf=front_series(ds))
        theory = theory_head_speed(ds)
        row |= {"case": "release", "head_speed": u, "theory_speed": theory,
                "head_speed_error": u / theory - 1.0, "energy_gain": energy_gain(ds),
                "energy_lost_by_1s": -float(ek[k1] + ep[k1]) / released,
                "t_energy_lost": float(t[k1])}
        series = (t, 100 * (ek + ep) / released)
    ds.close()
    return row, series


def _differs(value, default) -> bool:
    try:
        return float(value) != float(default)
    except (TypeError, ValueError):
        return str(value) != str(default)


def common_overrides(files, setting) -> dict:
    """The numerics (other than ``setting``) that every run in ``files`` sets away from the
    defaults, from the files' attributes: what the study held fixed besides its setting (a
    config block's ``numerics:``)."""
    defaults = Numerics()
    common = None
    for f in files:
        ds, _, _ = open_run(f)
        named = {k.removeprefix("numerics_"): v for k, v in ds.attrs.items()
                 if k.startswith("numerics_")}
        ds.close()
        mine = {k: v for k, v in named.items() if k != setting and hasattr(defaults, k)
                and _differs(v, getattr(defaults, k))}
        common = mine if common is None else {k: v for k, v in common.items()
                                              if k in mine and not _differs(mine[k], v)}
    return common or {}


def summarise(files, out_csv, out_png, still_scenes=(), setting="projection"):
    """The table (one row per run, in scene / resolution / value order, the values in the order
    of :data:`mfisph.defaults.CHOICES`) and the plot; returns the rows."""
    if setting not in CHOICES:
        raise ValueError(f"setting {setting!r} is not a numerics choice; choose from "
                         f"{', '.join(sorted(CHOICES))}")
    values = CHOICES[setting]
    runs = [run_row(f, still_scenes, setting) for f in files]
    rows = [r for r, _ in runs]
    scenes = list(dict.fromkeys(r["scene"] for r in rows))
    rows.sort(key=lambda r: (scenes.index(r["scene"]), -r["dx"], values.index(r[setting])))
    write_rows(rows, out_csv, first="run")
    _plot(runs, rows, out_png, setting, common_overrides(files, setting))
    return rows


def _plot(runs, rows, out, setting, overrides=None):
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    from mfisph.analysis.figures import save

    fig, (a_still, a_rel) = plt.subplots(1, 2, figsize=(12.4, 4.2))
    style = dict(zip(CHOICES[setting], ("-", "--", "-.", ":")))
    keys = list(dict.fromkeys((r["scene"], r["dx"]) for r in rows))
    colour = {k: f"C{i % 10}" for i, k in enumerate(keys)}
    for r, (t, curve) in runs:
        c, ls = colour[r["scene"], r["dx"]], style[r[setting]]
        name = f"{r['scene']}, dx = {r['dx']:g} m, {r[setting]}"
        if r["case"] == "still":
            a_still.semilogy(t[1:], np.maximum(curve[1:], 1e-6), ls, color=c,
                             label=f"{name}: peak {r['peak_speed']:.3g} m/s")
        else:
            a_rel.plot(t, curve, ls, color=c,
                       label=f"{name}: front {100 * r['head_speed_error']:+.1f} %, "
                             f"gain {100 * r['energy_gain']:.2f} %")
    a_still.axhline(STILL_BOUND, color="k", lw=0.8, ls=":")
    a_still.text(0.01, STILL_BOUND * 1.15, "bound 5e-3 m/s",
                 transform=a_still.get_yaxis_transform(), fontsize=7)
    a_still.set_xlabel("t (s)")
    a_still.set_ylabel("peak fluid speed (m/s); exact answer 0")
    names = ", ".join(f"{'solid' if ls == '-' else 'dashed' if ls == '--' else ls} {v}"
                      for v, ls in style.items())
    a_still.set_title(f"states at rest, {setting}: {names}", fontsize=9)
    a_rel.axhline(0.0, color="k", lw=0.8)
    a_rel.set_xlabel("t (s)")
    a_rel.set_ylabel("mechanical energy - start (% of the released PE)")
    a_rel.set_title("lock exchange: energy (it may only fall); front against two-layer theory",
                    fontsize=9)
    if overrides:
        fig.suptitle("every run also: " + ", ".join(f"{k} = {v}" for k, v in overrides.items()),
                     fontsize=9)
    for ax in (a_still, a_rel):
        ax.grid(alpha=0.3)
        if ax.lines:
            ax.legend(fontsize=6.5, loc="best")
    save(fig, out, pdf=False)

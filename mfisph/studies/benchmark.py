"""Run time against error: the table and Pareto plot of ``snakemake -j2 benchmark``.

Errors are measured against references no run is tuned to: the two-layer theory of the
dense front's head speed (:mod:`mfisph.theory`, 0.446 m/s for the paper's tank; measured as
:func:`mfisph.analysis.measures.head_speed`), and the finest run of the sweep (front position at the
snapshot times and the L1 difference of the heavy-fluid thickness profile).
"""

from __future__ import annotations

import json
import os
import sys
from pathlib import Path

import numpy as np

from mfisph.analysis.measures import (
    frame_index,
    free_surface_drift,
    front_series,
    head_speed,
    heavy_thickness,
    snapshot_times,
    theory_head_speed,
)
from mfisph.defaults import Numerics
from mfisph.io.tables import write_rows
from mfisph.io.trajectory import open_trajectory, partial_path


def _profile(ds, k, edges):
    return heavy_thickness(ds["x"].values[k], ds["y"].values[k], ds["fluid"].values,
                           ds["kind"].values, 0, edges, float(ds.attrs["dx"]))


def summarise(files, reference, out_csv, times=None):
    """One row per run: cost figures from the file attributes, errors against the
    reference run and theory (profiles at ``times``, s; default the scene snapshots).
    Returns the rows."""
    ref = open_trajectory(reference)
    times = snapshot_times(ref) if times is None else times
    edges = np.linspace(float(ref.attrs["tank_xmin"]), float(ref.attrs["tank_xmax"]), 26)
    ref_front = front_series(ref)
    rows = []
    for f in files:
        f = Path(f)
        if not f.exists() and partial_path(f).exists():
            # a run that diverged: record how far it got, no errors
            import netCDF4

            with netCDF4.Dataset(partial_path(f)) as nc:
                rows.append({"run": f.stem, "dx": float(nc.dx), "cfl": float(nc.numerics_cfl),
                             "ppe_rtol": float(nc.numerics_ppe_rtol),
                             "outcome": f"diverged at t = {float(nc['time'][:].max()):.2f} s",
                             "front_err_vs_finest_m": np.nan,
                             "front_speed_err_vs_theory": np.nan, "wall_time_s": np.nan})
            continue
        ds = open_trajectory(f)
        xf = front_series(ds)
        phases = json.loads(ds.attrs.get("phase_times_s", "{}"))
        row = {
            "run": Path(f).stem,
            "dx": float(ds.attrs["dx"]),
            "cfl": float(ds.attrs["numerics_cfl"]),
            "ppe_rtol": float(ds.attrs["numerics_ppe_rtol"]),
            "n_fluid": int(ds.attrs["n_fluid_particles"]),
            "steps": int(ds.attrs["n_steps"]),
            "wall_time_s": float(ds.attrs["wall_time_s"]),
            "particle_steps_per_s": float(ds.attrs["particle_steps_per_s"]),
            "peak_memory_mb": float(ds.attrs.get("peak_memory_mb", np.nan)),
            "front_speed": head_speed(ds, xf=xf),
            "theory_speed": theory_head_speed(ds),
            "free_surface_drift": free_surface_drift(ds, xf=xf),
            "outcome": "finished",
        }
        for name, v in phases.items():
            row[f"time_{name}_s"] = v
        row["front_speed_err_vs_theory"] = float(
            row["front_speed"] / row["theory_speed"] - 1.0)
        row["front_speed_err_vs_theory_free_surface"] = float(
            row["front_speed"] / (row["theory_speed"] + row["free_surface_drift"]) - 1.0)
        errs, l1s = [], []
        for s in times:
            k = frame_index(ds, s)
            kr = frame_index(ref, s)
            errs.append(abs(xf[k] - ref_front[kr]))
            l1s.append(float(np.abs(_profile(ds, k, edges) - _profile(ref, kr, edges)).mean()))
            row[f"front_at_{s:g}"] = float(xf[k])
        row["front_err_vs_finest_m"] = float(np.mean(errs))
        row["thickness_l1_vs_finest_m"] = float(np.mean(l1s))
        rows.append(row)
        ds.close()
    ref.close()
    write_rows(rows, out_csv, first="run")
    return rows


_DEFAULT = Numerics()


def observed_order(rows):
    """Order of convergence of the front error against the finest run, from a log fit."""
    pts = [(r["dx"], r["front_err_vs_finest_m"]) for r in rows
           if r["front_err_vs_finest_m"] > 0 and r["cfl"] == _DEFAULT.cfl
           and r["ppe_rtol"] == _DEFAULT.ppe_rtol]
    if len(pts) < 2:
        return np.nan
    dx, e = np.log(np.array(pts)).T
    return float(np.polyfit(dx, e, 1)[0])


def pareto_plot(rows, out, default_cfl=_DEFAULT.cfl, default_rtol=_DEFAULT.ppe_rtol):
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt
    import matplotlib.ticker  # noqa: F401

    fig, axs = plt.subplots(1, 2, figsize=(10, 4))
    base = [r for r in rows if r["cfl"] == default_cfl and r["ppe_rtol"] == default_rtol]
    groups = {"resolution": base}
    for dx in sorted({r["dx"] for r in rows if r["cfl"] != default_cfl
                      or r["ppe_rtol"] != default_rtol}):
        ref = [r for r in base if r["dx"] == dx]
        groups[f"cfl, dx = {dx:g}"] = ref + [r for r in rows if r["dx"] == dx
                                             and r["cfl"] != default_cfl]
        groups[f"PPE rtol, dx = {dx:g}"] = ref + [r for r in rows if r["dx"] == dx
                                                 and r["ppe_rtol"] != default_rtol]
    for ax, key, label in ((axs[0], "front_err_vs_finest_m", "front error vs finest run (m)"),
                           (axs[1], "front_speed_err_vs_theory",
                            "|head speed error| vs two-layer theory (fraction)")):
        # errors are signed (a slow head speed < 0): their size goes on the log axis
        plotted = False
        for name, rs in groups.items():
            # the reference run has zero error against itself: leave it off the log axis
            rs = sorted((r for r in rs if np.isfinite(r[key]) and abs(r[key]) > 0),
                        key=lambda r: r["wall_time_s"])
            if rs:
                plotted = True
                ax.plot([r["wall_time_s"] for r in rs], [abs(r[key]) for r in rs], "o-",
                        label=name)
        d = [r for r in rows if r["cfl"] == default_cfl and r["ppe_rtol"] == default_rtol
             and r["dx"] == 0.01]
        if d and np.isfinite(d[0][key]) and abs(d[0][key]) > 0:
            ax.plot(d[0]["wall_time_s"], abs(d[0][key]), "k*", ms=14,
                    label="default (dx = 0.01)")
        if plotted:
            ax.set_xscale("log")
            ax.set_yscale("log")
            ax.xaxis.set_minor_formatter(matplotlib.ticker.NullFormatter())
            ax.yaxis.set_minor_formatter(matplotlib.ticker.NullFormatter())
        ax.set_xlabel("wall time (s)")
        ax.set_ylabel(label)
        ax.grid(alpha=0.3, which="both")
        if ax.get_legend_handles_labels()[0]:
            ax.legend(fontsize=7)
        else:  # no run with a finite, non-zero error of this kind
            ax.text(0.5, 0.5, "no run to show", ha="center", va="center",
                    transform=ax.transAxes, color="0.5")
    fig.tight_layout()
    from mfisph.analysis.figures import save

    save(fig, out, pdf=False)


SKIP_CASES = {
    # name: (scene, run options, what is skipped relative to its partner)
    "lock_turbulence_on": ("lock_exchange", {"turbulence": "on"}, ""),
    "lock_turbulence_off": ("lock_exchange", {"turbulence": "off"},
                            "no velocity gradient, strain rate, eddy viscosity or SPS stress"),
    "two_fluids_at_rest": ("stratified_rest", {}, ""),
    "one_fluid_at_rest": ("still_tank", {}, "no interface identification (paper 4.3)"),
}


def skip_savings(scene_dir, out_csv, dx=0.02, t_end=0.5, repeats=3):
    """Median per-step cost of each case in :data:`SKIP_CASES`, by phase, to a CSV."""
    import tempfile

    from mfisph.case.scene import load_scene
    from mfisph.simulation.runner import run

    rows = []
    for name, (scene_name, opts, skipped) in SKIP_CASES.items():
        scene = load_scene(Path(scene_dir) / f"{scene_name}.yaml").with_run_options(
            dx=dx, t_end=t_end, **opts)
        per_step, phases = [], []
        for _ in range(repeats):
            with tempfile.TemporaryDirectory() as tmp:
                res = run(scene, Path(tmp) / "s.nc", progress=False, checkpoint_every=None)
            per_step.append(res.wall_time_s / res.n_steps)
            phases.append({k: v / res.n_steps for k, v in res.timers.items()})
        row = {"case": name, "scene": scene_name, "dx": dx, "n_fluid": res.n_fluid,
               "skipped": skipped, "ms_per_step_median": 1e3 * float(np.median(per_step))}
        for k in phases[0]:
            row[f"ms_{k}"] = 1e3 * float(np.median([p[k] for p in phases]))
        rows.append(row)
    write_rows(rows, out_csv, first="case")
    return rows


SCALING_TARGET_EXPONENT = 1.1
"""The per-step cost may grow no faster than N^this from 2.5e3 to 1.6e5 particles (issue 10)."""
SCALING_TARGET_THROUGHPUT = 6e5
"""Fluid particle-steps per second aimed for at 1e4 particles on 2 threads (issue 10)."""


def _rss_mb() -> float:
    """Resident memory of this process now, MB (Linux ``/proc``; NaN elsewhere)."""
    try:
        pages = int(Path("/proc/self/statm").read_text().split()[1])
    except (OSError, IndexError, ValueError):
        return float("nan")
    return pages * os.sysconf("SC_PAGE_SIZE") / 2**20


def _peak_rss_mb() -> float:
    """Peak resident memory of this process so far, MB (``ru_maxrss``; NaN where absent)."""
    try:
        import resource
    except ImportError:
        return float("nan")
    peak = resource.getrusage(resource.RUSAGE_SELF).ru_maxrss
    return peak / 2**20 if sys.platform == "darwin" else peak / 2**10


def _timed_block(model, steps):
    """Advance ``model`` by ``steps`` steps; returns the wall time per step (s) and each
    phase's time per step (s) from the model's timers."""
    import time

    before = dict(model.timers)
    t0 = time.perf_counter()
    for _ in range(steps):
        model.step(model.time_step(1.0)[0])
    wall = (time.perf_counter() - t0) / steps
    return wall, {k: (v - before.get(k, 0.0)) / steps for k, v in model.timers.items()}


def scaling(scene_path, out_csv, out_png, dxs=(0.01, 0.0071, 0.005, 0.0035, 0.0025),
            warmup=30, steps=40, repeats=3):
    """Per-step cost against particle count: the lock exchange advanced ``warmup`` steps from
    rest, then ``repeats`` blocks of ``steps`` steps timed; medians to a CSV, a log-log plot
    with the fitted exponent, and the exponent returned. Threads: whatever Numba is given.

    Memory: ``peak_rss_mb`` is the process's peak resident memory once a size is done, and
    ``bytes_per_particle`` that peak less the resident memory before the first model was
    built (interpreter, libraries, compiled kernels), per particle (fluid and solid). Sizes
    run in the order given and each model is freed before the next, so in a fresh process
    (as ``mfisph scaling`` runs) with ascending sizes the peak of each row is its own."""
    import numba
    from threadpoolctl import threadpool_limits

    from mfisph.case.scene import load_scene
    from mfisph.simulation.model import Model

    rows = []
    blas = threadpool_limits(limits=1, user_api="blas")  # as simulation.run does
    base_mb = _rss_mb()
    for dx in dxs:
        scene = load_scene(scene_path).with_run_options(dx=dx)
        model = Model.from_scene(scene)
        for _ in range(warmup):
            model.step(model.time_step(1.0)[0])
        blocks, phases, its = [], [], []
        for _ in range(repeats):
            it0 = model.solver.total_iterations
            wall, phase = _timed_block(model, steps)
            blocks.append(wall)
            phases.append(phase)
            its.append((model.solver.total_iterations - it0) / steps)
        nf = model.particles.nfluid
        med = float(np.median(blocks))
        row = {"dx": dx, "n_fluid": nf, "n_particles": model.particles.n,
               "threads": numba.get_num_threads(), "ms_per_step_median": 1e3 * med,
               "ms_per_step_min": 1e3 * min(blocks), "ms_per_step_max": 1e3 * max(blocks),
               "particle_steps_per_s": nf / med,
               "ppe_iterations_per_step": float(np.median(its))}
        for k in phases[0]:
            row[f"ms_{k}"] = 1e3 * float(np.median([p[k] for p in phases]))
        peak = _peak_rss_mb()
        row["peak_rss_mb"] = peak
        row["bytes_per_particle"] = (peak - base_mb) * 2**20 / model.particles.n
        rows.append(row)
        del model
    blas.restore_original_limits()
    n = np.array([r["n_fluid"] for r in rows], float)
    t = np.array([r["ms_per_step_median"] for r in rows])
    expo = float(np.polyfit(np.log(n), np.log(t), 1)[0]) if len(rows) > 1 else np.nan
    for r in rows:
        r["fitted_exponent"] = expo
    write_rows(rows, out_csv, first="dx")

    scaling_plot(rows, out_png)
    return rows, expo


def thread_speedup(scene_path, out_csv, dx=0.005, warmup=30, steps=20, repeats=4):
    """What the second thread buys, per phase, measured in one process: blocks of ``steps``
    steps alternate between one thread and all of Numba's (``numba.set_num_threads``),
    ``repeats`` of each, after ``warmup`` steps from rest. Alternating inside one process
    is what makes the ratio a measurement here: this machine's speed drifts by up to 2x
    between processes minutes apart, more than the ratio itself. The answer does not depend
    on the thread count (fixed reduction order), so both counts advance the same run.
    Writes one row per thread count (medians, ms per step and per phase) and a row
    ``speedup`` (one thread over all); returns the rows.

    Each block is followed by the machine's own probes at the same thread count
    (:mod:`mfisph.studies.machine`: ``probe_compute_ms``, arithmetic only, and
    ``probe_stream_ms``, main memory only), so that the speedup row shows beside the step's
    ratio the most this machine gives a second thread, in the same minutes."""
    import numba
    from threadpoolctl import threadpool_limits

    from mfisph.case.scene import load_scene
    from mfisph.simulation.model import PHASES, Model
    from mfisph.studies.machine import compute_probe, stream_probe

    probes = {"probe_compute_ms": compute_probe, "probe_stream_ms": stream_probe}

    most = numba.config.NUMBA_NUM_THREADS
    if most < 2:
        raise ValueError(f"thread-speedup compares one thread with more: NUMBA_NUM_THREADS is "
                         f"{most}, set it to 2 or more")
    with threadpool_limits(limits=1, user_api="blas"):  # as simulation.run does
        model = Model.from_scene(load_scene(scene_path).with_run_options(dx=dx))
        for _ in range(warmup):
            model.step(model.time_step(1.0)[0])
        blocks = {1: [], most: []}
        for _ in range(repeats):
            for threads in blocks:
                numba.set_num_threads(threads)
                wall, phase = _timed_block(model, steps)
                block = {f"ms_{k}": 1e3 * phase[k] for k in PHASES}
                block["ms_per_step"] = 1e3 * wall
                block["ms_other"] = block["ms_per_step"] - sum(block[f"ms_{k}"] for k in PHASES)
                block.update({k: 1e3 * probe() for k, probe in probes.items()})
                blocks[threads].append(block)
        numba.set_num_threads(most)
    rows = []
    for threads, got in blocks.items():
        row = {"threads": threads, "dx": dx, "n_fluid": model.particles.nfluid,
               "blocks": repeats, "steps_per_block": steps}
        row.update({k: float(np.median([b[k] for b in got])) for k in got[0]})
        rows.append(row)
    one, many = rows
    rows.append({"threads": f"speedup 1 -> {most}", "dx": dx, "n_fluid": one["n_fluid"],
                 "blocks": repeats, "steps_per_block": steps,
                 **{k: one[k] / many[k] for k in one
                    if (k.startswith("ms_") or k in probes) and many[k] > 0}})
    write_rows(rows, out_csv, first="threads")
    return rows


def setting_speed(scene_path, out_csv, setting, dx=0.005, t_start=1.0, steps=20, repeats=4,
                  turbulence="on"):
    """What a numerics choice costs per step and per phase, measured in one process: the
    scene runs with the default to ``t_start`` (s, on to the next scheduled hierarchy
    rebuild), then one model per value of ``setting`` (``defaults.CHOICES``) starts from that
    state (particle fields and the terms' state, the row numbering left to each) and blocks
    of ``steps`` steps alternate between them, ``repeats`` of each -- as for
    :func:`thread_speedup`, because this machine's drift between processes is larger than
    what a setting changes. The models part at round-off after the first block, so this
    times the settings on the same flow, not on the same particles. Writes one row per value
    (medians, ms per step and per phase, PPE iterations per step); returns the rows."""

    from threadpoolctl import threadpool_limits

    from mfisph.case.scene import load_scene
    from mfisph.defaults import CHOICES
    from mfisph.simulation.checkpoint import FIELDS
    from mfisph.simulation.model import PHASES, Model

    if setting not in CHOICES:
        raise ValueError(f"setting-speed compares the values of a choice: {setting!r} is not "
                         f"one (choices: {', '.join(sorted(CHOICES))})")
    scene = load_scene(scene_path).with_run_options(dx=dx, turbulence=turbulence)

    def model_with(value):
        return Model.from_scene(scene.with_numerics(**{setting: value}))

    with threadpool_limits(limits=1, user_api="blas"):  # as simulation.run does
        base = Model.from_scene(scene)
        t = 0.0
        while t < t_start or not base.solver.rebuild_due(base.steps_done):
            dt, _ = base.time_step(10.0)
            base.step(dt)
            t += dt
        state = {k: np.asarray(v) for k, v in base.state_dict().items() if k != "ppe_rows"}
        models = {}
        for value in CHOICES[setting]:
            m = model_with(value)
            for name in FIELDS:
                getattr(m.particles, name)[:] = getattr(base.particles, name)
            m.load_state(state)
            models[value] = m
        blocks = {value: [] for value in models}
        for _ in range(repeats):
            for value, m in models.items():
                its = m.solver.total_iterations
                wall, phase = _timed_block(m, steps)
                block = {f"ms_{k}": 1e3 * phase[k] for k in PHASES}
                block["ms_per_step"] = 1e3 * wall
                block["ppe_iterations_per_step"] = (m.solver.total_iterations - its) / steps
                blocks[value].append(block)
    rows = []
    for value, got in blocks.items():
        row = {setting: value, "dx": dx, "t_start": round(t, 4),
               "n_fluid": base.particles.nfluid, "blocks": repeats, "steps_per_block": steps}
        row.update({k: float(np.median([b[k] for b in got])) for k in got[0]})
        rows.append(row)
    write_rows(rows, out_csv, first=setting)
    return rows


def scaling_plot(rows, out_png):
    """Left: log-log per-step cost against N, with the phase split and the targets above.
    Right: PPE iterations per step and resident memory per particle against N."""
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt
    import matplotlib.ticker as mticker

    n = np.array([float(r["n_fluid"]) for r in rows])
    t = np.array([float(r["ms_per_step_median"]) for r in rows])
    expo = float(np.polyfit(np.log(n), np.log(t), 1)[0])
    fig, (ax, ai) = plt.subplots(1, 2, figsize=(10, 4))
    ax.loglog(n, t, "o-", label=f"mfisph, {rows[0]['threads']} thread(s): N^{expo:.2f}")
    for key, lab in (("ms_ppe_solve", "PPE solve"), ("ms_neighbours", "neighbours")):
        ax.loglog(n, [float(r[key]) for r in rows], ".--", label=lab)
    ax.loglog(n, t[0] * (n / n[0]) ** SCALING_TARGET_EXPONENT, "k:",
              label=f"N^{SCALING_TARGET_EXPONENT:g} from the smallest (target bound)")
    ax.loglog(n, n / SCALING_TARGET_THROUGHPUT * 1e3, "r:",
              label=f"{SCALING_TARGET_THROUGHPUT:.0e} particle-steps/s (target)")
    ax.set_ylabel("wall time per step (ms)")
    ax.set_title("cost per step", fontsize=9)
    ax.legend(fontsize=7)
    ai.semilogx(n, [float(r["ppe_iterations_per_step"]) for r in rows], "o-", color="C3",
                label="PPE iterations per step")
    ai.axhline(10, color="C3", ls=":", lw=1, label="10 iterations (target bound)")
    ai.set_ylim(0, None)
    ai.set_ylabel("PPE iterations per step", color="C3")
    mem = ai.twinx()
    mem.semilogx(n, [float(r.get("bytes_per_particle", np.nan)) / 1e3 for r in rows], "s--",
                 color="C4", label="resident memory per particle")
    mem.set_ylim(0, None)
    mem.set_ylabel("resident memory per particle (kB; includes fixed costs)", color="C4")
    ai.set_title("solver iterations and memory", fontsize=9)
    lines = ai.get_legend_handles_labels()
    more = mem.get_legend_handles_labels()
    ai.legend(lines[0] + more[0], lines[1] + more[1], fontsize=7, loc="upper center")
    for a in (ax, ai):
        a.xaxis.set_minor_formatter(mticker.NullFormatter())
        a.set_xticks(n)
        a.set_xticklabels([f"{v:.3g}" for v in n], fontsize=7)
        a.set_xlabel("fluid particles N")
        a.grid(alpha=0.3, which="both")
    fig.tight_layout()
    from mfisph.analysis.figures import save

    save(fig, out_png, pdf=False)

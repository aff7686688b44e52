"""Whole-process wall time of a run, repeated (``mfisph wallclock``; ``snakemake -j2 timing``).

Each repeat is a fresh ``mfisph run`` process -- interpreter start, compiled-kernel cache
load, model build, the run and its output -- on ``threads`` Numba threads, timed from outside,
one after the other (never beside another repeat). The row holds the median and every repeat,
the steps, the particle-steps per second of the median repeat (all particles, fluid and solid;
and fluid only, as the run's log counts them), the PPE iterations per step, the phase times
of the last repeat, and what the speed must not cost: the head speed against the two-layer theory
(:func:`mfisph.analysis.measures.head_speed`, 0.3-1.0 s) and the energy gain
(:func:`mfisph.analysis.measures.energy_gain`) of the repeats, which are bitwise equal for a
given thread count (the run is deterministic), so one file stands for all.
"""

from __future__ import annotations

import json
import os
import subprocess
import sys
import tempfile
import time
from pathlib import Path

import numpy as np

from mfisph.io.tables import write_rows


def _one(scene, args, threads, out):
    env = dict(os.environ, NUMBA_NUM_THREADS=str(threads))
    cmd = [sys.executable, "-m", "mfisph.cli", "run", str(scene), "--out", str(out),
           "--overwrite", "--no-resume", "--progress", "off", *args]
    t0 = time.perf_counter()
    proc = subprocess.run(cmd, env=env, capture_output=True, text=True)
    wall = time.perf_counter() - t0
    if proc.returncode != 0:
        tail = (proc.stderr.strip().splitlines() or ["no message"])[-1]
        raise RuntimeError(f"mfisph run failed (exit {proc.returncode}): {tail}")
    return wall


def wallclock(scene, out_csv, dx, t_end=None, turbulence=None, threads=2, repeats=3,
              sets=()):
    """Time ``repeats`` whole runs of ``scene`` at ``dx`` and write one CSV row; returns it."""
    from mfisph.analysis.measures import energy_gain, head_speed, theory_head_speed
    from mfisph.io.trajectory import open_trajectory

    args = ["--dx", str(dx)]
    if t_end is not None:
        args += ["--t-end", str(t_end)]
    if turbulence is not None:
        args += ["--turbulence", turbulence]
    for s in sets:
        args += ["--set", s]
    walls = []
    with tempfile.TemporaryDirectory(prefix="mfisph-wallclock-") as tmp:
        out = Path(tmp) / "run.nc"
        for _ in range(repeats):
            walls.append(_one(scene, args, threads, out))
        ds = open_trajectory(out)
        attrs = dict(ds.attrs)
        speed = head_speed(ds)
        theory = theory_head_speed(ds) if len(np.atleast_1d(attrs["fluid_densities"])) > 1 \
            else np.nan
        gain = energy_gain(ds)
        n_fluid = int(ds.sizes["particle"])
        n_particles = n_fluid + int(ds.sizes.get("solid", 0))
        ds.close()
    steps = int(attrs["n_steps"])
    median = float(np.median(walls))
    row = {"scene": Path(scene).stem, "dx": float(dx), "threads": int(threads),
           "repeats": int(repeats), "wall_s_median": median,
           "wall_s_all": " ".join(f"{w:.1f}" for w in walls), "steps": steps,
           "n_fluid": n_fluid, "n_particles": n_particles,
           "particle_steps_per_s": n_particles * steps / median,
           "fluid_particle_steps_per_s": n_fluid * steps / median,
           "ppe_iterations_per_step": int(attrs["ppe_iterations_total"]) / max(steps, 1),
           "phase_times_s": attrs.get("phase_times_s", "{}"),
           "head_speed": speed, "theory_speed": theory,
           "head_speed_error": speed / theory - 1.0 if theory == theory else np.nan,
           "energy_gain": gain, "sets": " ".join(sets)}
    write_rows([row], out_csv, first="scene")
    return row


def describe(row) -> str:
    phases = json.loads(row["phase_times_s"])
    ppe = phases.get("ppe_solve", np.nan)
    return (f"{row['scene']} dx {row['dx']:g}, {row['threads']} threads: median "
            f"{row['wall_s_median']:.1f} s of {row['wall_s_all']} s, {row['steps']} steps, "
            f"{row['particle_steps_per_s']:.3g} particle-steps/s, "
            f"{row['ppe_iterations_per_step']:.1f} PPE iterations per step (PPE solve "
            f"{ppe:.1f} s); head speed {row['head_speed']:.3f} m/s "
            f"({100 * row['head_speed_error']:+.1f} % against {row['theory_speed']:.3f}), "
            f"energy gain {100 * row['energy_gain']:.2f} %")

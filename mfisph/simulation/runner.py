"""A run of a scene: the model, its output, progress and checkpoints, and the run figures.

:func:`run` builds the :class:`~mfisph.simulation.model.Model`, the trajectory writer and the
callbacks, and hands them to a :class:`~mfisph.simulation.loop.Simulation`: divergence and
lost-particle checks every step, a frame at every output time, progress, and a checkpoint
every ``checkpoint_every`` wall seconds. On any failure every frame written so far is kept.
"""

from __future__ import annotations

import json
import math
import os
import sys
import time
from dataclasses import asdict, dataclass
from pathlib import Path

import numpy as np
from threadpoolctl import threadpool_limits

from mfisph.io.trajectory import TrajectoryWriter, partial_path
from mfisph.simulation import checkpoint
from mfisph.simulation.budget import EnergyBudget
from mfisph.simulation.loop import (
    Callback,
    IterationInterval,
    SimulatedTimes,
    Simulation,
    WallTimeInterval,
)
from mfisph.simulation.memory import hold_freed_memory
from mfisph.simulation.model import PHASES, Divergence, Model


@dataclass
class RunResult:
    path: Path
    n_steps: int
    wall_time_s: float
    n_particles: int
    n_fluid: int
    frames: int
    timers: dict
    resumed_from_step: int = 0
    wall_corrections: int = 0
    deep_clamp_steps: int = 0

    @property
    def particle_steps_per_s(self) -> float:
        return self.n_fluid * self.n_steps / max(self.wall_time_s, 1e-12)


class RunFailed(RuntimeError):
    """The run stopped early; ``partial`` holds every frame written before the failure."""

    def __init__(self, message, partial):
        super().__init__(message)
        self.partial = partial


def output_times(scene) -> np.ndarray:
    """t = 0, every ``output_interval``, the scene's snapshots and the end time, sorted."""
    n = int(math.floor(scene.t_end / scene.output_interval + 1e-9))
    ts = [k * scene.output_interval for k in range(n + 1)]
    ts += [s for s in scene.snapshots if s <= scene.t_end + 1e-12]
    ts.append(scene.t_end)
    ts = np.unique(np.round(np.asarray(ts, dtype=float), 12))
    return ts[ts <= scene.t_end + 1e-12]


def run_attrs(model: Model) -> dict:
    """Every choice that defines this run, as flat global attributes."""
    sc = model.scene
    attrs = {
        "scene": sc.name,
        "scene_description": sc.description,
        "scene_file": sc.source_file,
        "dx": model.dx,
        "h": model.h,
        "n0": model.n0,
        "gravity": list(sc.gravity),
        "free_surface": sc.free_surface,
        "turbulence_model": model.closure.name,
        "smagorinsky_cs": model.closure.cs,
        "t_end": sc.t_end,
        "output_interval": sc.output_interval,
        "snapshots": list(sc.snapshots) or "",
        "fluid_names": ", ".join(f.name for f in sc.fluids),
        "fluid_densities": [f.density for f in sc.fluids],
        "fluid_viscosities": [f.viscosity for f in sc.fluids],
        "time_step_rule": "min(cfl h/|u|max, visc_factor h^2/(nu+nu_t)max, "
                          f"force_factor sqrt(h/|g|), dt_max), {model.landing.rule}",
        "n_wall_layers": int(model.particles.nwall and
                             (model.particles.ndummy // max(model.particles.nwall, 1)) + 1),
        "tank_xmin": model.bounds[0],
        "tank_ymin": model.bounds[1],
        "tank_xmax": model.bounds[2],
        "tank_ymax": model.bounds[3],
        "domain_ymax": scene_domain_top(sc),
        "lost_volume_limit": sc.lost_volume_limit,
        "n_fluid_particles": model.particles.nfluid,
        "n_wall_particles": model.particles.nwall,
        "n_dummy_particles": model.particles.ndummy,
    }
    attrs.update(model.numerics.as_attrs(free_surface=sc.free_surface, fluids=len(sc.fluids)))
    return attrs


def scene_domain_top(scene) -> float:
    """The top of the domain a fluid particle may occupy (:meth:`Scene.domain`), m."""
    return scene.domain()[3]


class _Progress:
    """tqdm bar over simulated time on stderr (simulated s, steps/s, ETA), for long runs."""

    def __init__(self, t_end, enabled):
        self.bar = None
        if enabled:
            from tqdm import tqdm

            self.bar = tqdm(total=t_end, unit="s", unit_scale=False, file=sys.stderr,
                            bar_format="{l_bar}{bar}| {n:.3f}/{total:.3f} s sim "
                                       "[{elapsed}<{remaining}, {postfix}]", mininterval=1.0,
                            delay=2.0)
        self.last = 0.0

    def update(self, t, step, steps_per_s, limit):
        if self.bar is not None:
            self.bar.update(t - self.last)
            self.bar.set_postfix_str(f"step {step}, {steps_per_s:.0f} steps/s, dt by {limit}",
                                     refresh=False)
        self.last = t

    def write(self, line):
        """One line on stderr that does not break the bar."""
        if self.bar is not None:
            self.bar.write(line, file=sys.stderr)
        else:
            print(line, file=sys.stderr, flush=True)

    def close(self):
        if self.bar is not None:
            self.bar.close()


def run(scene, out, *, progress=None, checkpoint_every=5.0, resume=True,
        overwrite=False, energy_budget=None) -> RunResult:
    """Run ``scene`` to its end time and write the trajectory to ``out`` (NetCDF).

    A run killed at any point leaves ``<out>.partial`` and ``<out>.checkpoint.npz``; calling
    :func:`run` again with the same scene and options continues from the checkpoint and gives
    the same file an uninterrupted run would (bitwise: the state is saved exactly and every
    sum is evaluated in a fixed order). An existing ``out`` is kept unless ``overwrite``.
    ``energy_budget``: also write the per-step energy budget of :mod:`mfisph.simulation.budget`
    (CSV) there when the run ends or fails.
    """
    out = Path(out)
    _check_writable(out, overwrite)
    model = Model.from_scene(scene)
    if energy_budget is not None:
        model.budget = EnergyBudget()
    attrs = run_attrs(model)
    fp = checkpoint.fingerprint(attrs)
    attrs["run_fingerprint"] = fp
    ps = model.particles
    fields = ["x", "y", "u", "v", "p", "rho"] + (["nu_t"] if model.closure.active else [])
    names = [f.name for f in scene.fluids]
    ckpt_file = checkpoint.checkpoint_path(out)
    state = None
    if resume and ckpt_file.exists() and partial_path(out).exists():
        state = checkpoint.load(ckpt_file, fp)
        if state is not None and not set(model.state_dict()) <= set(state):
            state = None  # written by a version that kept other state: start again
    if state is not None:
        checkpoint.restore(model, state)
        t, step = float(state["t"]), int(state["step"])
        next_out, wall_before = int(state["next_out"]), float(state["wall"])
        writer = TrajectoryWriter(out, ps, attrs, names, fields,
                                  resume_frames=int(state["frame"]))
    else:
        t, step, next_out, wall_before = 0.0, 0, 1, 0.0
        writer = TrajectoryWriter(out, ps, attrs, names, fields)
        writer.write(0.0, ps, None)
    resumed = step
    if energy_budget is not None:
        model.budget.start_at(t)
    bar = _Progress(scene.t_end, progress if progress is not None else sys.stderr.isatty())
    t_start = time.perf_counter()

    def check(sim):
        for msg in model.check(sim.t, sim.step):
            bar.write(f"mfisph: {msg}")

    def save_checkpoint(sim):
        clock = dict(t=sim.t, step=sim.step, frame=writer.frame, next_out=outputs.index,
                     wall=wall_before + time.perf_counter() - t_start)
        checkpoint.save(ckpt_file, model, clock, fp)

    outputs = SimulatedTimes(output_times(scene), start=next_out)
    callbacks = [
        Callback(check, IterationInterval(1)),
        Callback(lambda sim: writer.write(sim.t, ps, sim.diagnostics), outputs, "output"),
        Callback(lambda sim: bar.update(sim.t, sim.step, sim.step / max(
            time.perf_counter() - t_start, 1e-9), sim.limit), IterationInterval(1)),
    ]
    if checkpoint_every is not None:
        callbacks.append(Callback(save_checkpoint, WallTimeInterval(
            checkpoint_every, also=lambda sim: model.solver.rebuild_due(sim.step)),
            "checkpoint"))
    sim = Simulation(model, scene.t_end, callbacks, t=t, step=step)
    # BLAS threads spin while they wait: two runs side by side (snakemake -j2) with OpenBLAS
    # free to use both cores made each AMG set-up 4-7 times slower (measured); the dense
    # algebra here is tiny, so one BLAS thread per run, and Numba's threads do the work
    blas_limit = threadpool_limits(limits=1, user_api="blas")
    hold_freed_memory()
    try:
        sim.run()
    except (Divergence, KeyboardInterrupt) as exc:
        bar.close()
        writer.set_attrs(n_steps=sim.step, failure=str(exc) or type(exc).__name__,
                         **_net_counts(model), **model.losses.attrs())
        writer.close()
        if isinstance(exc, KeyboardInterrupt):
            raise
        raise RunFailed(f"run diverged: {exc}; the {writer.frame} frame(s) written so far "
                        f"are in {partial_path(out)}", partial_path(out)) from None
    finally:
        blas_limit.restore_original_limits()
        if energy_budget is not None:
            model.budget.write(energy_budget)
    bar.close()
    wall = wall_before + time.perf_counter() - t_start
    timers = {k: round(v, 4) for k, v in model.timers.items()}
    writer.finish(**_run_figures(model, sim.step, wall, timers))
    if ckpt_file.exists():
        ckpt_file.unlink()
    return RunResult(out, sim.step, wall, ps.n, ps.nfluid, writer.frame, timers, resumed,
                     model.wall_corrections, model.floor.deep_clamp_steps)


def _check_writable(out: Path, overwrite: bool):
    if out.exists() and not overwrite:
        raise FileExistsError(f"{out} exists; pass --overwrite to replace it")
    try:
        out.parent.mkdir(parents=True, exist_ok=True)
    except OSError as exc:
        raise PermissionError(f"cannot create the output folder {out.parent}: "
                              f"{exc.strerror}") from None
    if not os.access(out.parent, os.W_OK):
        raise PermissionError(f"cannot write to {out.parent}")


def _net_counts(model) -> dict:
    """The safety nets' totals so far, as output attributes (a finished or a failed run)."""
    return dict(n_wall_corrections=model.wall_corrections,
                n_deep_clamped=model.floor.deep_clamped,
                n_deep_clamp_steps=model.floor.deep_clamp_steps,
                n_deep_negative=model.floor.deep_negative,
                n_deep_negative_steps=model.floor.deep_negative_steps)


def _run_figures(model, steps: int, wall: float, timers: dict) -> dict:
    """The attributes a finished trajectory records about its run."""
    import resource

    import numba

    ps = model.particles
    peak_mb = resource.getrusage(resource.RUSAGE_SELF).ru_maxrss / 1024.0
    try:
        layer = numba.threading_layer()
    except ValueError:  # no parallel kernel has run (an empty run)
        layer = "none"
    return dict(n_steps=steps, wall_time_s=round(wall, 3), n_particles=ps.n,
                numba_threads=numba.get_num_threads(), numba_threading_layer=layer,
                peak_memory_mb=round(peak_mb, 1),
                ppe_iterations_total=model.solver.total_iterations,
                ppe_rebuilds=model.solver.rebuilds,
                **_net_counts(model),
                **model.losses.attrs(),
                particle_steps_per_s=round(ps.nfluid * steps / max(wall, 1e-9), 1),
                phase_times_s=json.dumps(timers))


def result_summary(res: RunResult) -> dict:
    d = asdict(res)
    d["path"] = str(res.path)
    d["particle_steps_per_s"] = res.particle_steps_per_s
    d["phases"] = list(PHASES)
    return d

"""A run: the model plus stop time, output schedule, progress, checkpoints and run figures.

The :class:`~mfisph.integrator.Model` only knows how to advance by dt; :func:`run` owns the
loop (after Oceananigans' Model/Simulation split): it lands steps exactly on output times,
appends frames, checks for divergence after every step, writes a checkpoint every
``checkpoint_every`` wall seconds, and on any failure keeps every frame written so far.
"""

from __future__ import annotations

import hashlib
import json
import math
import os
import sys
import time
from dataclasses import asdict, dataclass
from pathlib import Path

import numpy as np
from threadpoolctl import threadpool_limits

from ._version import __version__
from .integrator import PHASES, Diagnostics, Divergence, Model
from .output import TrajectoryWriter, partial_path
from .pressure import PressureSolveError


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
                          "force_factor sqrt(h/|g|), dt_max), landing on output times",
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
    attrs.update(model.numerics.as_attrs())
    return attrs


def scene_domain_top(scene) -> float:
    """The top of the domain a fluid particle may occupy (:meth:`Scene.domain`), m."""
    return scene.domain()[3]


def _fingerprint(attrs) -> str:
    keep = {k: v for k, v in attrs.items() if k != "scene_file"}
    return hashlib.sha256(json.dumps(keep, sort_keys=True, default=str).encode()).hexdigest()[:16]


def checkpoint_path(out) -> Path:
    p = Path(out)
    return p.with_name(p.name + ".checkpoint.npz")


def _save_checkpoint(path, model, t, step, frame, next_out, fingerprint, wall):
    ps = model.particles
    tmp = path.with_name(path.name + ".tmp")
    with open(tmp, "wb") as fh:
        np.savez(fh, x=ps.x, y=ps.y, u=ps.u, v=ps.v, p=ps.p, rho=ps.rho, **model.state_dict(),
                 t=t, step=step, frame=frame, next_out=next_out, wall=wall,
                 fingerprint=fingerprint, version=__version__)
        fh.flush()
        os.fsync(fh.fileno())
    os.replace(tmp, path)


def _load_checkpoint(path, fingerprint):
    try:
        with np.load(path) as z:
            if str(z["fingerprint"]) != fingerprint:
                return None
            return {k: z[k] for k in z.files}
    except Exception:
        return None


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
        overwrite=False) -> RunResult:
    """Run ``scene`` to its end time and write the trajectory to ``out`` (NetCDF).

    A run killed at any point leaves ``<out>.partial`` and ``<out>.checkpoint.npz``; calling
    :func:`run` again with the same scene and options continues from the checkpoint and gives
    the same file an uninterrupted run would (bitwise: the state is saved exactly and every
    sum is evaluated in a fixed order). An existing ``out`` is kept unless ``overwrite``.
    """
    out = Path(out)
    if out.exists() and not overwrite:
        raise FileExistsError(f"{out} exists; pass --overwrite to replace it")
    try:
        out.parent.mkdir(parents=True, exist_ok=True)
    except OSError as exc:
        raise PermissionError(f"cannot create the output folder {out.parent}: "
                              f"{exc.strerror}") from None
    if not os.access(out.parent, os.W_OK):
        raise PermissionError(f"cannot write to {out.parent}")
    model = Model.from_scene(scene)
    attrs = run_attrs(model)
    fp = _fingerprint(attrs)
    attrs["run_fingerprint"] = fp
    ps = model.particles
    fields = ["x", "y", "u", "v", "p", "rho"] + (["nu_t"] if model.closure.active else [])
    times = output_times(scene)
    ckpt_file = checkpoint_path(out)
    state = _load_checkpoint(ckpt_file, fp) if (resume and ckpt_file.exists()
                                               and partial_path(out).exists()) else None
    t, step, k_out, wall_before = 0.0, 0, 0, 0.0
    diag = Diagnostics()
    if state is not None:
        for name in ("x", "y", "u", "v", "p", "rho"):
            getattr(ps, name)[:] = state[name]
        model.load_state(state)
        t, step = float(state["t"]), int(state["step"])
        k_out, wall_before = int(state["next_out"]), float(state["wall"])
        writer = TrajectoryWriter(out, ps, attrs, [f.name for f in scene.fluids], fields,
                                  resume_frames=int(state["frame"]))
        resumed = step
    else:
        writer = TrajectoryWriter(out, ps, attrs, [f.name for f in scene.fluids], fields)
        writer.write(0.0, ps, None)
        k_out = 1
        resumed = 0
    # BLAS threads spin while they wait: two runs side by side (snakemake -j2) with OpenBLAS
    # free to use both cores made each AMG set-up 4-7 times slower (measured); the dense
    # algebra here is tiny, so one BLAS thread per run, and Numba's threads do the work
    blas_limit = threadpool_limits(limits=1, user_api="blas")
    show = progress if progress is not None else sys.stderr.isatty()
    bar = _Progress(scene.t_end, show)
    t_start = time.perf_counter()
    last_ckpt = t_start
    try:
        while k_out < len(times):
            target = times[k_out]
            dt, limit = model.time_step(target - t)
            if dt < model.numerics.dt_min and target - t > model.numerics.dt_min:
                raise Divergence(f"t = {t:.4f} s, step {step}: time step collapsed to "
                                 f"{dt:.3g} s (limit: {limit})")
            try:
                info, diag = model.step(dt)
            except PressureSolveError as exc:
                raise Divergence(f"t = {t:.4f} s, step {step + 1}: {exc}") from None
            step += 1
            t = target if limit == "output" and abs(target - t - dt) < 1e-9 else t + dt
            for msg in model.check(t, step):
                bar.write(f"mfisph: {msg}")
            if abs(t - target) <= 1e-9:
                t = target
                tw = time.perf_counter()
                writer.write(t, ps, diag)
                model.timers["output"] = model.timers.get("output", 0.0) + (
                    time.perf_counter() - tw)
                k_out += 1
            now = time.perf_counter()
            bar.update(t, step, step / max(now - t_start, 1e-9), limit)
            # only where the next PPE solve rebuilds its AMG hierarchy anyway, so a resumed
            # run repeats the uninterrupted one bitwise
            if (checkpoint_every is not None and now - last_ckpt >= checkpoint_every
                    and model.solver.rebuild_due(step)):
                tc = time.perf_counter()
                _save_checkpoint(ckpt_file, model, t, step, writer.frame, k_out, fp,
                                 wall_before + now - t_start)
                model.timers["checkpoint"] = model.timers.get("checkpoint", 0.0) + (
                    time.perf_counter() - tc)
                last_ckpt = time.perf_counter()
    except (Divergence, KeyboardInterrupt) as exc:
        bar.close()
        writer.set_attrs(n_steps=step, failure=str(exc) or type(exc).__name__,
                         **model.losses.attrs())
        writer.close()
        if isinstance(exc, KeyboardInterrupt):
            raise
        raise RunFailed(f"run diverged: {exc}; the {writer.frame} frame(s) written so far "
                        f"are in {partial_path(out)}", partial_path(out)) from None
    finally:
        blas_limit.restore_original_limits()
    bar.close()
    wall = wall_before + time.perf_counter() - t_start
    timers = {k: round(v, 4) for k, v in model.timers.items()}
    import resource

    peak_mb = resource.getrusage(resource.RUSAGE_SELF).ru_maxrss / 1024.0
    writer.finish(n_steps=step, wall_time_s=round(wall, 3), n_particles=ps.n,
                  peak_memory_mb=round(peak_mb, 1),
                  ppe_iterations_total=model.solver.total_iterations,
                  ppe_rebuilds=model.solver.rebuilds,
                  n_wall_corrections=model.wall_corrections,
                  **model.losses.attrs(),
                  particle_steps_per_s=round(ps.nfluid * step / max(wall, 1e-9), 1),
                  phase_times_s=json.dumps(timers))
    if ckpt_file.exists():
        ckpt_file.unlink()
    return RunResult(out, step, wall, ps.n, ps.nfluid, writer.frame, timers, resumed)


def result_summary(res: RunResult) -> dict:
    d = asdict(res)
    d["path"] = str(res.path)
    d["particle_steps_per_s"] = res.particle_steps_per_s
    d["phases"] = list(PHASES)
    return d

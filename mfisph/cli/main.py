"""Command line: ``mfisph run``, the analysis commands the pipeline rules call, and ``info``.

Bad input ends with one line on stderr naming the problem and exit status 2 (usage) or 1
(a run that failed); ``--debug`` shows the traceback instead.
"""

from __future__ import annotations

import argparse
import json
import sys
from pathlib import Path

from mfisph.defaults import SMAGORINSKY_CS


def _add_run(sub):
    p = sub.add_parser("run", help="run a scene and write its CF trajectory NetCDF")
    p.add_argument("scene", help="scene YAML file (see config/scenes/)")
    p.add_argument("--dx", type=float, help="particle spacing, m (default: the scene's)")
    p.add_argument("--turbulence", choices=("on", "off"),
                   help=f"SPS turbulence on (Cs from the scene, else {SMAGORINSKY_CS}) or off "
                        "(Cs = 0)")
    p.add_argument("--t-end", type=float, help="end time, s (default: the scene's)")
    p.add_argument("--output-interval", type=float, metavar="SECONDS",
                   help="time between output frames, s (default: the scene's)")
    p.add_argument("--out", required=True, help="output NetCDF file")
    p.add_argument("--set", action="append", default=[], metavar="KEY=VALUE",
                   help="override a numerical parameter, e.g. --set cfl=0.1 (repeatable)")
    p.add_argument("--density", action="append", default=[], metavar="FLUID=KG_M3",
                   help="override a fluid's density, e.g. --density heavy=1500 (repeatable)")
    p.add_argument("--overwrite", action="store_true", help="replace an existing output")
    p.add_argument("--no-resume", action="store_true",
                   help="ignore a checkpoint left by a killed run and start again")
    p.add_argument("--checkpoint-every", type=float, default=5.0, metavar="SECONDS",
                   help="wall seconds between checkpoints (default 5)")
    p.add_argument("--progress", choices=("auto", "on", "off"), default="auto")
    p.add_argument("--summary", help="also write the run figures as JSON here")
    p.add_argument("--energy-budget", metavar="CSV",
                   help="also write the fluid's energy budget per step here "
                        "(mfisph.simulation.budget: the work of the viscous and pressure terms, "
                        "split against the source's divergence)")
    p.add_argument("--allow-divergence", metavar="STATUS.json",
                   help="for sweeps that probe stability: a run that diverges exits 0 and is "
                        "recorded in this JSON file (outcome, message, frames in the .partial); "
                        "a finished run is recorded there too")


_BOOLS = {"true": True, "yes": True, "1": True, "false": False, "no": False, "0": False}


def parse_sets(items):
    """``--set KEY=VALUE`` items as a dict of typed :class:`~mfisph.defaults.Numerics` changes
    (one clear error for an unknown key or a value of the wrong type)."""
    from mfisph.defaults import Numerics

    known = {f: type(getattr(Numerics(), f)) for f in Numerics.__dataclass_fields__}
    out = {}
    for item in items:
        if "=" not in item:
            raise ValueError(f"--set needs KEY=VALUE, got {item!r}")
        k, v = item.split("=", 1)
        if k not in known:
            raise ValueError(f"--set: unknown numerical parameter {k!r}")
        typ = known[k]
        if typ is bool:
            if v.lower() not in _BOOLS:
                raise ValueError(f"--set {k}: {v!r} is not a boolean (true/false, yes/no, 1/0)")
            out[k] = _BOOLS[v.lower()]
            continue
        try:
            out[k] = typ(v)
        except ValueError:
            raise ValueError(f"--set {k}: {v!r} is not a valid {typ.__name__}") from None
    return out


def cmd_run(args):
    import dataclasses

    from mfisph.case.scene import load_scene, scene_from_dict  # noqa: F401
    from mfisph.simulation.runner import RunFailed, result_summary, run

    scene = load_scene(args.scene).with_run_options(dx=args.dx, turbulence=args.turbulence,
                                                    t_end=args.t_end,
                                                    output_interval=args.output_interval)
    if args.density:
        from mfisph.case.scene import Fluid, SceneError, _positive

        fluids = {f.name: f for f in scene.fluids}
        for item in args.density:
            name, _, val = item.partition("=")
            if name not in fluids:
                raise SceneError(f"--density: unknown fluid {name!r} "
                                 f"(scene fluids: {', '.join(fluids)})")
            fluids[name] = Fluid(name, _positive(val, f"--density {name}"),
                                 fluids[name].viscosity)
        scene = dataclasses.replace(scene, fluids=tuple(fluids[f.name] for f in scene.fluids))
    scene = scene.with_numerics(**parse_sets(args.set))
    progress = None if args.progress == "auto" else args.progress == "on"
    try:
        res = run(scene, args.out, progress=progress, checkpoint_every=args.checkpoint_every,
                  resume=not args.no_resume, overwrite=args.overwrite,
                  energy_budget=args.energy_budget)
    except RunFailed as exc:
        if not args.allow_divergence:
            raise
        _write_status(args.allow_divergence, {"outcome": "diverged", "message": str(exc),
                                              "partial": str(exc.partial)})
        print(f"mfisph: run diverged (recorded in {args.allow_divergence}): {exc}",
              file=sys.stderr)
        return 0
    summary = result_summary(res)
    if args.allow_divergence:
        _write_status(args.allow_divergence, {"outcome": "finished", **summary})
    print(f"wrote {res.path}: {res.n_fluid} fluid / {res.n_particles} particles, "
          f"{res.n_steps} steps in {res.wall_time_s:.1f} s "
          f"({res.particle_steps_per_s:.3g} particle-steps/s)", file=sys.stderr)
    nets = _safety_nets(res)
    if nets:
        print(f"mfisph: safety nets fired: {nets}", file=sys.stderr)
    if args.summary:
        Path(args.summary).write_text(json.dumps(summary, indent=1))
    return 0


def _safety_nets(res) -> str:
    """What the run needed beyond the paper's scheme, in words ('' when nothing): the wall
    guard's put-backs and the steps in which the pressure floor clamped a deep row."""
    parts, names = [], []
    if res.wall_corrections:
        parts.append(f"the wall guard put back {res.wall_corrections} particle(s)")
        names.append("n_wall_corrections")
    if res.deep_clamp_steps:
        parts.append(f"the pressure floor clamped a deep row in {res.deep_clamp_steps} of "
                     f"{res.n_steps} steps")
        names.append("n_deep_clamp_steps")
    return f"{'; '.join(parts)} ({', '.join(names)} in the output)" if parts else ""


def _write_status(path, data):
    """Write a small JSON record atomically (a killed job never leaves half a file)."""
    p = Path(path)
    p.parent.mkdir(parents=True, exist_ok=True)
    tmp = p.with_name(p.name + ".tmp")
    tmp.write_text(json.dumps(data, indent=1, default=str))
    tmp.replace(p)


def cmd_info(args):
    from mfisph.case.scene import load_scene
    from mfisph.simulation.model import Model

    scene = load_scene(args.scene).with_run_options(dx=args.dx)
    m = Model.from_scene(scene)
    ps = m.particles
    print(json.dumps({"scene": scene.name, "dx": scene.dx, "fluid": ps.nfluid,
                      "wall": ps.nwall, "dummy": ps.ndummy, "total": ps.n,
                      "fluids": [f.name for f in scene.fluids]}, indent=1))
    return 0


def cmd_warm_up(args):
    from mfisph.simulation.warmup import warm_up

    report = warm_up(args.part)
    if args.report:
        _write_status(args.report, report)
    print(f"mfisph: {args.part} kernels ready in {report['seconds']:.1f} s", file=sys.stderr)
    return 0


def build_parser():
    p = argparse.ArgumentParser(prog="mfisph", description=__doc__.splitlines()[0])
    p.add_argument("--debug", action="store_true", help="show tracebacks")
    sub = p.add_subparsers(dest="command", required=True)
    _add_run(sub)
    pd = sub.add_parser("scene-doc", help="print the scene file format (Markdown)")
    pd.set_defaults(handler=lambda args: print(__import__("mfisph.case.scene_doc",
                                                          fromlist=["markdown"]).markdown(),
                                               end="") or 0)
    pi = sub.add_parser("info", help="particle counts of a scene at a given dx")
    pi.add_argument("scene")
    pi.add_argument("--dx", type=float)
    pw = sub.add_parser("warm-up", help="compile one half of the step's Numba kernels into the "
                                        "cache (run both halves side by side before the runs)")
    pw.add_argument("part", choices=("solver", "step"),
                    help="solver: the AMG-preconditioned Krylov solve; step: every other "
                         "kernel of a default step")
    pw.add_argument("--report", metavar="JSON",
                    help="also write the part and the seconds it took here")
    from mfisph.cli import analyse

    analyse.add_commands(sub)
    return p


def main(argv=None):
    parser = build_parser()
    args = parser.parse_args(argv)
    handlers = {"run": cmd_run, "info": cmd_info, "warm-up": cmd_warm_up}
    handler = handlers.get(args.command) or getattr(args, "handler", None)
    from mfisph.simulation.memory import hold_freed_memory

    hold_freed_memory()  # every command that steps a model (run, scaling, the benchmarks)
    try:
        return handler(args)
    except KeyboardInterrupt:
        print("mfisph: interrupted; rerun the same command to resume", file=sys.stderr)
        return 130
    except BrokenPipeError:
        # the reader went away (`mfisph info ... | head`): not an error of ours; point stdout at
        # devnull so the interpreter's final flush does not raise again (Python docs, signal)
        import os

        os.dup2(os.open(os.devnull, os.O_WRONLY), sys.stdout.fileno())
        return 1
    except Exception as exc:
        if args.debug:
            raise
        from mfisph.case.scene import SceneError
        from mfisph.simulation.runner import RunFailed

        kind = "error"
        if isinstance(exc, RunFailed):
            kind = "run failed"
        elif isinstance(exc, SceneError):
            kind = "bad scene"
        print(f"mfisph: {kind}: {exc}", file=sys.stderr)
        return 1 if isinstance(exc, RunFailed) else 2

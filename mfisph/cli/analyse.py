"""``mfisph analyse ...`` and ``mfisph figure ...``: the thin commands the pipeline calls."""

from __future__ import annotations

PRODUCT_NAMES = ("front", "profiles", "fields", "energy")


def _analyse(args):
    if len(args.out) != len(args.what):
        raise ValueError(f"analyse: {len(args.what)} product(s) ({' '.join(args.what)}) but "
                         f"{len(args.out)} --out path(s); give one path per product, in order")
    if len(set(args.what)) != len(args.what):
        raise ValueError(f"analyse: a product named twice ({' '.join(args.what)})")
    from mfisph.analysis import products

    products.make_products(args.traj, dict(zip(args.what, args.out)), times=args.times,
                           cell=args.cell)
    return 0


FIGURES = {
    "fig1": ("fig_interface_profiles", "profile files"),
    "fig2": ("fig_velocity_fields", "field files"),
    "fig3": ("fig_pressure", "field file, profile file"),
    "fig4": ("fig_eddy_viscosity", "field file, profile file"),
    "fig5": ("fig_no_turbulence", "trajectory (off), profile file (on)"),
    "fig6": ("fig_ramp_setup", "trajectory"),
    "fig7": ("fig_ramp_snapshots", "trajectory"),
    "fig8": ("fig_ramp_velocity", "field file"),
    "front": ("fig_front", "front files"),
    "energy": ("fig_energy", "energy files"),
    "animation": ("animation", "trajectory"),
}
_LISTS = {"fig1", "fig2", "front", "energy"}


def _figure(args):
    import inspect

    from mfisph.analysis import figures

    fn = getattr(figures, FIGURES[args.name][0])
    kw = {}
    if args.times and "times" in inspect.signature(fn).parameters:
        kw["times"] = tuple(args.times)
    if args.name in _LISTS:
        fn(args.inputs, args.out, **kw)
    else:
        fn(*args.inputs, args.out, **kw)
    return 0


def _bench(args):
    import json
    from pathlib import Path

    from mfisph.studies import benchmark as bench

    rows = bench.summarise(args.runs, args.reference, args.table, tuple(args.times))
    bench.pareto_plot(rows, args.plot)
    Path(args.summary).write_text(json.dumps(
        {"observed_order_front": bench.observed_order(rows), "rows": rows}, indent=1))
    return 0


def _stress(args):
    from mfisph.studies import stability as stress

    stress.summarise(args.runs, args.table, args.plot, still=args.still)
    return 0


def _validate(args):
    from mfisph.studies import validation

    rows = validation.summarise(args.runs, args.table, args.plot)
    for r in rows:
        print(f"rho_l/rho_h = {r['density_ratio']:.3f}, lock {r['lock_length_m']:g} m: "
              f"U = {r['head_speed']:.3f} m/s, theory {r['theory_speed']:.3f} "
              f"({100 * r['error']:+.1f} %); with the free surface's seiche "
              f"{r['theory_speed'] + r['free_surface_drift']:.3f} "
              f"({100 * r['error_free_surface']:+.1f} %)")
    return 0


def _spread(args):
    from mfisph.studies import spread

    rows = spread.summarise(args.runs, args.table, args.plot)
    for (scene, dx), (med, lo, hi) in spread.spread_by_case(rows).items():
        n = sum(r["scene"] == scene and r["dx"] == dx for r in rows)
        print(f"{scene} dx {dx:g}: head speed against theory median {100 * med:+.1f} % over {n} "
              f"output intervals, from {100 * lo:+.1f} to {100 * hi:+.1f} %")
    return 0


def _projection(args):
    from mfisph.studies import projection

    for r in projection.summarise(args.runs, args.table, args.plot, args.still, args.setting):
        head = f"{r['scene']} dx {r['dx']:g} {r[args.setting]}: "
        stop = "" if r["finished"] else f", stopped at t = {r['t_reached']:.2f} s: {r['failure']}"
        nets = f"; wall guard {r['wall_corrections']}, deep-clamp steps {r['deep_clamp_steps']}"
        if r["case"] == "still":
            print(f"{head}peak speed {r['peak_speed']:.3g} m/s, median at the end "
                  f"{r['median_speed_end']:.3g} m/s, mean height "
                  f"{1e3 * r['mean_height_change_m']:+.3f} mm{nets}{stop}")
        else:
            print(f"{head}head speed {100 * r['head_speed_error']:+.1f} % against theory, "
                  f"energy gain {100 * r['energy_gain']:.2f} %, lost by 1 s "
                  f"{100 * r['energy_lost_by_1s']:.1f} % of the released PE{nets}{stop}")
    return 0


def _budget(args):
    from mfisph.studies import budget

    for r in budget.summarise(args.runs, args.table, args.plot, args.settle):
        stop = "" if r["finished"] else f", stopped at t = {r['t_end']:.2f} s: {r['failure']}"
        print(f"{r['scene']} dx {r['dx']:g}: released {r['released_pe']:.2f} J/m; settling "
              f"(0-{r['settle_s']:g} s) {r['settling']:+.2f}; after it: energy change "
              f"{r['energy_change']:+.2f}, viscous + SPS {r['w_visc']:+.2f}, t_old "
              f"{r['t_old']:+.2f}, t_new {r['t_new']:+.2f}, t_walls {r['t_walls']:+.2f}, "
              f"w_p_other {r['w_p_other']:+.2f}, residual {r['residual']:+.3f} J/m{stop}")
    return 0


def _gallery(args):
    from mfisph.studies import gallery

    rows = gallery.summarise(args.runs, args.table, args.plots)
    for r in rows:
        status = "agrees" if r["agrees"] else "does not agree"
        stop = "" if r["finished"] else f", stopped: {r['failure']}"
        print(f"{r['case']} dx {r['dx']:g}: {gallery.CASES[r['case']].summary(r)} -- "
              f"{status}{stop}")
    return 0


def _skip(args):
    from mfisph.studies import benchmark as bench

    bench.skip_savings(args.scenes, args.out, dx=args.dx, t_end=args.t_end,
                       repeats=args.repeats)
    return 0


def _scaling(args):
    from mfisph.studies import benchmark as bench

    rows, expo = bench.scaling(args.scene, args.out, args.plot, tuple(args.dx),
                               warmup=args.warmup, steps=args.steps, repeats=args.repeats)
    for r in rows:
        print(f"dx {r['dx']:g}: N = {r['n_fluid']}, {r['ms_per_step_median']:.1f} ms/step, "
              f"{r['particle_steps_per_s']:.3g} particle-steps/s")
    print(f"per-step cost ~ N^{expo:.2f}")
    return 0


def _thread_speedup(args):
    from mfisph.studies import benchmark as bench

    rows = bench.thread_speedup(args.scene, args.out, dx=args.dx, warmup=args.warmup,
                                steps=args.steps, repeats=args.repeats)
    for r in rows[:2]:
        print(f"{r['threads']} thread(s): {r['ms_per_step']:.1f} ms per step "
              f"(PPE solve {r['ms_ppe_solve']:.1f}, neighbours {r['ms_neighbours']:.1f})")
    ratio = rows[2]
    print(f"{ratio['threads']}: {ratio['ms_per_step']:.2f}x per step; the machine's own "
          f"ceiling {ratio['probe_compute_ms']:.2f}x on arithmetic, "
          f"{ratio['probe_stream_ms']:.2f}x on main memory")
    return 0


def _setting_speed(args):
    from mfisph.studies import benchmark as bench

    rows = bench.setting_speed(args.scene, args.out, args.setting, dx=args.dx,
                               t_start=args.t_start, steps=args.steps, repeats=args.repeats)
    for r in rows:
        print(f"{args.setting} = {r[args.setting]}: {r['ms_per_step']:.1f} ms per step, "
              f"{r['ppe_iterations_per_step']:.2f} PPE iterations (solve "
              f"{r['ms_ppe_solve']:.1f}, assembly {r['ms_ppe_assembly']:.1f} ms)")
    return 0


def _ppe_bench(args):
    from mfisph.studies.ppe_routes import ppe_routes

    rows = ppe_routes(args.scene, args.out, dx=args.dx, t_capture=args.t_capture,
                      n_systems=args.systems, repeats=args.repeats,
                      settings_csv=args.settings)
    for r in rows:
        print(f"{r['route']:26s} {r['iterations_per_solve']:5.1f} iterations, "
              f"{r['preconditioner_calls_per_solve']:5.1f} preconditioner calls, "
              f"{r['ms_per_solve']:6.1f} ms per solve (set-up {r['setup_ms']:.0f} ms)")
    return 0


def _pressure_noise(args):
    from mfisph.cli.main import parse_sets
    from mfisph.studies.pressure_noise import pressure_noise

    _, s = pressure_noise(args.scene, args.out, args.dx, t_start=args.t_start,
                          steps=args.steps, turbulence=args.turbulence,
                          numerics=parse_sets(args.set))
    print(f"from t = {args.t_start:g} s, {args.steps} steps to {s['t_end']:.4f} s: pressure "
          f"change per step {s['rms_dp']:.1f} Pa rms ({100 * s['rms_dp'] / s['rms_p']:.1f} % "
          f"of the pressure's {s['rms_p']:.0f} Pa); deepest quarter's mean {s['deep_mean_p']:.0f}"
          f" Pa, jumping {s['deep_mean_jump_std']:.1f} Pa per step (std); the previous "
          f"solution leaves {s['previous_solution_residual']:.3f} of the PPE's right-hand "
          f"side; {s['ppe_iterations']:.1f} PPE iterations per step (all but the jumps: "
          f"medians over the steps)")
    return 0


def _wallclock(args):
    from mfisph.studies import wallclock

    row = wallclock.wallclock(args.scene, args.out, args.dx, t_end=args.t_end,
                              turbulence=args.turbulence, threads=args.threads,
                              repeats=args.repeats, sets=tuple(args.set))
    print(wallclock.describe(row))
    return 0


def _health(args):
    """One trajectory's figures of merit, on the definitions the project reports everywhere."""
    import numpy as np

    from mfisph.analysis import measures
    from mfisph.io.trajectory import open_trajectory

    ds = open_trajectory(args.traj)
    dens = np.atleast_1d(ds.attrs["fluid_densities"]).astype(float)
    names = str(ds["fluid"].attrs.get("flag_meanings", "")).split() if "fluid" in ds else []
    if args.heavy is None:
        heavy = int(np.argmax(dens))
    elif args.heavy in names:
        heavy = names.index(args.heavy)
    else:
        raise ValueError(f"health: no fluid named {args.heavy!r} in {args.traj} "
                         f"(fluids: {', '.join(names) or 'none recorded'})")
    fluid = measures.fluid_mask(ds)
    speed = np.hypot(ds["u"].values[:, fluid], ds["v"].values[:, fluid])
    t = ds["time"].values
    parts = []
    if dens.size > 1 and dens[heavy] > dens.min():
        u = measures.head_speed(ds, heavy)
        theory = measures.theory_head_speed(ds, heavy)
        lo, hi = measures.HEAD_WINDOW
        if np.isfinite(u):
            parts.append(f"head speed ({lo:.1f}-{hi:.1f} s) {u:.3f} m/s against the two-layer "
                         f"theory's {theory:.3f} ({100 * (u / theory - 1):+.1f} %)")
        else:
            parts.append(f"no head speed: fewer than 3 frames of the front in {lo:.1f}-{hi:.1f} s "
                         f"before it nears the far wall (theory {theory:.3f} m/s)")
    gain = measures.energy_gain(ds)
    if np.isfinite(gain):
        parts.append(f"energy gain {100 * gain:.2f} % of the released potential energy")
    parts.append(f"peak speed {np.nanmax(speed):.3g} m/s, median at the end "
                 f"{np.nanmedian(speed[-1]):.3g} m/s")
    # per run, or per fluid (n_lost_particles): the run's total
    nets = {k: int(np.sum(ds.attrs[k])) for k in ("n_wall_corrections", "n_deep_clamp_steps",
                                                  "n_lost_particles") if k in ds.attrs}
    parts.append(", ".join(f"{k} {v}" for k, v in nets.items()) or "no safety-net counts")
    print(f"{args.traj}: {len(t)} frames to t = {t[-1]:.3f} s, dx = {float(ds.attrs['dx']):g}; "
          + "; ".join(parts))
    return 0


def add_commands(sub):
    ph = sub.add_parser("health", help="a trajectory's head speed against theory, energy gain, "
                                       "peak speed and safety-net counts")
    ph.add_argument("traj")
    ph.add_argument("--heavy", metavar="FLUID",
                    help="the fluid whose front is measured (default: the densest)")
    ph.set_defaults(handler=_health)
    pc = sub.add_parser("scaling", help="per-step cost against particle count")
    pc.add_argument("scene")
    pc.add_argument("--out", required=True)
    pc.add_argument("--plot", required=True)
    pc.add_argument("--dx", type=float, nargs="+", default=[0.01, 0.0071, 0.005, 0.0035,
                                                            0.0025])
    pc.add_argument("--warmup", type=int, default=30)
    pc.add_argument("--steps", type=int, default=40)
    pc.add_argument("--repeats", type=int, default=3)
    pc.set_defaults(handler=_scaling)
    pt = sub.add_parser("thread-speedup",
                        help="one thread against all, per phase, alternating in one process")
    pt.add_argument("scene")
    pt.add_argument("--out", required=True)
    pt.add_argument("--dx", type=float, default=0.005)
    pt.add_argument("--warmup", type=int, default=30)
    pt.add_argument("--steps", type=int, default=20)
    pt.add_argument("--repeats", type=int, default=4)
    pt.set_defaults(handler=_thread_speedup)
    ps_ = sub.add_parser("setting-speed",
                         help="the values of a numerics choice timed per phase, alternating "
                              "in one process from one state")
    ps_.add_argument("scene")
    ps_.add_argument("--setting", required=True, help="a choice of defaults.CHOICES")
    ps_.add_argument("--out", required=True)
    ps_.add_argument("--dx", type=float, default=0.005)
    ps_.add_argument("--t-start", type=float, default=1.0)
    ps_.add_argument("--steps", type=int, default=20)
    ps_.add_argument("--repeats", type=int, default=4)
    ps_.set_defaults(handler=_setting_speed)
    pn = sub.add_parser("pressure-noise",
                        help="the pressure's change from step to step, and what the PPE's "
                             "warm start leaves of it")
    pn.add_argument("scene")
    pn.add_argument("--out", required=True, help="CSV of one row per recorded step")
    pn.add_argument("--dx", type=float, default=0.005)
    pn.add_argument("--t-start", type=float, default=0.5)
    pn.add_argument("--steps", type=int, default=20)
    pn.add_argument("--turbulence", choices=["on", "off"])
    pn.add_argument("--set", action="append", default=[], metavar="KEY=VALUE",
                    help="a numerics setting (as for `mfisph run`)")
    pn.set_defaults(handler=_pressure_noise)
    pw = sub.add_parser("wallclock", help="whole-process wall time of a run, repeated")
    pw.add_argument("scene")
    pw.add_argument("--out", required=True, help="CSV of one row")
    pw.add_argument("--dx", type=float, required=True)
    pw.add_argument("--t-end", type=float)
    pw.add_argument("--turbulence", choices=["on", "off"])
    pw.add_argument("--threads", type=int, default=2)
    pw.add_argument("--repeats", type=int, default=3)
    pw.add_argument("--set", action="append", default=[], metavar="KEY=VALUE",
                    help="a numerics setting for every repeat (as for `mfisph run`)")
    pw.set_defaults(handler=_wallclock)
    pr = sub.add_parser("ppe-bench", help="PPE solver routes timed on a run's own systems")
    pr.add_argument("scene")
    pr.add_argument("--out", required=True)
    pr.add_argument("--dx", type=float, default=0.005)
    pr.add_argument("--t-capture", type=float, default=0.5)
    pr.add_argument("--systems", type=int, default=20)
    pr.add_argument("--repeats", type=int, default=3)
    pr.add_argument("--settings", metavar="CSV",
                    help="also compare AMG settings (strength, aggregation, prolongation "
                         "smoothing, smoother, coarsest size) on the same systems")
    pr.set_defaults(handler=_ppe_bench)
    pk = sub.add_parser("skip-bench", help="what skipping unneeded terms saves, per step")
    pk.add_argument("--scenes", default="config/scenes")
    pk.add_argument("--out", required=True)
    pk.add_argument("--dx", type=float, default=0.02)
    pk.add_argument("--t-end", type=float, default=0.5)
    pk.add_argument("--repeats", type=int, default=3)
    pk.set_defaults(handler=_skip)
    _table_and_plot(sub, "validate", "front Froude number against two-layer theory",
                    "lock-release trajectories", _validate)
    _table_and_plot(sub, "spread", "one run's head-speed error against moved output times",
                    "lock-exchange trajectories that differ only in output_interval", _spread)
    pj = _table_and_plot(sub, "projection", "one numerics setting's values against each other "
                         "(default: the compact PPE against the exact projection): table, plot",
                         "runs of each value (finished or .partial)", _projection)
    pj.add_argument("--still", nargs="*", default=[],
                    help="scenes whose runs start at rest and should stay there")
    pj.add_argument("--setting", default="projection",
                    help="the numerics setting the runs differ in (default: projection)")
    pu = _table_and_plot(sub, "budget", "where the energy goes: the per-step budgets summed, "
                         "table, plot", "trajectories, each with its <stem>.budget.csv beside it",
                         _budget)
    pu.add_argument("--settle", type=float, default=0.1,
                    help="the first seconds, summed apart as the settling (default 0.1)")
    pg = _table_and_plot(sub, "gallery", "gallery runs against their references: table, "
                         "one figure per case", "gallery run outputs (finished or .partial)",
                         _gallery, plot=None)
    pg.add_argument("--plots", required=True, help="folder for <case>.png")
    pst = _table_and_plot(sub, "stress", "classify stress runs: table and stability map",
                          "run outputs (finished or .partial)", _stress)
    pst.add_argument("--still", nargs="*", default=[],
                     help="those of the runs that start at rest and should stay there")
    pb = sub.add_parser("bench", help="table and Pareto plot of run time against error")
    pb.add_argument("runs", nargs="+")
    pb.add_argument("--reference", required=True, help="the finest run")
    pb.add_argument("--times", type=float, nargs="+", required=True,
                    help="times at which fronts and profiles are compared, s")
    pb.add_argument("--table", required=True)
    pb.add_argument("--plot", required=True)
    pb.add_argument("--summary", required=True)
    pb.set_defaults(handler=_bench)
    pa = sub.add_parser("analyse", help="derive CF NetCDF products from a trajectory (read once)")
    pa.add_argument("what", nargs="+", choices=PRODUCT_NAMES, metavar="PRODUCT",
                    help=f"one or more of {', '.join(PRODUCT_NAMES)}")
    pa.add_argument("traj", help="trajectory NetCDF written by mfisph run")
    pa.add_argument("--out", required=True, nargs="+",
                    help="one output path per product, in the products' order")
    pa.add_argument("--times", type=float, nargs="+",
                    help="snapshot times, s (default: the run's scene snapshots)")
    pa.add_argument("--cell", type=float,
                    help="grid cell for fields, m (default: the run's particle spacing dx)")
    pa.set_defaults(handler=_analyse)
    pf = sub.add_parser("figure", help="draw one figure (PNG + PDF)")
    pf.add_argument("name", choices=sorted(FIGURES))
    pf.add_argument("inputs", nargs="+")
    pf.add_argument("--out", required=True)
    pf.add_argument("--times", type=float, nargs="+", help="snapshot times, s")
    pf.set_defaults(handler=_figure)


def _table_and_plot(sub, name, help, runs_help, handler, plot="--plot"):
    """A sweep command: run files in, a table (and a plot) out."""
    p = sub.add_parser(name, help=help)
    p.add_argument("runs", nargs="+", help=runs_help)
    p.add_argument("--table", required=True)
    if plot:
        p.add_argument(plot, required=True)
    p.set_defaults(handler=handler)
    return p

import functools
import math

from mfisph.case.scene import load_scene
from mfisph.defaults import Numerics


def traj(run):
    return f"{RES}/runs/{run}.nc"


@functools.lru_cache(maxsize=None)
def _scene(name):
    return load_scene(f"config/scenes/{name}.yaml")


def run_work(run):
    """Expected particle-steps of a run (millions): the fluid's area over dx^2 particles
    times t_end over a step of ~0.4 dx per m/s (cfl 0.2, h = 1.5 dx, |u|max ~ 0.7 m/s:
    1039 steps for the dx = 0.005 lock exchange to 2.155 s, 884 for the ramp to 3.4 s)."""
    r = RUNS[run]
    try:
        scene = _scene(r["scene"])
    except (OSError, ValueError):
        return 0.0  # the run itself reports what is wrong with its scene, in one line
    t_end = float(r.get("t_end", scene.t_end))
    return scene.fluid_area() / r["dx"] ** 2 * t_end / (0.4 * r["dx"]) / 1e6


def run_minutes(run):
    """Runtime bound, minutes: the expected particle-steps at 5e4 per second on one thread
    (the pipeline's runs made 1.2-1.5e5 beside another run, half that in a slow sitting),
    with a x3 margin."""
    return max(2, int(math.ceil(3 * run_work(run) * 1e6 / 5e4 / 60)))


def figures_all():
    names = ["fig1_interface_profiles", "fig2_velocity_fields", "fig3_pressure",
             "fig4_eddy_viscosity", "fig5_no_turbulence", "fig6_ramp_setup",
             "fig7_ramp_snapshots", "fig8_ramp_velocity", "front_position", "energy_budget"]
    return [f"{RES}/figures/{n}.png" for n in names] + [f"{RES}/figures/lock_exchange.gif"]


def scene_of(wildcards):
    return f"config/scenes/{RUNS[wildcards.run]['scene']}.yaml"


def times_of(run):
    """Snapshot times of a run: its config row's ``times``, else its scene file's
    ``time.snapshots`` -- the one place each fact lives."""
    import yaml

    if "times" in RUNS[run]:
        return RUNS[run]["times"]
    with open(f"config/scenes/{RUNS[run]['scene']}.yaml") as fh:
        return yaml.safe_load(fh)["time"]["snapshots"]


# -- benchmark (run time against error)
BENCH = config.get("benchmark", {})
DEFAULT_CFL, DEFAULT_TOL = Numerics().cfl, Numerics().ppe_rtol
MAIN_LE = {RUNS[r]["dx"]: r for r in RUNS
           if RUNS[r]["scene"] == "lock_exchange" and RUNS[r]["turbulence"] == "on"}


def bench_variants():
    v = [(dx, DEFAULT_CFL, DEFAULT_TOL) for dx in BENCH.get("extra_dx", [])]
    for dx in BENCH.get("knob_dx", []):
        v += [(dx, c, DEFAULT_TOL) for c in BENCH.get("cfl", [])]
        v += [(dx, DEFAULT_CFL, tol) for tol in BENCH.get("ppe_rtol", [])]
    return v


def bench_files():
    files = [traj(r) for r in MAIN_LE.values()]
    files += [f"{RES}/bench/runs/le_dx{dx}_cfl{c}_tol{t}.status.json"
              for dx, c, t in bench_variants()]
    return files


def bench_paths(files):
    return " ".join(f.replace(".status.json", ".nc") for f in files)


# -- stability envelope
STRESS = config.get("stress", {})


def stress_cases():
    """case -> (scene, dx, extra run options, t_end); STILL_CASES: those that start at rest."""
    cases = {}
    for dx in STRESS.get("cfl_dx", []):
        for c in STRESS.get("cfl", []):
            cases[f"cfl_dx{dx}_c{c}"] = ("lock_exchange", dx, f"--set cfl={c}",
                                         STRESS.get("t_end", 1.0))
    for rho in STRESS.get("heavy_density", []):
        cases[f"ratio_{rho}"] = ("lock_exchange", STRESS.get("dx", 0.02),
                                 f"--density heavy={rho}", STRESS.get("t_end", 1.0))
    for j in STRESS.get("jitter", []):
        cases[f"jitter_{j}"] = ("lock_exchange", STRESS.get("dx", 0.02),
                                f"--set initial_jitter={j}", STRESS.get("t_end", 1.0))
    if STRESS.get("long_t_end"):
        cases["long_lock"] = ("lock_exchange", STRESS.get("dx", 0.02), "",
                              STRESS["long_t_end"])
        cases["long_stratified"] = ("stratified_rest", STRESS.get("dx", 0.02), "",
                                    STRESS["long_t_end"])
    return cases


CASES = stress_cases()
STILL_CASES = [c for c in CASES if CASES[c][0] == "stratified_rest"]

# -- validation across density ratio and lock length
VAL = config.get("validate", {})
VAL_CASES = {f"{scene}_rho{rho:g}": (scene, rho)
             for scene in VAL.get("scenes", []) for rho in VAL.get("heavy_density", [])}

# -- one run's head-speed spread: the same release with only its output times moved
SPR = config.get("spread", {})
SPR_CASES = {f"{scene}_dx{dx:g}_out{iv:g}": (scene, dx, iv)
             for scene in SPR.get("scenes", []) for dx in SPR.get("dx", [])
             for iv in SPR.get("output_interval", [])}

# -- one numerics setting's values against each other: the compact PPE against the exact
# projection (config `projection:`), P = 0 on the free surface against the extrapolated rows
# (config `surface:`); study -> (setting, its config block, case -> (scene, dx, value))
from mfisph.defaults import CHOICES

COMPARISONS = {}
for _study, _setting in (("projection", "projection"), ("surface", "free_surface_pressure")):
    _block = config.get(_study, {})
    COMPARISONS[_study] = (_setting, _block, {
        f"{scene}_dx{dx:g}_{value}": (scene, dx, value)
        for scene, dxs in _block.get("scenes", {}).items() for dx in dxs
        for value in CHOICES[_setting]})

# -- the gallery of standard scenes (config `gallery:` scene -> resolutions)
GAL = config.get("gallery", {})
GAL_CASES = {f"{scene}_dx{dx:g}": (scene, dx) for scene, dxs in GAL.items() for dx in dxs}


# -- where the energy goes (the per-step budget)
BUD = config.get("budget", {})
BUD_CASES = {f"{BUD['scene']}_dx{dx:g}": dx for dx in BUD.get("dx", [])}


# Numba's cache filled once, in two halves side by side (`mfisph warm-up`), before the runs:
# otherwise the first two runs both compile every kernel (~28-34 s each). A target of `all`,
# not an input of the runs, so that a warm-up redone (or first added to a result folder made
# without it) never makes a run out of date; its priority puts it first.
WARM_UP = expand(f"{RES}/warm_up/{{part}}.json", part=["solver", "step"])

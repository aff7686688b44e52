"""Still states with exact answers (docs/references.md section 3).

1. One fluid at rest for 1 s: p = rho g (H - y) away from the surface, particles stay put.
2. Two fluids stably stratified at rest: piecewise-linear hydrostatic pressure with its kink
   at the interface and small spurious velocity (paper 5.5: no interface pressure noise).
3. With ``projection = exact``, water at rest stays at rest (peak speed under 5e-3 m/s).
"""

import dataclasses

import numpy as np
import pytest
from conftest import SCENES

from mfisph import load_scene, run
from mfisph.io.trajectory import open_trajectory

G = 9.81


@pytest.fixture(scope="module")
def still(tmp_path_factory):
    out = tmp_path_factory.mktemp("still") / "still.nc"
    run(load_scene(SCENES / "still_tank.yaml"), out, progress=False)
    return open_trajectory(out)


@pytest.fixture(scope="module")
def strat(tmp_path_factory):
    out = tmp_path_factory.mktemp("strat") / "strat.nc"
    run(load_scene(SCENES / "stratified_rest.yaml"), out, progress=False)
    return open_trajectory(out)


def _mean_profile_error(ds, exact_fn, depth, below=0.75, frames=slice(-5, None)):
    m = ds["kind"].values == 0
    errs = []
    for k in range(ds.sizes["time"])[frames]:
        y = ds["y"].values[k][m]
        p = ds["p"].values[k][m]
        sel = y < below * depth
        errs.append(np.abs(p[sel] - exact_fn(y[sel])).mean())
    return float(np.mean(errs))


def test_hydrostatic_pressure(still):
    H, rho = 0.2, 1000.0
    scale = rho * G * H
    err = _mean_profile_error(still, lambda y: rho * G * (H - y), H)
    # measured at dx = 0.01 after 1 s: 0.19 % (frames written after two half steps,
    # step_landing = last, read 2.2 %: the density term's share of P doubles in them)
    assert err / scale < 0.01, f"mean |p - rho g (H - y)| = {err / scale:.3%} of rho g H"


def test_still_water_stays_still(still):
    m = still["kind"].values == 0
    speed = np.hypot(still["u"].values[:, m], still["v"].values[:, m])
    disp = np.hypot(still["x"].values[-1, m] - still["x"].values[0, m],
                    still["y"].values[-1, m] - still["y"].values[0, m])
    c = np.sqrt(G * 0.2)  # long-wave speed, 1.4 m/s
    # measured at dx = 0.01 after 1 s: median 0.0096 m/s, max 0.10 m/s (a free-surface
    # particle); the bounds were set at ~1.5x the 0.016 / 0.14 m/s of an earlier scheme
    assert np.median(speed[-1]) < 0.02 * c
    assert speed[-1].max() < 0.15 * c
    # the lattice settles: measured median displacement 0.25 dx after 1 s
    assert np.median(disp) < 1.0 * float(still.attrs["dx"])


def test_stratified_pressure_is_piecewise_hydrostatic(strat):
    h1, h2, rho1, rho2 = 0.125, 0.125, 1300.0, 1000.0
    H = h1 + h2

    def exact(y):
        return np.where(y > h1, rho2 * G * (H - y), rho2 * G * h2 + rho1 * G * (h1 - y))

    bed = exact(np.array([0.0]))[0]
    assert bed == pytest.approx(2820.0, rel=0.01)  # docs/references.md section 3
    err = _mean_profile_error(strat, exact, H)
    # measured at dx = 0.01 after 1 s: 0.48 % (2.2 % with step_landing = last)
    assert err / bed < 0.01, f"mean pressure error {err / bed:.3%} of the bed pressure"


def test_stratified_spurious_velocity_small(strat):
    m = strat["kind"].values == 0
    speed = np.hypot(strat["u"].values[:, m], strat["v"].values[:, m])
    # reduced-gravity wave speed of the interface: sqrt(g' h/2) ~ 0.37 m/s
    # measured at dx = 0.01 after 1 s: median 0.0081 m/s, 99th percentile 0.055 m/s
    assert np.median(speed[-1]) < 0.025
    assert np.quantile(speed[-1], 0.99) < 0.13
    # the interface stays where it was: heavy particles do not rise above it
    fl = strat["fluid"].values[m]
    y_heavy = strat["y"].values[-1, m][fl == 0]
    assert np.quantile(y_heavy, 0.99) < 0.125 + 0.02


def test_closed_box_layers_stay_hydrostatic_up_to_a_constant(tmp_path):
    """The three layers at rest under a lid (``free_surface: false``): the pressure level is
    free, the pressure differences are the exact hydrostatic ones, and nothing moves. Before
    the closed box's source was made compatible and its pressure gauged, the pinned top
    particle absorbed the net compression as a point sink and the flow towards it grew."""
    from mfisph.studies.gallery import ThreeLayerRest

    text = (SCENES / "three_layer_rest.yaml").read_text()
    text = text.replace("name: three_layer_rest", "name: three_layer_lid\nfree_surface: false")
    text = text.replace("[0.0, 0.45]", "[0.0, 0.3]").replace("[0.6, 0.45]", "[0.6, 0.3]")
    text = text.replace("walls:\n", "walls:\n  - {box: [[-0.1, 0.3], [0.6, 0.4]]}\n")
    text = text.replace("end: 2.0", "end: 1.0")
    scene = tmp_path / "lid.yaml"
    scene.write_text(text)
    out = tmp_path / "lid.nc"
    run(load_scene(scene).with_run_options(dx=0.01), out, progress=False)
    ds = open_trajectory(out)
    layers, depth = ThreeLayerRest.layers(ds)
    m = ds["kind"].values == 0
    bed = float(ThreeLayerRest.exact([0.0], layers, G)[0])
    for k in (ds.sizes["time"] // 2, -1):
        y, p = ds["y"].values[k][m], ds["p"].values[k][m]
        diff = p - ThreeLayerRest.exact(y, layers, G)
        inner = (y > 0.1 * depth) & (y < 0.9 * depth)
        # measured at dx = 0.01: 0.26-0.27 % of the bed pressure about the level's median (the
        # code before the change diverged at t = 0.18 s); median speed 0.0069 m/s at 1 s
        assert np.abs(diff[inner] - np.median(diff[inner])).mean() < 0.03 * bed
    speed = np.hypot(ds["u"].values[-1][m], ds["v"].values[-1][m])
    assert np.median(speed) < 0.01 * np.sqrt(G * depth)


@pytest.mark.parametrize("wall_density", [
    "summed",
    pytest.param("rest", marks=pytest.mark.xfail(strict=True, reason=(
        "the default's bed row settles towards the wall rows: -0.35 J/m by 1 s at dx = 0.01"))),
])
def test_water_at_rest_keeps_its_potential_energy(wall_density, tmp_path):
    """Water at rest keeps its potential energy (exact answer: no change). With the walls'
    number density held at n0 (``rest``, the default) the bed row settles towards the wall
    rows and the column loses potential energy -- a sink the lock exchange's energy check
    cannot tell from the flow; reading the wall rows' summed density (``summed``) holds it.
    Measured at dx = 0.01 to 1 s: rest -0.35 J/m (the bed row 0.9 mm down), summed -0.003 J/m.
    The bound: the whole column 0.1 mm (1 % of dx) lower, 0.098 J/m here."""
    import dataclasses

    from mfisph.analysis.measures import energy_budget

    scene = load_scene(SCENES / "still_tank.yaml")
    scene = dataclasses.replace(scene, numerics=scene.numerics.replace(wall_density=wall_density))
    out = tmp_path / "still.nc"
    run(scene, out, progress=False)
    ds = open_trajectory(out)
    _, ep, _ = energy_budget(ds)
    m = ds["kind"].values == 0
    mass = 1000.0 * float(ds.attrs["dx"]) ** 2 * m.sum()
    assert abs(float(ep.min())) < mass * G * 1e-4, f"PE change {float(ep.min()):.3f} J/m"


def test_the_exact_projection_holds_still_water(tmp_path):
    # projection = exact (mfisph.ppe.projection): the corrected velocity meets the source to
    # round-off and the walls hold hydrostatics, so water at rest stays at rest -- the
    # issue's bound of 5e-3 m/s; the compact PPE reaches 0.06-0.14 m/s here (measured at
    # dx = 0.02: peak 0.0013 m/s over 1 s, mean height +0.0002 dx, pressure gradient below
    # 0.75 H 0.978 rho g in every step: 15 particles deep, the fit's rows reach the surface's
    # support; the frames written after two half steps, step_landing = last, read 0.992)
    scene = load_scene(SCENES / "still_tank.yaml").with_run_options(dx=0.02)
    scene = dataclasses.replace(scene, numerics=scene.numerics.replace(projection="exact"))
    out = tmp_path / "exact.nc"
    run(scene, out, progress=False)
    ds = open_trajectory(out)
    m = ds["kind"].values == 0
    speed = np.hypot(ds["u"].values[:, m], ds["v"].values[:, m])
    assert speed.max() < 5e-3
    y, p = ds["y"].values[-1, m], ds["p"].values[-1, m]
    deep = y < 0.75 * 0.2
    gradient = -np.polyfit(y[deep], p[deep], 1)[0]
    assert gradient == pytest.approx(1000.0 * G, rel=0.03)
    drift = abs(y.mean() - ds["y"].values[0, m].mean())
    assert drift < 0.01 * float(ds.attrs["dx"])
    assert int(ds.attrs["n_wall_corrections"]) == 0
    assert int(ds.attrs["n_deep_clamp_steps"]) == 0

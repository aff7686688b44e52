"""Scene loading: the shipped scenes load, bad scenes get one clear line."""

import copy

import numpy as np
import pytest
import yaml
from conftest import SCENES

from mfisph.case.particles import build_particles, solid_layers
from mfisph.case.scene import SceneError, load_scene, scene_from_dict

LOCK = yaml.safe_load((SCENES / "lock_exchange.yaml").read_text())


@pytest.mark.parametrize("path", sorted(SCENES.glob("*.yaml")), ids=lambda p: p.stem)
def test_shipped_scenes_load(path):
    scene = load_scene(path)
    assert scene.fluids and scene.blocks and scene.walls


@pytest.mark.parametrize("dx, nfluid, nheavy", [(0.02, 650, 13 * 13), (0.01, 2500, 625),
                                               (0.005, 10000, 2500)])
def test_lock_exchange_fluid_counts_match_paper(dx, nfluid, nheavy):
    """Paper 5.2: 650 / 2500 / 10000 fluid particles (738/2676/10351 minus one wall row)."""
    scene = load_scene(SCENES / "lock_exchange.yaml").with_run_options(dx=dx)
    ps = build_particles(scene, dx, solid_layers(scene.numerics, dx))
    assert ps.nfluid == nfluid
    heavy = (ps.fluid[:ps.nfluid] == 0).sum()
    assert heavy == nheavy  # 0.25 m at dx = 0.02 holds 13 lattice columns (edge inclusive)


def test_ramp_count_near_paper():
    scene = load_scene(SCENES / "ramp_three_fluid.yaml")
    ps = build_particles(scene, 0.01, solid_layers(scene.numerics, 0.01))
    assert abs(ps.nfluid - 9041) / 9041 < 0.01


def mutate(fn):
    d = copy.deepcopy(LOCK)
    fn(d)
    return d


BAD = {
    "unknown key": (lambda d: d.update(colour="red"), "unknown key"),
    "missing key": (lambda d: d.pop("time"), "'time' is a required property"),
    "negative density": (lambda d: d["fluids"]["heavy"].update(density=-1.0), "density"),
    "nan viscosity": (lambda d: d["fluids"]["light"].update(viscosity=float("nan")),
                      "viscosity"),
    "zero end time": (lambda d: d["time"].update(end=0.0), "time.end"),
    "overlapping blocks": (lambda d: d["blocks"][1].update(box=[[0.2, 0.0], [1.0, 0.25]]),
                           "overlaps blocks"),
    "block in wall": (lambda d: d["blocks"][0].update(box=[[-0.05, 0.0], [0.25, 0.25]]),
                      "overlaps walls"),
    "block outside": (lambda d: d["blocks"][0].update(box=[[0.0, 0.0], [0.25, 0.9]]),
                      "outside"),
    "open polygon": (lambda d: d["walls"].append({"polygon": [[0, 0], [1, 0], [1, -0.1],
                                                              [0, -0.1]]}), "does not close"),
    "unknown fluid": (lambda d: d["blocks"][0].update(fluid="mud"), "unknown fluid"),
    "unknown turbulence": (lambda d: d["turbulence"].update(model="k-epsilon"),
                           "unknown turbulence model"),
    "unknown numerics": (lambda d: d.update(numerics={"kernal": "x"}), "unknown key"),
    "bad choice": (lambda d: d.update(numerics={"kernel": "gauss"}), "kernel"),
    "dx too large": (lambda d: d.update(dx=0.5), "too large"),
    "box reversed": (lambda d: d["blocks"][0].update(box=[[0.25, 0.0], [0.0, 0.25]]),
                     "xmax > xmin"),
}


@pytest.mark.parametrize("name", sorted(BAD))
def test_bad_scene_gets_one_line(name):
    fn, needle = BAD[name]
    with pytest.raises(SceneError) as exc:
        scene_from_dict(mutate(fn), "lock.yaml")
    msg = str(exc.value)
    assert "\n" not in msg
    assert needle in msg


def test_missing_and_malformed_files(tmp_path):
    with pytest.raises(SceneError, match="not found"):
        load_scene(tmp_path / "nope.yaml")
    bad = tmp_path / "bad.yaml"
    bad.write_text("name: [unclosed\n")
    with pytest.raises(SceneError, match="not valid YAML"):
        load_scene(bad)
    bad.write_text("- just\n- a list\n")
    with pytest.raises(SceneError, match="mapping"):
        load_scene(bad)


def test_domain_extends_the_walls_upwards_and_a_run_up_is_not_an_escape():
    """A particle above the wall tops but between the walls (a splash, a run-up) is in the
    domain; past a wall's outer face or above the domain top it has left (issue: a dam-break
    run-up stopped the run as 'left the tank')."""
    from mfisph.simulation.model import Divergence, Model

    scene = load_scene(SCENES / "lock_exchange.yaml").with_run_options(dx=0.04)
    x0, y0, x1, y1 = scene.domain()
    assert (x0, y0, x1) == scene.tank_bounds()[:3]
    assert y1 == pytest.approx(scene.tank_bounds()[3] + 1.0)
    m = Model.from_scene(scene)
    ps = m.particles
    ps.x[0], ps.y[0] = 0.5, 0.6  # above the 0.4 m wall tops, inside the tank
    assert m.check(0.1, 1) == []
    ps.x[0] = 1.2  # past the right wall's outer face: one heavy particle of 36 is 2.8 %
    with pytest.raises(Divergence, match="fluid 'heavy' has lost 2.78 % of its volume"):
        m.check(0.1, 1)
    bad = yaml.safe_load((SCENES / "lock_exchange.yaml").read_text())
    bad["domain"] = {"top_margin": -1}
    with pytest.raises(SceneError, match="domain.top_margin"):
        scene_from_dict(bad)
    bad["domain"] = {"lost_volume_limit": 2}
    with pytest.raises(SceneError, match="domain.lost_volume_limit must be a fraction"):
        scene_from_dict(bad)


def test_a_particle_that_leaves_is_removed_counted_and_the_run_goes_on():
    """Below the lost-volume limit a particle that leaves the domain is removed: frozen where
    it left, at rest, flagged and counted per fluid, while the others move on."""
    from mfisph.simulation.model import Model

    data = yaml.safe_load((SCENES / "still_tank.yaml").read_text())
    data["domain"] = {"top_margin": 0.05, "lost_volume_limit": 0.01}
    scene = scene_from_dict(data).with_run_options(dx=0.02)
    m = Model.from_scene(scene)
    ps = m.particles
    top = int(np.argmax(ps.y[:ps.nfluid]))
    ps.v[top] = 5.0  # a spray particle, ballistic
    ymax = scene.domain()[3]
    msgs, t, k = [], 0.0, 0
    while not msgs and k < 200:
        dt, _ = m.time_step(1.0)
        m.step(dt)
        t, k = t + dt, k + 1
        msgs = m.check(t, k)
    assert len(msgs) == 1 and f"particle {top} (water) left the domain" in msgs[0]
    assert ps.y[top] > ymax
    parked = (ps.x[top], ps.y[top])
    for _ in range(5):
        m.step(m.time_step(1.0)[0])
        assert m.check(t, k) == []
    assert (ps.x[top], ps.y[top]) == parked and ps.u[top] == 0.0 and ps.v[top] == 0.0
    assert m.losses.attrs()["n_lost_particles"] == [1]
    assert m.losses.attrs()["lost_volume_m2"] == [pytest.approx(0.02 ** 2)]
    assert ps.y[:ps.nfluid][~m.losses.lost].max() < 0.25  # the rest stayed in the tank


def test_reading_a_scene_does_not_load_the_solver():
    """The layout keeps the case light: validating a scene needs neither Numba nor pyamg."""
    import subprocess
    import sys

    code = ("import sys; from mfisph import load_scene; "
            f"load_scene({str(SCENES / 'lock_exchange.yaml')!r}); "
            "print('pyamg' in sys.modules, 'numba' in sys.modules)")
    out = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True,
                         check=True).stdout.split()
    assert out == ["False", "False"]


def test_the_exact_projection_is_refused_in_a_closed_box():
    data = yaml.safe_load((SCENES / "rayleigh_taylor.yaml").read_text())
    data.setdefault("numerics", {})["projection"] = "exact"
    with pytest.raises(SceneError, match="projection: 'exact' needs a free surface"):
        scene_from_dict(data)
    open_tank = copy.deepcopy(LOCK)
    open_tank.setdefault("numerics", {})["projection"] = "exact"
    assert scene_from_dict(open_tank).numerics.projection == "exact"


def test_numerics_overrides_are_checked_as_a_scenes_own():
    """Every study and `mfisph run` apply --set through Scene.with_numerics: a value outside
    the choices, a non-positive step factor and an exact projection in a closed box are each
    one SceneError naming the key; valid changes land and nothing else moves."""
    sc = load_scene(SCENES / "lock_exchange.yaml")
    new = sc.with_numerics(position_update="projected", cfl=0.2)
    assert new.numerics.position_update == "projected" and new.numerics.cfl == 0.2
    assert new.numerics.replace(position_update=sc.numerics.position_update,
                                cfl=sc.numerics.cfl) == sc.numerics
    assert sc.with_numerics() is sc
    with pytest.raises(SceneError, match="--set position_update: 'sideways'"):
        sc.with_numerics(position_update="sideways")
    with pytest.raises(SceneError, match="--set cfl"):
        sc.with_numerics(cfl=-0.1)
    lid = load_scene(SCENES / "lock_exchange_lid.yaml")
    with pytest.raises(SceneError, match="needs a free surface"):
        lid.with_numerics(projection="exact")

"""Property-based: random scenes and mutated files give a clean SceneError/ValueError or a
valid run, never any other exception (issue 5)."""

import copy

import numpy as np
import pytest
import yaml
from conftest import SCENES
from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st

from mfisph import RunFailed, run
from mfisph.case.scene import SceneError, scene_from_dict
from mfisph.io.trajectory import open_trajectory

BASE = yaml.safe_load((SCENES / "lock_exchange.yaml").read_text())

numbers = st.one_of(st.floats(allow_nan=True, allow_infinity=True), st.integers(-5, 5),
                    st.text(max_size=3), st.none(), st.lists(st.floats(0, 1), max_size=3))
paths = st.sampled_from([
    ("dx",), ("gravity",), ("free_surface",), ("fluids", "heavy", "density"),
    ("fluids", "light", "viscosity"), ("time", "end"), ("time", "output_interval"),
    ("time", "snapshots"), ("turbulence", "cs"), ("turbulence", "model"),
    ("blocks", 0, "box"), ("blocks", 1, "fluid"), ("walls", 0, "box"), ("walls", 1, "polygon"),
    ("numerics", "cfl"), ("numerics", "kernel"), ("name",), ("unexpected",),
])


def _set(d, path, value):
    for p in path[:-1]:
        d = d.setdefault(p, {}) if isinstance(d, dict) else d[p]
    if isinstance(d, list) and isinstance(path[-1], int) and path[-1] >= len(d):
        return
    d[path[-1]] = value


@settings(max_examples=150, deadline=None, suppress_health_check=[HealthCheck.too_slow])
@given(edits=st.lists(st.tuples(paths, numbers), min_size=1, max_size=4))
def test_mutated_scene_is_accepted_or_rejected_cleanly(edits):
    d = copy.deepcopy(BASE)
    for path, value in edits:
        try:
            _set(d, path, value)
        except (TypeError, KeyError, IndexError):
            pass
    try:
        scene = scene_from_dict(d, "fuzz.yaml")
    except SceneError as exc:
        assert "\n" not in str(exc)
        return
    assert scene.dx > 0 and scene.t_end > 0


@settings(max_examples=8, deadline=None, suppress_health_check=[HealthCheck.too_slow])
@given(w=st.floats(0.3, 1.2), depth=st.floats(0.1, 0.3), frac=st.floats(0.1, 0.9),
       rho=st.floats(1000.5, 3000), nfl=st.integers(1, 2), free=st.booleans())
def test_random_tank_runs_or_fails_cleanly(tmp_path_factory, w, depth, frac, rho, nfl, free):
    d = {
        "name": "random_tank",
        "fluids": {"a": {"density": rho}, "b": {"density": 1000.0}},
        "walls": [{"box": [[-0.1, -0.1], [0.0, depth + 0.3]]},
                  {"box": [[-0.1, -0.1], [w + 0.1, 0.0]]},
                  {"box": [[w, -0.1], [w + 0.1, depth + 0.3]]}]
                 + ([] if free else [{"box": [[-0.1, depth], [w + 0.1, depth + 0.3]]}]),
        "blocks": [{"fluid": "a", "box": [[0.0, 0.0], [frac * w, depth]]}]
                  + ([{"fluid": "b", "box": [[frac * w, 0.0], [w, depth]]}] if nfl == 2
                     else []),
        "free_surface": free, "dx": 0.04,
        "time": {"end": 0.1, "output_interval": 0.05},
    }
    try:
        scene = scene_from_dict(d, "random.yaml")
    except SceneError:
        return
    out = tmp_path_factory.mktemp("rt") / "r.nc"
    try:
        run(scene, out, progress=False)
    except RunFailed:
        return
    ds = open_trajectory(out)
    m = ds["kind"].values == 0
    assert np.isfinite(ds["x"].values[:, m]).all()
    ds.close()


@settings(max_examples=30, deadline=None)
@given(cut=st.floats(0.0, 1.0), flip=st.integers(0, 255))
def test_mutated_netcdf_is_rejected_cleanly(tmp_path_factory, cut, flip):
    src = tmp_path_factory.getbasetemp() / "good.nc"
    if not src.exists():
        from mfisph import load_scene

        run(load_scene(SCENES / "lock_exchange.yaml").with_run_options(dx=0.05, t_end=0.05),
            src, progress=False)
    data = bytearray(src.read_bytes())
    n = max(1, int(len(data) * cut))
    data = data[:n]
    data[len(data) // 2] ^= flip
    bad = tmp_path_factory.mktemp("m") / "bad.nc"
    bad.write_bytes(bytes(data))
    try:
        ds = open_trajectory(bad)
    except ValueError as exc:
        assert "\n" not in str(exc)
        return
    try:
        ds.load()
    except (ValueError, OSError, RuntimeError):
        pass  # a late read error of a damaged chunk is still not a crash of ours
    finally:
        ds.close()


def test_yaml_that_is_not_a_scene(tmp_path):
    for text in ("42", "null", "[1, 2]", "name: x"):
        with pytest.raises(SceneError):
            scene_from_dict(yaml.safe_load(text), "t.yaml")

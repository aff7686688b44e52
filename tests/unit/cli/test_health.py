"""`mfisph health`: one line of a trajectory's figures of merit, on the package's definitions."""

import re
import subprocess
import sys

import numpy as np
import pytest
from conftest import ROOT, run_scene

from mfisph.analysis import measures
from mfisph.io.trajectory import open_trajectory
from mfisph.theory import dense_front_speed


@pytest.fixture(scope="module")
def lock(tmp_path_factory):
    return run_scene(tmp_path_factory, "lock_exchange", dx=0.04, t_end=1.1)


def _health(*args):
    return subprocess.run([sys.executable, "-m", "mfisph.cli", "health", *map(str, args)],
                          cwd=ROOT, capture_output=True, text=True, timeout=300)


def test_health_reports_the_head_speed_against_the_two_layer_theory(lock):
    res = _health(lock)
    assert res.returncode == 0, res.stderr
    line = res.stdout
    m = re.search(r"head speed \(0\.3-1\.0 s\) ([\d.]+) m/s against the two-layer theory's "
                  r"([\d.]+) \(([+-][\d.]+) %\)", line)
    assert m, line
    ds = open_trajectory(lock)
    assert float(m[1]) == pytest.approx(measures.head_speed(ds, 0), abs=5e-4)
    # the theory for this tank (1300 / 1000 kg/m3, the lattice's depth): the 0.446 m/s of
    # the two-layer estimate within the few mm by which a dx = 0.04 lattice misses 0.25 m
    depth = float(ds["y"].values[0][measures.fluid_mask(ds)].max()) + 0.02
    assert float(m[2]) == pytest.approx(dense_front_speed(1300.0, 1000.0, depth, 9.81), abs=5e-4)
    assert float(m[2]) == pytest.approx(0.446, rel=0.03)
    assert "energy gain" in line and "n_wall_corrections" in line


def test_health_names_an_unknown_fluid_in_one_line(lock):
    res = _health(lock, "--heavy", "brine")
    assert res.returncode == 2
    assert res.stderr.strip().count("\n") == 0
    assert "no fluid named 'brine'" in res.stderr and "heavy, light" in res.stderr


def test_health_of_one_fluid_at_rest_has_no_front(tmp_path_factory):
    out = run_scene(tmp_path_factory, "still_tank", dx=0.04, t_end=0.2)
    res = _health(out)
    assert res.returncode == 0, res.stderr
    assert "head speed" not in res.stdout and "peak speed" in res.stdout
    speed = re.search(r"peak speed ([\d.eE+-]+) m/s", res.stdout)
    ds = open_trajectory(out)
    fl = measures.fluid_mask(ds)
    assert float(speed[1]) == pytest.approx(
        np.nanmax(np.hypot(ds["u"].values[:, fl], ds["v"].values[:, fl])), rel=1e-2)

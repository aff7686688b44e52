"""The step-to-step pressure study: at rest it reads the hydrostatic level and almost no change."""

import csv

import numpy as np
import pytest
from conftest import SCENES

from mfisph.studies.pressure_noise import pressure_noise


def test_still_water_keeps_its_hydrostatic_level_from_step_to_step(tmp_path):
    rows, s = pressure_noise(SCENES / "still_tank.yaml", tmp_path / "n.csv", 0.02,
                             t_start=0.1, steps=5)
    assert len(rows) == 5
    # the deepest quarter of a 0.2 m column at rest: p = rho g (H - y) with H = 0.2 m; its
    # particles are its three lowest rows (y = 0.01, 0.03, 0.05 m), 1668 Pa on average, within the
    # discretisation's 1 % (the hydrostatic check of tests/verification) plus the settling
    expected = 1000.0 * 9.81 * (0.2 - np.mean([0.01, 0.03, 0.05]))
    assert s["deep_mean_p"] == pytest.approx(expected, rel=0.03)
    # nothing moves, so the pressure hardly changes, and the last solution nearly solves
    # the next system
    assert s["rms_dp"] < 0.01 * s["rms_p"]
    assert 0.0 < s["previous_solution_residual"] < 0.2
    with open(tmp_path / "n.csv") as fh:
        assert len(list(csv.DictReader(fh))) == 5


def test_too_few_steps_is_an_error(tmp_path):
    with pytest.raises(ValueError, match="at least 2"):
        pressure_noise(SCENES / "still_tank.yaml", tmp_path / "n.csv", 0.02, steps=1)


def test_the_exact_projection_is_refused_in_one_line(tmp_path):
    with pytest.raises(ValueError, match="compact projection"):
        pressure_noise(SCENES / "still_tank.yaml", tmp_path / "n.csv", 0.04, t_start=0.0,
                       steps=2, numerics={"projection": "exact"})

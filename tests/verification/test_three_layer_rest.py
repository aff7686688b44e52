"""Three fluids stably stratified at rest (the ramp tank's 1400 / 1200 / 1000 kg/m3): the
pressure is the exact piecewise-linear hydrostatic one, the fluid stays (nearly) at rest and
no layer moves. Measured by the gallery's own :class:`~mfisph.studies.gallery.ThreeLayerRest`
at dx = 0.01 m over the scene's 2 s."""

import math

import numpy as np
import pytest
from conftest import gallery_row

from mfisph.studies.gallery import ThreeLayerRest


@pytest.fixture(scope="module")
def row(tmp_path_factory):
    return gallery_row(tmp_path_factory, "three_layer_rest", 0.01, ThreeLayerRest)


def test_exact_profile_has_its_kinks_where_the_layers_meet():
    layers = [(0.0, 0.1, 1400.0), (0.1, 0.2, 1200.0), (0.2, 0.3, 1000.0)]
    p = ThreeLayerRest.exact(np.array([0.0, 0.1, 0.2, 0.3, 0.35]), layers, 9.81)
    assert p == pytest.approx([9.81 * (140 + 120 + 100), 9.81 * 220, 9.81 * 100, 0.0, 0.0])


def test_three_layers_stay_hydrostatic_and_at_rest(row):
    assert row["finished"] and row["n_lost_particles"] == 0
    assert row["bed_pressure_pa"] == pytest.approx(3531.6, rel=1e-3)
    # measured at dx = 0.01: 0.27 % of the bed pressure (1.03 % with step_landing = last,
    # whose frames follow two half steps)
    assert row["pressure_error"] < ThreeLayerRest.pressure_tolerance
    # measured: median 0.011 m/s, max 0.046 m/s after 2 s, against sqrt(g H) = 1.7 m/s
    c = math.sqrt(9.81 * row["depth_m"])
    assert row["median_speed_end_m_s"] < ThreeLayerRest.speed_tolerance * c
    assert row["max_speed_end_m_s"] < 0.15 * c
    # no layer rises or sinks: measured 0.35 mm
    assert row["layer_drift_m"] < 0.2 * 0.01

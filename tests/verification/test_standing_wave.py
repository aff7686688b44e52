"""The standing wave: the first sloshing mode of a 1 m x 0.5 m tank, amplitude 0.02 m, against
linear theory (:func:`mfisph.theory.standing_wave_period`, 1.182 s for the scene's geometry).
Measured by the gallery's own :class:`~mfisph.studies.gallery.StandingWave` at dx = 0.01 m
over the scene's 4 s (3.4 periods): the free surface's test of the scheme, in period and in
numerical dissipation (the viscous decay at nu = 1e-6 is negligible)."""

import pytest
from conftest import gallery_row

from mfisph.studies.gallery import StandingWave


@pytest.fixture(scope="module")
def row(tmp_path_factory):
    return gallery_row(tmp_path_factory, "standing_wave", 0.01, StandingWave)


def test_wave_runs_to_its_end_with_no_particle_lost(row):
    assert row["finished"] and row["t_reached"] == pytest.approx(4.0)
    assert row["n_lost_particles"] == 0
    assert row["theory_period_s"] == pytest.approx(1.182, rel=2e-3)


def test_period_and_damping_follow_linear_theory(row):
    """Damped-cosine fit over the first 2.25 periods: period within the gallery's 3 % and at
    most 5 % of the amplitude lost per half period (measured at dx = 0.01: -0.6 % and 3.0 %;
    at dx = 0.02 -1.0 % and 6.4 %, so this test runs at 0.01)."""
    assert abs(row["period_error"]) <= StandingWave.tolerance
    assert 0.0 < row["amplitude_loss_per_half_period"] <= StandingWave.damping_tolerance

"""Rayleigh-Taylor in a closed box (1 x 2 m, 1800 over 1000 kg/m3, g = 1 m/s2, Re = 420; the
Grenier et al. 2009 / Hu & Adams 2007 set-up): the run reaches t = 5 s with no particle lost,
and while k a is near 1 the spike-bubble half distance grows as linear theory from rest,
a0 cosh(n t) with the viscous rate n = 1.25 1/s. Measured by the gallery's own
:class:`~mfisph.studies.gallery.RayleighTaylor` at dx = 0.02 m."""

import pytest
from conftest import gallery_row

from mfisph.studies.gallery import RayleighTaylor


@pytest.fixture(scope="module")
def row(tmp_path_factory):
    return gallery_row(tmp_path_factory, "rayleigh_taylor", 0.02, RayleighTaylor)


def test_rayleigh_taylor_runs_to_five_seconds_without_loss(row):
    assert row["finished"] and row["t_reached"] == pytest.approx(5.0)
    assert row["n_lost_particles"] == 0


def test_early_growth_follows_linear_theory(row):
    """Over the first 0.5 s (measured: within 1.6 % of a0 cosh(n t))."""
    assert row["growth_rate_theory"] == pytest.approx(1.250, abs=1e-3)
    assert row["early_growth_error"] < RayleighTaylor.tolerance

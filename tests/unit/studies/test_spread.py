"""The spread table's statistics (the runs themselves are checked in tests/pipeline)."""

import pytest

from mfisph.studies.spread import spread_by_dx


def test_spread_by_dx_gives_median_and_range_per_resolution_coarse_first():
    rows = [{"dx": 0.01, "error": e} for e in (-0.048, -0.029, -0.034, -0.048, -0.068)]
    rows += [{"dx": 0.02, "error": e} for e in (-0.069, -0.058)]
    stats = spread_by_dx(rows)
    assert list(stats) == [0.02, 0.01]
    assert stats[0.01] == pytest.approx((-0.048, -0.068, -0.029))
    assert stats[0.02] == pytest.approx((-0.0635, -0.069, -0.058))

"""The spread table's statistics (the runs themselves are checked in tests/pipeline)."""

import pytest

from mfisph.studies.spread import spread_by_case


def test_spread_by_case_gives_median_and_range_per_scene_and_resolution_coarse_first():
    rows = [{"scene": "a", "dx": 0.01, "error": e}
            for e in (-0.048, -0.029, -0.034, -0.048, -0.068)]
    rows += [{"scene": "a", "dx": 0.02, "error": e} for e in (-0.069, -0.058)]
    rows += [{"scene": "b", "dx": 0.01, "error": e} for e in (-0.16, -0.007)]
    stats = spread_by_case(rows)
    assert list(stats) == [("a", 0.02), ("a", 0.01), ("b", 0.01)]
    assert stats["a", 0.01] == pytest.approx((-0.048, -0.068, -0.029))
    assert stats["a", 0.02] == pytest.approx((-0.0635, -0.069, -0.058))
    assert stats["b", 0.01] == pytest.approx((-0.0835, -0.16, -0.007))

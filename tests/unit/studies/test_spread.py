"""The spread table's statistics (the runs themselves are checked in tests/pipeline)."""

import math

import pytest

from mfisph.studies.spread import observed_order, spread_by_case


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


def test_observed_order_of_an_error_that_falls_as_dx_squared_is_two():
    """Medians 8 / 2 / 0.5 % at dx = 0.02 / 0.01 / 0.005 fall by 4 per halving: order 2;
    a 9 / 3 % pair over a ratio of 3 in dx is order 1; the coarsest has none."""
    stats = {("a", 0.02): (-0.08, -0.1, -0.06), ("a", 0.01): (0.02, 0.0, 0.03),
             ("a", 0.005): (-0.005, -0.01, 0.0), ("b", 0.03): (0.09, 0.09, 0.09),
             ("b", 0.01): (0.03, 0.03, 0.03)}
    orders = observed_order(stats)
    assert set(orders) == {("a", 0.01), ("a", 0.005), ("b", 0.01)}
    assert orders["a", 0.01] == pytest.approx(2.0)
    assert orders["a", 0.005] == pytest.approx(2.0)
    assert orders["b", 0.01] == pytest.approx(1.0)
    assert math.isnan(observed_order({("c", 0.02): (0.01, 0, 0.02),
                                      ("c", 0.01): (0.0, -0.01, 0.01)})["c", 0.01])

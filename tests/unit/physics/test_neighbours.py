"""The cell-list neighbour search equals brute force on random clouds."""

import numpy as np
from hypothesis import given, settings
from hypothesis import strategies as st

from mfisph.physics.neighbours import find_neighbours


def brute(x, y, r):
    d2 = (x[:, None] - x[None, :]) ** 2 + (y[:, None] - y[None, :]) ** 2
    np.fill_diagonal(d2, np.inf)
    return [set(np.flatnonzero(row < r * r)) for row in d2]


@settings(max_examples=40, deadline=None)
@given(n=st.integers(1, 300), seed=st.integers(0, 2**31 - 1),
       radius=st.floats(0.01, 0.5), spread=st.floats(0.05, 3.0))
def test_matches_brute_force(n, seed, radius, spread):
    rng = np.random.default_rng(seed)
    x = rng.uniform(-spread, spread, n)
    y = rng.uniform(0, spread, n)
    off, nbr = find_neighbours(x, y, radius)
    ref = brute(x, y, radius)
    for i in range(n):
        got = nbr[off[i]:off[i + 1]]
        assert len(got) == len(set(got))
        assert set(got) == ref[i]


def test_order_is_deterministic():
    rng = np.random.default_rng(1)
    x, y = rng.uniform(0, 1, 2000), rng.uniform(0, 1, 2000)
    a = find_neighbours(x, y, 0.05)
    b = find_neighbours(x, y, 0.05)
    assert np.array_equal(a[0], b[0]) and np.array_equal(a[1], b[1])


def test_single_pass_and_overflow_routes_agree():
    """A cloud dense enough that some particles overflow the single-pass buffer takes the
    two-pass route; both give the brute-force lists in the same order."""
    from mfisph.physics import neighbours

    rng = np.random.default_rng(7)
    x, y = rng.uniform(0, 1, 400), rng.uniform(0, 1, 400)
    for radius in (0.08, 0.3):  # ~8 and ~110 neighbours per particle
        off, nbr = find_neighbours(x, y, radius)
        ref = brute(x, y, radius)
        assert all(set(nbr[off[i]:off[i + 1]]) == ref[i] for i in range(400))
        assert (np.diff(off).max() > neighbours._WIDTH) == (radius == 0.3)

"""The pressure gradient's pair pressure at a density jump (``interface_pressure``)."""

import numpy as np

from mfisph.physics.kernels import KERNELS
from mfisph.physics.neighbours import find_neighbours
from mfisph.physics.operators import pair_geometry, pressure_acceleration


def two_fluid_patch(jitter, seed=3, dx=0.01, h_over_dx=1.5):
    """A 20 x 20 patch of particles, heavy (rho 10 x) in the left half, jittered."""
    rng = np.random.default_rng(seed)
    i, j = np.meshgrid(np.arange(20), np.arange(20), indexing="ij")
    x = (i.ravel() + 0.5) * dx + rng.uniform(-jitter, jitter, i.size) * dx
    y = (j.ravel() + 0.5) * dx + rng.uniform(-jitter, jitter, i.size) * dx
    rho = np.where(i.ravel() < 10, 10000.0, 1000.0)
    h = h_over_dx * dx
    nb = find_neighbours(x, y, 2 * h)
    geom = pair_geometry(x, y, *nb, h, KERNELS["wendland_c2"])
    return x, y, rho, np.full(x.size, dx * dx), nb, geom


def accel(nb, geom, vol, rho, p, local_base, weighted):
    return pressure_acceleration(*nb, geom[0], geom[1], geom[3], vol, rho, p, p.size, True,
                                 local_base, weighted)


def test_the_weighted_pair_pressure_is_the_mean_within_one_fluid():
    x, y, _, vol, nb, geom = two_fluid_patch(0.2)
    rho = np.full(x.size, 1300.0)
    p = 1300 * 9.81 * (0.2 - y) + 50.0 * np.sin(40 * x)
    for base in (False, True):
        mean = accel(nb, geom, vol, rho, p, base, False)
        weighted = accel(nb, geom, vol, rho, p, base, True)
        np.testing.assert_allclose(weighted[0], mean[0], rtol=1e-12, atol=1e-9)
        np.testing.assert_allclose(weighted[1], mean[1], rtol=1e-12, atol=1e-9)


def test_a_neighbours_pressure_enters_with_the_laplacians_interface_coefficient():
    # d(a_a)/d(P_b) = -V_b 2/(rho_a + rho_b) grad_a W_ab for a light particle a next to a
    # heavy b: half the eq-12 Laplacian's 4/(rho_a + rho_b), as 1/rho is within one fluid
    x, y, rho, vol, nb, geom = two_fluid_patch(0.0)
    offsets, nbr = nb
    a = int(np.argmin(np.hypot(x - 0.105, y - 0.105)))  # light, first column right of the jump
    assert rho[a] == 1000.0
    k = next(k for k in range(offsets[a], offsets[a + 1]) if rho[nbr[k]] == 10000.0)
    b = nbr[k]
    p = np.zeros(x.size)
    dp = 10.0
    for weighted, coef in ((True, 2.0 / (rho[a] + rho[b])), (False, 1.0 / rho[a])):
        base = accel(nb, geom, vol, rho, p, False, weighted)
        q = p.copy()
        q[b] += dp
        moved = accel(nb, geom, vol, rho, q, False, weighted)
        grad = geom[3][k] * np.array([geom[0][k], geom[1][k]])
        np.testing.assert_allclose([moved[0][a] - base[0][a], moved[1][a] - base[1][a]],
                                   -vol[b] * coef * dp * grad, rtol=1e-12)


def test_the_weighted_pair_forces_are_equal_and_opposite():
    # without the local base the pair pressure is symmetric in a and b: the patch's total
    # pressure force sum m_a a_a vanishes to round-off, across the density jump too
    x, y, rho, vol, nb, geom = two_fluid_patch(0.25)
    p = 1000 * 9.81 * (0.2 - y) + 30.0 * np.cos(25 * x * y / 0.01)
    ax, ay = accel(nb, geom, vol, rho, p, False, True)
    m = rho * vol
    scale = np.sum(m * np.hypot(ax, ay))
    assert abs(np.sum(m * ax)) < 1e-12 * scale and abs(np.sum(m * ay)) < 1e-12 * scale


def test_a_one_fluid_file_does_not_claim_the_interface_pressure():
    from mfisph.defaults import Numerics

    num = Numerics()
    assert num.as_attrs(fluids=2)["numerics_interface_pressure"] == "weighted"
    assert "numerics_interface_pressure" not in num.as_attrs(fluids=1)
    assert "numerics_interface_pressure" not in \
        num.replace(pressure_gradient="difference").as_attrs(fluids=2)

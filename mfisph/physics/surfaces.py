"""Free-surface (paper 4.2) and interface (paper 4.3) identification."""

from __future__ import annotations

import numpy as np
from numba import njit, prange

from mfisph.physics.operators import moment_matrix, smallest_eigenvalue


@njit(cache=True, parallel=True)
def near_surface(offsets, nbr, surface):
    """Particles on the free surface or with a free-surface particle within the support."""
    n = offsets.shape[0] - 1
    out = np.empty(n, dtype=np.bool_)
    for a in prange(n):
        hit = surface[a]
        k = offsets[a]
        while not hit and k < offsets[a + 1]:
            hit = surface[nbr[k]]
            k += 1
        out[a] = hit
    return out


def interface_flags(mixed_density, rho0, densities, tolerance):
    """Paper 4.3: a particle whose eq-10 density lies between two fluids' is on an interface.

    ``mixed_density`` is the Shepard-normalised eq-10 sum (kg/m^3), ``rho0`` each particle's
    own rest density. The particle is flagged when the two differ by more than
    ``tolerance`` times the smallest gap between the scene's densities.
    """
    d = np.unique(np.asarray(densities, dtype=float))
    if d.size < 2:
        return np.zeros(len(rho0), dtype=bool)
    gap = float(np.diff(d).min())
    return np.abs(mixed_density - rho0) > tolerance * gap


@njit(cache=True, parallel=True)
def scan_region_surface(offsets, nbr, rx, ry, dwr, vol, nfluid, scan, lam_surface,
                        lam_interior):
    """Free-surface test of Marrone et al. (2010, Comput. Phys. Commun. 181) on the fluid.

    For each fluid particle a: the moment matrix L_a = sum_b V_b (r_b - r_a) x grad_a W_ab
    (the identity on a full support, 1/m^0) and its smallest eigenvalue lam. lam below
    ``lam_surface`` is a surface particle (a support missing on more than one side),
    above ``lam_interior`` an interior one; in between the particle is on the surface unless
    a neighbour (fluid or solid) lies in the scan region on the side where its support is
    empty: along the normal n = -L^-1 sum_b V_b grad_a W_ab / |.| (pointing out of the
    fluid) with T = r_a + ``scan`` n, a neighbour at |r_ab| >= sqrt(2) scan within
    ``scan`` of T, or one nearer than sqrt(2) scan inside the square of half-diagonal
    ``scan`` about T with diagonals along n and its tangent (the "umbrella"). ``scan`` is
    Marrone's h, a third of the kernel's support (m). Returns (surface, lam) over the first
    ``nfluid`` particles. rx, ry = r_a - r_b (m), dwr = (dW/dr)/r (1/m^4), vol (m^2).

    Fixed summation order per particle (the neighbour list's), so the flags are the same
    for any thread count.
    """
    surface = np.zeros(nfluid, dtype=np.bool_)
    lam_out = np.empty(nfluid)
    for a in prange(nfluid):
        lxx, lxy, lyy = moment_matrix(offsets, nbr, rx, ry, dwr, vol, a)
        cx = 0.0
        cy = 0.0
        for k in range(offsets[a], offsets[a + 1]):
            f = vol[nbr[k]] * dwr[k]
            cx += f * rx[k]
            cy += f * ry[k]
        lam = smallest_eigenvalue(lxx, lxy, lyy)
        lam_out[a] = lam
        if lam <= lam_surface:
            surface[a] = True
            continue
        if lam > lam_interior:
            continue
        det = lxx * lyy - lxy * lxy
        nx = -(lyy * cx - lxy * cy) / det
        ny = -(lxx * cy - lxy * cx) / det
        norm = np.sqrt(nx * nx + ny * ny)
        if norm == 0.0:
            continue
        nx /= norm
        ny /= norm
        covered = False
        for k in range(offsets[a], offsets[a + 1]):
            ex = -rx[k] - scan * nx  # r_b - T
            ey = -ry[k] - scan * ny
            if rx[k] * rx[k] + ry[k] * ry[k] >= 2.0 * scan * scan:
                covered = ex * ex + ey * ey < scan * scan
            else:
                covered = abs(nx * ex + ny * ey) + abs(nx * ey - ny * ex) < scan
            if covered:
                break
        surface[a] = not covered
    return surface, lam_out

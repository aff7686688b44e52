"""Free-surface (paper 4.2) and interface (paper 4.3) identification."""

from __future__ import annotations

import numpy as np
from numba import njit, prange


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

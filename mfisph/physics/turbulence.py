"""Sub-Particle-Scale turbulence closures (paper section 3.4, eq 14-15).

A closure is chosen once from the scene: :class:`NoClosure` computes nothing (Cs = 0 costs no
strain-rate work); :class:`SPSClosure` computes the Smagorinsky eddy viscosity and the SPS
stress, which enter the prediction step (eq 4) as an extra acceleration.
"""

from __future__ import annotations

from dataclasses import dataclass, field

import numpy as np
from numba import njit, prange

from mfisph.physics.operators import stress_divergence, velocity_gradient


@njit(cache=True, parallel=True)
def sps_stress(dudx, dudy, dvdx, dvdy, cs, c_i, dx):
    """Smagorinsky SPS stress, eq 14-15 (units m^2/s^2 for tau/rho, m^2/s for nu_t).

    nu_T = (Cs dX)^2 |S|, |S| = sqrt(2 S_ij S_ij);
    tau_ij/rho = 2 nu_T S_ij - (2/3) K delta_ij with K = C_I dX^2 |S|^2 (Yoshizawa, as in
    SPHysics; the paper leaves K open).
    """
    n = dudx.shape[0]
    nu_t = np.empty(n)
    txx = np.empty(n)
    txy = np.empty(n)
    tyy = np.empty(n)
    l2 = (cs * dx) ** 2
    for a in prange(n):
        sxx = dudx[a]
        syy = dvdy[a]
        sxy = 0.5 * (dudy[a] + dvdx[a])
        s2 = 2.0 * (sxx * sxx + syy * syy + 2.0 * sxy * sxy)
        smag = np.sqrt(s2)
        nt = l2 * smag
        k = c_i * dx * dx * s2
        nu_t[a] = nt
        txx[a] = 2.0 * nt * sxx - (2.0 / 3.0) * k
        tyy[a] = 2.0 * nt * syy - (2.0 / 3.0) * k
        txy[a] = 2.0 * nt * sxy
    return nu_t, txx, txy, tyy


@dataclass
class NoClosure:
    """No turbulence model (the paper's Cs = 0 run). Contributes nothing, costs nothing."""

    name: str = "none"
    cs: float = 0.0
    active: bool = False
    nu_t = None

    def acceleration(self, ps, nb, geom, u, v):
        return None, None, None

    def state_dict(self) -> dict:
        return {"nu_t": np.zeros(0)}

    def load_state(self, state):
        pass


@dataclass
class SPSClosure:
    """Smagorinsky SPS closure: eddy viscosity (eq 15) and stress (eq 14).

    Parameters
    ----------
    cs : float
        Smagorinsky constant (default :data:`mfisph.defaults.SMAGORINSKY_CS`).
    c_i : float
        Yoshizawa constant for the isotropic part K (:attr:`Numerics.c_i`).
    dx : float
        Filter width Delta X = the initial particle spacing, m (paper eq 15).

    ``nu_t`` holds the eddy viscosity of the latest step (m^2/s, fluid particles), which the
    viscous time-step limit and the output read.
    """

    cs: float
    c_i: float
    dx: float
    name: str = "sps"
    active: bool = True
    nu_t: np.ndarray | None = field(default=None, repr=False, compare=False)

    def acceleration(self, ps, nb, geom, u, v):
        """Return (ax, ay, nu_t) for the fluid particles at the current state, with the
        velocities ``u, v`` of every particle (the walls' from the wall-slip term)."""
        offsets, nbr = nb
        rx, ry, _, dwr = geom
        nf = ps.nfluid
        g = velocity_gradient(offsets, nbr, rx, ry, dwr, ps.vol, u, v, nf)
        nu_t, txx, txy, tyy = sps_stress(*g, self.cs, self.c_i, self.dx)
        ax, ay = stress_divergence(offsets, nbr, rx, ry, dwr, ps.vol, ps.rho, txx, txy, tyy,
                                   nf, nf)
        self.nu_t = nu_t
        return ax, ay, nu_t

    def state_dict(self) -> dict:
        return {"nu_t": self.nu_t if self.nu_t is not None else np.zeros(0)}

    def load_state(self, state):
        if state["nu_t"].size:
            self.nu_t = state["nu_t"].copy()


def make_closure(model: str, cs: float, c_i: float, dx: float):
    """The closure a scene asks for; ``cs == 0`` is the paper's way of switching it off."""
    if model == "none" or cs == 0.0:
        return NoClosure()
    if model == "sps":
        return SPSClosure(cs=cs, c_i=c_i, dx=dx)
    raise ValueError(f"unknown turbulence model {model!r} (known: sps, none)")

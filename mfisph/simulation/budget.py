"""A per-step energy budget of the fluid (``mfisph run --energy-budget FILE.csv``).

With the central position update (paper eq 9), r(t+dt) = r + dt (u + u(t+dt)) / 2, the change of
the fluid's mechanical energy E = sum m (|u|^2 / 2 - g . r) over one step is exactly the work of
the step's non-gravity accelerations on the mid-step velocity u_m = (u + u(t+dt)) / 2:

    dE = W_visc + W_p,   W_visc = sum m u_m . (u* - u - g dt),   W_p = sum m u_m . (u(t+dt) - u*)

(J/m per unit width; viscous and SPS terms in W_visc, the pressure correction in W_p). With
another position update, r(t+dt) = r + dt u_r (``position_update = projected``: u_r =
u(t+dt)), the potential energy changes by the work of gravity on u_r instead of u_m, and the
difference is the update's own term, ``w_update`` = -dt sum m g . (u_r - u_m) (0 for the central
update; for the projected one -dt/2 g . (the fluid's momentum change), which telescopes over
steps of one length to -dt/2 g . (the momentum's net change)). Shifting and the wall guard move
particles outside that account, so ``residual`` = dE - W_visc - W_p - w_update is 0 to
round-off only on steps where neither acts. If the gradient were minus the adjoint of the
source's divergence D, the pressure's work would be dt sum V P D u_m over every particle
(fluid, wall, dummy), which the budget splits as ``t_old`` = dt/2 sum V P D u (the last step's
velocity, as the new positions measure it) and ``t_new`` = dt/2 sum V P D u(t+dt) over the fluid
rows (a Dirichlet free-surface row holds P = 0 and adds nothing), and ``t_walls`` over the solid
particles (D with the walls at rest, at the predicted positions the pressure was solved on).
``w_p_other`` = W_p - t_old - t_new - t_walls is the work of whatever part of the gradient is not
that adjoint (the compact PPE's local base; the renormalised or extrapolated surface rows).

The budget holds the steps of this invocation (a resumed run's file starts at its resume step)
and is written, atomically, when the run ends or fails.
"""

from __future__ import annotations

import os
from pathlib import Path

import numpy as np

from mfisph.io.tables import write_rows
from mfisph.physics.operators import velocity_divergence

__all__ = ["EnergyBudget", "NoBudget"]


class NoBudget:
    """No budget (the default): the step's two budget calls do nothing."""

    def projected(self, model, start, nb, geom, surface):
        pass

    def moved(self, model, dt):
        pass


class EnergyBudget:
    """Records one row per step (module docstring); :meth:`write` saves them as CSV."""

    def __init__(self):
        self.rows = []
        self._t = 0.0
        self._keep = None

    @staticmethod
    def _energy(ps, gravity, x, y, u, v):
        m = ps.rho0[:ps.nfluid] * ps.vol[:ps.nfluid]
        gx, gy = gravity
        return float(np.sum(m * (0.5 * (u * u + v * v) - gx * x - gy * y)))

    @staticmethod
    def _divergence(ps, nb, geom, u, v):
        uu = np.zeros(ps.n)
        vv = np.zeros(ps.n)
        uu[:ps.nfluid] = u
        vv[:ps.nfluid] = v
        return velocity_divergence(*nb, geom[0], geom[1], geom[3], ps.vol, uu, vv)

    def projected(self, model, start, nb, geom, surface):
        """After the pressure solve, before the correction: keep u*, the start of the step and
        the geometry the pressure was solved on."""
        ps = model.particles
        nf = ps.nfluid
        self._keep = (start, ps.u[:nf].copy(), ps.v[:nf].copy(), nb, geom, surface.copy())

    def moved(self, model, dt):
        """At the end of the step: one row."""
        ps = model.particles
        nf = ps.nfluid
        (x0, y0, u0, v0), us, vs, nb, geom, surface = self._keep
        self._keep = None
        g = model.scene.gravity
        e0 = self._energy(ps, g, x0, y0, u0, v0)
        u1, v1 = ps.u[:nf], ps.v[:nf]
        e1 = self._energy(ps, g, ps.x[:nf], ps.y[:nf], u1, v1)
        m = ps.rho0[:nf] * ps.vol[:nf]
        um, vm = 0.5 * (u0 + u1), 0.5 * (v0 + v1)
        w_visc = float(np.sum(m * (um * (us - u0 - g[0] * dt) + vm * (vs - v0 - g[1] * dt))))
        w_p = float(np.sum(m * (um * (u1 - us) + vm * (v1 - vs))))
        transport = model.position.velocity  # the velocity the positions moved with
        w_update = -dt * float(np.sum(m * (g[0] * (transport(u0, u1) - um)
                                           + g[1] * (transport(v0, v1) - vm))))
        vp = 0.5 * dt * ps.vol * ps.p
        d_old = self._divergence(ps, nb, geom, u0, v0)
        d_new = self._divergence(ps, nb, geom, u1, v1)
        t_old = float(np.sum(vp[:nf] * d_old[:nf]))
        t_new = float(np.sum(vp[:nf] * d_new[:nf]))
        t_walls = float(np.sum(vp[nf:] * (d_old[nf:] + d_new[nf:])))
        self._t += dt
        self.rows.append({"step": model.steps_done, "t": self._t, "dt": dt,
                          "energy_change": e1 - e0, "w_visc": w_visc, "w_p": w_p,
                          "w_update": w_update,
                          "residual": e1 - e0 - w_visc - w_p - w_update,
                          "t_old": t_old, "t_new": t_new,
                          "t_walls": t_walls, "w_p_other": w_p - t_old - t_new - t_walls})

    def start_at(self, t: float):
        """The simulated time the first recorded step starts from (a resumed run), s."""
        self._t = float(t)

    def write(self, path):
        """Write the rows as CSV (through a temporary file, so a reader never sees half)."""
        path = Path(path)
        tmp = path.with_name(path.name + ".tmp")
        write_rows(self.rows, tmp, first="step")
        os.replace(tmp, path)

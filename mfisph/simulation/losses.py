"""Fluid particles that left the domain: removed, counted, and the run stopped past a limit."""

from __future__ import annotations

import numpy as np


class Divergence(RuntimeError):
    """The run has gone unstable; the message names the simulated time, step and cause."""


class Losses:
    """Fluid particles that left the domain (:meth:`~mfisph.case.scene.Scene.domain`).

    A particle past a wall's outer face, below the bed or above the domain top is removed
    from the flow: it stays where it left, at rest, with zero pressure, and no other particle
    comes within its kernel support there (the domain ends at the walls' outer faces, two
    or more solid rows from any fluid, and ``top_margin`` above the wall tops). Its
    potential energy is frozen at the value it had, so removing it never adds energy. The
    run stops only when a fluid has lost more than ``limit`` of its starting volume.
    """

    def __init__(self, particles, domain, limit, fluid_names, dx):
        nf = particles.nfluid
        self.domain = domain
        self.limit = limit
        self.names = list(fluid_names)
        self.fluid = particles.fluid[:nf].copy()
        self.start = np.bincount(self.fluid, minlength=len(self.names))
        self.lost = np.zeros(nf, dtype=bool)
        self.x = np.zeros(nf)
        self.y = np.zeros(nf)
        self.dx = dx

    def count(self) -> np.ndarray:
        """Lost particles per fluid."""
        return np.bincount(self.fluid[self.lost], minlength=len(self.names))

    def remove_escaped(self, ps, t, step) -> list:
        """Mark the fluid particles outside the domain as lost; one message per particle.

        Raises :class:`Divergence` when a fluid's lost volume fraction exceeds the limit.
        """
        nf = ps.nfluid
        xmin, ymin, xmax, ymax = self.domain
        x, y = ps.x[:nf], ps.y[:nf]
        out = ((x < xmin) | (x > xmax) | (y < ymin) | (y > ymax)) & ~self.lost
        if not out.any():
            return []
        idx = np.flatnonzero(out)
        self.lost[idx] = True
        self.x[idx] = x[idx]
        self.y[idx] = y[idx]
        self.hold(ps)
        counts = self.count()
        frac = counts / np.maximum(self.start, 1)
        msgs = [f"t = {t:.4f} s, step {step}: particle {i} ({self.names[self.fluid[i]]}) left "
                f"the domain at ({x[i]:.3f}, {y[i]:.3f}) m and was removed "
                f"({counts[self.fluid[i]]} lost, "
                f"{100 * frac[self.fluid[i]]:.3g} % of its volume)" for i in idx]
        worst = int(np.argmax(frac))
        if frac[worst] > self.limit:
            i = int(idx[-1])
            raise Divergence(
                f"t = {t:.4f} s, step {step}: fluid {self.names[worst]!r} has lost "
                f"{100 * frac[worst]:.3g} % of its volume ({counts[worst]} particles), over "
                f"the limit of {100 * self.limit:.3g} % (domain: lost_volume_limit); the "
                f"last, particle {i}, left at ({x[i]:.3f}, {y[i]:.3f}) m (domain x "
                f"{xmin:g}..{xmax:g}, y {ymin:g}..{ymax:g} m)")
        return msgs

    def hold(self, ps):
        """Keep every lost particle where it left, at rest, at zero pressure."""
        if not self.lost.any():
            return
        nf = ps.nfluid
        ps.x[:nf][self.lost] = self.x[self.lost]
        ps.y[:nf][self.lost] = self.y[self.lost]
        ps.u[:nf][self.lost] = 0.0
        ps.v[:nf][self.lost] = 0.0
        ps.p[:nf][self.lost] = 0.0

    def state_dict(self) -> dict:
        return {"lost": self.lost}

    def load_state(self, state, ps):
        """Resume: the lost mask from a checkpoint (their frozen positions are the current)."""
        nf = ps.nfluid
        self.lost[:] = state["lost"]
        self.x[:] = ps.x[:nf]
        self.y[:] = ps.y[:nf]

    def attrs(self) -> dict:
        vol = self.count() * self.dx * self.dx
        return {"n_lost_particles": [int(c) for c in self.count()],
                "lost_volume_m2": [float(v) for v in vol],
                "lost_volume_fraction": [float(c / max(s, 1))
                                         for c, s in zip(self.count(), self.start)]}

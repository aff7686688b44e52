"""The two-step ISPH time step (paper eq 3-9) as a short list of named operations.

    predict      u* = u + (g + visc + SPS) dt,  r* = r + u* dt          (eq 4-5, 13-15)
    densities    n* at r*, free-surface and wall densities              (eq 10, 4.2)
    pressure     solve the unified PPE at r*                            (eq 7, 12, 4.1)
    correct      u(t+dt) = u* - grad P / rho dt                         (eq 8, 11)
    move         r(t+dt) = r + (u + u(t+dt)) / 2 dt                     (eq 9)

:class:`Model` is built once from a scene; the scene decides which terms exist (turbulence,
interface detection, free-surface detection) so the step itself has no scattered switches.
"""

from __future__ import annotations

import math
import time
from dataclasses import dataclass, field

import numpy as np
from numba import njit, prange

from .defaults import Numerics
from .geometry import KIND_DUMMY, KIND_FLUID, Particles, build_particles, solid_layers
from .kernels import KERNELS, kernel_w
from .neighbours import find_neighbours
from .operators import (
    fluid_solid_density,
    number_density,
    number_density_gradient,
    pair_geometry,
    pressure_acceleration,
    shepard_fluid_density,
    shifting_displacement,
    velocity_divergence,
    viscous_acceleration,
)
from .pressure import PressureSolver, assemble
from .surfaces import interface_flags, near_surface
from .turbulence import make_closure

PHASES = ("neighbours", "prediction", "ppe_assembly", "ppe_solve", "correction")


class Divergence(RuntimeError):
    """The run has gone unstable; the message names the simulated time, step and cause."""


@dataclass
class StepInfo:
    dt: float
    ppe_iterations: int
    ppe_residual: float


@dataclass
class Diagnostics:
    """Per-particle fields of the latest step that the output may want (fluid particles)."""

    nu_t: np.ndarray | None = None
    density: np.ndarray | None = None
    surface: np.ndarray | None = None
    interface: np.ndarray | None = None
    lost: np.ndarray | None = None


@njit(cache=True, parallel=True)
def _dummy_pressure(p, kind, parent):
    """Dummies mirror their wall parent's pressure (Shao & Lo 2003)."""
    for i in prange(p.shape[0]):
        if kind[i] == KIND_DUMMY:
            p[i] = p[parent[i]]


class Losses:
    """Fluid particles that left the domain (:meth:`~mfisph.scene.Scene.domain`).

    A particle past a wall's outer face, below the bed or above the domain top is removed
    from the flow: it stays where it left, at rest, with zero pressure, and no other particle
    comes within its kernel support there (the domain ends at the walls' outer faces, two
    or more solid rows from any fluid, and ``top_margin`` above the wall tops). Its
    potential energy is frozen at the value it had, so removing it never adds energy. The
    run stops only when a fluid has lost more than ``limit`` of its starting volume.
    """

    def __init__(self, particles, domain, limit, fluid_names):
        nf = particles.nfluid
        self.domain = domain
        self.limit = limit
        self.names = list(fluid_names)
        self.fluid = particles.fluid[:nf].copy()
        self.start = np.bincount(self.fluid, minlength=len(self.names))
        self.lost = np.zeros(nf, dtype=bool)
        self.x = np.zeros(nf)
        self.y = np.zeros(nf)
        self.dx = 0.0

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

    def restore(self, lost, ps):
        """Resume: the lost mask from a checkpoint (their frozen positions are the current)."""
        nf = ps.nfluid
        self.lost[:] = lost
        self.x[:] = ps.x[:nf]
        self.y[:] = ps.y[:nf]

    def attrs(self) -> dict:
        vol = self.count() * self.dx * self.dx
        return {"n_lost_particles": [int(c) for c in self.count()],
                "lost_volume_m2": [float(v) for v in vol],
                "lost_volume_fraction": [float(c / max(s, 1))
                                         for c, s in zip(self.count(), self.start)]}


@dataclass
class Model:
    """Everything fixed for a run: particles, parameters, the chosen closure and solver."""

    scene: object
    dx: float
    numerics: Numerics
    particles: Particles
    h: float
    n0: float
    closure: object
    solver: PressureSolver
    gravity: tuple
    track_interfaces: bool
    detect_surface: bool
    row_particle: np.ndarray  # the PPE rows: every fluid and wall particle, fixed for a run
    row_of: np.ndarray  # particle -> PPE row (-1 for dummies)
    losses: Losses | None = None
    steps_done: int = 0
    timers: dict = field(default_factory=lambda: dict.fromkeys(PHASES, 0.0))

    @classmethod
    def from_scene(cls, scene) -> Model:
        num = scene.numerics
        dx = scene.dx
        ps = build_particles(scene, dx, solid_layers(num, dx))
        if num.initial_jitter > 0.0:
            rng = np.random.default_rng(20161)
            nf = ps.nfluid
            ps.x[:nf] += rng.uniform(-1, 1, nf) * num.initial_jitter * dx
            ps.y[:nf] += rng.uniform(-1, 1, nf) * num.initial_jitter * dx
        h = num.h_over_dx * dx
        code = KERNELS[num.kernel]
        # Full-support number density of the square lattice: the rest state n0 of eq 7.
        rng = int(math.ceil(2 * num.h_over_dx)) + 1
        n0 = 0.0
        for i in range(-rng, rng + 1):
            for j in range(-rng, rng + 1):
                n0 += kernel_w(math.hypot(i * dx, j * dx), h, code)
        closure = make_closure(scene.turbulence_model, scene.cs, num.c_i, dx)
        solver = PressureSolver(num.ppe_solver, num.ppe_rtol, num.ppe_maxiter,
                                num.ppe_rebuild_every)
        row_particle = np.flatnonzero(ps.kind != KIND_DUMMY).astype(np.int64)
        row_of = np.full(ps.n, -1, dtype=np.int64)
        row_of[row_particle] = np.arange(row_particle.shape[0])
        losses = Losses(ps, scene.domain(), scene.lost_volume_limit,
                        [f.name for f in scene.fluids])
        losses.dx = dx
        return cls(scene=scene, dx=dx, numerics=num, particles=ps, h=h, n0=n0,
                   closure=closure, solver=solver, gravity=tuple(scene.gravity),
                   track_interfaces=len(scene.fluids) > 1, detect_surface=scene.free_surface,
                   row_particle=row_particle, row_of=row_of, losses=losses)

    # -- the step -------------------------------------------------------------------------

    def time_step(self, t_left: float) -> tuple[float, str]:
        """dt from the advective, viscous and body-force limits; returns (dt, binding limit)."""
        ps, num, h = self.particles, self.numerics, self.h
        nf = ps.nfluid
        speed2 = ps.u[:nf] ** 2 + ps.v[:nf] ** 2
        if self._ballistic is not None and self._ballistic.any() and not self._ballistic.all():
            # a particle with no fluid neighbour flies ballistically: it cannot make the
            # pressure solve unstable, so it does not set the step for all (spray)
            speed2 = speed2[~self._ballistic]
        umax = float(np.sqrt(speed2.max())) if nf else 0.0
        nu_max = float(ps.nu[:nf].max()) if nf else 0.0
        if self._nu_t is not None and len(self._nu_t):
            nu_max += float(self._nu_t.max())
        g = math.hypot(*self.gravity)
        limits = {"dt_max": num.dt_max}
        if umax > 0:
            limits["cfl"] = num.cfl * h / umax
        if nu_max > 0:
            limits["viscous"] = num.visc_factor * h * h / nu_max
        if g > 0:
            limits["force"] = num.force_factor * math.sqrt(h / g)
        name = min(limits, key=limits.get)
        dt = limits[name]
        if t_left < dt * (1 + 1e-9):
            return t_left, "output"
        if t_left < 2 * dt:  # two even steps rather than one full and one sliver
            return 0.5 * t_left, "output"
        return dt, name

    _nu_t = None
    _ballistic = None  # fluid particles with no fluid neighbour at the last step
    _n_int = None

    @property
    def n_int(self):
        """Number density integrated by continuity (ppe_source = "continuity"), 1/m^2."""
        if self._n_int is None:
            self._n_int = np.full(self.particles.n, self.n0)
        return self._n_int

    @n_int.setter
    def n_int(self, value):
        self._n_int = value

    def step(self, dt: float) -> tuple[StepInfo, Diagnostics]:
        ps, num = self.particles, self.numerics
        nf = ps.nfluid
        code = KERNELS[num.kernel]
        radius = 2.0 * self.h
        tm = self.timers
        gx, gy = self.gravity

        # predict (eq 4-5): gravity, laminar viscosity (eq 13), SPS stress (eq 14-15) at r_t
        t0 = time.perf_counter()
        nb = find_neighbours(ps.x, ps.y, radius)
        geom = pair_geometry(ps.x, ps.y, *nb, self.h, code)
        t1 = time.perf_counter()
        tm["neighbours"] += t1 - t0
        ax, ay = viscous_acceleration(*nb, *geom[:2], geom[3], ps.vol, ps.rho, ps.nu,
                                      ps.u, ps.v, nf)
        diag = Diagnostics()
        if self.closure.active:
            tx, ty, nu_t = self.closure.acceleration(ps, nb, geom)
            ax += tx
            ay += ty
            diag.nu_t = nu_t
            self._nu_t = nu_t
        u0 = ps.u[:nf].copy()
        v0 = ps.v[:nf].copy()
        x0 = ps.x[:nf].copy()
        y0 = ps.y[:nf].copy()
        ps.u[:nf] = u0 + (ax + gx) * dt
        ps.v[:nf] = v0 + (ay + gy) * dt
        ps.x[:nf] = x0 + ps.u[:nf] * dt
        ps.y[:nf] = y0 + ps.v[:nf] * dt
        t2 = time.perf_counter()
        tm["prediction"] += t2 - t1

        # densities at r*
        nb = find_neighbours(ps.x, ps.y, radius)
        geom = pair_geometry(ps.x, ps.y, *nb, self.h, code)
        w0 = kernel_w(0.0, self.h, code)
        t3 = time.perf_counter()
        tm["neighbours"] += t3 - t2
        n_star = number_density(*nb, geom[2], w0)
        is_fluid = ps.kind == KIND_FLUID
        mixed = shepard_fluid_density(*nb, geom[2], w0, ps.rho0, is_fluid, ps.rho0.min())
        ps.rho[nf:] = mixed[nf:]  # wall density = the adjacent fluid's (Shepard average)
        if self.detect_surface:
            n_fl, n_so = fluid_solid_density(*nb, geom[2], w0, is_fluid)
            self._ballistic = n_fl[:nf] <= w0 * (1.0 + 1e-12)
            fill = n_fl / np.maximum(self.n0 - n_so, 1e-3 * self.n0)
            surface = fill < num.free_surface_threshold
            surface[ps.kind == KIND_DUMMY] = False
        else:
            surface = np.zeros(ps.n, dtype=bool)
            surface[int(np.argmax(np.where(is_fluid, ps.y, -np.inf)))] = True  # pin the level
        source = self.ppe_source(nb, geom, n_star, dt)
        indptr, indices, data, rhs = assemble(*nb, geom[3], ps.vol, ps.rho, ps.kind, ps.parent,
                                         self.row_of, surface, source,
                                         self.row_particle.shape[0], self.row_particle)
        t4 = time.perf_counter()
        tm["ppe_assembly"] += t4 - t3

        # pressure (eq 7, 12): fluid and wall unknowns, P = 0 on the free surface
        sol = self.solver.solve(indptr, indices, data, rhs, self.steps_done)
        ps.p[:] = 0.0
        ps.p[self.row_particle] = sol.p
        ps.p[surface] = 0.0
        if num.pressure_floor == "everywhere":
            np.maximum(ps.p, 0.0, out=ps.p)
        elif num.pressure_floor == "near_surface":
            near = near_surface(*nb, surface)
            ps.p[near & (ps.p < 0.0)] = 0.0
        _dummy_pressure(ps.p, ps.kind, ps.parent)
        t5 = time.perf_counter()
        tm["ppe_solve"] += t5 - t4

        # correct (eq 8, 11) at r*, then move with the central scheme (eq 9)
        pax, pay = pressure_acceleration(
            *nb, *geom[:2], geom[3], ps.vol, ps.rho, ps.p, nf,
            num.pressure_gradient in ("volume_symmetric", "local_symmetric"),
            num.pressure_gradient == "local_symmetric")
        ps.u[:nf] += pax * dt
        ps.v[:nf] += pay * dt
        if num.position_update == "central":
            ps.x[:nf] = x0 + 0.5 * (u0 + ps.u[:nf]) * dt
            ps.y[:nf] = y0 + 0.5 * (v0 + ps.v[:nf]) * dt
        else:  # the positions the PPE was solved for: r* + dt^2 a_p = r + u(t+dt) dt
            ps.x[:nf] = x0 + ps.u[:nf] * dt
            ps.y[:nf] = y0 + ps.v[:nf] * dt
        if num.ppe_source == "continuity":
            # integrate the density the PPE works on by continuity with the corrected velocity
            vel_u, vel_v = ps.u.copy(), ps.v.copy()
            vel_u[nf:] = 0.0
            vel_v[nf:] = 0.0
            div = velocity_divergence(*nb, *geom[:2], geom[3], ps.vol, vel_u, vel_v)
            n_new = self.n_int * (1.0 - dt * div)
            beta = num.density_reinit
            if beta > 0.0:
                # pull the integrated density towards the summed one where the support is
                # full (no free-surface particle among the neighbours), so that integration
                # errors cannot build up a spurious pressure over a long run
                full = ~near_surface(*nb, surface)
                n_new[full] += beta * (n_star[full] - n_new[full])
            self.n_int = n_new
            self.n_int[surface] = self.n0
            self.n_int[ps.kind == KIND_DUMMY] = self.n0
        if num.shifting > 0.0:
            self.shift(nb, geom, surface, dt)
        if num.wall_guard:
            self.guard_walls(x0, y0)
        self.losses.hold(ps)
        diag.lost = self.losses.lost
        diag.density = ps.rho0[:nf] * n_star[:nf] / self.n0
        if self.track_interfaces:
            diag.interface = interface_flags(mixed[:nf], ps.rho0[:nf],
                                             [f.density for f in self.scene.fluids],
                                             num.interface_tolerance)
        diag.surface = surface[:nf]
        tm["correction"] += time.perf_counter() - t5
        self.steps_done += 1
        return StepInfo(dt, sol.iterations, sol.residual), diag

    wall_corrections = 0

    def guard_walls(self, x0, y0):
        """Put back any fluid particle whose step ended inside a wall.

        A safety net, not part of the paper's scheme: the wall pressure should keep fluid
        out, and does almost always; when a particle does enter a solid lattice cell
        (:class:`~mfisph.geometry.SolidCells`: the wall as its particles make it, so a
        slope is its staircase, whose faces lie dx/2 from the fluid rows), it returns to its
        start-of-step position with zero velocity (an inelastic collision, as MPS codes do)
        and the event is counted in the output attribute ``n_wall_corrections``. (Guarding
        the exact polygon instead fired from the first step on the ramp, where the 45 degree
        face runs through the first fluid row.)
        """
        ps = self.particles
        nf = ps.nfluid
        if self._solid is None:
            from .geometry import solid_cells

            self._solid = solid_cells(self.scene, self.dx)
        inside = self._solid.contains(ps.x[:nf], ps.y[:nf])
        if inside.any():
            ps.x[:nf][inside] = x0[inside]
            ps.y[:nf][inside] = y0[inside]
            ps.u[:nf][inside] = 0.0
            ps.v[:nf][inside] = 0.0
            if self._n_int is not None:
                # its integrated density recorded the crash into the wall; forget it, or the
                # next solve pushes it back with a pressure spike
                self._n_int[:nf][inside] = self.n0
            self.wall_corrections += int(inside.sum())

    _solid = None

    def shift(self, nb, geom, surface, dt):
        """Particle shifting (off in the paper; ``numerics.shifting`` = A > 0 switches it on).

        Uses the neighbour list of r*; the displacements are a small fraction of dx, so the
        list is still a good approximation at r(t+dt).
        """
        ps = self.particles
        nf = ps.nfluid
        umax = float(np.sqrt(ps.u[:nf] ** 2 + ps.v[:nf] ** 2).max()) if nf else 0.0
        coef = self.numerics.shifting * self.h * umax * dt
        sx, sy = shifting_displacement(*nb, *geom[:2], geom[3], ps.vol, nf, surface,
                                       near_surface(*nb, surface), coef)
        if self._n_int is not None:
            # the integrated density moves with the particle: n(r + dr) = n + dr . grad n,
            # with grad n_a = sum_b grad_a W_ab (shifting relocates particles; without this
            # their density reads as compressed or expanded and the PPE inflates the fluid)
            gnx, gny = number_density_gradient(*nb, geom[0], geom[1], geom[3], nf)
            self._n_int[:nf] += sx * gnx + sy * gny
        ps.x[:nf] += sx
        ps.y[:nf] += sy

    def ppe_source(self, nb, geom, n_star, dt):
        """Right-hand side of eq 7, 1/s^2, for every particle.

        ``density``: the paper's (n0 - n*)/(n0 dt^2) with n* the summed number density at
        the predicted positions (only its compressive part with ``compression_only``).
        ``continuity`` (default): the same density-invariant term, but with the number
        density integrated by continuity (``n_int``) instead of summed, plus the divergence
        of the predicted velocity: gamma (n0 - n_int)/(n0 dt^2) + (n_int/n0) div u*/dt. The
        summed n* of a disordered or truncated support (n = 0.995 n0 on the second row
        below the surface) reads as a density error no displacement can remove; n_int only
        changes when the flow compresses.
        """
        ps, num = self.particles, self.numerics
        if num.ppe_source == "continuity":
            vel_u, vel_v = ps.u.copy(), ps.v.copy()
            vel_u[ps.nfluid:] = 0.0
            vel_v[ps.nfluid:] = 0.0
            div = velocity_divergence(*nb, *geom[:2], geom[3], ps.vol, vel_u, vel_v)
            n_int = self.n_int
            return (num.density_relaxation * (self.n0 - n_int) / (self.n0 * dt * dt)
                    + n_int * div / (self.n0 * dt))
        dens = (self.n0 - n_star) / (self.n0 * dt * dt)
        if num.compression_only:
            dens = np.minimum(dens, 0.0)
        return num.density_relaxation * dens

    def check(self, t: float, step: int) -> list:
        """Stop with :class:`Divergence` on NaN or runaway particles, or once a fluid has
        lost more than the scene's limit; remove particles that left the domain
        (:class:`Losses`) and return one message for each."""
        ps = self.particles
        nf = ps.nfluid
        for name, arr in (("x", ps.x), ("y", ps.y), ("u", ps.u), ("v", ps.v), ("p", ps.p)):
            if not np.all(np.isfinite(arr[:nf])):
                raise Divergence(f"t = {t:.4f} s, step {step}: non-finite {name}")
        msgs = self.losses.remove_escaped(ps, t, step)
        speed = float(np.sqrt(ps.u[:nf] ** 2 + ps.v[:nf] ** 2).max()) if nf else 0.0
        if speed > self.numerics.max_speed:
            raise Divergence(f"t = {t:.4f} s, step {step}: speed {speed:.3g} m/s exceeds "
                             f"max_speed = {self.numerics.max_speed} m/s")
        return msgs

    @property
    def bounds(self):
        return self.scene.tank_bounds()

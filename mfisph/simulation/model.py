"""The two-step ISPH time step (paper eq 3-9) as a short list of named operations.

    predict      u* = u + (g + visc + SPS) dt,  r* = r + u* dt          (eq 4-5, 13-15)
    locate       neighbour list and pair geometry at r*
    densities    n* at r*, wall densities, free surface                 (eq 10, 4.2)
    pressure     solve the unified PPE at r* (compact, or the exact projection)  (eq 7, 12, 4.1)
    correct      u(t+dt) = u* - grad P / rho dt                         (eq 8, 11)
    move         r(t+dt) from the position update (eq 9), the source's density advanced,
                 shifting, the wall guard, lost particles held
    (budget      what the step did to the energy: a no-op unless asked for,
                 :mod:`mfisph.simulation.budget`)

:class:`Model` is built once from a scene: every option that changes what the step computes
is resolved there into a term object of :mod:`mfisph.physics.terms` (or a no-op variant), so
the step itself has no switches. Each term owns its state; :meth:`Model.state_dict` and
:meth:`Model.load_state` gather it for checkpoints.
"""

from __future__ import annotations

import math
import time
from dataclasses import dataclass, field

import numpy as np

from mfisph.case.particles import (
    KIND_DUMMY,
    KIND_FLUID,
    Particles,
    build_particles,
    solid_cells,
    solid_layers,
)
from mfisph.defaults import Numerics
from mfisph.physics.kernels import KERNELS, kernel_dw, kernel_w
from mfisph.physics.neighbours import find_neighbours
from mfisph.physics.operators import (
    number_density,
    pair_geometry,
    shepard_fluid_density,
    viscous_acceleration,
)
from mfisph.physics.terms import (
    FLOORS,
    CellRows,
    CentralUpdate,
    CompactProjection,
    DirichletSurface,
    ExactProjection,
    ExtrapolatedSurface,
    FickianShifting,
    FreeSurface,
    InterfaceFlags,
    NoInterfaces,
    NoShifting,
    NoWallGuard,
    ParticleRows,
    PinnedLevel,
    PressureEquation,
    PressureGradient,
    ProjectedUpdate,
    ScanRegionSurface,
    WallGuard,
    WallsAtRest,
    body_force_step,
    density_timescale,
    make_source,
    make_walls,
)
from mfisph.physics.turbulence import make_closure
from mfisph.ppe.pressure import PressureSolver
from mfisph.simulation.budget import NoBudget
from mfisph.simulation.losses import Divergence, Losses

__all__ = ["PHASES", "Diagnostics", "Divergence", "Model", "StepInfo"]

PHASES = ("neighbours", "prediction", "ppe_assembly", "ppe_solve", "correction")


@dataclass
class StepInfo:
    dt: float
    ppe_iterations: int
    ppe_residual: float


@dataclass
class Diagnostics:
    """Per-particle fields of the latest step that the output may want (fluid particles), and
    the safety nets' running counts."""

    nu_t: np.ndarray | None = None
    density: np.ndarray | None = None
    surface: np.ndarray | None = None
    interface: np.ndarray | None = None
    lost: np.ndarray | None = None
    wall_corrections: int = 0
    deep_clamp_steps: int = 0
    deep_negative_steps: int = 0


def _lattice_sum(h_over_dx: float, dx: float, term) -> float:
    """sum of ``term(i, j, r, h)`` over the square lattice nodes (i dx, j dx) within the
    support of a particle at the origin (r = their distance, m; the node itself included)."""
    h = h_over_dx * dx
    reach = int(math.ceil(2 * h_over_dx)) + 1
    return sum(term(i, j, math.hypot(i * dx, j * dx), h)
               for i in range(-reach, reach + 1) for j in range(-reach, reach + 1))


def rest_number_density(h_over_dx: float, dx: float, code: int) -> float:
    """Full-support number density of the square lattice, 1/m^2: the rest state n0 of eq 7."""
    return _lattice_sum(h_over_dx, dx, lambda i, j, r, h: kernel_w(r, h, code))


def lattice_moment(h_over_dx: float, dx: float, code: int) -> float:
    """-sum_b V_b (y_b - y_a)^2 F_ab over the full square lattice, F = (dW/dr)/r: the
    gradient sum's response to a unit linear field (1 for an exact kernel gradient; 0.997 for
    the Wendland kernel at h = 1.5 dx)."""
    return _lattice_sum(h_over_dx, dx, lambda i, j, r, h: 0.0 if r == 0.0 else
                        -dx * dx * (j * dx) ** 2 * kernel_dw(r, h, code) / r)


def lattice_coefficient_sum(h_over_dx: float, dx: float, code: int) -> float:
    """-sum_b V_b F_ab over the full square lattice, 1/m^2: times 2/rho, the eq-12 row's
    diagonal on a full support of one fluid."""
    return _lattice_sum(h_over_dx, dx, lambda i, j, r, h: 0.0 if r == 0.0 else
                        -dx * dx * kernel_dw(r, h, code) / r)


class EvenLanding:
    """``step_landing = even``: the steps up to the next time a step must end on (an output,
    a snapshot, the end) all have the same length, the interval divided into as many steps
    as the limit allows, dt = t_left / ceil(t_left / dt_limit). Every step then takes the
    same dt up to the limit's own change, so an output frame holds the state of an ordinary
    step; shortening the last one or two steps (:class:`LastLanding`) doubles the density
    term's share of the pressure in them (its 1/(dt max(dt, tau)), see ``density_timescale``)
    and the frames written there record that step's pressure."""

    rule = "each output interval divided into even steps"

    @staticmethod
    def step(dt: float, limit: str, t_left: float) -> tuple[float, str]:
        """The step (s) and the name of the limit that set it, ``t_left`` (s) to the landing."""
        if t_left < dt * (1 + 1e-9):
            return t_left, "output"
        return t_left / math.ceil(t_left / dt * (1 - 1e-9)), limit


class LastLanding:
    """``step_landing = last``: full steps, then the last one shortened to land (two even
    steps where one full step and a sliver would remain)."""

    rule = "full steps, the last one or two shortened to land on output times"

    @staticmethod
    def step(dt: float, limit: str, t_left: float) -> tuple[float, str]:
        if t_left < dt * (1 + 1e-9):
            return t_left, "output"
        if t_left < 2 * dt:  # two even steps rather than one full and one sliver
            return 0.5 * t_left, "output"
        return dt, limit


LANDINGS = {"even": EvenLanding, "last": LastLanding}


@dataclass
class Model:
    """Everything fixed for a run: particles, parameters and the terms of the step."""

    scene: object
    dx: float
    numerics: Numerics
    particles: Particles
    h: float
    n0: float
    closure: object  # SPS turbulence (eq 14-15) or none
    surface: object  # FreeSurface | PinnedLevel
    source: object  # ContinuitySource | DensitySource
    projection: object  # CompactProjection (PPE, floor, gradient) | ExactProjection
    position: object  # CentralUpdate | ProjectedUpdate
    shifting: object  # FickianShifting | NoShifting
    guard: object  # WallGuard | NoWallGuard
    interfaces: object  # InterfaceFlags | NoInterfaces
    losses: Losses
    walls: object = field(default_factory=WallsAtRest)  # WallsAtRest | FreeSlipWalls | NoSlipWalls
    steps_done: int = 0
    timers: dict = field(default_factory=lambda: dict.fromkeys(PHASES, 0.0))
    budget: object = field(default_factory=NoBudget)  # NoBudget | EnergyBudget
    landing: object = field(default_factory=EvenLanding)  # EvenLanding | LastLanding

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
        n0 = rest_number_density(num.h_over_dx, dx, code)
        densities = [f.density for f in scene.fluids]
        surface_rows = (ExtrapolatedSurface(ps, 0.5 * dx, lattice_moment(num.h_over_dx, dx, code),
                                            lattice_coefficient_sum(num.h_over_dx, dx, code))
                        if scene.free_surface and num.free_surface_pressure == "extrapolated"
                        else DirichletSurface(ps))
        surface_args = (num.free_surface_threshold, n0, num.wall_surface == "dry", dx,
                        scene.gravity)
        if not scene.free_surface:
            surface = PinnedLevel()
        elif num.free_surface_detection == "scan":
            surface = ScanRegionSurface(*surface_args, scan=2.0 * h / 3.0)
        else:
            surface = FreeSurface(*surface_args)
        return cls(
            scene=scene, dx=dx, numerics=num, particles=ps, h=h, n0=n0,
            closure=make_closure(scene.turbulence_model, scene.cs, num.c_i, dx),
            surface=surface,
            source=make_source(num, n0, ps, density_timescale(num, h, scene.gravity)),
            projection=(ExactProjection(ps, scene.gravity) if num.projection == "exact"
                        else CompactProjection(
                            PressureEquation(ps, PressureSolver.from_numerics(num),
                                             surface_rows,
                                CellRows(2.0 * h) if (num.ppe_row_order == "cells"
                                                      and num.ppe_solver == "amg")
                                else ParticleRows(),
                                num.ppe_system == "symmetric"),
                            FLOORS[num.pressure_floor](ps.kind != KIND_DUMMY),
                            PressureGradient(num.pressure_gradient,
                                             renormalise_surface=(
                                                 scene.free_surface
                                                 and num.surface_gradient == "renormalised"
                                                 and num.free_surface_pressure == "dirichlet"),
                                             surface_rows=surface_rows,
                                             weighted=num.interface_pressure == "weighted"),
                            surface.gauge)),
            position=CentralUpdate() if num.position_update == "central" else ProjectedUpdate(),
            shifting=FickianShifting(num.shifting, h) if num.shifting > 0.0 else NoShifting(),
            guard=WallGuard(solid_cells(scene, dx)) if num.wall_guard else NoWallGuard(),
            interfaces=(InterfaceFlags(densities, num.interface_tolerance)
                        if len(scene.fluids) > 1 else NoInterfaces()),
            losses=Losses(ps, scene.domain(), scene.lost_volume_limit,
                          [f.name for f in scene.fluids], dx),
            walls=make_walls(num.wall_slip, scene, dx, ps),
            landing=LANDINGS[num.step_landing]())

    @property
    def solver(self):
        """The PPE's solver (its ``total_iterations``, ``rebuilds``)."""
        return self.projection.solver

    @property
    def ppe(self) -> PressureEquation:
        """The compact PPE (``projection = compact`` only)."""
        return self.projection.ppe

    @property
    def floor(self):
        return self.projection.floor

    @property
    def wall_corrections(self) -> int:
        """Fluid particles the wall guard has put back so far."""
        return self.guard.corrections

    # -- the step -------------------------------------------------------------------------

    def step(self, dt: float) -> tuple[StepInfo, Diagnostics]:
        """Advance the particles by dt (s); returns the solve's figures and the diagnostics."""
        diag = Diagnostics()
        start = self.predict(dt, diag)
        nb, geom = self.locate("neighbours")
        n_star, mixed, surface = self.densities(nb, geom)
        sol = self.solve_pressure(nb, geom, n_star, surface, dt)
        self.budget.projected(self, start, nb, geom, surface)
        self.correct(nb, geom, surface, dt)
        self.move(nb, geom, start, n_star, surface, dt)
        self.budget.moved(self, dt)
        self.diagnose(diag, n_star, mixed, surface)
        self.steps_done += 1
        return StepInfo(dt, sol.iterations, sol.residual), diag

    def locate(self, phase):
        """Neighbour list and pair geometry at the current positions."""
        t0 = time.perf_counter()
        ps, code = self.particles, KERNELS[self.numerics.kernel]
        nb = find_neighbours(ps.x, ps.y, 2.0 * self.h)
        geom = pair_geometry(ps.x, ps.y, *nb, self.h, code)
        self.timers[phase] += time.perf_counter() - t0
        return nb, geom

    def predict(self, dt, diag):
        """u* = u + (g + laminar viscosity (eq 13) + SPS stress (eq 14-15)) dt at r_t, and
        r* = r + u* dt (eq 4-5). Returns the start-of-step (x, y, u, v) of the fluid."""
        ps = self.particles
        nf = ps.nfluid
        gx, gy = self.scene.gravity
        nb, geom = self.locate("neighbours")
        t0 = time.perf_counter()
        if self.source.wants_start_density:  # density_reinit_target = moved
            w0 = kernel_w(0.0, self.h, KERNELS[self.numerics.kernel])
            self.source.start_of_step(number_density(*nb, geom[2], w0))
        uw, vw = self.walls.velocities(ps, nb, geom)
        ax, ay = viscous_acceleration(*nb, *geom[:2], geom[3], ps.vol, ps.rho, ps.nu,
                                      uw, vw, nf)
        tx, ty, diag.nu_t = self.closure.acceleration(ps, nb, geom, uw, vw)
        if tx is not None:
            ax += tx
            ay += ty
        start = (ps.x[:nf].copy(), ps.y[:nf].copy(), ps.u[:nf].copy(), ps.v[:nf].copy())
        x0, y0, u0, v0 = start
        ps.u[:nf] = u0 + (ax + gx) * dt
        ps.v[:nf] = v0 + (ay + gy) * dt
        ps.x[:nf] = x0 + ps.u[:nf] * dt
        ps.y[:nf] = y0 + ps.v[:nf] * dt
        self.timers["prediction"] += time.perf_counter() - t0
        return start

    def densities(self, nb, geom):
        """n* (eq 7), the Shepard mixed density (eq 10; the walls take the adjacent fluid's)
        and the free surface (4.2) at r*."""
        ps = self.particles
        t0 = time.perf_counter()
        w0 = kernel_w(0.0, self.h, KERNELS[self.numerics.kernel])
        n_star = number_density(*nb, geom[2], w0)
        is_fluid = ps.kind == KIND_FLUID
        mixed = shepard_fluid_density(*nb, geom[2], w0, ps.rho0, is_fluid, ps.rho0.min())
        ps.rho[ps.nfluid:] = mixed[ps.nfluid:]
        surface = self.surface.detect(ps, nb, geom, w0, is_fluid)
        self.timers["ppe_assembly"] += time.perf_counter() - t0
        return n_star, mixed, surface

    def solve_pressure(self, nb, geom, n_star, surface, dt):
        """The unified PPE (eq 7, 12) on fluid and wall particles, the free surface as
        ``free_surface_pressure`` says (P = 0 by default)."""
        ps = self.particles
        t0 = time.perf_counter()
        source = self.surface.compatible(self.source.rhs(ps, nb, geom, n_star, dt), ps)
        self.timers["ppe_assembly"] += time.perf_counter() - t0
        return self.projection.pressure(ps, nb, geom, surface, source, self.steps_done,
                                        self.timers)

    def correct(self, nb, geom, surface, dt):
        """u(t+dt) = u* - (grad P / rho) dt at r* (eq 8, 11)."""
        ps = self.particles
        t0 = time.perf_counter()
        pax, pay = self.projection.acceleration(ps, nb, geom, surface)
        ps.u[:ps.nfluid] += pax * dt
        ps.v[:ps.nfluid] += pay * dt
        self.timers["correction"] += time.perf_counter() - t0

    def move(self, nb, geom, start, n_star, surface, dt):
        """Positions at t + dt, the source's density advanced, shifting, the wall guard."""
        ps = self.particles
        t0 = time.perf_counter()
        self.position.move(ps, start, dt)
        self.source.advance(ps, nb, geom, n_star, surface, dt)
        self.shifting.apply(ps, nb, geom, surface, dt, self.source)
        self.guard.apply(ps, start)
        self.losses.hold(ps)
        self.timers["correction"] += time.perf_counter() - t0

    def diagnose(self, diag, n_star, mixed, surface):
        ps = self.particles
        nf = ps.nfluid
        diag.lost = self.losses.lost
        diag.density = ps.rho0[:nf] * n_star[:nf] / self.n0
        diag.interface = self.interfaces.flags(mixed[:nf], ps.rho0[:nf])
        diag.surface = surface[:nf]
        diag.wall_corrections = self.guard.corrections
        diag.deep_clamp_steps = self.floor.deep_clamp_steps
        diag.deep_negative_steps = self.floor.deep_negative_steps

    # -- time step, checks, checkpoints ---------------------------------------------------

    def time_step(self, t_left: float) -> tuple[float, str]:
        """dt from the advective, viscous and body-force limits; returns (dt, binding limit)."""
        ps, num, h = self.particles, self.numerics, self.h
        nf = ps.nfluid
        speed2 = ps.u[:nf] ** 2 + ps.v[:nf] ** 2
        ballistic = self.surface.ballistic
        if ballistic is not None and ballistic.any() and not ballistic.all():
            # a particle with no fluid neighbour flies ballistically: it cannot make the
            # pressure solve unstable, so it does not set the step for all (spray)
            speed2 = speed2[~ballistic]
        umax = float(np.sqrt(speed2.max())) if nf else 0.0
        nu_max = float(ps.nu[:nf].max()) if nf else 0.0
        nu_t = self.closure.nu_t
        if nu_t is not None and len(nu_t):
            nu_max += float(nu_t.max())
        limits = {"dt_max": num.dt_max}
        if umax > 0:
            limits["cfl"] = num.cfl * h / umax
        if nu_max > 0:
            limits["viscous"] = num.visc_factor * h * h / nu_max
        force = body_force_step(num, h, self.scene.gravity)
        if force is not None:
            limits["force"] = force
        name = min(limits, key=limits.get)
        return self.landing.step(limits[name], name, t_left)

    def check(self, t: float, step: int) -> list:
        """Stop with :class:`Divergence` on NaN or runaway particles, or once a fluid has
        lost more than the scene's limit; remove particles that left the domain
        (:class:`~mfisph.simulation.losses.Losses`) and return one message for each."""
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

    def state_dict(self) -> dict:
        """Everything beyond the particle fields that a resumed run needs to repeat the
        uninterrupted one bitwise (arrays and ints; names as stored in checkpoints)."""
        state = {}
        for term in (self.closure, self.surface, self.source, self.projection, self.losses):
            state.update(term.state_dict())
        state["wall_corrections"] = self.guard.corrections
        state["steps_done"] = self.steps_done
        return state

    def load_state(self, state):
        """Restore :meth:`state_dict` (after the particle fields have been restored)."""
        for term in (self.closure, self.surface, self.source, self.projection):
            term.load_state(state)
        self.losses.load_state(state, self.particles)
        self.guard.corrections = int(state["wall_corrections"])
        self.steps_done = int(state["steps_done"])

    @property
    def bounds(self):
        return self.scene.tank_bounds()

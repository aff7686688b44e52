"""The terms of the ISPH step, each an object chosen once from the scene and its numerics.

Every option of :class:`~mfisph.defaults.Numerics` that changes what the step computes is
resolved here into one object (with a no-op variant where the option can be off), so
:meth:`mfisph.simulation.model.Model.step` is a fixed list of calls with no switches. A term that
carries state from step to step owns it and exposes it through ``state_dict()`` /
``load_state()`` for checkpoints.

    FreeSurface / PinnedLevel           which particles hold P = 0 (paper 4.2)
    ContinuitySource / DensitySource    the right-hand side of the PPE (eq 7)
    CompactProjection / ExactProjection the pressure step: P from the PPE and -grad P / rho
      PressureEquation                  assemble and solve the compact PPE (eq 7, 12, 4.1)
      ParticleRows / CellRows           the order of its rows
      ClampEverywhere / ClampNearSurface / NoClamp   its pressure floor
      PressureGradient                  -grad P / rho of the correction (eq 8, 11)
      (ExactProjection: :mod:`mfisph.ppe.projection`, ``projection = exact``)
    CentralUpdate / ProjectedUpdate     the position update (eq 9)
    FickianShifting / NoShifting        particle shifting (Lind et al. 2012)
    WallGuard / NoWallGuard             the safety net against wall penetration
    InterfaceFlags / NoInterfaces       interface identification (paper 4.3)
"""

from __future__ import annotations

import math
import time

import numpy as np
from numba import njit, prange

from mfisph.case.particles import KIND_DUMMY, KIND_FLUID, KIND_WALL, solid_normals
from mfisph.physics.operators import (
    corrected_velocity_divergence,
    extrapolated_surface_acceleration,
    fluid_solid_density,
    highest_fluid_neighbour,
    number_density_gradient,
    pressure_acceleration,
    renormalised_pressure_acceleration,
    shifting_displacement,
    solid_velocity,
    surface_extrapolation,
    velocity_divergence,
)
from mfisph.physics.surfaces import interface_flags, near_surface, scan_region_surface
from mfisph.ppe.pressure import PressureSolver, assemble, wall_members
from mfisph.ppe.projection import ExactSolver

# -- free surface (paper 4.2) -------------------------------------------------------------


class FreeSurface:
    """A particle is on the free surface when the fluid fills less than ``threshold`` of the
    non-solid part of its support (:func:`~mfisph.physics.operators.fluid_solid_density`).
    Wall particles take the same test, or with ``dry_walls`` hold P = 0 only when their
    highest fluid neighbour is more than dx/2 below them (``wall_surface = dry``; heights
    along ``gravity``).

    Also records which fluid particles have no fluid neighbour at all (``ballistic``: spray,
    which the time step ignores).
    """

    def __init__(self, threshold: float, n0: float, dry_walls: bool, dx: float, gravity):
        self.threshold = threshold
        self.n0 = n0
        self.dry_walls = dry_walls
        self.dx = dx
        g = np.asarray(gravity, dtype=float)
        self.up = -g / max(float(np.hypot(*g)), 1e-300)
        self.ballistic = None

    def detect(self, ps, nb, geom, w0, is_fluid):
        n_fl, n_so = fluid_solid_density(*nb, geom[2], w0, is_fluid)
        self.ballistic = n_fl[:ps.nfluid] <= w0 * (1.0 + 1e-12)
        fill = n_fl / np.maximum(self.n0 - n_so, 1e-3 * self.n0)
        surface = fill < self.threshold
        self._fluid_test(ps, nb, geom, surface)
        if self.dry_walls:
            height = self.up[0] * ps.x + self.up[1] * ps.y
            # the solid particles' test only: the fluid ones come first
            top = highest_fluid_neighbour(*nb, height, is_fluid, ps.nfluid)
            surface = np.where(is_fluid, surface, top < height - 0.5 * self.dx)
        surface[ps.kind == KIND_DUMMY] = False
        return surface

    @staticmethod
    def _fluid_test(ps, nb, geom, surface):
        """The fluid's flags: the fill test as computed (``free_surface_detection = fill``)."""

    @staticmethod
    def compatible(source, ps):
        """The free surface absorbs any net compression: the source as it is."""
        return source

    @staticmethod
    def gauge(p, ps):
        """P = 0 on the free surface is the gauge: nothing to do."""

    def state_dict(self) -> dict:
        return {"ballistic": self.ballistic if self.ballistic is not None
                else np.zeros(0, dtype=bool)}

    def load_state(self, state):
        if state["ballistic"].size:
            self.ballistic = state["ballistic"].copy()


class ScanRegionSurface(FreeSurface):
    """The fluid's free surface by Marrone et al. (2010)
    (:func:`~mfisph.physics.surfaces.scan_region_surface`,
    ``free_surface_detection = scan``): a particle whose support is cut on one side is on the
    surface only if no neighbour covers that side, so a top-row particle pushed into the row
    below (fill above the threshold) stays flagged, and a gap in a disordered bulk does not
    read as surface. The wall particles take :class:`FreeSurface`'s test."""

    LAMBDA_SURFACE = 0.2
    LAMBDA_INTERIOR = 0.75

    def __init__(self, threshold: float, n0: float, dry_walls: bool, dx: float, gravity,
                 scan: float):
        super().__init__(threshold, n0, dry_walls, dx, gravity)
        self.scan = scan

    def _fluid_test(self, ps, nb, geom, surface):
        rx, ry, _, dwr = geom
        flags, _ = scan_region_surface(*nb, rx, ry, dwr, ps.vol, ps.nfluid, self.scan,
                                       self.LAMBDA_SURFACE, self.LAMBDA_INTERIOR)
        surface[:ps.nfluid] = flags


class PinnedLevel:
    """No free surface (a closed box): the topmost fluid particle alone holds P = 0, which
    pins the pressure level of an otherwise pure-Neumann problem."""

    ballistic = None

    def detect(self, ps, nb, geom, w0, is_fluid):
        surface = np.zeros(ps.n, dtype=bool)
        surface[int(np.argmax(np.where(is_fluid, ps.y, -np.inf)))] = True
        return surface

    @staticmethod
    def compatible(source, ps):
        """The source less its volume-weighted mean over the PPE's unknowns (fluid and wall
        particles), 1/s^2. With no free surface the PPE is a pure-Neumann problem, solvable
        only when the volume integral of its source vanishes (the eq-12 Laplacian times the
        particle volume is symmetric, so its left null vector is the volumes). The pinned
        particle fixes the level only; without this, it would absorb the net compression a
        closed box cannot satisfy -- the continuity source's density noise -- as a point
        sink, and the pressure level and the flow towards the pin grow every step (the
        Rayleigh-Taylor box diverged at t = 0.93 s that way)."""
        rows = ps.kind != KIND_DUMMY
        w = ps.vol[rows]
        out = source.copy()
        out[rows] -= float(np.sum(w * source[rows])) / float(np.sum(w))
        return out

    @staticmethod
    def gauge(p, ps):
        """Shift the solved pressure so that its minimum over the fluid and wall particles is
        0 (Pa): in a closed box only pressure differences act, and the pinned particle's
        P = 0 is an arbitrary level that the particle noise can put above its neighbours'
        pressure; a pressure floor would then clamp a whole region of a valid solution."""
        rows = ps.kind != KIND_DUMMY
        p[rows] -= float(p[rows].min())

    def state_dict(self) -> dict:
        return {"ballistic": np.zeros(0, dtype=bool)}

    def load_state(self, state):
        pass


# -- the walls' velocity in the viscous and SPS terms ----------------------------------------


class WallsAtRest:
    """Wall and dummy particles carry u = 0 in the viscous (eq 13) and SPS (eq 14-15) sums
    (``wall_slip = at_rest``): the fluid next to a wall sees half the shear of a no-slip
    wall and the SPS strain rate reads the wall's zero velocity."""

    def velocities(self, ps, nb, geom):
        return ps.u, ps.v


class _ExtrapolatedWalls:
    """Solid particles carry a velocity extrapolated from their fluid neighbours
    (:func:`~mfisph.physics.operators.solid_velocity`); ``normals`` are the walls' unit
    normals (:func:`~mfisph.case.particles.solid_normals`), read where the normal component
    is mirrored."""

    mirror_normal = False
    sign = 1.0

    def __init__(self, normals):
        self.nx, self.ny = normals

    def velocities(self, ps, nb, geom):
        nf = ps.nfluid
        us, vs = solid_velocity(*nb, geom[2], ps.u, ps.v, nf, self.nx, self.ny,
                                self.mirror_normal, self.sign)
        u, v = ps.u.copy(), ps.v.copy()
        u[nf:] = us
        v[nf:] = vs
        return u, v


class FreeSlipWalls(_ExtrapolatedWalls):
    """``wall_slip = free``: the walls carry the fluid's tangential velocity and the mirror
    image of its normal one, so they exert no shear and add no strain to the SPS closure,
    while the viscous term still resists motion into the wall."""

    mirror_normal = True


class NoSlipWalls(_ExtrapolatedWalls):
    """``wall_slip = no_slip``: the walls carry minus the fluid's velocity, which puts u = 0
    on the wall face (Adami et al. 2012)."""

    sign = -1.0


def make_walls(wall_slip: str, scene, dx: float, ps):
    """The wall-velocity term of ``wall_slip``."""
    if wall_slip == "at_rest":
        return WallsAtRest()
    cls = FreeSlipWalls if wall_slip == "free" else NoSlipWalls
    return cls(solid_normals(scene, dx, ps))


# -- the PPE source (eq 7) ----------------------------------------------------------------


def _fluid_divergence(ps, nb, geom, corrected=False):
    """div u at every particle with the walls at rest (1/s); ``corrected``: with the kernel
    gradient correction (``divergence_form = corrected``)."""
    vel_u, vel_v = ps.u.copy(), ps.v.copy()
    vel_u[ps.nfluid:] = 0.0
    vel_v[ps.nfluid:] = 0.0
    if corrected:
        return corrected_velocity_divergence(*nb, *geom[:2], geom[3], ps.vol, vel_u, vel_v,
                                             CORRECTION_MIN_EIGENVALUE)
    return velocity_divergence(*nb, *geom[:2], geom[3], ps.vol, vel_u, vel_v)


CORRECTION_MIN_EIGENVALUE = 0.25
"""Below this smallest eigenvalue of the moment matrix (full support 1, the starting
lattice's top row 0.50) the kernel gradient correction is not applied: a thin jet's M^-1
would multiply its noise."""


class ContinuitySource:
    """gamma (n0 - n_int)/(n0 dt^2) + (n_int/n0) div u*/dt, 1/s^2 (``ppe_source = continuity``).

    The density-invariant term of eq 7, but on the number density ``n_int`` integrated by
    continuity (owned here, 1/m^2) instead of summed, plus the divergence of the predicted
    velocity. The summed n* of a disordered or truncated support (n = 0.995 n0 on the second
    row below the surface) reads as a density error no displacement can remove; n_int only
    changes when the flow compresses. ``reinit`` > 0 pulls n_int towards the summed density
    where the support is full (``density_reinit``): n* at the predicted positions, or with
    ``pull_moved`` (``density_reinit_target = moved``) the density at the positions the step
    moved the particles to, summed when the next step starts (:meth:`start_of_step`). With
    ``tau`` > 0 (``density_timescale = body_force``) the density term's dt^2 is dt max(dt,
    tau). ``held`` marks the particles whose n_int stays n0: the dummies always, and with
    ``wall_density = rest`` or ``summed`` the wall particles too (they never move, so their
    volume never changes and their rows carry the divergence term only); otherwise a wall
    particle integrates the fluid's divergence like a fluid one. ``summed`` (``wall_density =
    summed``) marks the wall rows whose density term reads their summed number density instead,
    compression only, max(n*, n0): a wall particle never moves, so its sum changes only as the
    fluid closes in, and the term pushes back a fluid row that settles onto the wall.
    """

    def __init__(self, n0: float, held: np.ndarray, relaxation: float, reinit: float,
                 tau: float = 0.0, pull_moved: bool = False, summed=None, corrected=False):
        self.n0 = n0
        self.corrected = corrected
        self.summed = summed
        self.relaxation = relaxation
        self.reinit = reinit
        self.tau = tau
        self.held = held
        self.n_int = np.full(held.shape[0], n0)
        self.wants_start_density = pull_moved and reinit > 0.0
        self.full = np.zeros(0, dtype=bool)  # the next step's pull: full support, not held

    def rhs(self, ps, nb, geom, n_star, dt):
        div = _fluid_divergence(ps, nb, geom, self.corrected)
        n = self.n_int
        if self.summed is not None:
            n = n.copy()
            n[self.summed] = np.maximum(n_star[self.summed], self.n0)
        return (self.relaxation * (self.n0 - n) / (self.n0 * dt * max(dt, self.tau))
                + n * div / (self.n0 * dt))

    def advance(self, ps, nb, geom, n_star, surface, dt):
        """Integrate n_int over the step with the corrected velocity."""
        div = _fluid_divergence(ps, nb, geom, self.corrected)
        n_new = self.n_int * (1.0 - dt * div)
        if self.wants_start_density:
            self.full = ~near_surface(*nb, surface) & ~self.held
        elif self.reinit > 0.0:
            full = ~near_surface(*nb, surface)
            n_new[full] += self.reinit * (n_star[full] - n_new[full])
        self.n_int = n_new
        self.n_int[surface] = self.n0
        self.n_int[self.held] = self.n0

    def start_of_step(self, n_now):
        """With ``pull_moved``: pull n_int towards ``n_now``, the summed number density at the
        positions the last step ended on (1/m^2), where that step found a full support."""
        full = self.full
        if full.size:
            self.n_int[full] += self.reinit * (n_now[full] - self.n_int[full])

    def moved(self, ps, nb, geom, sx, sy):
        """The particles were shifted by (sx, sy): n(r + dr) = n + dr . grad n."""
        nf = ps.nfluid
        gnx, gny = number_density_gradient(*nb, geom[0], geom[1], geom[3], nf)
        self.n_int[:nf] += sx * gnx + sy * gny

    def state_dict(self) -> dict:
        return {"n_int": self.n_int, "reinit_full": self.full}

    def load_state(self, state):
        if state["n_int"].size:
            self.n_int = state["n_int"].copy()
        if "reinit_full" in state:
            self.full = state["reinit_full"].astype(bool)


class DensitySource:
    """The paper's eq 7 source, gamma (n0 - n*)/(n0 dt^2) on the summed number density n* at
    the predicted positions (only its compressive part with ``compression_only``; dt^2 is
    dt max(dt, tau) as in :class:`ContinuitySource`). Stateless:
    the summed density follows the particles wherever they move."""

    wants_start_density = False

    def __init__(self, n0: float, relaxation: float, compression_only: bool, tau: float = 0.0):
        self.n0 = n0
        self.relaxation = relaxation
        self.compression_only = compression_only
        self.tau = tau

    def rhs(self, ps, nb, geom, n_star, dt):
        dens = (self.n0 - n_star) / (self.n0 * dt * max(dt, self.tau))
        if self.compression_only:
            dens = np.minimum(dens, 0.0)
        return self.relaxation * dens

    def advance(self, ps, nb, geom, n_star, surface, dt):
        pass

    def moved(self, ps, nb, geom, sx, sy):
        pass

    def state_dict(self) -> dict:
        return {"n_int": np.zeros(0)}

    def load_state(self, state):
        pass


def body_force_step(num, h: float, gravity) -> float | None:
    """The body-force step limit force_factor sqrt(h/|g|), s; None without gravity."""
    g = math.hypot(*gravity)
    return num.force_factor * math.sqrt(h / g) if g > 0.0 else None


def density_timescale(num, h: float, gravity) -> float:
    """The shortest time (s) over which the density term asks for a density error to be
    corrected (``density_timescale``): 0 (always one step) or the body-force step limit."""
    tau = body_force_step(num, h, gravity)
    return tau if num.density_timescale == "body_force" and tau is not None else 0.0


def make_source(num, n0: float, ps, tau: float = 0.0):
    """The PPE source term; ``tau`` from :func:`density_timescale` (0: the step)."""
    if num.ppe_source == "continuity":
        integrated = num.wall_density == "integrated"
        held = (ps.kind == KIND_DUMMY) if integrated else (ps.kind != KIND_FLUID)
        summed = (ps.kind == KIND_WALL) if num.wall_density == "summed" else None
        return ContinuitySource(n0, held, num.density_relaxation, num.density_reinit, tau,
                                pull_moved=num.density_reinit_target == "moved", summed=summed,
                                corrected=num.divergence_form == "corrected")
    return DensitySource(n0, num.density_relaxation, num.compression_only, tau)


# -- the pressure equation (eq 7, 12) and its floor ---------------------------------------


@njit(cache=True, parallel=True)
def _dummy_pressure(p, kind, parent):
    """Dummies mirror their wall parent's pressure (Shao & Lo 2003)."""
    for i in prange(p.shape[0]):
        if kind[i] == KIND_DUMMY:
            p[i] = p[parent[i]]


class DirichletSurface:
    """P = 0 on the free-surface particles (paper 4.2; ``free_surface_pressure = dirichlet``):
    their PPE rows keep only the diagonal, and the pressure gradient there is the bulk form's
    (or ``surface_gradient``'s)."""

    def __init__(self, ps):
        self.no_extra = np.zeros(ps.n)

    def rows(self, ps, nb, geom, surface):
        """(the particles held at P = 0, the extra diagonal of every row)."""
        return surface, self.no_extra

    @staticmethod
    def acceleration(ps, nb, geom, surface, ax, ay):
        return ax, ay


class ExtrapolatedSurface:
    """The free-surface fluid particles solve a PPE row of their own, completed by their
    missing neighbours, whose pressure is extrapolated linearly to P = 0 at ``delta`` (dx/2:
    the water line of the starting lattice) above the particle along the support's outward
    normal (``free_surface_pressure = extrapolated``;
    :func:`~mfisph.physics.operators.surface_extrapolation`), and take the difference form of
    the pressure gradient completed by the same missing neighbours
    (:func:`~mfisph.physics.operators.extrapolated_surface_acceleration`) instead of
    ``pressure_gradient``'s. Wall particles above the water (``wall_surface``) still hold
    P = 0 and count as missing; a surface particle whose support holds less than
    :attr:`MIN_FILL` of the lattice's coefficient sum (a thin jet, spray) keeps P = 0 and the
    bulk gradient. On the starting lattice a hydrostatic pressure meets the extrapolated rows
    and holds the top row up with g, next to the side walls too, where P = 0 and the bulk form
    give it about half."""

    MIN_FILL = 0.5
    """The top row of the lattice has 0.66 of the full support's coefficient sum."""

    def __init__(self, ps, delta: float, moment: float, full_sum: float):
        self.delta = delta
        self.moment = moment
        self.full_sum = full_sum
        self.fluid = ps.kind == KIND_FLUID
        self._last = (None, None, None, None)

    def _rows(self, ps, nb, geom, surface):
        """The held particles and :func:`surface_extrapolation`'s arrays for these
        neighbours and flags: the PPE's rows and the correction of one step read the same,
        computed once (the step passes the same objects to both, at the same r*)."""
        last_nb, last_geom, last_surface, rows = self._last
        if nb is last_nb and geom is last_geom and surface is last_surface:
            return rows
        held = surface & ~self.fluid
        rows = held, surface_extrapolation(*nb, *geom[:2], geom[3], ps.vol, ps.rho, ps.kind,
                                           ps.parent, held, surface & self.fluid, self.delta,
                                           self.full_sum, self.MIN_FILL)
        self._last = (nb, geom, surface, rows)
        return rows

    def rows(self, ps, nb, geom, surface):
        """(the particles held at P = 0, the extra diagonal of every row)."""
        _, (extra, _, _, done) = self._rows(ps, nb, geom, surface)
        return surface & ~done, extra

    def acceleration(self, ps, nb, geom, surface, ax, ay):
        nf = ps.nfluid
        held, (_, nx, ny, done) = self._rows(ps, nb, geom, surface)
        sx, sy = extrapolated_surface_acceleration(*nb, *geom[:2], geom[3], ps.vol, ps.rho,
                                                   ps.p, ps.kind, ps.parent, held, done[:nf],
                                                   nx, ny, self.delta, self.moment)
        return np.where(done[:nf], sx, ax), np.where(done[:nf], sy, ay)


class ParticleRows:
    """The PPE's rows in particle order, fixed for the run (``ppe_row_order = particle``)."""

    def order(self, ps, rows):
        return None


class CellRows:
    """The PPE's rows sorted by cell (``ppe_row_order = cells``): at every scheduled rebuild
    of the AMG hierarchy the non-dummy particles are ranked by the cell of side ``size`` (m;
    the neighbour search's 2h) they sit in, row by row of cells, and by index within a cell
    -- the order in which the neighbour search lists them, so that a row's columns arrive
    nearly sorted. The particles move, and the order set at t stays spatial for the next
    ``ppe_rebuild_every`` steps only, which is why it changes with the hierarchy: the rows
    of each of the 16 blocks of the parallel Gauss-Seidel (:mod:`mfisph.ppe.amg`) then form
    a band of the tank instead of particles spread over it, and the aggregates and the
    vectors of the V-cycle are read in space order."""

    def __init__(self, size: float):
        self.size = size

    def order(self, ps, rows):
        """The row order (particle indices) for the particles' positions now."""
        rows = np.sort(rows)
        cx = np.floor((ps.x[rows] - ps.x.min()) / self.size).astype(np.int64)
        cy = np.floor((ps.y[rows] - ps.y.min()) / self.size).astype(np.int64)
        return rows[np.argsort(cy * (int(cx.max()) + 1) + cx, kind="stable")]


class PressureEquation:
    """The unified PPE on every fluid and wall particle (dummies mirror their wall parent) and
    its solver; ``row_order`` (:class:`ParticleRows`, :class:`CellRows`) numbers the rows."""

    def __init__(self, ps, solver: PressureSolver, surface_rows=None, row_order=None,
                 symmetric: bool = False):
        self.solver = solver
        self.member_ptr, self.members = wall_members(ps, symmetric)
        self.surface_rows = surface_rows if surface_rows is not None else DirichletSurface(ps)
        self.row_order = row_order if row_order is not None else ParticleRows()
        self._renumber(ps, np.flatnonzero(ps.kind != KIND_DUMMY).astype(np.int64))
        self.dirichlet = None  # the rows held at P = 0 by the last assemble

    def _renumber(self, ps, row_particle):
        """Rows in the order ``row_particle``; the solver's warm start follows its particles."""
        guess = self.solver.guess
        if guess is not None and guess.shape[0] == row_particle.shape[0]:
            by_particle = np.zeros(ps.n)
            by_particle[self.row_particle] = guess
            self.solver.guess = by_particle[row_particle]
        self._index_rows(row_particle, ps.n)

    def _index_rows(self, row_particle, n):
        """``row_particle`` (row -> particle) and its inverse ``row_of`` (-1 on the dummies)."""
        self.row_particle = row_particle
        self.row_of = np.full(n, -1, dtype=np.int64)
        self.row_of[row_particle] = np.arange(row_particle.shape[0])

    def assemble(self, ps, nb, geom, surface, source, step=0):
        rows = (self.row_order.order(ps, self.row_particle)
                if self.solver.rebuild_due(step) else None)
        if rows is not None:
            self._renumber(ps, rows)
        self.dirichlet, extra = self.surface_rows.rows(ps, nb, geom, surface)
        return assemble(*nb, geom[3], ps.vol, ps.rho, ps.kind, ps.parent, self.row_of,
                        self.dirichlet, source, self.row_particle.shape[0], self.row_particle,
                        extra, self.member_ptr, self.members)

    def solve(self, ps, system, surface, step):
        """Solve and write P into the particles (0 on the Dirichlet rows); returns the
        solution."""
        if self.dirichlet is None:
            raise RuntimeError("PressureEquation.solve before assemble")
        sol = self.solver.solve(*system, step)
        ps.p[:] = 0.0
        ps.p[self.row_particle] = sol.p
        ps.p[self.dirichlet] = 0.0
        return sol

    @staticmethod
    def mirror_dummies(ps):
        _dummy_pressure(ps.p, ps.kind, ps.parent)

    def state_dict(self) -> dict:
        """The solver's counters, the row numbering and the warm start, per particle (0 on
        the dummies), so that a state loads into any row order."""
        s = self.solver
        guess = np.zeros(0)
        if s.guess is not None:
            guess = np.zeros(self.row_of.shape[0])
            guess[self.row_particle] = s.guess
        return {"ppe_guess": guess, "ppe_iterations": s.total_iterations,
                "ppe_rebuilds": s.rebuilds, "ppe_rows": self.row_particle}

    def load_state(self, state):
        if "ppe_rows" in state:
            self._index_rows(state["ppe_rows"].astype(np.int64), self.row_of.shape[0])
        if state["ppe_guess"].size:
            self.solver.guess = state["ppe_guess"][self.row_particle].copy()
        self.solver.total_iterations = int(state["ppe_iterations"])
        self.solver.rebuilds = int(state["ppe_rebuilds"])


class _Floor:
    """Counts, for every floor, the deep rows (neither on the free surface nor within one
    support of it) among ``unknowns``, the fluid and wall rows the PPE solves (a dummy only
    mirrors its wall parent), whose solved gauge pressure is negative: ``deep_negative``
    particle-steps in ``deep_negative_steps`` steps (output attributes ``n_deep_negative`` /
    ``n_deep_negative_steps``), a measure of the pressure noise whichever floor acts; and
    those of them the floor clamped, where the clamp is not part of the scheme
    (``deep_clamped`` / ``deep_clamp_steps``, attributes ``n_deep_clamped`` /
    ``n_deep_clamp_steps``)."""

    COUNTERS = ("deep_negative", "deep_negative_steps", "deep_clamped", "deep_clamp_steps")

    def __init__(self, unknowns):
        self.unknowns = unknowns
        for name in self.COUNTERS:
            setattr(self, name, 0)

    def _deep_negative(self, p, near):
        """Tally the deep negative rows given the near-surface mask; returns their count."""
        k = int(np.count_nonzero((p < 0.0) & self.unknowns & ~near))
        self.deep_negative += k
        self.deep_negative_steps += int(k > 0)
        return k

    def state_dict(self) -> dict:
        return {name: getattr(self, name) for name in self.COUNTERS}

    def load_state(self, state):
        for name in self.COUNTERS:
            setattr(self, name, int(state.get(name, 0)))


class ClampEverywhere(_Floor):
    """P < 0 -> 0 everywhere (``pressure_floor = everywhere``)."""

    def apply(self, p, nb, surface):
        negative = p < 0.0
        if negative.any():
            k = self._deep_negative(p, near_surface(*nb, surface))
            self.deep_clamped += k
            self.deep_clamp_steps += int(k > 0)
            p[negative] = 0.0


class ClampNearSurface(_Floor):
    """P < 0 -> 0 on and within one support of the free surface (never deep)."""

    def apply(self, p, nb, surface):
        near = near_surface(*nb, surface)
        self._deep_negative(p, near)
        p[near & (p < 0.0)] = 0.0


class NoClamp(_Floor):
    """The solved pressure as it is (``pressure_floor = none``); only counted."""

    def apply(self, p, nb, surface):
        if (p < 0.0).any():
            self._deep_negative(p, near_surface(*nb, surface))


FLOORS = {"everywhere": ClampEverywhere, "near_surface": ClampNearSurface, "none": NoClamp}


class PressureGradient:
    """-(1/rho) grad P of the correction step (eq 8, 11) in the form ``pressure_gradient``
    names (:func:`~mfisph.physics.operators.pressure_acceleration`); ``surface_rows``
    (:class:`DirichletSurface`: nothing, :class:`ExtrapolatedSurface`: its own form on the
    extrapolated surface particles) then replaces it where its rows say; with
    ``renormalise_surface``
    (``surface_gradient = renormalised`` in a free-surface scene) the free-surface particles take
    the renormalised difference form instead
    (:func:`~mfisph.physics.operators.renormalised_pressure_acceleration`), exact for a linear
    pressure on their half support, where the other forms give half of it."""

    FORMS = {"local_symmetric": (True, True), "volume_symmetric": (True, False),
             "difference": (False, False)}
    MIN_EIGENVALUE = 0.25
    """A surface particle whose moment matrix has a smallest eigenvalue below this keeps the
    bulk form (the lattice's top row has 0.50, a wall corner of the surface 0.58)."""

    def __init__(self, form: str, renormalise_surface: bool = False, surface_rows=None,
                 weighted: bool = False):
        self.symmetric, self.local_base = self.FORMS[form]
        self.weighted = weighted and self.symmetric
        self.renormalise_surface = renormalise_surface
        self.surface_rows = surface_rows

    def acceleration(self, ps, nb, geom, surface):
        nf = ps.nfluid
        ax, ay = pressure_acceleration(*nb, *geom[:2], geom[3], ps.vol, ps.rho, ps.p,
                                       nf, self.symmetric, self.local_base, self.weighted)
        if self.surface_rows is not None:
            ax, ay = self.surface_rows.acceleration(ps, nb, geom, surface, ax, ay)
        if self.renormalise_surface:
            sx, sy, done = renormalised_pressure_acceleration(
                *nb, *geom[:2], geom[3], ps.vol, ps.rho, ps.p, surface[:nf],
                self.MIN_EIGENVALUE)
            ax = np.where(done, sx, ax)
            ay = np.where(done, sy, ay)
        return ax, ay


class CompactProjection:
    """The pressure step with the compact PPE (``projection = compact``): assemble and solve
    the eq-7 / eq-12 system, level it (the surface term's gauge), apply the floor, mirror the
    dummies; the correction applies ``gradient``."""

    def __init__(self, ppe: PressureEquation, floor, gradient: PressureGradient, gauge):
        self.ppe = ppe
        self.floor = floor
        self.gradient = gradient
        self.gauge = gauge

    @property
    def solver(self):
        return self.ppe.solver

    def pressure(self, ps, nb, geom, surface, source, step, timers):
        t0 = time.perf_counter()
        system = self.ppe.assemble(ps, nb, geom, surface, source, step)
        t1 = time.perf_counter()
        timers["ppe_assembly"] += t1 - t0
        sol = self.ppe.solve(ps, system, surface, step)
        self.gauge(ps.p, ps)
        self.floor.apply(ps.p, nb, surface)
        self.ppe.mirror_dummies(ps)
        timers["ppe_solve"] += time.perf_counter() - t1
        return sol

    def acceleration(self, ps, nb, geom, surface):
        return self.gradient.acceleration(ps, nb, geom, surface)

    def state_dict(self) -> dict:
        return {**self.ppe.state_dict(), **self.floor.state_dict()}

    def load_state(self, state):
        self.ppe.load_state(state)
        self.floor.load_state(state)


class ExactProjection:
    """The pressure step with the exact projection (``projection = exact``,
    :class:`mfisph.ppe.projection.ExactSolver`): no floor (``floor`` only counts), the
    walls' pressure extrapolated, the gradient the one the solve inverted."""

    def __init__(self, ps, gravity):
        self.exact = ExactSolver(gravity)
        self.floor = NoClamp(ps.kind == KIND_FLUID)

    @property
    def solver(self):
        return self.exact

    def pressure(self, ps, nb, geom, surface, source, step, timers):
        t0 = time.perf_counter()
        sol = self.exact.pressure(ps, nb, geom, surface, source)
        self.floor.apply(ps.p, nb, surface)
        timers["ppe_solve"] += time.perf_counter() - t0
        return sol

    def acceleration(self, ps, nb, geom, surface):
        """The gradient the solve inverted (its surface rows are renormalised already)."""
        return self.exact.acceleration(ps)

    def state_dict(self) -> dict:
        e = self.exact
        return {"ppe_guess": e.guess if e.guess is not None else np.zeros(0),
                "ppe_iterations": e.total_iterations, "ppe_rebuilds": 0,
                **self.floor.state_dict()}

    def load_state(self, state):
        if state["ppe_guess"].size:
            self.exact.guess = state["ppe_guess"].copy()
        self.exact.total_iterations = int(state["ppe_iterations"])
        self.floor.load_state(state)


# -- moving the particles ------------------------------------------------------------------


class CentralUpdate:
    """r(t+dt) = r + (u + u(t+dt)) / 2 dt, the paper's eq 9."""

    @staticmethod
    def velocity(u0, u1):
        """The velocity the positions move with, from the step's start and end values (m/s)."""
        return 0.5 * (u0 + u1)

    def move(self, ps, start, dt):
        x0, y0, u0, v0 = start
        nf = ps.nfluid
        ps.x[:nf] = x0 + self.velocity(u0, ps.u[:nf]) * dt
        ps.y[:nf] = y0 + self.velocity(v0, ps.v[:nf]) * dt


class ProjectedUpdate:
    """r(t+dt) = r + u(t+dt) dt: the positions whose density the PPE corrected."""

    @staticmethod
    def velocity(u0, u1):
        """The velocity the positions move with: the corrected one (m/s)."""
        return u1

    def move(self, ps, start, dt):
        x0, y0, u0, v0 = start
        nf = ps.nfluid
        ps.x[:nf] = x0 + self.velocity(u0, ps.u[:nf]) * dt
        ps.y[:nf] = y0 + self.velocity(v0, ps.v[:nf]) * dt


class FickianShifting:
    """Particle shifting dr = -A h |u|_max dt grad C (Lind et al. 2012), normal component
    removed next to the free surface (:func:`~mfisph.physics.operators.shifting_displacement`).

    Uses the neighbour list of r*; the displacements are a small fraction of dx, so the list
    is still a good approximation at r(t+dt). The PPE source is told where its particles
    went (:meth:`ContinuitySource.moved`).
    """

    def __init__(self, coefficient: float, h: float):
        self.coefficient = coefficient
        self.h = h

    def apply(self, ps, nb, geom, surface, dt, source):
        nf = ps.nfluid
        umax = float(np.sqrt(ps.u[:nf] ** 2 + ps.v[:nf] ** 2).max()) if nf else 0.0
        coef = self.coefficient * self.h * umax * dt
        sx, sy = shifting_displacement(*nb, *geom[:2], geom[3], ps.vol, ps.rho0, nf, surface,
                                       near_surface(*nb, surface), coef)
        source.moved(ps, nb, geom, sx, sy)
        ps.x[:nf] += sx
        ps.y[:nf] += sy


class NoShifting:
    """The paper's scheme: no shifting."""

    def apply(self, ps, nb, geom, surface, dt, source):
        pass


class WallGuard:
    """Put back any fluid particle whose step ended inside a wall.

    A safety net, not part of the paper's scheme: the wall pressure should keep fluid out,
    and does almost always; when a particle does enter a solid lattice cell
    (:class:`~mfisph.case.particles.SolidCells`: the wall as its particles make it, so a slope
    is its staircase with the tips that reach the first fluid row cut off), the coordinate
    that took it in goes back to its start-of-step value and that velocity component to zero
    -- an inelastic
    collision with the face it crossed, free slip along it, as the walls are (``wall_slip``)
    -- and the event is counted in ``corrections`` (output attribute ``n_wall_corrections``).
    Where neither coordinate alone would have taken it in, it crossed a corner or the cut
    face of a slope's tip: both go back, and at a concave corner the particle stops, while on
    a cut face only its velocity into that face goes (free slip along the slope; stopped
    there, a particle on the ramp's 45 degree face at dx = 0.02 started 2 of 15 events at
    rest, now none of 10). The particle keeps the density its step integrated (``n_int``): the
    compression it met at the wall is what the next pressure solve pushes it back out with.
    With that density reset to rest and the particle stopped at every face, a particle at rest
    against a wall is held there by the guard instead of the pressure, put back every step
    (on the ramp at dx = 0.01, 889 of 1127 events; ``docs/results.md``). The exact polygon
    would not do: the ramp's 45 degree face runs through the first fluid row.
    """

    def __init__(self, solid):
        self.solid = solid
        self.corrections = 0

    def apply(self, ps, start):
        nf = ps.nfluid
        inside = self.solid.contains(ps.x[:nf], ps.y[:nf])
        if not inside.any():
            return
        i = np.flatnonzero(inside)
        x0, y0 = start[0][i], start[1][i]
        x1, y1 = ps.x[i], ps.y[i]
        # the move along one axis alone: which face did it cross?
        by_x = self.solid.contains(x1, y0)
        by_y = self.solid.contains(x0, y1)
        back_x = by_x | ~by_y  # a vertical face, or a corner
        back_y = by_y | ~by_x  # a horizontal face, or a corner
        # neither move alone took it in: a concave corner, or the cut face of a slope's tip
        nx, ny = self.solid.tip_normal(x1, y1)
        cut = ~by_x & ~by_y & ((nx != 0.0) | (ny != 0.0))
        un = ps.u[i] * nx + ps.v[i] * ny  # along the outward normal
        slide_u = ps.u[i] - np.minimum(un, 0.0) * nx
        slide_v = ps.v[i] - np.minimum(un, 0.0) * ny
        ps.x[i[back_x]] = x0[back_x]
        ps.u[i[back_x]] = 0.0
        ps.y[i[back_y]] = y0[back_y]
        ps.v[i[back_y]] = 0.0
        ps.u[i[cut]] = slide_u[cut]  # free slip along the cut face: only its normal part goes
        ps.v[i[cut]] = slide_v[cut]
        self.corrections += int(i.size)


class NoWallGuard:
    corrections = 0

    def apply(self, ps, start):
        pass


class InterfaceFlags:
    """Paper 4.3 on the Shepard-normalised eq-10 density (:func:`interface_flags`)."""

    def __init__(self, densities, tolerance):
        self.densities = list(densities)
        self.tolerance = tolerance

    def flags(self, mixed, rho0):
        return interface_flags(mixed, rho0, self.densities, self.tolerance)


class NoInterfaces:
    """One fluid: no interface to identify."""

    def flags(self, mixed, rho0):
        return None


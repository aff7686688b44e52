"""The term objects of mfisph.physics.terms: each option resolves to one term, and each no-op
variant changes nothing while the active one does what it says."""

import dataclasses

import numpy as np
import pytest
import scipy.sparse as sp
from conftest import SCENES

from mfisph import load_scene
from mfisph.case.particles import KIND_DUMMY, KIND_WALL, solid_cells
from mfisph.physics import terms as T
from mfisph.physics.operators import number_density_gradient, shifting_displacement
from mfisph.physics.turbulence import NoClosure, SPSClosure
from mfisph.simulation.model import Model


def model(scene="lock_exchange", turbulence="off", dx=0.04, **numerics):
    sc = load_scene(SCENES / f"{scene}.yaml").with_run_options(dx=dx, turbulence=turbulence)
    sc = dataclasses.replace(sc, numerics=sc.numerics.replace(**numerics))
    return Model.from_scene(sc)


def run(m, steps=5):
    for _ in range(steps):
        m.step(m.time_step(1.0)[0])
    return m


@pytest.mark.parametrize("numerics, attr, cls", [
    ({}, "source", T.ContinuitySource),
    ({"ppe_source": "density"}, "source", T.DensitySource),
    ({}, "floor", T.ClampNearSurface),
    ({"pressure_floor": "everywhere"}, "floor", T.ClampEverywhere),
    ({"pressure_floor": "none"}, "floor", T.NoClamp),
    ({}, "position", T.CentralUpdate),
    ({"position_update": "projected"}, "position", T.ProjectedUpdate),
    ({}, "shifting", T.NoShifting),
    ({"shifting": 1.0}, "shifting", T.FickianShifting),
    ({}, "guard", T.WallGuard),
    ({"wall_guard": False}, "guard", T.NoWallGuard),
    ({}, "projection", T.CompactProjection),
    ({"projection": "exact"}, "projection", T.ExactProjection),
    ({"projection": "exact"}, "floor", T.NoClamp),
    ({}, "walls", T.FreeSlipWalls),
    ({"wall_slip": "at_rest"}, "walls", T.WallsAtRest),
    ({"wall_slip": "no_slip"}, "walls", T.NoSlipWalls),
])
def test_each_option_resolves_to_one_term(numerics, attr, cls):
    assert isinstance(getattr(model(**numerics), attr), cls)


def test_scene_decides_closure_surface_and_interfaces():
    m = model(turbulence="on")
    assert isinstance(m.closure, SPSClosure) and isinstance(m.interfaces, T.InterfaceFlags)
    assert isinstance(m.surface, T.FreeSurface)
    one = model("dam_break")
    assert isinstance(one.closure, NoClosure) and isinstance(one.interfaces, T.NoInterfaces)


def test_the_clamps_act_where_they_say():
    m = run(model(pressure_floor="none"))
    ps = m.particles
    nb, geom = m.locate("neighbours")
    surface = np.zeros(ps.n, dtype=bool)
    surface[int(np.argmax(np.where(ps.kind == 0, ps.y, -np.inf)))] = True
    p = np.linspace(-1.0, 1.0, ps.n)
    unknowns = ps.kind != KIND_DUMMY
    q = p.copy()
    T.NoClamp(unknowns).apply(q, nb, surface)
    assert np.array_equal(q, p)
    q = p.copy()
    T.ClampEverywhere(unknowns).apply(q, nb, surface)
    assert q.min() == 0.0 and np.array_equal(q[p > 0], p[p > 0])
    q = p.copy()
    T.ClampNearSurface(unknowns).apply(q, nb, surface)
    from mfisph.physics.surfaces import near_surface

    near = near_surface(*nb, surface)
    assert np.all(q[near] >= 0.0) and np.array_equal(q[~near], p[~near])


@pytest.mark.parametrize("floor", [
    "near_surface",
    pytest.param("none", marks=pytest.mark.xfail(strict=True, reason=(
        "without the floor the surface holds tension: a neighbour follows the particle out"))),
])
def test_a_free_surface_holds_no_tension(floor):
    """Water does not pull on a particle that leaves its surface (exact answer: the particle
    flies alone, the rest stays in the water). A still-tank surface particle is kicked upward
    at 5 m/s; over the next 60 steps no other particle may rise more than half a spacing above
    the water line (0.2 m, the lattice's top face; the top row's centres sit at 0.19 m). With
    the near-surface floor the highest other particle reaches 0.200 m; with ``pressure_floor
    = none`` the suction behind the departing particle lifts its neighbour to 0.224 m (with
    the Dirichlet surface rows to 0.40 m)."""
    m = model("still_tank", dx=0.02, pressure_floor=floor)
    ps = m.particles
    nf = ps.nfluid
    top = int(np.argmax(ps.y[:nf]))
    ps.v[top] = 5.0
    others = np.arange(nf) != top
    highest = 0.0
    for _ in range(60):
        m.step(m.time_step(1.0)[0])
        highest = max(highest, float(ps.y[:nf][others].max()))
    assert highest < 0.2 + 0.01, f"a neighbour rose to {highest:.3f} m"


def test_the_floor_counts_the_deep_particles_it_clamps():
    """Only ``everywhere`` clamps a deep row, and it counts each one (the PPE's rows only:
    a dummy's pressure is its wall parent's); every floor counts the deep rows whose solved
    pressure is negative, clamped or not."""
    m = model()
    ps = m.particles
    nb, _ = m.locate("neighbours")
    surface = ps.y >= ps.y[ps.kind == 0].max() - 1e-9
    p = np.linspace(-1.0, 1.0, ps.n)
    unknowns = ps.kind != KIND_DUMMY
    from mfisph.physics.surfaces import near_surface

    deep = (p < 0) & ~near_surface(*nb, surface) & unknowns
    assert 0 < deep.sum() < (p < 0).sum()
    for floor, expected in ((T.ClampEverywhere(unknowns), int(deep.sum())),
                            (T.ClampNearSurface(unknowns), 0), (T.NoClamp(unknowns), 0)):
        for _ in range(2):
            floor.apply(p.copy(), nb, surface)
        assert (floor.deep_clamped, floor.deep_clamp_steps) == (2 * expected, 2 * (expected > 0))
        assert (floor.deep_negative, floor.deep_negative_steps) == (2 * int(deep.sum()), 2)
        again = type(floor)(unknowns)
        again.load_state(floor.state_dict())
        assert again.state_dict() == floor.state_dict()


def test_shifting_moves_particles_towards_uniform_spacing_and_its_density_follows():
    """Fickian shifting moves a disordered particle down the concentration gradient, and the
    continuity source's n_int moves with it (dr . grad n), so a shift alone asks for no
    pressure."""
    m = run(model(shifting=1.0), 3)
    off = run(model(), 3)
    ps, ref = m.particles, off.particles
    nf = ps.nfluid
    assert not np.array_equal(ps.x[:nf], ref.x[:nf])  # shifting acted
    shift = np.hypot(ps.x[:nf] - ref.x[:nf], ps.y[:nf] - ref.y[:nf])
    assert shift.max() < 0.05 * m.dx  # a small fraction of dx after three steps

    # a pure shift of one particle of a disordered set: n_int changes by dr . grad n there
    m2 = model(shifting=1.0, initial_jitter=0.2)
    nb, geom = m2.locate("neighbours")
    nf = m2.particles.nfluid
    gnx, _ = number_density_gradient(*nb, geom[0], geom[1], geom[3], nf)
    before = m2.source.n_int.copy()
    sx, sy = np.zeros(nf), np.zeros(nf)
    sx[40] = 1e-4
    m2.source.moved(m2.particles, nb, geom, sx, sy)
    assert abs(gnx[40]) > 0.0
    assert np.flatnonzero(m2.source.n_int != before).tolist() == [40]
    assert m2.source.n_int[40] - before[40] == pytest.approx(1e-4 * gnx[40], rel=1e-12)


def test_no_wall_guard_lets_a_particle_into_the_wall_and_the_guard_puts_it_back():
    for guard, inside_after in ((True, False), (False, True)):
        m = model(wall_guard=guard)
        ps = m.particles
        nf = ps.nfluid
        i = int(np.argmin(ps.x[:nf] + ps.y[:nf]))  # the bottom-left corner particle
        start = (ps.x[:nf].copy(), ps.y[:nf].copy(), ps.u[:nf].copy(), ps.v[:nf].copy())
        ps.x[i] -= 2 * m.dx  # into the left wall
        m.guard.apply(ps, start)
        solid = solid_cells(m.scene, m.dx)
        assert bool(solid.contains(ps.x[i:i + 1], ps.y[i:i + 1])[0]) == inside_after
        assert m.wall_corrections == (1 if guard else 0)


def _into_the_bed(m, i, ddx, ddy, u, v):
    """Particle i moved by (ddx, ddy) dx with velocity (u, v) from its start, then the guard."""
    ps = m.particles
    nf = ps.nfluid
    start = (ps.x[:nf].copy(), ps.y[:nf].copy(), ps.u[:nf].copy(), ps.v[:nf].copy())
    ps.x[i] += ddx * m.dx
    ps.y[i] += ddy * m.dx
    ps.u[i], ps.v[i] = u, v
    m.guard.apply(ps, start)
    return start


def test_the_guard_stops_the_crossing_component_and_lets_the_particle_slide():
    """A particle that crosses the bed's face while moving along it keeps its move and speed
    along the bed and loses those into it (free slip, inelastic); one that enters at a
    corner, where either component alone would take it in, goes back and stops."""
    m = model()
    ps = m.particles
    nf = ps.nfluid
    bed_row = np.flatnonzero(np.isclose(ps.y[:nf], ps.y[:nf].min()))
    i = int(bed_row[np.argsort(ps.x[bed_row])[len(bed_row) // 2]])  # mid-bed, first row
    x0, y0 = ps.x[i], ps.y[i]
    _into_the_bed(m, i, 0.3, -0.8, 0.2, -0.5)
    assert ps.x[i] == pytest.approx(x0 + 0.3 * m.dx) and ps.y[i] == y0
    assert ps.u[i] == 0.2 and ps.v[i] == 0.0 and m.wall_corrections == 1
    corner = int(np.argmin(ps.x[:nf] + ps.y[:nf]))  # the bottom-left corner particle
    xc, yc = ps.x[corner], ps.y[corner]
    _into_the_bed(m, corner, -0.8, -0.8, -0.3, -0.3)
    assert (ps.x[corner], ps.y[corner], ps.u[corner], ps.v[corner]) == (xc, yc, 0.0, 0.0)
    assert m.wall_corrections == 2


def test_the_guard_lets_a_particle_slide_along_a_slope():
    """A particle that crosses the ramp's 45 degree face where the staircase's tip was cut
    (neither coordinate alone takes it in) goes back and loses only its velocity into the
    face, keeping the part along the slope; one moving away from the face keeps all."""
    m = model("ramp_three_fluid", dx=0.01)
    ps = m.particles
    i = 0
    for u, v, expected in ((-0.2, 0.1, (-0.15, 0.15)), (0.1, 0.3, (0.1, 0.3))):
        ps.x[i], ps.y[i] = 0.70, 0.05  # on the first fluid row's line x + y = 0.75
        before = m.wall_corrections
        _into_the_bed(m, i, -0.3, -0.3, u, v)  # ends in the cut tip's kept part
        assert (ps.x[i], ps.y[i]) == (0.70, 0.05) and m.wall_corrections == before + 1
        assert (ps.u[i], ps.v[i]) == pytest.approx(expected, abs=1e-12)


def test_no_particle_rests_on_the_guard():
    """A particle at rest against a wall is held off it by the pressure, not by the guard:
    on the ramp (the staircase face, dx = 0.02, 2 s) the guard meets only particles that
    arrive moving. Stopping every crossing particle and resetting its density made 70 of 98
    events particles that started their step at rest; then 1 of 39 (0 of 43 with
    ``interface_pressure = mean``, 0 of 52 with ``pressure_floor = everywhere``); with free-slip
    walls and the staircase's tips cut, 2 of 15 while a particle that crossed a cut face was
    stopped, none of 10 now that it slides along it."""
    m = model("ramp_three_fluid", dx=0.02)
    guard, at_rest = m.guard, []

    def counted(ps, start):
        nf = ps.nfluid
        inside = guard.solid.contains(ps.x[:nf], ps.y[:nf])
        at_rest.extend(np.hypot(start[2], start[3])[inside] < 1e-3)
        type(guard).apply(guard, ps, start)

    guard.apply = counted
    t = 0.0
    while t < 2.0:
        dt = m.time_step(10.0)[0]
        m.step(dt)
        t += dt
    assert m.wall_corrections > 0 and sum(at_rest) <= 0.05 * m.wall_corrections


@pytest.mark.parametrize("projection", ["compact", "exact"])
def test_state_dict_round_trip_repeats_the_run_bitwise(projection):
    """A model restored from another's state_dict (and particle fields) takes the same next
    steps bitwise: what the checkpoint stores is all the state the terms carry."""
    opts = {"turbulence": "on", "shifting": 1.0, "projection": projection}
    a = run(model(**opts), 20)  # the next solve rebuilds the AMG
    b = model(**opts)
    for name in ("x", "y", "u", "v", "p", "rho"):
        getattr(b.particles, name)[:] = getattr(a.particles, name)
    b.load_state({k: np.asarray(v) for k, v in a.state_dict().items()})
    run(a, 3)
    run(b, 3)
    for name in ("x", "y", "u", "v", "p"):
        assert np.array_equal(getattr(a.particles, name), getattr(b.particles, name)), name


def test_shifting_never_moves_a_particle_across_a_fluid_interface():
    """At a fluid-fluid interface shifting keeps only the component along the interface
    (normal to grad rho0), so it cannot carry heavy fluid up into light (Mokos et al. 2017);
    away from it, the full Fickian shift acts."""
    m = model(shifting=1.0, initial_jitter=0.2)
    ps = m.particles
    nf = ps.nfluid
    nb, geom = m.locate("neighbours")
    none = np.zeros(ps.n, dtype=bool)
    sx, sy = shifting_displacement(*nb, *geom[:2], geom[3], ps.vol, ps.rho0, nf, none, none,
                                   1e-3)
    off, nbr = nb
    rho0 = ps.rho0
    at_interface = np.array([np.any((nbr[off[a]:off[a + 1]] < nf)
                                    & (rho0[nbr[off[a]:off[a + 1]]] != rho0[a]))
                             for a in range(nf)])
    assert at_interface.sum() > 10 and (~at_interface).sum() > 10
    for a in np.flatnonzero(at_interface):
        k = slice(off[a], off[a + 1])
        b = nbr[k]
        f = np.where(b < nf, ps.vol[b] * geom[3][k] * (rho0[b] - rho0[a]), 0.0)
        gx, gy = np.sum(f * geom[0][k]), np.sum(f * geom[1][k])
        normal = (sx[a] * gx + sy[a] * gy) / np.hypot(gx, gy)
        assert abs(normal) <= 1e-12 * max(np.hypot(sx[a], sy[a]), 1e-30) + 1e-18
    assert np.hypot(sx[at_interface], sy[at_interface]).max() > 0.0  # tangential remains
    # away from the interface: dr = -coef grad C exactly
    a = int(np.flatnonzero(~at_interface)[0])
    k = slice(off[a], off[a + 1])
    gC = (np.sum(ps.vol[nbr[k]] * geom[3][k] * geom[0][k]),
          np.sum(ps.vol[nbr[k]] * geom[3][k] * geom[1][k]))
    assert sx[a] == pytest.approx(-1e-3 * gC[0]) and sy[a] == pytest.approx(-1e-3 * gC[1])


def test_pinned_level_makes_the_closed_box_source_compatible_and_gauges_the_pressure():
    """With no free surface the PPE is a Neumann problem: its source must integrate to zero
    over the unknowns (the pinned particle would otherwise be a point sink), and the level of
    the solved pressure is free, so it is set with the minimum at 0 (no floor can bite)."""
    from types import SimpleNamespace

    from mfisph.case.particles import Kind
    from mfisph.physics.terms import FreeSurface, PinnedLevel

    kind = np.array([Kind.FLUID] * 4 + [Kind.WALL, Kind.DUMMY])
    ps = SimpleNamespace(kind=kind, vol=np.array([1.0, 1.0, 2.0, 1.0, 1.0, 1.0]))
    src = np.array([3.0, -1.0, 2.0, 0.5, 1.0, 7.0])
    out = PinnedLevel.compatible(src, ps)
    rows = kind != Kind.DUMMY
    assert np.sum(ps.vol[rows] * out[rows]) == pytest.approx(0.0, abs=1e-12)
    assert np.allclose(np.diff(out[rows]), np.diff(src[rows]))  # a shift, nothing else
    assert out[5] == src[5]
    p = np.array([5.0, -2.0, 3.0, 1.0, 0.5, -9.0])
    PinnedLevel.gauge(p, ps)
    assert p[rows].min() == 0.0 and p[0] == 7.0 and p[5] == -9.0
    assert FreeSurface.compatible(src, ps) is src


@pytest.mark.parametrize("wall_surface", [
    "dry",
    pytest.param("fill", marks=pytest.mark.xfail(strict=True, reason=(
        "the fluid's fill test flags the two bed-corner wall particles (their own support "
        "reaches past the solid lattice kept, which reads as empty) and the wall particle "
        "beside the water line on each side: see defaults.Numerics.wall_surface")))])
def test_only_the_wall_above_the_water_holds_the_surface_pressure(wall_surface):
    """Still tank, 0.2 m of water at dx = 0.01, starting lattice: no wall particle below the
    water line is a P = 0 particle, and every wall particle beyond the fluid's reach (more
    than 2h above the water) is; the fluid's own surface is the top row either way."""
    from mfisph.physics.kernels import KERNELS, kernel_w

    m = model("still_tank", dx=0.01, wall_surface=wall_surface)
    ps = m.particles
    nb, geom = m.locate("neighbours")
    w0 = kernel_w(0.0, m.h, KERNELS[m.numerics.kernel])
    surface = m.surface.detect(ps, nb, geom, w0, ps.kind == 0)
    wall = ps.kind == 1
    assert not (surface & wall & (ps.y < 0.2)).any()
    assert (surface[wall & (ps.y > 0.2 + 2 * m.h)]).all()
    fluid = ps.kind == 0
    np.testing.assert_array_equal(surface[fluid], ps.y[fluid] > 0.19)


@pytest.mark.parametrize("wall_density", ["integrated", "rest"])
def test_wall_density_rest_holds_the_walls_at_the_rest_number_density(wall_density):
    """Dummies always keep n0 in the continuity source. Wall particles integrate the fluid's
    divergence (``integrated``) or keep n0 exactly (``rest``: they never move, so their
    volume never changes); the fluid's follows the flow's compression either way."""
    m = run(model(turbulence="on", wall_density=wall_density), steps=10)
    ps, n_int = m.particles, m.source.n_int
    walls = ps.kind == KIND_WALL
    assert np.all(n_int[ps.kind == KIND_DUMMY] == m.n0)
    assert np.abs(n_int[:ps.nfluid] / m.n0 - 1.0).max() > 1e-6
    drift = np.abs(n_int[walls] / m.n0 - 1.0).max()
    assert (drift == 0.0) if wall_density == "rest" else (drift > 1e-6)


@pytest.mark.parametrize("timescale", ["step", "body_force"])
def test_density_timescale_spreads_the_density_correction_over_the_body_force_step(timescale):
    """At rest (div u = 0) the continuity source is gamma (n0 - n_int)/(n0 dt T): T = dt with
    ``step``; with ``body_force`` T = max(dt, tau), tau = force_factor sqrt(h/|g|)."""
    m = model(density_timescale=timescale)
    ps = m.particles
    nf = ps.nfluid
    ps.u[:] = 0.0
    ps.v[:] = 0.0
    m.source.n_int[:nf] = 0.99 * m.n0
    nb, geom = m.locate("neighbours")
    tau = m.numerics.force_factor * np.sqrt(m.h / 9.81)
    for dt in (0.25 * tau, 2.0 * tau):
        expect = 0.01 / (dt * (max(dt, tau) if timescale == "body_force" else dt))
        rhs = m.source.rhs(ps, nb, geom, None, dt)
        np.testing.assert_allclose(rhs[:nf], expect, rtol=1e-12)
        assert np.all(rhs[nf:] == 0.0)


def test_reinit_target_moved_pulls_towards_the_density_where_the_step_ended():
    """With ``density_reinit_target = moved`` the pull towards the summed density happens when
    the next step starts, on the density summed at the positions the last step ended on: after
    a step, n_int moves by exactly ``density_reinit`` of the gap to that density where the
    support was full, the wall and dummy rows stay n0, and the mask survives a checkpoint."""
    from mfisph.physics.kernels import KERNELS, kernel_w
    from mfisph.physics.operators import number_density

    m = run(model(turbulence="on", density_reinit_target="moved"), steps=4)
    src, ps = m.source, m.particles
    full = src.full.copy()
    assert full.any() and not full.all()
    before = src.n_int.copy()
    nb, geom = m.locate("neighbours")
    n_now = number_density(*nb, geom[2], kernel_w(0.0, m.h, KERNELS[m.numerics.kernel]))
    src.start_of_step(n_now)
    moved = full & (ps.kind == 0)
    np.testing.assert_allclose(src.n_int[moved],
                               before[moved] + 0.02 * (n_now[moved] - before[moved]), rtol=1e-14)
    assert np.all(src.n_int[~full] == before[~full])
    assert np.all(src.n_int[ps.kind != 0] == m.n0)
    fresh = model(turbulence="on", density_reinit_target="moved")
    fresh.source.load_state(src.state_dict())
    assert np.array_equal(fresh.source.full, full)


def _uniform_flow(wall_slip, u0=0.3, v0=0.0):
    """A still tank's particles at rest positions, every fluid particle moving at (u0, v0)."""
    m = model("still_tank", dx=0.02, wall_slip=wall_slip)
    ps = m.particles
    ps.u[:ps.nfluid] = u0
    ps.v[:ps.nfluid] = v0
    nb, geom = m.locate("neighbours")
    return m, ps, nb, geom


def _bed_row(ps, dx=0.02):
    """The fluid row next to the bed, two supports (6 dx) from the side walls: a bed particle
    nearer the corner sees its fluid neighbours on one side only, which tilts its normal."""
    x, y = ps.x[:ps.nfluid], ps.y[:ps.nfluid]
    return np.flatnonzero((y < 0.6 * dx) & (x > 6 * dx) & (x < x.max() - 6 * dx))


@pytest.mark.parametrize("wall_slip, drag", [("free", False), ("at_rest", True),
                                             ("no_slip", True)])
def test_free_slip_walls_exert_no_shear_on_a_flow_along_them(wall_slip, drag):
    """Uniform flow along the bed (exact answer: no shear stress under free slip): the viscous
    acceleration of the bed row and its velocity gradient vanish with free-slip walls (the
    walls carry the flow's own tangential velocity), and oppose the flow with walls at rest
    or no-slip walls; no-slip (u = 0 on the wall face) drags twice as hard as walls at rest."""
    from mfisph.physics.operators import velocity_gradient, viscous_acceleration

    m, ps, nb, geom = _uniform_flow(wall_slip)
    uw, vw = m.walls.velocities(ps, nb, geom)
    nu = np.full(ps.n, 1.0e-3)
    ax, _ = viscous_acceleration(*nb, *geom[:2], geom[3], ps.vol, ps.rho, nu, uw, vw,
                                 ps.nfluid)
    dudx, dudy, _, _ = velocity_gradient(*nb, *geom[:2], geom[3], ps.vol, uw, vw, ps.nfluid)
    bed = _bed_row(ps)
    if drag:
        assert np.all(ax[bed] < 0.0) and np.all(np.abs(dudy[bed]) > 1.0)
    else:
        assert np.abs(ax[bed]).max() < 1e-12 and np.abs(dudy[bed]).max() < 1e-9
    if wall_slip == "no_slip":
        _, ps0, nb0, geom0 = _uniform_flow("at_rest")
        rest = viscous_acceleration(*nb0, *geom0[:2], geom0[3], ps0.vol, ps0.rho, nu,
                                    ps0.u, ps0.v, ps0.nfluid)[0]
        assert np.allclose(ax[bed] / rest[bed], 2.0, rtol=0.05)


def test_free_slip_walls_mirror_the_flow_into_them():
    """Fluid moving straight down onto the bed: free-slip bed particles carry the mirror image,
    +v, so the bed still resists the motion into it (the viscous term points up)."""
    from mfisph.physics.operators import viscous_acceleration

    m, ps, nb, geom = _uniform_flow("free", u0=0.0, v0=-0.2)
    uw, vw = m.walls.velocities(ps, nb, geom)
    nf = ps.nfluid
    x, y = ps.x[nf:], ps.y[nf:]
    below = (y < 0.0) & (x > 0.1) & (x < 0.4) & (y > -0.02)
    assert np.allclose(vw[nf:][below], 0.2) and np.allclose(uw[nf:][below], 0.0, atol=1e-12)
    nu = np.full(ps.n, 1.0e-3)
    _, ay = viscous_acceleration(*nb, *geom[:2], geom[3], ps.vol, ps.rho, nu, uw, vw, nf)
    assert np.all(ay[_bed_row(ps)] > 0.0)


def test_free_slip_moves_the_eddy_viscosity_off_the_walls():
    """The SPS closure of a uniform flow along the walls: with free-slip walls the strain rate
    is zero next to them as everywhere (nu_t = 0), with walls at rest the bed row reads the
    wall's zero velocity as strain."""
    for wall_slip, strained in (("free", False), ("at_rest", True)):
        m, ps, nb, geom = _uniform_flow(wall_slip)
        closure = SPSClosure(cs=0.1, c_i=0.0066, dx=0.02)
        uw, vw = m.walls.velocities(ps, nb, geom)
        _, _, nu_t = closure.acceleration(ps, nb, geom, uw, vw)
        bed = _bed_row(ps)
        assert (nu_t[bed].min() > 1e-5) if strained else (nu_t[bed].max() < 1e-12)


def test_surface_gradient_resolves_from_the_scene():
    # it acts with the Dirichlet surface rows only (the extrapolated rows, the default, have a
    # gradient of their own)
    dirichlet = {"free_surface_pressure": "dirichlet"}
    assert not model(**dirichlet).projection.gradient.renormalise_surface
    assert model(surface_gradient="renormalised",
                 **dirichlet).projection.gradient.renormalise_surface
    closed = model("lock_exchange_lid", surface_gradient="renormalised", **dirichlet)
    assert not closed.scene.free_surface
    assert not closed.projection.gradient.renormalise_surface
    num = closed.numerics
    assert "numerics_surface_gradient" not in num.as_attrs(free_surface=False)
    assert num.as_attrs()["numerics_surface_gradient"] == "renormalised"
    assert model(**dirichlet).numerics.as_attrs()["numerics_surface_gradient"] == "bulk"
    assert "numerics_surface_gradient" not in model().numerics.as_attrs()


def test_the_renormalised_surface_gradient_is_exact_for_a_linear_pressure():
    # the still tank's starting lattice with P = rho g (H - y) + 40 x on every particle: the
    # free-surface particles get -grad P / rho exactly; the plain forms give them about half of
    # the vertical gradient (their support is cut by the surface); the rest is the bulk form
    rho, g, cx = 1000.0, 9.81, 40.0
    m = model("still_tank", dx=0.02, surface_gradient="renormalised",
              free_surface_pressure="dirichlet")
    bulk = model("still_tank", dx=0.02, free_surface_pressure="dirichlet")
    ps = m.particles
    nf = ps.nfluid
    nb, geom = m.locate("neighbours")
    _, _, surface = m.densities(nb, geom)
    top = surface[:nf]
    assert top.sum() == 25 and np.all(ps.y[:nf][top] > 0.18)  # the top row, 0.5 m / dx
    ps.p[:] = rho * g * (0.2 - ps.y) + cx * ps.x
    ax, ay = m.projection.acceleration(ps, nb, geom, surface)
    bx, by = bulk.projection.acceleration(ps, nb, geom, surface)
    np.testing.assert_allclose(ax[top], -cx / rho, rtol=1e-9)
    np.testing.assert_allclose(ay[top], g, rtol=1e-9)
    mid = top & (ps.x[:nf] > 0.1) & (ps.x[:nf] < 0.4)  # away from the side walls' corners
    assert np.all((by[mid] > 0.4 * g) & (by[mid] < 0.7 * g))
    assert np.array_equal(ax[~top], bx[~top]) and np.array_equal(ay[~top], by[~top])


def test_a_surface_particle_with_a_thin_support_keeps_the_bulk_gradient():
    # a lone pair of particles: the moment matrix is singular across the pair, so the
    # renormalised form would divide by zero; the bulk form stays
    from mfisph.physics.operators import pressure_acceleration, renormalised_pressure_acceleration

    offsets = np.array([0, 1, 2])
    nbr = np.array([1, 0])
    rx = np.array([-0.01, 0.01])
    ry = np.zeros(2)
    dwr = np.full(2, -1.0e6)
    vol, rho, p = np.full(2, 1e-4), np.full(2, 1000.0), np.array([10.0, 20.0])
    ax, ay, done = renormalised_pressure_acceleration(offsets, nbr, rx, ry, dwr, vol, rho, p,
                                                      np.ones(2, dtype=bool), 0.25)
    assert not done.any() and np.all(ax == 0.0)
    bx, _ = pressure_acceleration(offsets, nbr, rx, ry, dwr, vol, rho, p, 2, True, True)
    assert np.all(np.isfinite(bx))


def _still_lattice(**numerics):
    m = model("still_tank", dx=0.02, **numerics)
    nb, geom = m.locate("neighbours")
    _, _, surface = m.densities(nb, geom)
    return m, m.particles, nb, geom, surface


def test_extrapolated_surface_rows_hold_the_hydrostatic_lattice():
    """The still tank's starting lattice with the hydrostatic P = rho g (H - y) (zero at the
    water line H, dx/2 above the top row): a linear pressure has no Laplacian, so every
    extrapolated top-row equation is met with a zero source -- next to the side walls too,
    whose particles above the water hold P = 0 and count as missing (residual under 1e-9 of
    the row's diagonal term); the Dirichlet rows hold P = 0 instead."""
    import scipy.sparse as sp

    rho, g, H = 1000.0, 9.81, 0.2
    m, ps, nb, geom, surface = _still_lattice(free_surface_pressure="extrapolated")
    d = model("still_tank", dx=0.02, free_surface_pressure="dirichlet")
    assert isinstance(m.ppe.surface_rows, T.ExtrapolatedSurface)
    assert isinstance(d.ppe.surface_rows, T.DirichletSurface)
    src = np.zeros(ps.n)

    def matrix(mod):
        ip, ix, data, _ = mod.ppe.assemble(ps, nb, geom, surface, src)
        n = ip.shape[0] - 1
        return sp.csr_matrix((data, ix, ip), shape=(n, n))

    A, D = matrix(m), matrix(d)
    rows = m.ppe.row_particle
    top = surface[rows] & (ps.kind[rows] == 0)
    assert top.sum() == 25  # the whole top row, corners included
    assert not m.ppe.dirichlet[rows][top].any()
    # fluid and wet wall particles hydrostatic (the dummies beside the water mirror a wall
    # particle at their own height), the dry wall above the water at P = 0
    p = np.where(m.ppe.dirichlet[rows], 0.0, rho * g * (H - ps.y[rows]))
    r = A @ p  # only the top rows are read: the wall rows' own equations are not hydrostatic
    assert np.abs(r[top]).max() < 1e-9 * (A.diagonal()[top] * p[top]).min()
    assert D[top].nnz == top.sum()  # Dirichlet: diagonal-only rows


def test_extrapolated_surface_gradient_holds_the_top_row_up():
    """The same lattice and hydrostatic pressure: the extrapolated surface gives the whole top
    row, corners included, -grad P / rho = g (within 0.5 %: the kernel's lattice moment is
    0.997) and no sideways push; the bulk form with P = 0 on the surface gives it about half."""
    rho, g, H = 1000.0, 9.81, 0.2
    m, ps, nb, geom, surface = _still_lattice(free_surface_pressure="extrapolated")
    d = model("still_tank", dx=0.02)
    nf = ps.nfluid
    top = surface[:nf]
    m.ppe.assemble(ps, nb, geom, surface, np.zeros(ps.n))
    ps.p[:] = np.where(m.ppe.dirichlet, 0.0, rho * g * (H - ps.y))
    m.ppe.mirror_dummies(ps)
    ax, ay = m.projection.acceleration(ps, nb, geom, surface)
    np.testing.assert_allclose(ay[top], g, rtol=5e-3)
    np.testing.assert_allclose(ax[top], 0.0, atol=1e-6 * g)
    ps.p[surface] = 0.0
    _, by0 = d.projection.acceleration(ps, nb, geom, surface)
    mid = top & (ps.x[:nf] > 0.1) & (ps.x[:nf] < 0.4)
    assert np.all((by0[mid] > 0.4 * g) & (by0[mid] < 0.75 * g))


def test_extrapolated_surface_leaves_spray_at_zero_pressure():
    """A surface particle whose support holds under half of the lattice's coefficient sum (a
    lone drop above the water) keeps P = 0 and the bulk gradient: an extrapolated row would
    scale its source by the inverse of a vanishing diagonal."""
    m = model("still_tank", dx=0.02, free_surface_pressure="extrapolated")
    ps = m.particles
    nf = ps.nfluid
    k = int(np.argmax(ps.y[:nf]))
    ps.y[k] += 0.05  # lifted 2.5 dx above the water: no fluid neighbour left
    nb, geom = m.locate("neighbours")
    _, _, surface = m.densities(nb, geom)
    assert surface[k]
    m.ppe.assemble(ps, nb, geom, surface, np.zeros(ps.n))
    assert m.ppe.dirichlet[k]
    assert not m.ppe.dirichlet[:nf][surface[:nf] & (np.arange(nf) != k)].any()


def test_free_surface_pressure_resolves_from_the_scene():
    """Chosen once from the scene: a closed box has no free surface (Dirichlet rows only for
    its pinned level), and the attributes name the option only where it acts; with the
    extrapolated surface, ``surface_gradient`` does not act and is left out."""
    m = model(free_surface_pressure="extrapolated")
    assert isinstance(m.ppe.surface_rows, T.ExtrapolatedSurface)
    assert m.projection.gradient.surface_rows is m.ppe.surface_rows
    attrs = m.numerics.as_attrs()
    assert attrs["numerics_free_surface_pressure"] == "extrapolated"
    assert "numerics_surface_gradient" not in attrs
    closed = model("lock_exchange_lid", free_surface_pressure="extrapolated")
    assert isinstance(closed.ppe.surface_rows, T.DirichletSurface)
    assert "numerics_free_surface_pressure" not in closed.numerics.as_attrs(free_surface=False)
    assert model().numerics.as_attrs()["numerics_free_surface_pressure"] == "extrapolated"
    assert isinstance(model().ppe.surface_rows, T.ExtrapolatedSurface)  # the default
    assert not model(free_surface_pressure="extrapolated",
                     surface_gradient="renormalised").projection.gradient.renormalise_surface


def test_ppe_row_order_resolves_from_the_numerics():
    assert isinstance(model().ppe.row_order, T.CellRows)
    assert isinstance(model(ppe_row_order="particle").ppe.row_order, T.ParticleRows)
    assert isinstance(model(ppe_solver="direct").ppe.row_order, T.ParticleRows)


def test_ppe_system_resolves_to_the_matrix_and_the_krylov_method():
    """``ppe_system = symmetric`` gives every wall row its dummies (the members the assembly
    adds) and solves with CG on the symmetric hierarchy; ``mirrored`` gives no members and
    BiCGSTAB. Both run, and the symmetric one resumes bitwise from a checkpoint's state."""
    mirrored = model(ppe_system="mirrored")
    assert mirrored.ppe.members.size == 0 and not mirrored.solver.cg
    opts = {"turbulence": "on", "ppe_system": "symmetric"}
    a = run(model(**opts), 20)
    ps = a.particles
    assert a.solver.cg and a.solver.transpose_restriction
    assert a.ppe.members.size == np.count_nonzero(ps.kind == KIND_DUMMY)
    assert np.all(ps.parent[a.ppe.members] >= ps.nfluid)
    b = model(**opts)
    for name in ("x", "y", "u", "v", "p", "rho"):
        getattr(b.particles, name)[:] = getattr(ps, name)
    b.load_state({k: np.asarray(v) for k, v in a.state_dict().items()})
    run(a, 3)
    run(b, 3)
    for name in ("x", "y", "u", "v", "p"):
        assert np.array_equal(getattr(a.particles, name), getattr(b.particles, name)), name


def _system(m, step):
    """The PPE system at the model's positions, as the step assembles it at ``step``."""
    ps = m.particles
    nb, geom = m.locate("neighbours")
    n_star, _, surface = m.densities(nb, geom)
    source = m.surface.compatible(m.source.rhs(ps, nb, geom, n_star, 1e-3), ps)
    return m.ppe.assemble(ps, nb, geom, surface, source, step)


def test_cell_rows_renumber_the_same_equations_in_space_order():
    """The cell order is a symmetric permutation of the particle order's system, entry for
    entry, with each row's columns sorted; its rows run through the tank cell by cell; and
    the warm start follows its particles through the renumbering."""
    cells = run(model(dx=0.03), 30)
    plain = model(dx=0.03, ppe_row_order="particle")
    for name in ("x", "y", "u", "v", "p", "rho"):
        getattr(plain.particles, name)[:] = getattr(cells.particles, name)
    state = {k: np.asarray(v) for k, v in cells.state_dict().items() if k != "ppe_rows"}
    plain.load_state(state)
    before = np.zeros(cells.particles.n)
    before[cells.ppe.row_particle] = cells.ppe.solver.guess
    a = _system(cells, step=40)  # a scheduled rebuild: the rows are renumbered
    b = _system(plain, step=40)
    rp, pp = cells.ppe.row_particle, plain.ppe.row_particle
    assert not np.array_equal(rp, pp) and np.array_equal(np.sort(rp), pp)
    assert np.array_equal(cells.ppe.solver.guess, before[rp])  # the same P per particle
    # the same system renumbered: row r of the cell order is row perm[r] of the other
    n = rp.shape[0]
    A = sp.csr_matrix(a[2::-1], shape=(n, n))
    B = sp.csr_matrix(b[2::-1], shape=(n, n))
    perm = plain.ppe.row_of[rp]
    assert (A != B[perm][:, perm]).nnz == 0 and np.array_equal(a[3], b[3][perm])
    assert all(np.all(np.diff(a[1][a[0][r]:a[0][r + 1]]) > 0) for r in range(n))
    # row by row of cells: the cell index never decreases along the rows
    ps = cells.particles
    size = 2.0 * cells.h
    cx = np.floor((ps.x[rp] - ps.x.min()) / size)
    cy = np.floor((ps.y[rp] - ps.y.min()) / size)
    assert np.all(np.diff(cy * (cx.max() + 1) + cx) >= 0)

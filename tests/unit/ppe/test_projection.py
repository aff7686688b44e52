"""The exact projection's operators (mfisph.ppe.projection): the gradient is the divergence's
adjoint, the renormalised rows and the wall extrapolation are exact for linear pressures, and a
step's corrected velocity meets the source to round-off."""

import dataclasses

import numpy as np
from conftest import SCENES

from mfisph import load_scene
from mfisph.physics.operators import velocity_divergence
from mfisph.ppe.projection import divergence_operator, gradient_operator, solid_extrapolation
from mfisph.simulation.model import Diagnostics, Model

G = 9.81


def model(scene="still_tank", dx=0.04, jitter=0.2, **numerics):
    sc = load_scene(SCENES / f"{scene}.yaml").with_run_options(dx=dx, turbulence="off")
    num = sc.numerics.replace(initial_jitter=jitter, projection="exact", **numerics)
    return Model.from_scene(dataclasses.replace(sc, numerics=num))


def operators(m, renormalised=None):
    ps = m.particles
    nb, geom = m.locate("neighbours")
    rx, ry, w, dwr = geom
    ren = np.zeros(ps.n, dtype=bool) if renormalised is None else renormalised
    D = divergence_operator(*nb, rx, ry, dwr, ps.vol, ps.nfluid)
    Gr = gradient_operator(*nb, rx, ry, dwr, ps.vol, ps.nfluid, ren)
    return ps, nb, geom, D, Gr


def test_the_gradient_is_minus_the_adjoint_of_the_divergence():
    # sum_a V_a u_a . (G p)_a = -sum_a V_a p_a (D u)_a for any u and p: the pressure force
    # does work only on the divergence the constraint sets
    m = model()
    ps, nb, geom, (Dx, Dy), (Gx, Gy) = operators(m)
    rng = np.random.default_rng(7)
    nf = ps.nfluid
    u, v, p = rng.normal(size=nf), rng.normal(size=nf), rng.normal(size=ps.n)
    work = float(np.sum(ps.vol[:nf] * (u * (Gx @ p) + v * (Gy @ p))))
    div = Dx @ u + Dy @ v
    assert abs(work + float(np.sum(ps.vol * p * div))) < 1e-12 * abs(work)
    # and D is the source's divergence (mfisph.physics.operators.velocity_divergence)
    uu = np.zeros(ps.n)
    vv = np.zeros(ps.n)
    uu[:nf], vv[:nf] = u, v
    ref = velocity_divergence(*nb, geom[0], geom[1], geom[3], ps.vol, uu, vv)
    np.testing.assert_allclose(div, ref, rtol=1e-12, atol=1e-12 * np.abs(ref).max())


def test_renormalised_rows_are_exact_for_a_linear_pressure_where_the_plain_form_is_not():
    m = model(jitter=0.1)
    ps = m.particles
    top = ps.kind == 0
    top &= ps.y > ps.y[top].max() - 0.5 * m.dx  # the fluid's top row: truncated support
    ps_, nb, geom, _, (Gx, Gy) = operators(m, renormalised=top)
    _, _, _, _, (Px, Py) = operators(m)
    p = 3.0 * ps.x - 1000.0 * G * ps.y + 50.0
    rows = top[:ps.nfluid]
    np.testing.assert_allclose((Gx @ p)[rows], 3.0, atol=1e-8)
    np.testing.assert_allclose((Gy @ p)[rows], -1000.0 * G, rtol=1e-10)
    # the volume-symmetric form on a truncated support misses rho g by tens of per cent
    assert np.all(np.abs((Py @ p)[rows] / (-1000.0 * G) - 1.0) > 0.2)


def test_walls_take_the_hydrostatic_pressure_of_the_fluid_next_to_them():
    m = model(jitter=0.1)
    ps = m.particles
    nb, geom = m.locate("neighbours")
    rx, ry, w, dwr = geom
    S, c = solid_extrapolation(*nb, rx, ry, w, ps.rho0, ps.nfluid, (0.0, -G))
    H = 0.2
    exact = 1000.0 * G * (H - ps.y)
    p = S @ exact[:ps.nfluid] + c
    seen = np.asarray(S.sum(axis=1)).ravel() > 0  # solid particles with fluid in range
    assert seen[ps.nfluid:].sum() > 50
    np.testing.assert_allclose(p[seen], exact[seen], rtol=1e-10, atol=1e-9)
    assert np.all(p[~seen] == 0.0)


def test_the_corrected_velocity_meets_the_source_to_round_off():
    # one step split into its operations: after the correction, D u = D u* - dt * source on
    # every fluid row of the system (the compact PPE leaves ~20 % of div u* in a still tank)
    m = model(dx=0.02, jitter=0.1)
    ps = m.particles
    dt = m.time_step(1.0)[0]
    m.predict(dt, Diagnostics())
    nb, geom = m.locate("neighbours")
    n_star, _, surface = m.densities(nb, geom)
    src = m.surface.compatible(m.source.rhs(ps, nb, geom, n_star, dt), ps)
    u_star, v_star = ps.u.copy(), ps.v.copy()
    m.solve_pressure(nb, geom, n_star, surface, dt)
    m.correct(nb, geom, surface, dt)
    nf = ps.nfluid

    def div(u, v):
        uu, vv = np.zeros(ps.n), np.zeros(ps.n)
        uu[:nf], vv[:nf] = u[:nf], v[:nf]
        return velocity_divergence(*nb, geom[0], geom[1], geom[3], ps.vol, uu, vv)[:nf]

    rows = ~surface[:nf]
    d_star = div(u_star, v_star)
    want = d_star - dt * src[:nf]
    got = div(ps.u, ps.v)
    scale = np.abs(d_star[rows]).max()
    assert scale > 0
    np.testing.assert_allclose(got[rows], want[rows], atol=1e-9 * scale)
    assert not np.allclose(d_star[rows], want[rows])  # the pressure did act

"""The PPE solver comparison: the symmetric (Galerkin) form it times, and every route's answer."""

import numpy as np
import scipy.sparse.linalg as spla
from conftest import SCENES

from mfisph.case.particles import KIND_DUMMY, KIND_WALL
from mfisph.ppe.amg import Hierarchy
from mfisph.studies import ppe_routes as pr


def _captured(n=3):
    return pr.capture(SCENES / "lock_exchange.yaml", 0.04, 0.05, n, turbulence="off",
                      numerics=pr.DIRICHLET)


def test_symmetric_form_is_symmetric_and_keeps_the_fluid_rows():
    """Q^T V A Q is symmetric; a fluid row whose support holds no dummy is today's row
    times the particle volume (the Galerkin sum only changes the wall rows); P = 0 rows stay
    identity rows; interior rows annihilate a constant pressure."""
    systems, model = _captured(1)
    ps, row_of = model.particles, model.ppe.row_of
    rec = systems[0]
    A, b = pr.csr(rec["csr"])
    G, g = pr.symmetric_system(rec, ps, row_of)
    assert abs(G - G.T).max() < 1e-12 * abs(G).max()
    assert abs(A - A.T).max() > 1e-6 * abs(A).max()  # today's matrix is not symmetric
    offsets, nbr = rec["offsets"], rec["nbr"]
    vol = ps.vol[0]
    checked = 0
    for a in range(ps.nfluid):
        nb = nbr[offsets[a]:offsets[a + 1]]
        if rec["surface"][a] or np.any(ps.kind[nb] == KIND_DUMMY):
            continue
        r = row_of[a]
        np.testing.assert_allclose(G[r].toarray(), vol * A[r].toarray(), rtol=1e-12,
                                   atol=1e-12 * abs(G).max())
        np.testing.assert_allclose(g[r], vol * b[r], rtol=1e-12)
        checked += 1
    assert checked > 50
    fixed = row_of[np.flatnonzero(rec["surface"] & (ps.kind != KIND_DUMMY))]
    assert fixed.size > 0
    for r in fixed:
        assert G[r].nnz == 1 and g[r] == 0.0
    # rows (wall rows with their dummies included) with no P = 0 particle in any member's
    # support: a constant pressure has no Laplacian
    owner = np.where(ps.kind == KIND_DUMMY, ps.parent, np.arange(ps.n))
    pair_a = owner[np.repeat(np.arange(ps.n), np.diff(offsets))]
    pair_b = owner[nbr]
    near_fixed = np.unique(row_of[pair_a[rec["surface"][pair_b]]])
    interior = np.setdiff1d(np.arange(G.shape[0]), np.union1d(fixed, near_fixed))
    walls = row_of[np.flatnonzero(ps.kind == KIND_WALL)]
    assert np.intersect1d(interior, walls).size > 20
    sums = np.asarray(G[interior].sum(axis=1)).ravel()
    assert np.abs(sums).max() < 1e-9 * G.diagonal().max()


def test_every_route_reaches_the_direct_solution():
    """Each route meets the true-residual tolerance on every captured system, and CG on the
    symmetric form and BiCGSTAB on today's matrix agree with SuperLU on their own systems."""
    systems, model = _captured(3)
    plain = [pr.csr(r["csr"]) for r in systems]
    sym = [pr.symmetric_system(r, model.particles, model.ppe.row_of) for r in systems]
    rows = pr.compare(plain, sym, systems[0]["guess"], model.numerics.ppe_amg_theta,
                      rtol=1e-8)
    assert {r["route"] for r in rows} == {"bicgstab_amg", "bicgstab_amg_extrapolated",
                                         "bicgstab_amg_full", "bicgstab_amg_adjoint",
                                         "bicgstab_amg_py", "cg_amg_symmetric",
                                         "bicgstab_lu_stale"}
    for r in rows:
        assert r["worst_true_residual"] <= 1e-7, r
        assert r["iterations_per_solve"] > 0
    G, g = pr.symmetric_system(systems[-1], model.particles, model.ppe.row_of)
    vcycle = pr._vcycle_operator(Hierarchy(G, theta=0.1, symmetric=True))
    x, its, res, _ = pr._krylov(spla.cg, G, g, np.zeros_like(g), vcycle, 1e-10, 200)
    direct = spla.spsolve(G.tocsc(), g)
    assert res <= 1e-10
    np.testing.assert_allclose(x, direct, rtol=0, atol=1e-7 * np.abs(direct).max())


def test_amg_settings_all_converge_and_filtering_narrows_the_coarse_levels():
    """Every compared AMG setting meets the tolerance on the captured systems (pyamg counts
    an iteration it stops at), and the filtered prolongation has a lower operator complexity
    than the full one on the same matrix."""
    systems, _ = _captured(2)
    plain = [pr.csr(r["csr"]) for r in systems]
    x_first = systems[0]["guess"]
    if x_first is None:
        x_first = np.zeros(plain[0][1].shape[0])
    names = ("production (filtered)", "full prolongation smoothing", "Jacobi smoother")
    rows = {r["setting"]: r for r in pr.amg_settings(
        plain, x_first, 1e-8, settings={n: pr.AMG_SETTINGS[n] for n in names})}
    assert set(rows) == set(names)
    for r in rows.values():
        assert 0 < r["iterations_per_solve"] < 200
        # a V(1,1) cycle reads the fine matrix at least three times (two sweeps, residual)
        assert r["vcycle_products"] >= 3.0
        assert r["fine_products_per_solve"] >= 8 * r["iterations_per_solve"]
    assert (rows["production (filtered)"]["operator_complexity"]
            <= rows["full prolongation smoothing"]["operator_complexity"])


def test_symmetric_form_refuses_extrapolated_surface_rows():
    """The Galerkin form keeps P = 0 identity rows; systems with the extrapolated surface rows
    (the default) have none, so it says so instead of returning another discretisation."""
    import pytest

    systems, model = pr.capture(SCENES / "lock_exchange.yaml", 0.04, 0.05, 1, turbulence="off")
    with pytest.raises(ValueError, match="free_surface_pressure = dirichlet"):
        pr.symmetric_system(systems[0], model.particles, systems[0]["row_of"])

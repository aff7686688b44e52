"""The PPE assembly (eq 7, 12) and its compiled AMG-BiCGSTAB solve."""

import numpy as np
import pytest
import scipy.sparse as sp
import scipy.sparse.linalg as spla
from conftest import SCENES

from mfisph import load_scene
from mfisph.case.particles import KIND_DUMMY
from mfisph.physics.kernels import KERNELS
from mfisph.physics.neighbours import find_neighbours
from mfisph.physics.operators import pair_geometry
from mfisph.ppe.amg import Hierarchy, smoothed_aggregation
from mfisph.ppe.pressure import PressureSolver, assemble, wall_members
from mfisph.simulation.model import Model


def _system(dx=0.02, source=None, surface_rows=(), symmetric=False):
    scene = load_scene(SCENES / "lock_exchange.yaml").with_run_options(dx=dx)
    m = Model.from_scene(scene)
    ps = m.particles
    nb = find_neighbours(ps.x, ps.y, 2 * m.h)
    geom = pair_geometry(ps.x, ps.y, *nb, m.h, KERNELS[m.numerics.kernel])
    rng = np.random.default_rng(3)
    src = rng.normal(size=ps.n) if source is None else source
    dirichlet = np.zeros(ps.n, dtype=bool)
    dirichlet[list(surface_rows)] = True
    ip, ix, data, rhs = assemble(*nb, geom[3], ps.vol, ps.rho, ps.kind, ps.parent, m.ppe.row_of,
                                 dirichlet, src, m.ppe.row_particle.shape[0], m.ppe.row_particle,
                                 np.zeros(ps.n), *wall_members(ps, symmetric))
    A = sp.csr_matrix((data, ix, ip), shape=(rhs.shape[0],) * 2)
    return m, A, rhs, dirichlet


def test_csr_rows_sorted_unique_and_laplacian_annihilates_constants():
    """Every row's columns ascend with no repeats; away from walls and P = 0 rows each row
    sums to zero (a constant pressure has no Laplacian) and the one-fluid block is
    symmetric, as eq 12 with the pair-mean density is."""
    m, A, _, _ = _system()
    for r in range(A.shape[0]):
        cols = A.indices[A.indptr[r]:A.indptr[r + 1]]
        assert np.all(np.diff(cols) > 0)
    ps = m.particles
    nf = ps.nfluid
    # fluid rows whose neighbours are all fluid: zero row sum
    off = find_neighbours(ps.x, ps.y, 2 * m.h)
    interior = [a for a in range(nf) if np.all(off[1][off[0][a]:off[0][a + 1]] < nf)]
    assert len(interior) > 100
    sums = np.asarray(A.sum(axis=1)).ravel()
    assert np.abs(sums[interior]).max() < 1e-9 * A.diagonal().max()
    block = A[interior][:, interior]
    assert abs(block - block.T).max() < 1e-9 * A.diagonal().max()


def test_symmetric_system_carries_the_dummies_equations():
    """``ppe_system = symmetric``: each wall row adds the equations of the dummies that
    mirror it (the Galerkin form Q^T A Q of P_dummy = P_wall), which makes the matrix
    symmetric to round-off, where the mirrored one is not; a fluid row with no dummy in its
    support is the same row in both, and every right-hand side is the same (a dummy adds its
    pairs to its wall's row, not its source: it holds no fluid)."""
    m, A, rhs, _ = _system(surface_rows=range(0, 40))
    _, S, rhs_s, _ = _system(surface_rows=range(0, 40), symmetric=True)
    scale = abs(A).max()
    assert abs(A - A.T).max() > 1e-3 * scale
    assert abs(S - S.T).max() < 1e-14 * scale
    ps = m.particles
    off, nbr = find_neighbours(ps.x, ps.y, 2 * m.h)
    no_dummy = [a for a in range(ps.nfluid)
                if not np.any(ps.kind[nbr[off[a]:off[a + 1]]] == KIND_DUMMY)]
    rows = m.ppe.row_of[no_dummy]
    assert abs(A[rows] - S[rows]).max() == 0.0
    ptr, _ = wall_members(ps, True)
    walls = np.flatnonzero(np.diff(ptr) > 0)
    assert len(walls) > 50
    wall_rows = m.ppe.row_of[walls]
    assert abs(A[wall_rows] - S[wall_rows]).max() > 1e-3 * scale  # the dummies' pairs
    assert np.array_equal(rhs, rhs_s)


def test_cg_on_the_symmetric_system_matches_the_direct_solve():
    """The compiled CG with one V-cycle per iteration (``ppe_system = symmetric``) meets the
    tolerance on the true residual and agrees with SuperLU, from a cold start and from a warm
    one with the hierarchy reused; BiCGSTAB on the same matrix gets the same answer."""
    _, S, rhs, _ = _system(dx=0.01, surface_rows=range(0, 60), symmetric=True)
    exact = spla.spsolve(S.tocsc(), rhs)
    cg = PressureSolver("amg", rtol=1e-8, strength_theta=0.1, filtered=True, cg=True)
    sol = cg.solve_matrix(S, rhs, 0)
    assert sol.residual <= 1e-8 and sol.iterations > 0
    assert np.abs(sol.p - exact).max() < 1e-6 * np.abs(exact).max()
    again = cg.solve_matrix(S, rhs * 1.001, 1)  # warm start, the same hierarchy
    assert not again.rebuilt and again.iterations < sol.iterations
    bicg = PressureSolver("amg", rtol=1e-8, strength_theta=0.1, filtered=True,
                          transpose_restriction=True).solve_matrix(S, rhs, 0)
    assert np.abs(bicg.p - exact).max() < 1e-6 * np.abs(exact).max()


def test_dirichlet_rows_hold_zero_and_decouple():
    m, A, rhs, dirichlet = _system(surface_rows=range(0, 40))
    rows = m.ppe.row_of[np.flatnonzero(dirichlet)]
    for r in rows:
        cols = A.indices[A.indptr[r]:A.indptr[r + 1]]
        assert list(cols) == [r] and rhs[r] == 0.0
    # no other row couples to a P = 0 row
    Acoo = A.tocoo()
    off_diag = Acoo.row != Acoo.col
    assert not np.isin(Acoo.col[off_diag], rows).any()
    assert np.all(m.particles.kind[m.ppe.row_particle] != KIND_DUMMY)


@pytest.mark.parametrize("filtered", [False, True])
@pytest.mark.parametrize("symmetric", [False, True])
def test_setup_equals_pyamgs_smoothed_aggregation(symmetric, filtered):
    """The CSR set-up builds the hierarchy of pyamg's own smoothed_aggregation_solver with the
    solver's options, on a PPE matrix with walls and P = 0 rows: bitwise with the full
    prolongation smoothing (the same products on the same operands); with the filtered one
    (pyamg's ``filter_entries``) the same sparsity and values to round-off (pyamg projects
    the update onto U B = 0 in compiled code, the set-up here in NumPy), and fewer non-zeros
    on every coarse level than the full smoothing."""
    import pyamg

    _, A, _, _ = _system(dx=0.01, surface_rows=range(0, 60))
    if symmetric:
        A = ((A + A.T) * 0.5).tocsr()
    smooth = {"omega": 4.0 / 3.0, "weighting": "local"}
    if filtered:
        smooth["filter_entries"] = True
    ml = pyamg.smoothed_aggregation_solver(
        A, symmetry="symmetric" if symmetric else "nonsymmetric", max_coarse=50,
        strength=("symmetric", {"theta": 0.1}), smooth=("jacobi", smooth))
    As, Ps, Rs = smoothed_aggregation(A, 0.1, 50, symmetric, filtered=filtered)
    tol = 1e-12 if filtered else 0.0
    assert len(As) == len(ml.levels) >= 3
    for lv, level in enumerate(ml.levels):
        ref = level.A.tocsr()
        assert ref.nnz == As[lv].nnz
        assert abs(ref - As[lv]).max() <= tol * abs(ref).max()
        if lv < len(Ps):
            assert abs(level.P.tocsr() - Ps[lv]).max() <= tol
            assert abs(level.R.tocsr() - Rs[lv]).max() <= tol
    if filtered:
        full, _, _ = smoothed_aggregation(A, 0.1, 50, symmetric)
        assert all(a.nnz < b.nnz for a, b in zip(As[1:], full[1:]))


def test_presmoothing_from_zero_equals_the_full_sweep():
    """The V-cycle's first sweep on each level skips what multiplies the zero start: on the
    fine level (columns ascending) and on the Galerkin coarse levels (columns unsorted) it
    gives the full Gauss-Seidel sweep's values bitwise, block-parallel and sequential."""
    from mfisph.ppe.amg import _PARALLEL_ROWS, _gauss_seidel, _gauss_seidel_from_zero, _operator

    _, A, _, _ = _system(dx=0.005, surface_rows=range(0, 120))
    assert A.shape[0] > _PARALLEL_ROWS  # the fine level takes the block-parallel path
    h = Hierarchy(A, theta=0.1, filtered=True)
    lv = h.levels()
    tot = int(h.vo[-1])
    b = np.random.default_rng(5).normal(size=tot)
    unsorted = 0
    for level in range(h.n_levels - 1):
        ap, ai, ad = _operator(lv, level)
        o, n = int(h.vo[level]), int(h.vo[level + 1] - h.vo[level])
        rows_sorted = all(np.all(np.diff(ai[ap[i]:ap[i + 1]]) > 0) for i in range(n))
        unsorted += not rows_sorted
        full, xold = np.zeros(tot), np.zeros(tot)
        _gauss_seidel(ap, ai, ad, lv.diag, full, xold, b, o, n, True)
        fast = np.full(tot, np.nan)
        fast[:o] = 0.0
        fast[o + n:] = 0.0
        _gauss_seidel_from_zero(ap, ai, ad, lv.diag, fast, b, o, n, level == 0)
        assert np.array_equal(fast[o:o + n], full[o:o + n]), level
    assert unsorted > 0  # the coarse path without the sorted shortcut is exercised


@pytest.mark.parametrize("filtered", [False, True])
@pytest.mark.parametrize("rtol", [1e-6, 1e-10])
def test_amg_solve_matches_direct_solve(rtol, filtered):
    """The compiled AMG-BiCGSTAB reaches the requested true residual and the SuperLU
    answer to that accuracy; a hierarchy refreshed with a perturbed matrix still does."""
    m, A, rhs, _ = _system(dx=0.01, surface_rows=range(0, 60))
    exact = spla.spsolve(A.tocsc(), rhs)
    h = Hierarchy(A, theta=0.1, filtered=filtered)
    x, its, res = h.solve(A, rhs, np.zeros_like(rhs), rtol, 200)
    assert its > 0
    assert np.linalg.norm(A @ x - rhs) <= 1.01 * rtol * np.linalg.norm(rhs)
    cond_scale = np.linalg.norm(exact)
    assert np.linalg.norm(x - exact) < 1e4 * rtol * cond_scale
    B = A.copy()
    B.data *= 1.0 + 0.05 * np.random.default_rng(0).uniform(-1, 1, B.data.shape)
    h.refresh(B)
    y, its2, res2 = h.solve(B, rhs, x, rtol, 200)
    assert its2 >= 0 and np.linalg.norm(B @ y - rhs) <= 1.01 * rtol * np.linalg.norm(rhs)


def test_solver_rebuild_schedule_and_failure():
    """Rebuilds happen on the schedule only; a solve that cannot reach the tolerance raises
    (as does a singular system: with no P = 0 row the pressure is defined up to a constant
    and a random right-hand side has no solution -- the solver says so, it does not return
    garbage)."""
    m, A, rhs, _ = _system(surface_rows=range(0, 40))
    s = PressureSolver("amg", 1e-8, 200, rebuild_every=5)
    for step in range(12):
        sol = s.solve(A.indptr, A.indices, A.data, rhs, step)
        assert sol.rebuilt == (step % 5 == 0)
        assert s.rebuild_due(step) == (step % 5 == 0)
    assert s.rebuilds == 3
    s = PressureSolver("amg", 1e-14, 1, rebuild_every=5)  # cannot converge in one iteration
    from mfisph.ppe.pressure import PressureSolveError

    with pytest.raises(PressureSolveError, match="relative residual"):
        s.solve(A.indptr, A.indices, A.data, rhs, 0)
    _, A0, rhs0, _ = _system()  # no Dirichlet row: singular
    with pytest.raises(PressureSolveError, match="relative residual"):
        PressureSolver("amg", 1e-8, 50).solve(A0.indptr, A0.indices, A0.data, rhs0, 0)

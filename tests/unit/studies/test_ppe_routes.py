"""The PPE solver comparison: the symmetric form it times, and every route's answer."""

import numpy as np
import scipy.sparse.linalg as spla
from conftest import SCENES

from mfisph.case.particles import KIND_DUMMY
from mfisph.ppe.pressure import PressureSolver
from mfisph.studies import ppe_routes as pr


def _captured(n=3):
    return pr.capture(SCENES / "lock_exchange.yaml", 0.04, 0.05, n, turbulence="off")


def test_the_captured_symmetric_form_is_the_same_steps_equation():
    """The captured symmetric system is symmetric where the assembled one is not, with the
    same right-hand side and the same rows wherever no dummy is in a fluid particle's
    support: only the wall rows differ (``ppe_system = symmetric``)."""
    systems, model = _captured(1)
    ps = model.particles
    A, b = pr.csr(systems[0]["csr"])
    S, s = pr.csr(systems[0]["sym_csr"])
    assert abs(S - S.T).max() < 1e-14 * abs(S).max()
    assert abs(A - A.T).max() > 1e-6 * abs(A).max()
    assert np.array_equal(b, s)
    nb, _ = model.locate("neighbours")
    offsets, nbr = nb
    rows = [model.ppe.row_of[a] for a in range(ps.nfluid)
            if not np.any(ps.kind[nbr[offsets[a]:offsets[a + 1]]] == KIND_DUMMY)]
    assert len(rows) > 50
    assert abs(A[rows] - S[rows]).max() < 1e-9 * abs(A).max()


def test_every_route_reaches_the_direct_solution():
    """Each route meets the true-residual tolerance on every captured system, and the
    compiled CG on the symmetric form agrees with SuperLU on its own system."""
    systems, model = _captured(3)
    plain = [pr.csr(r["csr"]) for r in systems]
    sym = [pr.csr(r["sym_csr"]) for r in systems]
    rows = pr.compare(plain, sym, systems[0]["guess"], model.numerics.ppe_amg_theta,
                      rtol=1e-8)
    assert {r["route"] for r in rows} == {"bicgstab_amg", "bicgstab_amg_extrapolated",
                                         "bicgstab_amg_full", "bicgstab_amg_adjoint",
                                         "cg_amg_symmetric", "bicgstab_lu_stale"}
    for r in rows:
        assert r["worst_true_residual"] <= 1e-7, r
        assert r["iterations_per_solve"] > 0
        # a start that solved nothing would leave the whole right-hand side; the run's
        # previous solution leaves less, the exact solution none
        assert 0.0 < r["previous_solution_residual_median"] < 1.0
    S, s = sym[-1]
    sol = PressureSolver("amg", rtol=1e-10, strength_theta=0.1, filtered=True,
                         cg=True).solve_matrix(S, s, 0)
    direct = spla.spsolve(S.tocsc(), s)
    assert sol.residual <= 1e-10
    np.testing.assert_allclose(sol.p, direct, rtol=0, atol=1e-7 * np.abs(direct).max())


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

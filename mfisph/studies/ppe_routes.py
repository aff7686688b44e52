"""PPE solver routes compared on the systems of a real run (``mfisph ppe-bench``).

The run's own solver (:class:`~mfisph.ppe.pressure.PressureSolver`: smoothed-aggregation
AMG preconditioning compiled BiCGSTAB, hierarchy reused and refreshed, warm start) is timed
on a sequence of captured PPE systems against the routes issue 10 asks about:

``bicgstab_amg``
    the production solver, compiled end to end (two V-cycles per iteration);
``bicgstab_amg_full`` (or ``_filtered``), ``bicgstab_amg_adjoint`` (or ``_transpose``)
    the same with the other prolongation smoothing (``ppe_amg_prolongation``), and with the
    other restriction (``ppe_amg_restriction``);
``cg_amg_symmetric``
    the compiled CG with one V-cycle of the symmetric hierarchy per iteration on the
    *symmetric* PPE of the same step, as ``ppe_system = symmetric`` assembles it (each wall
    row also carries the pairs of the dummies that mirror it);
``bicgstab_lu_stale``
    SuperLU of the first system of the block as the preconditioner of BiCGSTAB for the
    following ones (a sparse factorisation every k steps);
``bicgstab_amg_extrapolated``
    the production solver started from 2 p(n-1) - p(n-2) instead of p(n-1).

Every route is judged on the true relative residual ||b - A p|| / ||b|| <= ``rtol``; the
captured systems are the run's (the scene's own numerics), so the iteration counts are the
run's too.
"""

from __future__ import annotations

import time

import numpy as np
import scipy.sparse as sp
import scipy.sparse.linalg as spla

from mfisph.defaults import Numerics
from mfisph.io.tables import write_rows


def capture(scene_path, dx, t_capture, n_systems, turbulence="on", numerics=None):
    """Run the scene (with the ``numerics`` overrides, a dict) to ``t_capture`` (s) and record
    ``n_systems`` PPE systems from the next scheduled hierarchy rebuild on:
    a list of dicts with the CSR system as assembled, the same step's symmetric form
    (``ppe_system = symmetric``'s assembly of the same pairs, flags and source) and the
    solver's warm start. Returns (systems, model)."""

    from mfisph.case.scene import load_scene
    from mfisph.ppe.pressure import assemble as assemble_rows
    from mfisph.ppe.pressure import wall_members
    from mfisph.simulation.model import Model

    scene = load_scene(scene_path).with_run_options(dx=dx, turbulence=turbulence)
    scene = scene.with_numerics(**(numerics or {}))
    model = Model.from_scene(scene)
    systems = []
    t = [0.0]
    assemble = model.ppe.assemble

    members = wall_members(model.particles, True)

    def recording(ps, nb, geom, surface, source, step):
        system = assemble(ps, nb, geom, surface, source, step)
        # from a scheduled rebuild on, as the run's hierarchy sees them (the rows keep
        # their numbering until the next one: ``ppe_row_order``)
        if systems or (t[0] >= t_capture and model.ppe.solver.rebuild_due(step)):
            if len(systems) < n_systems:
                ppe = model.ppe
                dirichlet, extra = ppe.surface_rows.rows(ps, nb, geom, surface)
                sym = assemble_rows(*nb, geom[3], ps.vol, ps.rho, ps.kind, ps.parent,
                                    ppe.row_of, dirichlet, source, ppe.row_particle.shape[0],
                                    ppe.row_particle, extra, *members)
                guess = ppe.solver.guess
                systems.append({"csr": tuple(a.copy() for a in system), "sym_csr": sym,
                                "guess": None if guess is None else guess.copy()})
        return system

    model.ppe.assemble = recording
    while len(systems) < n_systems:
        dt, _ = model.time_step(10.0)
        model.step(dt)
        t[0] += dt
    model.ppe.assemble = assemble
    return systems, model


def csr(system):
    indptr, indices, data, rhs = system
    n = rhs.shape[0]
    return sp.csr_matrix((data, indices, indptr), shape=(n, n)), rhs


def _true_residual(A, b, x):
    return float(np.linalg.norm(b - A @ x) / np.linalg.norm(b))


def _krylov(method, A, b, x0, M, rtol, maxiter):
    """SciPy's CG / BiCGSTAB until the *true* residual meets rtol (restarting, as the
    production solver does). Returns (x, iterations, true residual, preconditioner calls)."""
    calls = [0]

    def counted(v):
        calls[0] += 1
        return M.matvec(v)

    iterations = [0]

    def step(_xk):
        iterations[0] += 1

    Mc = spla.LinearOperator(A.shape, matvec=counted)
    x = np.array(x0, dtype=float, copy=True)
    for _ in range(5):
        x, _ = method(A, b, x0=x, rtol=rtol, maxiter=maxiter - iterations[0], M=Mc,
                      callback=step)
        its = iterations[0]
        res = _true_residual(A, b, x)
        if res <= rtol or its >= maxiter:
            break
    return x, its, res, calls[0]


def _sequence(matrices, x_first, solve):
    """Solve the captured sequence in order, each from the previous solution (the start the
    run uses): ``solve(k, A, b, history) -> (x, iterations, true residual, preconditioner
    calls)``. Returns the per-system iterations, calls and residuals, the total time (s) and
    the relative residual the previous solution leaves in each system (the start of every
    route but the extrapolated one), taken outside the timer."""
    hist, its, calls, res, start_residual, total = [x_first], [], [], [], [], 0.0
    for k, (A, b) in enumerate(matrices):
        start_residual.append(_true_residual(A, b, hist[-1]))
        t0 = time.perf_counter()
        x, n_it, r, n_calls = solve(k, A, b, hist)
        total += time.perf_counter() - t0
        hist.append(x)
        its.append(n_it)
        calls.append(n_calls)
        res.append(r)
    return its, calls, res, total, start_residual


def compare(plain, sym, x_first, theta, rtol, maxiter=200, filtered=True, transpose=True):
    """Time each route over the captured sequence -- ``plain``: the systems as assembled,
    ``sym``: their symmetric forms, each a list of (matrix, rhs) -- with the hierarchy or
    factor built on the first system and refreshed or reused for the rest, as the run does
    (``filtered``, ``transpose``: the run's ``ppe_amg_prolongation`` and
    ``ppe_amg_restriction``). Returns one row per route."""
    from mfisph.ppe.amg import Hierarchy

    rows = []

    def record(route, matrix, setup, result, note):
        its, pcalls, res, seconds, start_residual = result
        rows.append({"route": route, "matrix": matrix, "systems": len(plain),
                     "previous_solution_residual_median": float(np.median(start_residual)),
                     "iterations_per_solve": float(np.mean(its)),
                     "preconditioner_calls_per_solve": float(np.mean(pcalls)),
                     "ms_per_solve": 1e3 * seconds / len(plain),
                     "setup_ms": 1e3 * setup, "worst_true_residual": float(max(res)),
                     "note": note})

    def timed(build):
        t0 = time.perf_counter()
        made = build()
        return made, time.perf_counter() - t0

    # the production solver, the same with an extrapolated start, with the other
    # prolongation smoothing (full when the run filters, filtered when it does not) and with
    # the other restriction (P^T or the smoothed adjoint)
    other_restriction = "adjoint" if transpose else "transpose"
    for route, extrapolate, filt, trans in (
            ("bicgstab_amg", False, filtered, transpose),
            ("bicgstab_amg_extrapolated", True, filtered, transpose),
            ("bicgstab_amg_" + ("full" if filtered else "filtered"), False, not filtered,
             transpose),
            ("bicgstab_amg_" + other_restriction, False, filtered, not transpose)):
        h, setup = timed(lambda f=filt, t=trans: Hierarchy(plain[0][0], theta=theta,
                                                           filtered=f, symmetric=t))

        def production(k, A, b, hist, h=h, extrapolate=extrapolate):
            x0 = 2 * hist[-1] - hist[-2] if extrapolate and len(hist) > 1 else hist[-1]
            if k:
                h.refresh(A)
            x, n_it, _ = h.solve(A, b, x0, rtol, maxiter)
            return x, n_it, _true_residual(A, b, x), 2 * n_it

        record(route, "mirrored dummies", setup, _sequence(plain, x_first, production),
               "compiled, 2 V-cycles per iteration, "
               + ("filtered" if filt else "full") + " prolongation smoothing, restriction "
               + ("P^T" if trans else "the smoothed adjoint"))

    # CG on the symmetric form of the same steps, one V-cycle of the symmetric hierarchy
    h, setup = timed(lambda: Hierarchy(sym[0][0], theta=theta, symmetric=True,
                                       filtered=filtered))

    def cg(k, A, b, hist, h=h):
        if k:
            h.refresh(A)
        x, n_it, _ = h.solve(A, b, hist[-1], rtol, maxiter, cg=True)
        return x, n_it, _true_residual(A, b, x), n_it

    record("cg_amg_symmetric", "symmetric (wall rows carry their dummies' pairs)", setup,
           _sequence(sym, x_first, cg), "compiled, 1 V-cycle per iteration, "
           + ("filtered" if filtered else "full") + " prolongation smoothing, restriction P^T")

    # a sparse factorisation of the first system, reused as the preconditioner
    lu, setup = timed(lambda: spla.splu(plain[0][0].tocsc()))
    M = spla.LinearOperator(plain[0][0].shape, matvec=lu.solve)
    record("bicgstab_lu_stale", "mirrored dummies", setup,
           _sequence(plain, x_first,
                     lambda k, A, b, hist: _krylov(spla.bicgstab, A, b, hist[-1], M, rtol,
                                                   maxiter)),
           f"SuperLU of the first system (fill {lu.L.nnz + lu.U.nnz} non-zeros)")
    return rows


_SETTINGS_BASE = {
    "symmetry": "nonsymmetric", "max_coarse": 50,
    "strength": ("symmetric", {"theta": Numerics().ppe_amg_theta}),
    "aggregate": "standard",
    "smooth": ("jacobi", {"omega": 4.0 / 3.0, "weighting": "local", "filter_entries": True}),
    "presmoother": ("gauss_seidel", {"sweep": "forward"}),
    "postsmoother": ("gauss_seidel", {"sweep": "backward"}),
}
"""pyamg's options for the production hierarchy (``ppe_amg_prolongation = filtered``, the
default theta, ``Hierarchy``'s coarsest size and ``smoothed_aggregation``'s weight 4/3, V(1,1)
with forward Gauss-Seidel down and backward up, as the compiled V-cycle)."""

AMG_SETTINGS = {
    "production (filtered)": {},
    "full prolongation smoothing": {
        "smooth": ("jacobi", {"omega": 4.0 / 3.0, "weighting": "local"})},
    "theta 0.05": {"strength": ("symmetric", {"theta": 0.05})},
    "theta 0.08": {"strength": ("symmetric", {"theta": 0.08})},
    "theta 0.12": {"strength": ("symmetric", {"theta": 0.12})},
    "evolution strength": {"strength": ("evolution", {})},
    "lloyd aggregation": {"aggregate": ("lloyd", {"ratio": 0.1})},
    "unsmoothed aggregation": {"smooth": None},
    "energy-minimising prolongation": {"smooth": ("energy", {"maxiter": 4})},
    "prolongation omega 1": {
        "smooth": ("jacobi", {"omega": 1.0, "weighting": "local", "filter_entries": True})},
    "symmetric Gauss-Seidel V(1,1)": {
        "presmoother": ("gauss_seidel", {"sweep": "symmetric"}),
        "postsmoother": ("gauss_seidel", {"sweep": "symmetric"})},
    "Jacobi smoother": {"presmoother": ("jacobi", {"omega": 2.0 / 3.0}),
                        "postsmoother": ("jacobi", {"omega": 2.0 / 3.0})},
    "Chebyshev smoother": {"presmoother": ("chebyshev", {"degree": 2}),
                           "postsmoother": ("chebyshev", {"degree": 2})},
    "coarsest level up to 500 rows": {"max_coarse": 500},
}
"""The AMG settings :func:`amg_settings` compares (changes to :data:`_SETTINGS_BASE`)."""

def _smoother_products(option):
    """Work of one smoothing step in products with the level's matrix: a forward or
    backward Gauss-Seidel or a Jacobi sweep reads the matrix once, a symmetric sweep twice;
    a Chebyshev step of degree d makes d + 1 products."""
    name, kw = option
    if name == "chebyshev":
        return kw.get("degree", 3) + 1.0
    return 2.0 if kw.get("sweep") == "symmetric" else 1.0


def vcycle_products(ml, presmoother, postsmoother):
    """Work of one V-cycle of the pyamg hierarchy ``ml`` in products with its finest
    matrix: on every level but the coarsest the pre- and post-smoothing, the residual, the
    restriction and the prolongation (each the non-zeros it reads), on the coarsest a dense
    solve (n^2). Unlike pyamg's ``cycle_complexity`` it counts what each smoother costs."""
    pre, post = _smoother_products(presmoother), _smoother_products(postsmoother)
    work = 0.0
    for lv in ml.levels[:-1]:
        work += (pre + post + 1.0) * lv.A.nnz + lv.P.nnz + lv.R.nnz
    work += ml.levels[-1].A.shape[0] ** 2
    return work / ml.levels[0].A.nnz


def amg_settings(plain, x_first, rtol=1e-6, maxiter=200, settings=None):
    """Compare AMG set-ups on a captured sequence, as pyamg builds and cycles them (so that
    smoothers and aggregations the compiled V-cycle does not have can be tried): the
    hierarchy built on the first system, each later system swapped into its finest level,
    BiCGSTAB from the previous solution to the relative residual ``rtol``. The cost of a
    solve is counted in fine-matrix products: per iteration 2 V-cycles
    (:func:`vcycle_products`) and 2 products with the matrix, so settings compare without
    Python's overhead. Returns one row per setting."""
    import warnings

    import pyamg

    rows = []
    for name, change in (settings or AMG_SETTINGS).items():
        options = {**_SETTINGS_BASE, **change}
        with warnings.catch_warnings():
            warnings.simplefilter("ignore")
            t0 = time.perf_counter()
            ml = pyamg.smoothed_aggregation_solver(plain[0][0], **options)
            setup = time.perf_counter() - t0
            x, its = x_first, []
            for k, (A, b) in enumerate(plain):
                if k:
                    ml.levels[0].A = A
                res = []
                x = ml.solve(b, x0=np.array(x, copy=True), tol=rtol, accel="bicgstab",
                             maxiter=maxiter, residuals=res)
                its.append(len(res) - 1)
        cycle = vcycle_products(ml, options["presmoother"], options["postsmoother"])
        rows.append({"setting": name, "levels": len(ml.levels),
                     "rows_per_level": " ".join(str(lv.A.shape[0]) for lv in ml.levels),
                     "operator_complexity": float(ml.operator_complexity()),
                     "vcycle_products": cycle,
                     "iterations_per_solve": float(np.mean(its)),
                     "fine_products_per_solve": 2.0 * float(np.mean(its)) * (cycle + 1.0),
                     "setup_ms_pyamg": 1e3 * setup})
    return rows


def ppe_routes(scene_path, out_csv, dx=0.005, t_capture=0.5, n_systems=20, repeats=3,
               rtol=1e-8, settings_csv=None, settings_rtol=1e-6):
    """Capture ``n_systems`` consecutive PPE systems of the scene at ``dx`` after
    ``t_capture`` s, then time every route ``repeats`` times; the CSV keeps each route's
    median time (and its iteration counts, which do not vary between repeats).
    ``settings_csv``: also compare the AMG settings of :func:`amg_settings` on the same
    systems (at ``settings_rtol``, the runs' tolerance) and write them there."""
    from threadpoolctl import threadpool_limits

    # one BLAS thread, as a run has: idle OpenBLAS threads spinning beside Numba's doubled
    # the cost of every route on 2 cores
    with threadpool_limits(limits=1, user_api="blas"):
        systems, model = capture(scene_path, dx, t_capture, n_systems)
        plain = [csr(r["csr"]) for r in systems]
        sym = [csr(r["sym_csr"]) for r in systems]
        x_first = systems[0]["guess"]
        if x_first is None:
            x_first = np.zeros(plain[0][1].shape[0])
        theta = model.numerics.ppe_amg_theta
        filtered = model.numerics.ppe_amg_prolongation == "filtered"
        transpose = model.numerics.ppe_amg_restriction == "transpose"
        runs = [compare(plain, sym, x_first, theta, rtol, filtered=filtered,
                        transpose=transpose)
                for _ in range(repeats)]
        if settings_csv is not None:
            write_rows(amg_settings(plain, x_first, settings_rtol), settings_csv,
                       first="setting")
    rows = []
    for i, row in enumerate(runs[0]):
        row = dict(row)
        row["ms_per_solve"] = float(np.median([r[i]["ms_per_solve"] for r in runs]))
        row["setup_ms"] = float(np.median([r[i]["setup_ms"] for r in runs]))
        row.update(dx=dx, t_capture=t_capture, unknowns=int(systems[0]["csr"][3].shape[0]),
                   nonzeros=int(systems[0]["csr"][1].shape[0]), rtol=rtol, repeats=repeats)
        rows.append(row)
    write_rows(rows, out_csv, first="route")
    return rows

"""The unified pressure Poisson equation (paper eq 7 with the eq-12 Laplacian) and its solve.

One equation for every fluid and for the wall particles (paper 4.1):

    div(grad P / rho)_a = (n0 - n*_a) / (n0 dt^2)

with the eq-12 Laplacian sum_b V_b 4/(rho_a + rho_b) (P_a - P_b) F_ab. This is eq 12 with the
neighbour mass m_b = rho_b V_b replaced by the pair mean (rho_a + rho_b)/2 V_b: identical for
one fluid, and symmetric in a and b at an interface. The source uses the number density n
(Hu & Adams 2006) instead of the mass sum of eq 10, whose smearing across an interface would
read as compression and make spurious interface pressure.

The rows are fixed for a whole run: every fluid and wall particle, in particle order.
Free-surface particles (paper 4.2) are Dirichlet rows, P = 0: their row keeps only its
diagonal and their column is dropped from the other rows (P = 0 is known); with
``free_surface_pressure = extrapolated`` they are full rows whose missing neighbours add to the
diagonal (:class:`~mfisph.physics.terms.ExtrapolatedSurface`), and only the dry wall particles
hold P = 0. Keeping them as
rows, rather than removing them, keeps the matrix size constant as the surface moves, so
one AMG hierarchy serves many steps (:class:`PressureSolver`). Dummy particles behind the
wall are not unknowns: they mirror their wall parent's pressure (Shao & Lo 2003), so their
coefficient is added to the parent's column.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
import scipy.sparse as sp
import scipy.sparse.linalg as spla
from numba import njit, prange

from mfisph.case.particles import KIND_DUMMY
from mfisph.ppe.amg import Hierarchy


class PressureSolveError(RuntimeError):
    """The PPE solve did not converge; carries the residual and iteration count."""

    def __init__(self, message, residual=np.nan, iterations=-1):
        super().__init__(message)
        self.residual = residual
        self.iterations = iterations


@njit(cache=True, parallel=True)
def assemble(offsets, nbr, dwr, vol, rho, kind, parent, row_of, dirichlet, source, nrows,
             row_particle, extra_diag, member_ptr, members):
    """The PPE (eq 7 with the eq-12 Laplacian) as CSR arrays and right-hand side.

    ``source`` is the right-hand side of eq 7, div(grad P / rho) = source (1/s^2), per
    particle; ``dirichlet`` marks the particles held at P = 0; ``extra_diag`` (m^3/kg per
    m^2, zero in the bulk) is added to each row's diagonal: the missing neighbours of a
    free-surface row whose pressure is extrapolated
    (:class:`~mfisph.physics.terms.ExtrapolatedSurface`). The row of particle a also carries
    the pairs of the particles ``members[member_ptr[a]:member_ptr[a + 1]]`` (the dummies
    that mirror a wall particle, ``ppe_system = symmetric``; none with ``mirrored``), not
    their sources: a dummy holds no fluid, so nothing compresses there; as every particle has
    the same volume dx^2, the pair coefficients are symmetric and so is that matrix. Returns
    (indptr, indices, data, rhs) with sorted, duplicate-free columns in every row (dummies of
    one wall particle are merged into its column), ready for ``scipy.sparse.csr_matrix``
    without conversion. Sign convention: the matrix is the negative Laplacian, so it has a positive
    diagonal and compression gives a positive pressure.
    """
    bound = np.empty(nrows + 1, dtype=np.int64)
    bound[0] = 0
    for r in range(nrows):
        a = row_particle[r]
        size = offsets[a + 1] - offsets[a] + 1
        for j in range(member_ptr[a], member_ptr[a + 1]):
            d = members[j]
            size += offsets[d + 1] - offsets[d]
        bound[r + 1] = bound[r] + size
    cols = np.empty(bound[nrows], dtype=np.int64)
    vals = np.empty(bound[nrows])
    count = np.empty(nrows, dtype=np.int64)
    rhs = np.empty(nrows)
    for r in prange(nrows):
        a = row_particle[r]
        fixed = dirichlet[a]
        diag = 0.0
        lo = bound[r]
        m = 0
        for j in range(member_ptr[a] - 1, member_ptr[a + 1]):
            e = a
            if j >= member_ptr[a]:
                e = members[j]
            for k in range(offsets[e], offsets[e + 1]):
                b = nbr[k]
                c = -vol[b] * 4.0 / (rho[e] + rho[b]) * dwr[k]
                diag += c
                q = parent[b] if kind[b] == KIND_DUMMY else b
                target = row_of[q]
                if target == r:  # a pair inside this wall particle's column: P_d - P_a = 0
                    diag -= c
                    continue
                if target < 0 or fixed or dirichlet[q]:
                    continue
                # insert (target, -c) into the sorted run cols[lo:lo + m]
                i = m
                while i > 0 and cols[lo + i - 1] > target:
                    i -= 1
                if i > 0 and cols[lo + i - 1] == target:
                    vals[lo + i - 1] -= c
                    continue
                for t in range(m, i, -1):
                    cols[lo + t] = cols[lo + t - 1]
                    vals[lo + t] = vals[lo + t - 1]
                cols[lo + i] = target
                vals[lo + i] = -c
                m += 1
        diag += extra_diag[a]
        i = m
        while i > 0 and cols[lo + i - 1] > r:
            i -= 1
        for t in range(m, i, -1):
            cols[lo + t] = cols[lo + t - 1]
            vals[lo + t] = vals[lo + t - 1]
        cols[lo + i] = r
        vals[lo + i] = diag if diag > 0.0 else 1.0
        count[r] = m + 1
        rhs[r] = 0.0 if fixed else -source[a]
    indptr = np.empty(nrows + 1, dtype=np.int64)
    indptr[0] = 0
    for r in range(nrows):
        indptr[r + 1] = indptr[r] + count[r]
    indices = np.empty(indptr[nrows], dtype=np.int64)
    data = np.empty(indptr[nrows])
    for r in prange(nrows):
        lo = bound[r]
        o = indptr[r]
        for t in range(count[r]):
            indices[o + t] = cols[lo + t]
            data[o + t] = vals[lo + t]
    return indptr, indices, data, rhs


def wall_members(ps, symmetric: bool):
    """``(member_ptr, members)`` for :func:`assemble`: with ``symmetric`` every wall particle's
    dummies (the particles whose ``parent`` it is), else none. Particle a's members are
    ``members[member_ptr[a]:member_ptr[a + 1]]``, in ascending order."""
    n = ps.n
    if not symmetric:
        return np.zeros(n + 1, dtype=np.int64), np.zeros(0, dtype=np.int64)
    dummies = np.flatnonzero(ps.kind == KIND_DUMMY)
    owner = ps.parent[dummies]
    order = np.lexsort((dummies, owner))
    ptr = np.zeros(n + 1, dtype=np.int64)
    np.cumsum(np.bincount(owner, minlength=n), out=ptr[1:])
    return ptr, dummies[order].astype(np.int64)


@dataclass
class PPESolution:
    p: np.ndarray
    iterations: int
    residual: float
    rebuilt: bool = False


class PressureSolver:
    """Solve A p = b for the PPE with the method named in :class:`~mfisph.defaults.Numerics`.

    ``amg``: smoothed-aggregation AMG (pyamg set-up) preconditioning a Krylov method, run
    compiled (:mod:`mfisph.ppe.amg`): BiCGSTAB, whose two V-cycles per iteration take the
    mirrored PPE (its dummy mapping makes A slightly non-symmetric), or with ``cg`` conjugate
    gradients with one V-cycle per iteration, for the symmetric PPE (``ppe_system =
    symmetric``), always on the symmetric hierarchy. ``transpose_restriction``: the
    hierarchy restricts with P^T (a symmetric V-cycle) instead of a prolongation smoothed
    with A^T. The hierarchy is rebuilt when
    ``step % rebuild_every == 0``, when the matrix size changes, when a solve needs more
    than twice the iterations of the first solve after the
    last rebuild (plus two), or when a stale hierarchy fails to converge; in between, only the
    fine-level matrix is swapped. Each solve starts from the previous solution. Because the
    schedule depends on the step number and the solver state only, a run resumed from a
    checkpoint taken where ``rebuild_due`` is true repeats the uninterrupted run bitwise.
    ``direct``: SuperLU, for reference.
    """

    def __init__(self, method: str = "amg", rtol: float = 1e-6, maxiter: int = 200,
                 rebuild_every: int = 20, strength_theta: float = 0.0,
                 filtered: bool = False, transpose_restriction: bool = False,
                 cg: bool = False):
        if method not in ("amg", "direct"):
            raise ValueError(f"unknown PPE solver {method!r} (known: amg, direct)")
        self.method = method
        self.theta = strength_theta
        self.filtered = filtered
        self.transpose_restriction = transpose_restriction or cg
        self.cg = cg
        self.rtol = rtol
        self.maxiter = maxiter
        self.rebuild_every = max(int(rebuild_every), 1)
        self.total_iterations = 0
        self.rebuilds = 0
        self.guess = None
        self._hierarchy = None
        self._fresh_iterations = 0

    @classmethod
    def from_numerics(cls, num) -> PressureSolver:
        """The solver a :class:`~mfisph.defaults.Numerics` names (``ppe_*`` settings)."""
        return cls(num.ppe_solver, num.ppe_rtol, num.ppe_maxiter, num.ppe_rebuild_every,
                   num.ppe_amg_theta, num.ppe_amg_prolongation == "filtered",
                   num.ppe_amg_restriction == "transpose", num.ppe_system == "symmetric")

    def rebuild_due(self, step: int) -> bool:
        """Whether the solve of step number ``step`` (0-based) rebuilds on schedule."""
        return self.method != "amg" or step % self.rebuild_every == 0

    def solve(self, indptr, indices, data, rhs, step: int = 0) -> PPESolution:
        """Solve the system given as CSR arrays (as :func:`assemble` returns them). The
        arrays go to the compiled solve as they are; a SciPy matrix is made only for an AMG
        set-up or the direct solve."""
        return self.solve_matrix((indptr, indices, data), rhs, step)

    def solve_matrix(self, A, rhs, step: int = 0) -> PPESolution:
        """As :meth:`solve`, with A a SciPy sparse matrix or the ``(indptr, indices, data)``
        arrays."""
        n = rhs.shape[0]
        bnorm = float(np.linalg.norm(rhs))
        if n == 0 or bnorm == 0.0:
            self.guess = np.zeros(n)
            return PPESolution(np.zeros(n), 0, 0.0)
        rebuilt = False
        if self.method == "direct":
            A = _matrix(A, n)
            p = spla.spsolve(A.tocsc(), rhs)
            res = float(np.linalg.norm(A @ p - rhs)) / bnorm
            its = 1
        else:
            x0 = self.guess if self.guess is not None and self.guess.shape[0] == n else None
            if x0 is None:
                x0 = np.zeros(n)
            h = self._hierarchy
            stale = (h is None or self.rebuild_due(step) or h.vo[1] != n)
            if not stale:
                h.refresh(A)
                p, its, res = h.solve(A, rhs, x0, self.rtol, self.maxiter, self.cg)
                stale = its < 0
            if stale:
                self._hierarchy = h = Hierarchy(_matrix(A, n), theta=self.theta,
                                                filtered=self.filtered,
                                                symmetric=self.transpose_restriction)
                self.rebuilds += 1
                rebuilt = True
                p, its, res = h.solve(A, rhs, x0, self.rtol, self.maxiter, self.cg)
                self._fresh_iterations = its
            elif its > 2 * self._fresh_iterations + 2:
                self._hierarchy = None  # worn out: rebuild at the next solve
            if its < 0:
                its = self.maxiter
        self.total_iterations += its
        if not np.all(np.isfinite(p)) or res > max(100 * self.rtol, 1e-6):
            raise PressureSolveError(
                f"pressure solve failed: relative residual {res:.3g} after {its} iterations",
                res, its)
        self.guess = p
        return PPESolution(p, its, res, rebuilt)


def _matrix(A, n):
    """A as a SciPy CSR matrix (from the ``(indptr, indices, data)`` arrays if need be)."""
    if not isinstance(A, tuple):
        return A
    indptr, indices, data = A
    M = sp.csr_matrix((data, indices, indptr), shape=(n, n))
    M.has_sorted_indices = True
    M.has_canonical_format = True
    return M

"""Algebraic multigrid preconditioned Krylov solves (CG, BiCGSTAB), compiled with Numba end to
end.

pyamg's building blocks make the smoothed-aggregation hierarchy (the set-up: aggregation,
prolongation smoothing, Galerkin coarse operators, :func:`smoothed_aggregation`); this module
flattens it into plain arrays and runs
the whole Krylov solve -- V-cycles, Gauss-Seidel sweeps, restriction, prolongation and the
dense coarse solve -- inside one compiled function. Measured on the dx = 0.005 lock exchange
(10^4 unknowns, 2 x 10^5 non-zeros, one thread): a BiCGSTAB iteration (two V-cycles, two
products) costs ~3.5-4 ms here against ~5-6 ms through pyamg's own solve, and a V-cycle about
four sparse matrix-vector products, i.e. it is compute-bound now.

A hierarchy is reusable: the PPE matrix of the next step has the same rows (every non-dummy
particle, see :mod:`mfisph.ppe.pressure`) and nearly the same graph, so :meth:`Hierarchy.refresh`
swaps in the new fine-level matrix and keeps the transfer operators and coarse levels. The
iteration count then grows slowly, and the caller rebuilds on a fixed schedule.
"""

from __future__ import annotations

from typing import NamedTuple

import numpy as np
import scipy.sparse as sp
from numba import njit, prange
from pyamg.aggregation.aggregate import standard_aggregation
from pyamg.aggregation.tentative import fit_candidates
from pyamg.relaxation.utils import relaxation_as_linear_operator
from pyamg.strength import symmetric_strength_of_connection


class Stack(NamedTuple):
    """CSR matrices of several levels in flat arrays: level ``lv`` is ``ptr[po[lv]:po[lv+1]]``,
    ``idx`` and ``dat`` ``[io[lv]:io[lv+1]]`` (column indices local to the level)."""

    ptr: np.ndarray
    idx: np.ndarray
    dat: np.ndarray
    po: np.ndarray
    io: np.ndarray


class Levels(NamedTuple):
    """The hierarchy as the compiled V-cycle reads it (a Numba-typed named tuple).

    ``fp, fi, fd``: the fine-level operator (the PPE matrix itself, CSR); ``a``: the
    operators of the levels between the fine and the coarsest (level ``lv`` of the hierarchy
    is ``a``'s level ``lv - 1``); ``p`` / ``r``: prolongation and restriction of each level
    to the next; ``diag``: the diagonals of every level, concatenated; ``vo``: level offsets
    into the concatenated level vectors; ``cinv``: the dense inverse of the coarsest
    operator. The fine level is kept apart because it changes every step
    (:meth:`Hierarchy.refresh`) while the others are fixed for the hierarchy's life."""

    fp: np.ndarray
    fi: np.ndarray
    fd: np.ndarray
    a: Stack
    p: Stack
    r: Stack
    diag: np.ndarray
    vo: np.ndarray
    cinv: np.ndarray


class Work(NamedTuple):
    """Scratch vectors over all levels (length ``vo[-1]``): solution, right-hand side,
    residual, and the previous iterate the block Gauss-Seidel reads across blocks."""

    xs: np.ndarray
    bs: np.ndarray
    rs: np.ndarray
    xold: np.ndarray


@njit(cache=True)
def _level(m, lv):
    """The CSR arrays of level ``lv`` of a :class:`Stack`."""
    return (m.ptr[m.po[lv]:m.po[lv + 1]], m.idx[m.io[lv]:m.io[lv + 1]],
            m.dat[m.io[lv]:m.io[lv + 1]])

@njit(cache=True)
def _operator(h, lv):
    """The CSR arrays of the operator of hierarchy level ``lv`` (:class:`Levels`)."""
    if lv == 0:
        return h.fp, h.fi, h.fd
    return _level(h.a, lv - 1)


_BLOCKS = 16
"""Fixed number of row blocks for the parallel kernels. The work split and every reduction
order depend on this constant, never on the thread count, so 1 and 2 threads give
bitwise-identical pressures."""
_PARALLEL_ROWS = 4096
"""Levels with more rows than this use the block-parallel smoother."""


@njit(cache=True, parallel=True)
def _spmv(ip, ix, dat, x, y, row0, col0, nrow):
    """y[row0 + i] = sum_k dat[k] x[col0 + ix[k]] for the CSR block rows 0..nrow-1."""
    for i in prange(nrow):
        s = 0.0
        for k in range(ip[i], ip[i + 1]):
            s += dat[k] * x[col0 + ix[k]]
        y[row0 + i] = s


@njit(cache=True)
def _gs_rows(ip, ix, dat, diag, x, xold, b, o, lo, hi, forward):
    """Gauss-Seidel over rows lo..hi-1; columns outside the block read ``xold``."""
    n = hi - lo
    for ii in range(n):
        i = lo + ii if forward else hi - 1 - ii
        s = b[o + i]
        for k in range(ip[i], ip[i + 1]):
            j = ix[k]
            s -= dat[k] * (x[o + j] if lo <= j < hi else xold[o + j])
        x[o + i] += s / diag[o + i]


@njit(cache=True)
def _gs_rows_from_zero(ip, ix, dat, diag, x, b, o, lo, hi, ascending):
    """The forward sweep of :func:`_gs_rows` from x = 0 (the pre-smoothing of a V-cycle):
    every column at or after the row, and every column outside the block, still holds 0, so
    only the block's strictly lower part is gathered and multiplied; with ``ascending``
    columns (the PPE as assembled) each row stops at its diagonal, otherwise (the Galerkin
    coarse operators' columns are not sorted) every entry's column is tested. The same
    values as the full sweep: a product with a zero adds nothing."""
    for i in range(lo, hi):
        s = b[o + i]
        for k in range(ip[i], ip[i + 1]):
            j = ix[k]
            if ascending and j >= i:
                break
            if lo <= j < i:
                s -= dat[k] * x[o + j]
        x[o + i] = s / diag[o + i]


@njit(cache=True, parallel=True)
def _gauss_seidel(ip, ix, dat, diag, x, xold, b, o, n, forward):
    """One sweep. Large levels: hybrid Gauss-Seidel (Jacobi between ``_BLOCKS`` row blocks,
    Gauss-Seidel within each), which runs the blocks in parallel and reads the same values
    whatever the thread count; small levels: plain sequential Gauss-Seidel."""
    if n <= _PARALLEL_ROWS:
        _gs_rows(ip, ix, dat, diag, x, x, b, o, 0, n, forward)
        return
    for i in prange(n):
        xold[o + i] = x[o + i]
    size = (n + _BLOCKS - 1) // _BLOCKS
    for blk in prange(_BLOCKS):
        lo = blk * size
        hi = min(n, lo + size)
        if lo < hi:
            _gs_rows(ip, ix, dat, diag, x, xold, b, o, lo, hi, forward)


@njit(cache=True, parallel=True)
def _gauss_seidel_from_zero(ip, ix, dat, diag, x, b, o, n, ascending):
    """One forward sweep of :func:`_gauss_seidel` from x = 0 on rows 0..n-1 of the level at
    offset ``o`` (which it overwrites): the same blocks, the same values."""
    if n <= _PARALLEL_ROWS:
        _gs_rows_from_zero(ip, ix, dat, diag, x, b, o, 0, n, ascending)
        return
    size = (n + _BLOCKS - 1) // _BLOCKS
    for blk in prange(_BLOCKS):
        lo = blk * size
        hi = min(n, lo + size)
        if lo < hi:
            _gs_rows_from_zero(ip, ix, dat, diag, x, b, o, lo, hi, ascending)


@njit(cache=True, parallel=True)
def _vcycle(h, b, out, w):
    """One V(1,1) cycle for A out = b on the hierarchy ``h`` (:class:`Levels`), with scratch
    ``w`` (:class:`Work`): forward Gauss-Seidel down, backward up."""
    vo, diag = h.vo, h.diag
    xs, bs, rs, xold = w.xs, w.bs, w.rs, w.xold
    nlev = vo.shape[0] - 1
    n0 = vo[1]
    for i in range(n0):
        bs[i] = b[i]
    for lv in range(nlev - 1):
        o = vo[lv]
        n = vo[lv + 1] - o
        ap, ai, ad = _operator(h, lv)
        # the fine level is the PPE as assembled, its columns ascending in every row
        _gauss_seidel_from_zero(ap, ai, ad, diag, xs, bs, o, n, lv == 0)
        for i in prange(n):  # residual of this level
            s = bs[o + i]
            for k in range(ap[i], ap[i + 1]):
                s -= ad[k] * xs[o + ai[k]]
            rs[o + i] = s
        rp, ri, rd = _level(h.r, lv)
        nc = vo[lv + 2] - vo[lv + 1]
        _spmv(rp, ri, rd, rs, bs, vo[lv + 1], o, nc)
    oc = vo[nlev - 1]
    nc = vo[nlev] - oc
    for i in range(nc):
        s = 0.0
        for j in range(nc):
            s += h.cinv[i, j] * bs[oc + j]
        xs[oc + i] = s
    for lv in range(nlev - 2, -1, -1):
        o = vo[lv]
        n = vo[lv + 1] - o
        pp, pi, pd = _level(h.p, lv)
        oc = vo[lv + 1]
        for i in prange(n):
            s = 0.0
            for k in range(pp[i], pp[i + 1]):
                s += pd[k] * xs[oc + pi[k]]
            xs[o + i] += s
        ap, ai, ad = _operator(h, lv)
        _gauss_seidel(ap, ai, ad, diag, xs, xold, bs, o, n, False)
    for i in range(n0):
        out[i] = xs[i]


@njit(cache=True)
def _partial_dot(a, b, lo, hi):
    s = 0.0
    for i in range(lo, hi):
        s += a[i] * b[i]
    return s


@njit(cache=True, parallel=True)
def _dot(a, b):
    """Dot product summed in ``_BLOCKS`` fixed partial sums (deterministic, parallel).

    The partial sum is a separate function on purpose: written inline in the ``prange``
    body, Numba treated the accumulator as a loop reduction and the result changed with the
    thread count in the last bits."""
    n = a.shape[0]
    size = (n + _BLOCKS - 1) // _BLOCKS
    part = np.zeros(_BLOCKS)
    for blk in prange(_BLOCKS):
        part[blk] = _partial_dot(a, b, blk * size, min(n, (blk + 1) * size))
    total = 0.0
    for blk in range(_BLOCKS):
        total += part[blk]
    return total


@njit(cache=True, parallel=True)
def _residual(ip, ix, dat, b, x, r):
    """r = b - A x for the CSR matrix (ip, ix, dat), in place; returns ||r||."""
    n = b.shape[0]
    _spmv(ip, ix, dat, x, r, 0, 0, n)
    for i in prange(n):
        r[i] = b[i] - r[i]
    return np.sqrt(_dot(r, r))


@njit(cache=True)
def _krylov_start(h, b, x):
    """The V-cycle's scratch for the hierarchy ``h`` and ||b||; x set to 0 where b = 0 (the
    solution, with no iteration)."""
    tot = h.vo[h.vo.shape[0] - 1]
    w = Work(np.zeros(tot), np.zeros(tot), np.zeros(tot), np.zeros(tot))
    bnorm = np.sqrt(_dot(b, b))
    if bnorm == 0.0:
        for i in range(b.shape[0]):
            x[i] = 0.0
    return w, bnorm


@njit(cache=True, parallel=True)
def _bicgstab(ip, ix, dat, b, x, rtol, maxiter, h):
    """Right-preconditioned BiCGSTAB for the CSR matrix (ip, ix, dat), one V-cycle of the
    hierarchy ``h`` (:class:`Levels`) per preconditioner application; x is the initial guess
    and is overwritten.

    Convergence is declared on the true residual ||b - A x|| / ||b|| <= rtol, never on the
    recurrence alone (which drifts); a breakdown or a false convergence restarts from the
    true residual. Returns (iterations, true relative residual); iterations = -1 when
    ``maxiter`` was reached without meeting ``rtol``.
    """
    n = b.shape[0]
    w, bnorm = _krylov_start(h, b, x)
    if bnorm == 0.0:
        return 0, 0.0
    r = np.empty(n)
    r0 = np.empty(n)
    p = np.zeros(n)
    v = np.zeros(n)
    ph = np.empty(n)
    sh = np.empty(n)
    s = np.empty(n)
    t = np.empty(n)
    rho = alpha = omega = 1.0
    restart = True
    it = 0
    while it < maxiter:
        if restart:
            # (re)start from the true residual: the recurrence for r drifts from b - A x
            rnorm = _residual(ip, ix, dat, b, x, r)
            for i in prange(n):
                r0[i] = r[i]
                p[i] = 0.0
                v[i] = 0.0
            if rnorm <= rtol * bnorm:
                return it, rnorm / bnorm
            rho = alpha = omega = 1.0
            restart = False
        it += 1
        rho1 = _dot(r0, r)
        if rho1 == 0.0:
            restart = True
            continue
        beta = (rho1 / rho) * (alpha / omega)
        rho = rho1
        for i in prange(n):
            p[i] = r[i] + beta * (p[i] - omega * v[i])
        _vcycle(h, p, ph, w)
        _spmv(ip, ix, dat, ph, v, 0, 0, n)
        r0v = _dot(r0, v)
        if r0v == 0.0:
            restart = True
            continue
        alpha = rho / r0v
        for i in prange(n):
            s[i] = r[i] - alpha * v[i]
        if np.sqrt(_dot(s, s)) <= rtol * bnorm:
            for i in prange(n):
                x[i] += alpha * ph[i]
            restart = True  # confirm with the true residual
            continue
        _vcycle(h, s, sh, w)
        _spmv(ip, ix, dat, sh, t, 0, 0, n)
        tt = _dot(t, t)
        omega = _dot(t, s) / tt if tt > 0.0 else 0.0
        for i in prange(n):
            x[i] += alpha * ph[i] + omega * sh[i]
            r[i] = s[i] - omega * t[i]
        if np.sqrt(_dot(r, r)) <= rtol * bnorm or omega == 0.0:
            restart = True
    rnorm = _residual(ip, ix, dat, b, x, r)
    return (it if rnorm <= rtol * bnorm else -1), rnorm / bnorm


@njit(cache=True, parallel=True)
def _pcg(ip, ix, dat, b, x, rtol, maxiter, h):
    """Preconditioned conjugate gradients for the symmetric positive definite CSR matrix
    (ip, ix, dat), one V-cycle of the symmetric hierarchy ``h`` (:class:`Levels`, restriction
    P^T, forward Gauss-Seidel down and backward up: a symmetric preconditioner) per
    iteration; x is the initial guess and is overwritten.

    As :func:`_bicgstab`: convergence is declared on the true residual ||b - A x|| / ||b||
    <= rtol, the recurrence's residual only proposing it (a false convergence restarts from
    the true residual). Returns (iterations, true relative residual); iterations = -1 when
    ``maxiter`` was reached without meeting ``rtol``.
    """
    n = b.shape[0]
    w, bnorm = _krylov_start(h, b, x)
    if bnorm == 0.0:
        return 0, 0.0
    r = np.empty(n)
    z = np.empty(n)
    p = np.empty(n)
    q = np.empty(n)
    rz = 1.0
    restart = True
    it = 0
    while it < maxiter:
        if restart:
            rnorm = _residual(ip, ix, dat, b, x, r)
            if rnorm <= rtol * bnorm:
                return it, rnorm / bnorm
            _vcycle(h, r, z, w)
            rz = _dot(r, z)
            for i in prange(n):
                p[i] = z[i]
            restart = False
        it += 1
        _spmv(ip, ix, dat, p, q, 0, 0, n)
        pq = _dot(p, q)
        if pq <= 0.0 or rz <= 0.0:  # not positive definite along p: start again
            restart = True
            continue
        alpha = rz / pq
        for i in prange(n):
            x[i] += alpha * p[i]
            r[i] -= alpha * q[i]
        if np.sqrt(_dot(r, r)) <= rtol * bnorm:
            restart = True  # confirm with the true residual
            continue
        _vcycle(h, r, z, w)
        rz1 = _dot(r, z)
        beta = rz1 / rz
        rz = rz1
        for i in prange(n):
            p[i] = z[i] + beta * p[i]
    rnorm = _residual(ip, ix, dat, b, x, r)
    return (it if rnorm <= rtol * bnorm else -1), rnorm / bnorm


def _flatten(mats) -> Stack:
    if not mats:  # a one-level hierarchy: the dense coarse solve is the whole V-cycle
        z = np.zeros(1, dtype=np.int64)
        return Stack(z, z, np.zeros(1), np.zeros(2, dtype=np.int64),
                     np.zeros(2, dtype=np.int64))
    ptr = np.concatenate([m.indptr for m in mats]).astype(np.int64, copy=False)
    idx = np.concatenate([m.indices for m in mats]).astype(np.int64, copy=False)
    dat = np.concatenate([m.data for m in mats]).astype(np.float64, copy=False)
    po = np.cumsum([0] + [m.indptr.shape[0] for m in mats]).astype(np.int64)
    io = np.cumsum([0] + [m.indices.shape[0] for m in mats]).astype(np.int64)
    return Stack(ptr, idx, dat, po, io)


_IMPROVE = ("block_gauss_seidel", {"sweep": "symmetric", "iterations": 4})
"""pyamg's default improvement of the near-nullspace candidate on the finest level: four
symmetric Gauss-Seidel sweeps on A B = 0 from B = 1."""


def _jacobi_smoothed(A, T, omega, update_only=False):
    """P = (I - omega D^-1 A) T with D_i = sum_j |A_ij| (pyamg's 'local' weighting, the
    Gershgorin bound of each row instead of a global spectral-radius estimate from random
    vectors: cheaper, +0.8 iterations per solve, and no random numbers, so the set-up is
    deterministic without seeding). ``update_only``: return omega D^-1 A T instead."""
    d = abs(A) @ np.ones(A.shape[0])
    dinv = np.zeros_like(d)
    nz = d != 0
    dinv[nz] = 1.0 / np.abs(d[nz])
    S = sp.csr_matrix(A, copy=True)
    S.data *= np.repeat(dinv, np.diff(S.indptr))
    S.data *= omega
    if update_only:
        return S @ T
    return (T - S @ T).tocsr()


def _filtered_jacobi_smoothed(A, C, T, B, omega):
    """Filtered prolongation smoothing (pyamg's ``filter_entries``): P = T - U with
    U = omega D^-1 A_C T, where A_C keeps only the entries of A on the strength pattern
    ``C`` (weak couplings dropped, diagonal kept) and D_i = sum_j |A_C,ij| ('local'
    weighting, as :func:`_jacobi_smoothed`); each row of U is then projected so that
    U B = 0 for the coarse candidate ``B`` (n_coarse x 1), so that P still interpolates
    the near-nullspace exactly (P B = T B). Dropping the weak couplings keeps P's
    stencil, and with it the Galerkin coarse operators, narrow: on the PPE of the dx = 0.005
    lock exchange the operator complexity falls from 1.56 to 1.17."""
    pattern = sp.csr_matrix((np.ones(C.nnz), C.indices, C.indptr), shape=C.shape)
    AC = A.multiply(pattern).tocsr()
    AC.eliminate_zeros()
    U = (_jacobi_smoothed(AC, T, omega, update_only=True)).tocsr()
    U.sort_indices()
    rows = np.repeat(np.arange(U.shape[0]), np.diff(U.indptr))
    b = B[U.indices, 0]
    num = np.bincount(rows, weights=U.data * b, minlength=U.shape[0])
    den = np.bincount(rows, weights=b * b, minlength=U.shape[0])
    scale = np.divide(num, den, out=np.zeros_like(num), where=den != 0.0)
    U.data -= scale[rows] * b
    return (T - U).tocsr()


def smoothed_aggregation(A, theta, max_coarse, symmetric=False, omega=4.0 / 3.0,
                         max_levels=10, filtered=False):
    """The smoothed-aggregation set-up of ``pyamg.smoothed_aggregation_solver`` (symmetric
    strength with threshold ``theta``, standard aggregation, the constant candidate improved
    by :data:`_IMPROVE` on the finest level, Jacobi-smoothed prolongation with 'local'
    weighting -- on the strong couplings only when ``filtered``
    (:func:`_filtered_jacobi_smoothed`) --, Galerkin coarse operators R A P), kept in CSR
    from end to end.

    pyamg builds the same operators as block-sparse (BSR) matrices with 1 x 1 blocks, and
    its BSR ``abs`` (inside the prolongation smoother) goes through a Python-level
    ``sum_duplicates`` that was 170 of its 207 ms per set-up at 10^4 unknowns; here the
    set-up takes ~75 ms. Every product is the same CSR or dense operation on the same
    operands, so the operators equal pyamg's bitwise (``tests/unit/ppe/test_pressure.py``).
    Returns the level matrices, prolongations and restrictions (lists, CSR)."""
    def smooth(M, C, T, Bc):
        if filtered:
            return _filtered_jacobi_smoothed(M, C, T, Bc, omega)
        return _jacobi_smoothed(M, T, omega)

    A = sp.csr_matrix(A)
    B = np.ones((A.shape[0], 1))
    BH = B.copy()
    As, Ps, Rs = [A], [], []
    while len(As) < max_levels and As[-1].shape[0] > max_coarse:
        A = As[-1]
        AH = None if symmetric else A.T.tocsr()
        C = symmetric_strength_of_connection(A, theta=theta)
        agg, _ = standard_aggregation(C)
        if len(As) == 1:
            zero = np.zeros((A.shape[0], 1))
            B = relaxation_as_linear_operator(_IMPROVE, A, zero) @ B
            if not symmetric:
                BH = relaxation_as_linear_operator(_IMPROVE, AH, zero) @ BH
        T, B = fit_candidates(agg, B)
        P = smooth(A, C, T.tocsr(), B)
        if symmetric:
            R = P.T.tocsr()
        else:
            TH, BH = fit_candidates(agg, BH)
            R = smooth(AH, C, TH.tocsr(), BH).T.tocsr()
        Ps.append(P)
        Rs.append(R)
        As.append((R @ A @ P).tocsr())
    return As, Ps, Rs


class Hierarchy:
    """A smoothed-aggregation hierarchy in flat arrays, ready for the compiled solve.

    ``max_coarse`` unknowns or fewer on the coarsest level, solved by a dense inverse. The
    set-up (:func:`smoothed_aggregation`) is deterministic: the same matrix gives the same
    hierarchy. ``filtered`` smooths the prolongation on the strong couplings only
    (:func:`_filtered_jacobi_smoothed`). ``symmetric`` builds the symmetric hierarchy
    (restriction = prolongation transposed), so that a V-cycle is a symmetric
    preconditioner for a symmetric matrix (CG, ``ppe_system = symmetric``). The mirrored PPE
    is not symmetric (its dummy mapping), but BiCGSTAB takes any preconditioner, and with it
    too the run's solver builds the symmetric one (``ppe_amg_restriction = transpose``): it
    skips the transposed aggregation candidates and the smoothing of the restriction, a third
    of the set-up.
    """

    def __init__(self, A, max_coarse: int = 50, theta: float = 0.0, symmetric: bool = False,
                 filtered: bool = False):
        mats, prolong, restrict = smoothed_aggregation(A, theta, max_coarse, symmetric,
                                                       filtered=filtered)
        self.n_levels = len(mats)
        self.symmetric = symmetric
        self.vo = np.cumsum([0] + [m.shape[0] for m in mats]).astype(np.int64)
        self.cinv = np.linalg.pinv(mats[-1].toarray())
        self._p = _flatten(prolong)
        self._r = _flatten(restrict)
        self._set_operators(mats)

    def _set_operators(self, mats):
        # levels 1 .. L-2 and their diagonals are fixed for the hierarchy's life: flattened
        # once here, so that a refresh only swaps the fine level's arrays
        self._a = _flatten(mats[1:-1])
        self._rest_diag = [m.diagonal() for m in mats[1:]]
        self._set_fine(_csr_arrays(mats[0]))

    def _set_fine(self, csr):
        ptr, idx, dat = csr
        if ptr.shape[0] != self.vo[1] + 1:
            raise ValueError("refresh needs a matrix of the same shape")
        diag0 = _csr_diagonal(ptr, idx, dat)
        self.diag = np.concatenate([diag0, *self._rest_diag])
        if np.any(self.diag == 0.0):
            raise ValueError("AMG level with a zero diagonal entry")
        self._fine = (ptr, idx, dat)

    def refresh(self, A):
        """Use the new fine matrix A (same rows; a SciPy CSR matrix or the ``(indptr, indices,
        data)`` arrays) with the old transfer and coarse operators."""
        self._set_fine(_csr_arrays(A))

    def levels(self) -> Levels:
        """The hierarchy as the compiled V-cycle (``_vcycle``) reads it."""
        return Levels(*self._fine, self._a, self._p, self._r, self.diag, self.vo, self.cinv)

    def solve(self, A, b, x0, rtol: float, maxiter: int, cg: bool = False):
        """Solve A x = b from x0 (copied); A as for :meth:`refresh`. BiCGSTAB, or with ``cg``
        conjugate gradients (A symmetric positive definite and the hierarchy ``symmetric``).
        Returns (x, iterations, relative residual)."""
        if cg and not self.symmetric:
            raise ValueError("CG needs the symmetric hierarchy (restriction P^T)")
        ptr, idx, dat = _csr_arrays(A)
        x = np.array(x0, dtype=np.float64, copy=True)
        b = np.ascontiguousarray(b, dtype=np.float64)
        krylov = _pcg if cg else _bicgstab
        its, res = krylov(ptr, idx, dat, b, x, float(rtol), int(maxiter), self.levels())
        return x, its, res


def _csr_arrays(A):
    """``(indptr, indices, data)`` as int64 / int64 / float64 arrays (no copy where they
    are already), from a SciPy sparse matrix (its columns sorted if they are not) or from the
    arrays themselves, whose columns must ascend in every row (the V-cycle's pre-smoothing
    stops each fine-level row at its diagonal; :func:`mfisph.ppe.pressure.assemble` sorts)."""
    if isinstance(A, tuple):
        ptr, idx, dat = A
    else:
        A = A.tocsr()
        if not A.has_sorted_indices:
            A = A.sorted_indices()
        ptr, idx, dat = A.indptr, A.indices, A.data
    return (np.ascontiguousarray(ptr, dtype=np.int64), np.ascontiguousarray(idx, dtype=np.int64),
            np.ascontiguousarray(dat, dtype=np.float64))


@njit(cache=True, parallel=True)
def _csr_diagonal(ptr, idx, dat):
    """The diagonal of a square CSR matrix (0 where a row has no diagonal entry)."""
    n = ptr.shape[0] - 1
    d = np.zeros(n)
    for i in prange(n):
        for k in range(ptr[i], ptr[i + 1]):
            if idx[k] == i:
                d[i] += dat[k]
    return d

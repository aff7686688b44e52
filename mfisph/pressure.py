"""The unified pressure Poisson equation (paper eq 7 with the eq-12 Laplacian) and its solve.

One equation for every fluid and for the wall particles (paper 4.1):

    div(grad P / rho)_a = (n0 - n*_a) / (n0 dt^2)

with the eq-12 Laplacian sum_b V_b 4/(rho_a + rho_b) (P_a - P_b) F_ab. This is eq 12 with the
neighbour mass m_b = rho_b V_b replaced by the pair mean (rho_a + rho_b)/2 V_b: identical for
one fluid, and symmetric in a and b at an interface. The source uses the number density n
(Hu & Adams 2006) instead of the mass sum of eq 10, whose smearing across an interface would
read as compression and make spurious interface pressure.

Free-surface particles (paper 4.2) are Dirichlet rows with P = 0. Dummy particles behind the
wall are not unknowns: their pressure is their wall parent's plus a hydrostatic offset
``p_offset`` (the discrete Neumann condition dP/dn = rho g.n), which enters as a column of the
parent and a constant on the right-hand side.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
import pyamg
import scipy.sparse as sp
import scipy.sparse.linalg as spla
from numba import njit, prange

KIND_FLUID, KIND_WALL, KIND_DUMMY = 0, 1, 2


class PressureSolveError(RuntimeError):
    """The PPE solve did not converge; carries the residual and iteration count."""

    def __init__(self, message, residual=np.nan, iterations=-1):
        super().__init__(message)
        self.residual = residual
        self.iterations = iterations


@njit(cache=True, parallel=True)
def assemble(offsets, nbr, dwr, vol, rho, kind, parent, p_offset, row_of, source, nrows,
             row_particle):
    """COO triplets and right-hand side of the PPE for the unknown particles.

    ``source`` is the right-hand side of eq 7, div(grad P / rho) = source (1/s^2), per
    particle. Returns (rows, cols, vals, rhs). Sign convention: the matrix is the negative
    Laplacian, so it has a positive diagonal and compression gives a positive pressure.
    """
    nnz_row = np.empty(nrows + 1, dtype=np.int64)
    nnz_row[0] = 0
    for r in range(nrows):
        a = row_particle[r]
        nnz_row[r + 1] = nnz_row[r] + (offsets[a + 1] - offsets[a]) + 1
    total = nnz_row[nrows]
    rows = np.empty(total, dtype=np.int64)
    cols = np.empty(total, dtype=np.int64)
    vals = np.empty(total)
    rhs = np.empty(nrows)
    for r in prange(nrows):
        a = row_particle[r]
        diag = 0.0
        bsum = -source[a]
        pos = nnz_row[r]
        for k in range(offsets[a], offsets[a + 1]):
            b = nbr[k]
            c = -vol[b] * 4.0 / (rho[a] + rho[b]) * dwr[k]
            diag += c
            if kind[b] == KIND_DUMMY:
                q = parent[b]
                bsum += c * p_offset[b]
                target = row_of[q]
            else:
                target = row_of[b]
            rows[pos] = r
            if target >= 0:
                cols[pos] = target
                vals[pos] = -c
            else:
                cols[pos] = r
                vals[pos] = 0.0
            pos += 1
        rows[pos] = r
        cols[pos] = r
        vals[pos] = diag
        rhs[r] = bsum
    return rows, cols, vals, rhs


@dataclass
class PPESolution:
    p: np.ndarray
    iterations: int
    residual: float


class PressureSolver:
    """Solve A p = b for the PPE with the method named in :class:`~mfisph.defaults.Numerics`.

    ``amg``: pyamg smoothed aggregation as the preconditioner of BiCGSTAB (the dummy mapping
    makes A slightly non-symmetric, so plain CG is not safe). ``direct``: SuperLU.
    """

    def __init__(self, method: str = "amg", rtol: float = 1e-8, maxiter: int = 200):
        if method not in ("amg", "direct"):
            raise ValueError(f"unknown PPE solver {method!r} (known: amg, direct)")
        self.method = method
        self.rtol = rtol
        self.maxiter = maxiter
        self.total_iterations = 0

    def solve(self, rows, cols, vals, rhs, x0=None) -> PPESolution:
        n = rhs.shape[0]
        if n == 0:
            return PPESolution(np.zeros(0), 0, 0.0)
        A = sp.csr_matrix((vals, (rows, cols)), shape=(n, n))
        A.sum_duplicates()
        return self.solve_matrix(A, rhs, x0)

    def solve_matrix(self, A, rhs, x0=None) -> PPESolution:
        n = rhs.shape[0]
        if n == 0:
            return PPESolution(np.zeros(0), 0, 0.0)
        bnorm = float(np.linalg.norm(rhs))
        if bnorm == 0.0:
            return PPESolution(np.zeros(n), 0, 0.0)
        if self.method == "direct":
            p = spla.spsolve(A.tocsc(), rhs)
            res = float(np.linalg.norm(A @ p - rhs)) / bnorm
            its = 1
        else:
            # pyamg estimates spectral radii from random vectors drawn from NumPy's global
            # generator: seed it for the setup (and put it back) so runs are reproducible
            rng_state = np.random.get_state()
            np.random.seed(20161)
            try:
                ml = pyamg.smoothed_aggregation_solver(A, symmetry="nonsymmetric",
                                                       max_coarse=50)
            finally:
                np.random.set_state(rng_state)
            residuals = []
            p = ml.solve(rhs, x0=x0, tol=self.rtol, maxiter=self.maxiter, accel="bicgstab",
                         residuals=residuals)
            res = float(np.linalg.norm(A @ p - rhs)) / bnorm
            its = max(len(residuals) - 1, 0)
        self.total_iterations += its
        if not np.all(np.isfinite(p)) or res > max(100 * self.rtol, 1e-6):
            raise PressureSolveError(
                f"pressure solve failed: relative residual {res:.3g} after {its} iterations",
                res, its)
        return PPESolution(p, its, res)


@njit(cache=True, parallel=True)
def gradient_matrix(offsets, nbr, rx, ry, dwr, vol, rho, nfluid, skip, lxx, lxy, lyx, lyy):
    """COO triplets of G, the map P -> pressure acceleration of the fluid particles.

    a_a = -(1/rho_a) L_a sum_b V_b (P_b - P_a) grad_a W_ab (the corrected pressure gradient),
    rows 2a (x) and 2a + 1 (y), columns = particle indices. Neighbours with ``skip`` are left
    out (dummies, dry walls). Units: m^2/kg, so G P is in m/s^2 for P in Pa.
    """
    nnz = np.empty(nfluid + 1, dtype=np.int64)
    nnz[0] = 0
    for a in range(nfluid):
        nnz[a + 1] = nnz[a] + 2 * (offsets[a + 1] - offsets[a] + 1)
    total = nnz[nfluid]
    rows = np.empty(total, dtype=np.int64)
    cols = np.empty(total, dtype=np.int64)
    vals = np.zeros(total)
    for a in prange(nfluid):
        pos = nnz[a]
        sx = 0.0
        sy = 0.0
        inv = -1.0 / rho[a]
        for k in range(offsets[a], offsets[a + 1]):
            b = nbr[k]
            rows[pos] = 2 * a
            rows[pos + 1] = 2 * a + 1
            cols[pos] = b
            cols[pos + 1] = b
            if not skip[b]:
                f = vol[b] * dwr[k]
                gx = f * rx[k]
                gy = f * ry[k]
                cx = inv * (lxx[a] * gx + lxy[a] * gy)
                cy = inv * (lyx[a] * gx + lyy[a] * gy)
                vals[pos] = cx
                vals[pos + 1] = cy
                sx += cx
                sy += cy
            pos += 2
        rows[pos] = 2 * a
        rows[pos + 1] = 2 * a + 1
        cols[pos] = a
        cols[pos + 1] = a
        vals[pos] = -sx
        vals[pos + 1] = -sy
    return rows, cols, vals


@njit(cache=True, parallel=True)
def density_change_matrix(offsets, nbr, rx, ry, dwr, nfluid, row_particle):
    """COO triplets of D: (accelerations of the fluid) -> (n change)/dt^2 of the PPE rows.

    dn_i / dt^2 = sum_j grad_i W_ij . (a_i - a_j) (the linearised number density change when
    every fluid particle moves by dt^2 a; solids do not move). Row r is particle
    ``row_particle[r]``; columns 2j, 2j + 1 are the acceleration components of fluid j.
    """
    nrows = row_particle.shape[0]
    nnz = np.empty(nrows + 1, dtype=np.int64)
    nnz[0] = 0
    for r in range(nrows):
        i = row_particle[r]
        nnz[r + 1] = nnz[r] + 2 * (offsets[i + 1] - offsets[i] + 1)
    total = nnz[nrows]
    rows = np.empty(total, dtype=np.int64)
    cols = np.zeros(total, dtype=np.int64)
    vals = np.zeros(total)
    for r in prange(nrows):
        i = row_particle[r]
        pos = nnz[r]
        sx = 0.0
        sy = 0.0
        for k in range(offsets[i], offsets[i + 1]):
            j = nbr[k]
            gx = dwr[k] * rx[k]
            gy = dwr[k] * ry[k]
            rows[pos] = r
            rows[pos + 1] = r
            if j < nfluid:
                cols[pos] = 2 * j
                cols[pos + 1] = 2 * j + 1
                vals[pos] = -gx
                vals[pos + 1] = -gy
            sx += gx
            sy += gy
            pos += 2
        rows[pos] = r
        rows[pos + 1] = r
        if i < nfluid:
            cols[pos] = 2 * i
            cols[pos + 1] = 2 * i + 1
            vals[pos] = sx
            vals[pos + 1] = sy
    return rows, cols, vals

"""The exact projection (``projection = exact``): the pressure makes the corrected velocity
satisfy the source's own divergence, with the walls' pressure extrapolated from the fluid.

The compact PPE (:mod:`mfisph.ppe.pressure`) approximates div(grad P / rho) by the eq-12
Laplacian, which is not the product of the SPH divergence and gradient the step applies: in a
still tank the correction removes only 74-81 % of the predicted velocity's divergence, and
the local base of its gradient breaks the pairwise antisymmetry that keeps the pressure from
doing work (``docs/results.md``). Here the operator is that product itself:

    D (u* - dt rho^-1 G p) = s   ->   (D rho^-1 G S) p_f = D u*/dt - s/dt = source

with, over the fluid (velocities, columns) and every particle (rows of D, columns of G):

- D the divergence the source uses, (D u)_a = sum_b V_b (u_b - u_a) . grad_a W_ab, walls at
  rest (1/s);
- G the volume-symmetric gradient (G p)_a = sum_b V_b (P_a + P_b) grad_a W_ab (Pa/m), which
  with equal volumes is -D^T: sum_a V_a u_a . (G p)_a = -sum_a V_a P_a (D u)_a for every u and
  P, so the correction is orthogonal, in the kinetic-energy inner product, to every velocity
  field the constraint admits: it cannot add kinetic energy beyond the work on the source's
  divergence. On free-surface particles (P = 0, not rows of the system) G is the renormalised
  difference form M^-1 sum_b V_b (P_b - P_a) grad_a W_ab, M = sum_b V_b (r_b - r_a) x grad_a W_ab,
  exact for a linear pressure on their truncated support: with the plain form their pressure
  force is half of rho g, the top row sinks into the second, and a still tank goes unstable
  within 0.5 s;
- S the wall condition of Adami, Hu & Adams (2012, J. Comput. Phys. 231): a wall or dummy
  particle's pressure is the kernel-weighted mean of its fluid neighbours'
  P_f + rho_f g . (r_w - r_f) (the walls do not move), so the walls hold hydrostatics and are
  not unknowns; a solid particle with no fluid neighbour keeps P = 0 (no fluid sees it).

Free-surface scenes only (:func:`~mfisph.case.scene.check_numerics_fit`): in a closed box
the pressure level has no stable anchor yet. The symmetric gradient feels the level (a
constant P adds the kernel-sum error 2 P sum_b V_b grad W_ab), a negative one pulls particles
together, and a particle held at P = 0 is pressed into the lid: the lidded lock exchange at
dx = 0.02 lost 142 wall-guard corrections to one such particle in 1.1 s, and with the level
set by a zero mean or by the topmost particle kept as a row it collapsed.

The system is square over the non-surface fluid particles, sparse with the neighbours of
neighbours (~4x the compact PPE's non-zeros) and not symmetric (S); it is solved by SciPy's
SuperLU (the compact PPE's AMG needed ~250 BiCGSTAB iterations on it at dx = 0.01). Being
exact to round-off, it needs no pressure floor and no wall guard in a still tank. Assembly
and solve are NumPy / SciPy sparse products, for measurements at dx >= 0.01 rather than speed
(``docs/results.md`` has the figures).
"""

from __future__ import annotations

import numpy as np
import scipy.sparse as sp
import scipy.sparse.linalg as spla

from mfisph.ppe.pressure import PPESolution, PressureSolveError

__all__ = ["ExactSolver", "divergence_operator", "gradient_operator", "solid_extrapolation"]


def _pair_rows(offsets):
    return np.repeat(np.arange(offsets.shape[0] - 1), np.diff(offsets))


def divergence_operator(offsets, nbr, rx, ry, dwr, vol, nfluid):
    """(Dx, Dy), each (n x nfluid) CSR, 1/m: (D u)_a = Dx u + Dy v with the fluid's velocity
    (u, v) and every solid particle at rest, for every particle a (the source's divergence,
    :func:`~mfisph.physics.operators.velocity_divergence`)."""
    n = offsets.shape[0] - 1
    rows = _pair_rows(offsets)
    c = vol[nbr] * dwr
    cx, cy = c * rx, c * ry
    fl = nbr < nfluid
    own = np.arange(nfluid)
    r = np.concatenate([rows[fl], own])
    col = np.concatenate([nbr[fl], own])
    sx = np.bincount(rows, cx, n)[:nfluid]
    sy = np.bincount(rows, cy, n)[:nfluid]
    Dx = sp.csr_matrix((np.concatenate([cx[fl], -sx]), (r, col)), shape=(n, nfluid))
    Dy = sp.csr_matrix((np.concatenate([cy[fl], -sy]), (r, col)), shape=(n, nfluid))
    return Dx, Dy


def gradient_operator(offsets, nbr, rx, ry, dwr, vol, nfluid, renormalised):
    """(Gx, Gy), each (nfluid x n) CSR, 1/m: grad P_a = (Gx P, Gy P) for the fluid particles.

    The volume-symmetric form sum_b V_b (P_a + P_b) grad_a W_ab, except on the rows marked in
    ``renormalised`` (length >= nfluid), which take M^-1 sum_b V_b (P_b - P_a) grad_a W_ab with
    M = -sum_b V_b dwr r_ab x r_ab (exact for a linear P; a row whose M is near singular,
    det M < 1e-3, keeps the symmetric form)."""
    n = offsets.shape[0] - 1
    rows = _pair_rows(offsets)
    sel = rows < nfluid
    ra, b = rows[sel], nbr[sel]
    c = vol[b] * dwr[sel]
    x, y = rx[sel], ry[sel]
    cx, cy = c * x, c * y
    m11 = np.bincount(ra, -c * x * x, nfluid)
    m12 = np.bincount(ra, -c * x * y, nfluid)
    m22 = np.bincount(ra, -c * y * y, nfluid)
    det = m11 * m22 - m12 * m12
    ok = np.asarray(renormalised[:nfluid], dtype=bool) & (det > 1e-3)
    inv = np.where(ok, 1.0 / np.where(ok, det, 1.0), 0.0)
    rx_ = np.where(ok[ra], inv[ra] * (m22[ra] * cx - m12[ra] * cy), cx)
    ry_ = np.where(ok[ra], inv[ra] * (-m12[ra] * cx + m11[ra] * cy), cy)
    sx = np.bincount(ra, rx_, nfluid)
    sy = np.bincount(ra, ry_, nfluid)
    own = np.arange(nfluid)
    r = np.concatenate([ra, own])
    col = np.concatenate([b, own])
    dx = np.where(ok, -sx, sx)  # difference form: -sum on P_a; symmetric: +sum
    dy = np.where(ok, -sy, sy)
    Gx = sp.csr_matrix((np.concatenate([rx_, dx]), (r, col)), shape=(nfluid, n))
    Gy = sp.csr_matrix((np.concatenate([ry_, dy]), (r, col)), shape=(nfluid, n))
    return Gx, Gy


def solid_extrapolation(offsets, nbr, rx, ry, w, rho0, nfluid, gravity):
    """(S, c): every particle's pressure P = S P_f + c from the fluid's P_f (Pa). Fluid rows
    are the identity; a solid particle w takes sum_f W_wf (P_f + rho0_f g . (r_w - r_f)) /
    sum_f W_wf over its fluid neighbours (Adami et al. 2012, walls at rest), or 0 with none."""
    n = offsets.shape[0] - 1
    rows = _pair_rows(offsets)
    sel = (rows >= nfluid) & (nbr < nfluid)
    r, f, ww = rows[sel], nbr[sel], w[sel]
    den = np.bincount(r, ww, n)
    wn = ww / den[r]
    gx, gy = gravity
    c = np.bincount(r, wn * rho0[f] * (gx * rx[sel] + gy * ry[sel]), n)
    own = np.arange(nfluid)
    S = sp.csr_matrix((np.concatenate([np.ones(nfluid), wn]),
                       (np.concatenate([own, r]), np.concatenate([own, f]))), shape=(n, nfluid))
    c[:nfluid] = 0.0
    return S, c


class ExactSolver:
    """The pressure solve of ``projection = exact`` (module docstring): solve, then
    ``acceleration`` applies -(1/rho) grad P with the very operator the solve inverted."""

    def __init__(self, gravity):
        self.gravity = tuple(float(g) for g in gravity)
        self._grad = None
        self.total_iterations = 0
        self.rebuilds = 0
        self.guess = None

    @staticmethod
    def rebuild_due(step: int) -> bool:
        """A direct solve keeps nothing between steps: every step is a point a checkpoint can
        resume from bitwise."""
        return True

    def pressure(self, ps, nb, geom, surface, source):
        """Solve for P (written into ``ps.p`` for every particle; 0 on the free surface) and
        return the solution's figures. ``source`` is the PPE's right-hand side per particle
        (1/s^2; div(grad P / rho) = source)."""
        offsets, nbr = nb
        rx, ry, w, dwr = geom
        nf = ps.nfluid
        Dx, Dy = divergence_operator(offsets, nbr, rx, ry, dwr, ps.vol, nf)
        Dx, Dy = Dx[:nf], Dy[:nf]
        Gx, Gy = gradient_operator(offsets, nbr, rx, ry, dwr, ps.vol, nf, surface)
        S, c = solid_extrapolation(offsets, nbr, rx, ry, w, ps.rho0, nf, self.gravity)
        inv_rho = sp.diags(1.0 / ps.rho[:nf])
        GxS, GyS = (Gx @ S).tocsr(), (Gy @ S).tocsr()
        A = (Dx @ (inv_rho @ GxS) + Dy @ (inv_rho @ GyS)).tocsr()
        rhs = source[:nf] - (Dx @ ((Gx @ c) / ps.rho[:nf]) + Dy @ ((Gy @ c) / ps.rho[:nf]))
        rows = np.flatnonzero(~surface[:nf])
        p_f = np.zeros(nf)
        residual = 0.0
        if rows.size:
            Au = A[rows][:, rows]
            b = rhs[rows]
            x = spla.spsolve(Au.tocsc(), b)
            if not np.all(np.isfinite(x)):
                raise PressureSolveError("exact projection: the system is singular")
            bn = float(np.linalg.norm(b))
            residual = float(np.linalg.norm(Au @ x - b)) / bn if bn > 0 else 0.0
            p_f[rows] = x
        ps.p[:] = S @ p_f + c
        self._grad = (Gx, Gy)
        self.total_iterations += 1
        self.guess = p_f
        return PPESolution(ps.p, 1, residual)

    def acceleration(self, ps):
        """-(1/rho) grad P for the fluid, m/s^2, with the gradient of the last solve."""
        Gx, Gy = self._grad
        rho = ps.rho[:ps.nfluid]
        return -(Gx @ ps.p) / rho, -(Gy @ ps.p) / rho

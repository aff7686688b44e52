"""SPH sums over a CSR neighbour list (Numba): paper eq 10-13 and the velocity gradient.

Naming: particle a is the row, b its neighbour; ``rx, ry`` = r_a - r_b; ``w`` = W_ab;
``dwr`` = (dW/dr)/r, so grad_a W_ab = dwr * (rx, ry). Every particle carries a volume ``vol``
(dx^2 in 2-D, m^2) and a rest density ``rho0`` (kg/m^3); m_b = rho0_b vol_b.
Each function writes only its own particle's entry, so the loops are race-free and
deterministic under ``prange``.
"""

from __future__ import annotations

import math

import numpy as np
from numba import njit, prange

from mfisph.case.particles import KIND_DUMMY
from mfisph.physics.kernels import kernel_dw, kernel_w


@njit(cache=True, parallel=True)
def pair_geometry(x, y, offsets, nbr, h, code):
    """Per-pair ``rx, ry, w, dwr`` for the neighbour list (see module docstring)."""
    m = nbr.shape[0]
    rx = np.empty(m)
    ry = np.empty(m)
    w = np.empty(m)
    dwr = np.empty(m)
    n = x.shape[0]
    for a in prange(n):
        for k in range(offsets[a], offsets[a + 1]):
            b = nbr[k]
            dx = x[a] - x[b]
            dy = y[a] - y[b]
            r = np.sqrt(dx * dx + dy * dy)
            rx[k] = dx
            ry[k] = dy
            w[k] = kernel_w(r, h, code)
            dwr[k] = kernel_dw(r, h, code) / max(r, 1e-12 * h)
    return rx, ry, w, dwr


@njit(cache=True, parallel=True)
def number_density(offsets, nbr, w, w0):
    """n_a = W(0) + sum_b W_ab, 1/m^2: the particle's own density is rho0_a vol_a n_a
    (Hu & Adams 2006), free of the interface smearing of the mass sum (eq 10)."""
    n = offsets.shape[0] - 1
    out = np.empty(n)
    for a in prange(n):
        s = w0
        for k in range(offsets[a], offsets[a + 1]):
            s += w[k]
        out[a] = s
    return out


@njit(cache=True, parallel=True)
def shepard_fluid_density(offsets, nbr, w, w0, rho0, is_fluid, fallback):
    """Shepard average over fluid neighbours: sum_b f_b W_ab / sum_b W_ab (self included for
    fluid particles); ``fallback`` where no fluid is in range.

    With f = rho0 this is the Shepard-normalised eq 10: for a fluid particle the mixed density
    that paper 4.3 reads interfaces from; for a wall particle the density of the fluid next to
    it, used for its PPE coefficients and dummy pressures. With f = u* it extrapolates the
    fluid's predicted velocity onto the wall (:mod:`mfisph.ppe.pressure`).
    """
    n = offsets.shape[0] - 1
    out = np.empty(n)
    for a in prange(n):
        num = 0.0
        den = 0.0
        if is_fluid[a]:
            num = w0 * rho0[a]
            den = w0
        for k in range(offsets[a], offsets[a + 1]):
            b = nbr[k]
            if is_fluid[b]:
                num += w[k] * rho0[b]
                den += w[k]
        out[a] = num / den if den > 0.0 else fallback
    return out


@njit(cache=True, inline="always")
def gradient_sums(offsets, nbr, rx, ry, dwr, vol, u, v, a):
    """G_ij = sum_b V_b (u_b - u_a)_i (grad_a W_ab)_j at particle a, 1/s: (G_xx, G_xy, G_yx,
    G_yy), the plain SPH velocity gradient."""
    sxx = 0.0
    sxy = 0.0
    syx = 0.0
    syy = 0.0
    for k in range(offsets[a], offsets[a + 1]):
        b = nbr[k]
        f = vol[b] * dwr[k]
        du = u[b] - u[a]
        dv = v[b] - v[a]
        sxx += f * du * rx[k]
        sxy += f * du * ry[k]
        syx += f * dv * rx[k]
        syy += f * dv * ry[k]
    return sxx, sxy, syx, syy


@njit(cache=True, inline="always")
def moment_matrix(offsets, nbr, rx, ry, dwr, vol, a):
    """M_a = sum_b V_b (r_b - r_a) x grad_a W_ab at particle a (symmetric, as grad W lies along
    r): (M_xx, M_xy, M_yy), the identity on a full support to the kernel's lattice sum."""
    mxx = 0.0
    mxy = 0.0
    myy = 0.0
    for k in range(offsets[a], offsets[a + 1]):
        f = vol[nbr[k]] * dwr[k]
        mxx -= f * rx[k] * rx[k]
        mxy -= f * rx[k] * ry[k]
        myy -= f * ry[k] * ry[k]
    return mxx, mxy, myy


@njit(cache=True, parallel=True)
def velocity_gradient(offsets, nbr, rx, ry, dwr, vol, u, v, nfluid):
    """grad u_a = sum_b V_b (u_b - u_a) (x) grad_a W_ab for the first ``nfluid`` particles.

    Returns (dudx, dudy, dvdx, dvdy), 1/s. Wall and dummy neighbours carry the velocity
    ``u, v`` gives them (``wall_slip``: the fluid's mirrored for free slip, 0 at rest).
    """
    dudx = np.zeros(nfluid)
    dudy = np.zeros(nfluid)
    dvdx = np.zeros(nfluid)
    dvdy = np.zeros(nfluid)
    for a in prange(nfluid):
        dudx[a], dudy[a], dvdx[a], dvdy[a] = gradient_sums(offsets, nbr, rx, ry, dwr, vol, u,
                                                           v, a)
    return dudx, dudy, dvdx, dvdy


@njit(cache=True, parallel=True)
def solid_velocity(offsets, nbr, w, u, v, nfluid, nx, ny, mirror_normal, sign):
    """The velocity each solid particle carries in the viscous and SPS sums, m/s.

    u~ = sum_f W_sf u_f / sum_f W_sf over the fluid neighbours f of solid particle s (0 with
    none in reach; Adami, Hu & Adams 2012); with ``mirror_normal`` its component along the
    wall normal (nx, ny) (unit, per solid particle) is reversed, u~ - 2 (u~ . n) n; then
    times ``sign``. Returns (us, vs) over the solid particles (index i is particle
    nfluid + i).
    """
    n = offsets.shape[0] - 1
    us = np.zeros(n - nfluid)
    vs = np.zeros(n - nfluid)
    for i in prange(n - nfluid):
        a = nfluid + i
        den = 0.0
        su = 0.0
        sv = 0.0
        for k in range(offsets[a], offsets[a + 1]):
            b = nbr[k]
            if b < nfluid:
                den += w[k]
                su += w[k] * u[b]
                sv += w[k] * v[b]
        if den > 0.0:
            mu = su / den
            mv = sv / den
            if mirror_normal:
                un = mu * nx[i] + mv * ny[i]
                mu -= 2.0 * un * nx[i]
                mv -= 2.0 * un * ny[i]
            us[i] = sign * mu
            vs[i] = sign * mv
    return us, vs


@njit(cache=True, parallel=True)
def viscous_acceleration(offsets, nbr, rx, ry, dwr, vol, rho, nu, u, v, nfluid):
    """Laminar viscous term, paper eq 13, m/s^2, for the first ``nfluid`` particles:

    (mu/rho lap u)_a = sum_b m_b 2 (nu_a + nu_b) / (rho_a + rho_b) (u_a - u_b) F_ab,
    F_ab = r_ab . grad_a W_ab / |r_ab|^2 = dwr. Walls carry the velocity ``u, v`` gives them
    (``wall_slip``) and the fluid's nu.
    """
    ax = np.zeros(nfluid)
    ay = np.zeros(nfluid)
    for a in prange(nfluid):
        sx = 0.0
        sy = 0.0
        for k in range(offsets[a], offsets[a + 1]):
            b = nbr[k]
            nub = nu[b] if nu[b] > 0.0 else nu[a]
            c = rho[b] * vol[b] * 2.0 * (nu[a] + nub) / (rho[a] + rho[b]) * dwr[k]
            sx += c * (u[a] - u[b])
            sy += c * (v[a] - v[b])
        ax[a] = sx
        ay[a] = sy
    return ax, ay


@njit(cache=True, parallel=True)
def stress_divergence(offsets, nbr, rx, ry, dwr, vol, rho, txx, txy, tyy, nfluid, nstress):
    """(1/rho_a) div(tau)_a = (1/rho_a) sum_b V_b (tau_a + tau_b) . grad_a W_ab, m/s^2.

    ``txx, txy, tyy`` are tau/rho (m^2/s^2) for the first ``nstress`` particles (the fluid);
    others carry none. The volume form keeps a density jump from creating a spurious force.
    """
    ax = np.zeros(nfluid)
    ay = np.zeros(nfluid)
    for a in prange(nfluid):
        sx = 0.0
        sy = 0.0
        axx = rho[a] * txx[a]
        axy = rho[a] * txy[a]
        ayy = rho[a] * tyy[a]
        for k in range(offsets[a], offsets[a + 1]):
            b = nbr[k]
            bxx = axx
            bxy = axy
            byy = ayy
            if b < nstress:
                bxx += rho[b] * txx[b]
                bxy += rho[b] * txy[b]
                byy += rho[b] * tyy[b]
            f = vol[b] * dwr[k]
            gx = f * rx[k]
            gy = f * ry[k]
            sx += bxx * gx + bxy * gy
            sy += bxy * gx + byy * gy
        ax[a] = sx / rho[a]
        ay[a] = sy / rho[a]
    return ax, ay


@njit(cache=True, parallel=True)
def pressure_acceleration(offsets, nbr, rx, ry, dwr, vol, rho, p, nfluid, symmetric,
                          local_base, weighted=False):
    """-(1/rho) grad P for the first ``nfluid`` particles, m/s^2 (paper eq 8, 11).

    symmetric=True: -(1/rho_a) sum_b V_b (P_a + P_b) grad_a W_ab (Colagrossi & Landrini 2003),
    which is eq 11 for one fluid; with the paper's mass weights m_b/rho_b^2 a density jump
    would add a spurious force of order P grad(rho)/rho^2 at every interface.
    symmetric=False: the difference form with (P_b - P_a).
    local_base=True (with symmetric): (P_a + P_b - 2 P_min,a) with P_min,a the lowest pressure
    among a and its neighbours. The symmetric sum's error from an imperfect particle
    arrangement, 2 P_a sum_b V_b grad W, grows with the absolute pressure, so deep water went
    unstable at the bed; measured from the local minimum it scales with the local pressure
    variation only, and the repulsion that keeps particles from pairing stays.
    """
    ax = np.zeros(nfluid)
    ay = np.zeros(nfluid)
    sgn = 1.0 if symmetric else -1.0
    for a in prange(nfluid):
        sx = 0.0
        sy = 0.0
        base = 0.0
        if local_base and symmetric:
            base = p[a]
            for k in range(offsets[a], offsets[a + 1]):
                base = min(base, p[nbr[k]])
        pa = sgn * (p[a] - base) - base
        if weighted:
            for k in range(offsets[a], offsets[a + 1]):
                b = nbr[k]
                # 2 / (rho_a + rho_b) times rho_b (P_a - B) + rho_a (P_b - B): the
                # density-weighted pair pressure, (P_a + P_b - 2B) within one fluid
                f = (vol[b] * 2.0 * (rho[b] * (pa + base) + rho[a] * (p[b] - base))
                     / (rho[a] + rho[b]) * dwr[k])
                sx += f * rx[k]
                sy += f * ry[k]
        else:
            for k in range(offsets[a], offsets[a + 1]):
                b = nbr[k]
                f = vol[b] * (pa + p[b]) * dwr[k]
                sx += f * rx[k]
                sy += f * ry[k]
        ax[a] = -sx / rho[a]
        ay[a] = -sy / rho[a]
    return ax, ay


@njit(cache=True, inline="always")
def smallest_eigenvalue(mxx, mxy, myy):
    """The smaller eigenvalue of the symmetric 2 x 2 matrix [[mxx, mxy], [mxy, myy]] (the
    moment matrix M_a: 1 on a full support, about 0.5 on a free surface, 0 for a lone
    particle)."""
    return 0.5 * (mxx + myy) - np.sqrt(0.25 * (mxx - myy) ** 2 + mxy * mxy)


@njit(cache=True, parallel=True)
def renormalised_pressure_acceleration(offsets, nbr, rx, ry, dwr, vol, rho, p, selected,
                                       min_eigenvalue):
    """-(1/rho) grad P by the renormalised difference form on the ``selected`` particles, m/s^2.

    grad P_a = M_a^-1 sum_b V_b (P_b - P_a) grad_a W_ab with the moment matrix
    M_a = sum_b V_b (r_b - r_a) x grad_a W_ab (Bonet & Lok 1999; symmetric, as grad W is along
    r), which is exact for a linear pressure on any support. On a free-surface particle the
    support is cut in half: the lattice's top row has M = diag(0.74, 0.50), so the plain forms
    give it half of the vertical gradient (the pressure force is rho g / 2 where rho g
    balances gravity) and the top row sinks into the second. Returns (ax, ay, done) over
    ``selected.shape[0]`` particles; ``done`` is False where a particle is not selected or
    where M's smallest eigenvalue is below ``min_eigenvalue`` (a thin jet or a lone particle,
    whose M^-1 would multiply the noise), and ax, ay are 0 there.
    """
    n = selected.shape[0]
    ax = np.zeros(n)
    ay = np.zeros(n)
    done = np.zeros(n, dtype=np.bool_)
    for a in prange(n):
        if not selected[a]:
            continue
        gx = 0.0
        gy = 0.0
        for k in range(offsets[a], offsets[a + 1]):
            f = vol[nbr[k]] * dwr[k]
            dp = p[nbr[k]] - p[a]
            gx += f * dp * rx[k]
            gy += f * dp * ry[k]
        mxx, mxy, myy = moment_matrix(offsets, nbr, rx, ry, dwr, vol, a)
        lam = smallest_eigenvalue(mxx, mxy, myy)
        if lam < min_eigenvalue:
            continue
        det = mxx * myy - mxy * mxy
        ax[a] = -(myy * gx - mxy * gy) / (det * rho[a])
        ay[a] = -(mxx * gy - mxy * gx) / (det * rho[a])
        done[a] = True
    return ax, ay, done


@njit(cache=True, parallel=True)
def velocity_divergence(offsets, nbr, rx, ry, dwr, vol, u, v):
    """div u_a = sum_b V_b (u_b - u_a) . grad_a W_ab, 1/s, for every particle (walls: u = 0)."""
    n = offsets.shape[0] - 1
    out = np.empty(n)
    for a in prange(n):
        s = 0.0
        for k in range(offsets[a], offsets[a + 1]):
            b = nbr[k]
            s += vol[b] * dwr[k] * ((u[b] - u[a]) * rx[k] + (v[b] - v[a]) * ry[k])
        out[a] = s
    return out


@njit(cache=True, parallel=True)
def corrected_velocity_divergence(offsets, nbr, rx, ry, dwr, vol, u, v, min_eigenvalue):
    """div u_a = sum_b V_b (u_b - u_a) . M_a^-1 grad_a W_ab, 1/s, with the moment matrix
    M_a = sum_b V_b (r_b - r_a) x grad_a W_ab (kernel-gradient correction, Bonet & Lok 1999):
    exact for a linear velocity on any support, so a disordered or truncated support adds no
    divergence of its own to a smooth flow. Where M's smallest eigenvalue is below
    ``min_eigenvalue`` (spray, a thin jet) the plain sum is kept. Walls: u = 0."""
    n = offsets.shape[0] - 1
    out = np.empty(n)
    for a in prange(n):
        mxx, mxy, myy = moment_matrix(offsets, nbr, rx, ry, dwr, vol, a)
        gxx, gxy, gyx, gyy = gradient_sums(offsets, nbr, rx, ry, dwr, vol, u, v, a)
        lam = smallest_eigenvalue(mxx, mxy, myy)
        if lam < min_eigenvalue:
            out[a] = gxx + gyy
            continue
        # div = tr(G M^-1), M^-1 = [[myy, -mxy], [-mxy, mxx]] / det
        out[a] = (gxx * myy - (gxy + gyx) * mxy + gyy * mxx) / (mxx * myy - mxy * mxy)
    return out


@njit(cache=True, parallel=True)
def fluid_solid_density(offsets, nbr, w, w0, is_fluid):
    """Number density split into its fluid and solid parts, (n_f, n_s), 1/m^2 (self included).

    n_f / (n0 - n_s) is the fraction of the *non-solid* part of the support that holds fluid:
    1 in the bulk and against a submerged wall, about 0.79 on a free surface. Counting wall
    particles as fluid would hide the free surface where it meets a side wall.
    """
    n = offsets.shape[0] - 1
    nfl = np.empty(n)
    nso = np.empty(n)
    for a in prange(n):
        f = 0.0
        s = 0.0
        if is_fluid[a]:
            f = w0
        else:
            s = w0
        for k in range(offsets[a], offsets[a + 1]):
            if is_fluid[nbr[k]]:
                f += w[k]
            else:
                s += w[k]
        nfl[a] = f
        nso[a] = s
    return nfl, nso


@njit(cache=True)
def _tangential(sx, sy, nx, ny):
    """(sx, sy) without its component along the direction (nx, ny) (any length; unchanged
    when it is zero)."""
    n = np.sqrt(nx * nx + ny * ny)
    if n == 0.0:
        return sx, sy
    nx /= n
    ny /= n
    d = sx * nx + sy * ny
    return sx - d * nx, sy - d * ny


@njit(cache=True, parallel=True)
def shifting_displacement(offsets, nbr, rx, ry, dwr, vol, rho0, nfluid, surface, near_surface,
                          coef):
    """Fickian particle shifting, Lind et al. (2012): dr_a = -coef grad C_a, m.

    grad C_a = sum_b V_b grad_a W_ab (solids included, so a wall pushes back). ``coef`` is
    A h U dt (m^2). On and next to the free surface the component along the surface normal
    n = -grad C / |grad C| is removed, so shifting does not spray surface particles outward;
    a particle with a fluid of another density in its support (a fluid-fluid interface) keeps
    only the component along the interface, normal to grad rho0 = sum_b V_b (rho0_b - rho0_a)
    grad_a W_ab over its fluid neighbours (Mokos et al. 2017), so shifting never carries a
    particle across the interface (which would raise the potential energy).
    """
    dxs = np.zeros(nfluid)
    dys = np.zeros(nfluid)
    for a in prange(nfluid):
        gx = 0.0
        gy = 0.0
        grx = 0.0
        gry = 0.0
        for k in range(offsets[a], offsets[a + 1]):
            b = nbr[k]
            f = vol[b] * dwr[k]
            gx += f * rx[k]
            gy += f * ry[k]
            if b < nfluid:
                drho = rho0[b] - rho0[a]
                grx += f * drho * rx[k]
                gry += f * drho * ry[k]
        sx, sy = _tangential(-coef * gx, -coef * gy, grx, gry)
        if surface[a] or near_surface[a]:
            sx, sy = _tangential(sx, sy, gx, gy)
            if surface[a]:
                sx = 0.0
                sy = 0.0
        dxs[a] = sx
        dys[a] = sy
    return dxs, dys


@njit(cache=True, parallel=True)
def number_density_gradient(offsets, nbr, rx, ry, dwr, nfluid):
    """grad n_a = sum_b grad_a W_ab, 1/m^3, for the first ``nfluid`` particles."""
    gx = np.zeros(nfluid)
    gy = np.zeros(nfluid)
    for a in prange(nfluid):
        sx = 0.0
        sy = 0.0
        for k in range(offsets[a], offsets[a + 1]):
            sx += dwr[k] * rx[k]
            sy += dwr[k] * ry[k]
        gx[a] = sx
        gy[a] = sy
    return gx, gy


@njit(cache=True, parallel=True)
def highest_fluid_neighbour(offsets, nbr, height, is_fluid, first):
    """The greatest ``height`` (m) among each particle's fluid neighbours, for the particles
    from ``first`` on (-inf before it, and with no fluid neighbour)."""
    n = offsets.shape[0] - 1
    out = np.full(n, -np.inf)
    for a in prange(first, n):
        top = -np.inf
        for k in range(offsets[a], offsets[a + 1]):
            b = nbr[k]
            if is_fluid[b] and height[b] > top:
                top = height[b]
        out[a] = top
    return out


@njit(cache=True, inline="always")
def _held(b, kind, parent, held):
    """Whether neighbour b's pressure is a held P = 0 (a Dirichlet wall particle, or a dummy
    mirroring one)."""
    q = parent[b] if kind[b] == KIND_DUMMY else b
    return held[q]


@njit(cache=True, parallel=True)
def surface_extrapolation(offsets, nbr, rx, ry, dwr, vol, rho, kind, parent, held, selected,
                          delta, full_sum, min_fill):
    """The eq-12 Laplacian row of a free-surface particle completed by its missing neighbours,
    whose pressure is extrapolated linearly to P = 0 at ``delta`` (m) above the particle along
    the outward normal n: P_g = P_a (1 - s_n / delta), s_n the missing neighbour's height over
    a along n. A neighbour that holds P = 0 (``held``: a wall particle above the water, or a
    dummy mirroring one) counts as missing too. On a full support sum_b c_ab (r_b - r_a)
    vanishes, so the missing neighbours' sum_g c_ag (P_a - P_g) = (P_a / delta) n . sum_g
    c_ag (r_g - r_a) equals (P_a / delta) |S_a| with S_a = sum_b c_ab (r_a - r_b) over the
    present neighbours and n = S_a / |S_a| (c_ab = -V_b 4/(rho_a + rho_b) F_ab > 0, the row's
    coefficients). A selected particle whose present neighbours' coefficient sum is below
    ``min_fill`` of the full lattice's (``full_sum`` = -sum V F over the lattice, 1/m^2, times
    2/rho_a: a thin jet, spray) keeps P = 0.

    Returns (extra, nx, ny, extrapolated): ``extra`` (m/kg, the PPE's diagonal: times Pa it
    gives 1/s^2) added to the row's diagonal, which already holds the held neighbours'
    coefficients, so that the row reads sum_present c_ab (P_a - P_b) + (|S_a| / delta) P_a;
    the normal; and which rows are extrapolated (all zero / False elsewhere)."""
    n = selected.shape[0]
    extra = np.zeros(n)
    nx = np.zeros(n)
    ny = np.zeros(n)
    done = np.zeros(n, dtype=np.bool_)
    for a in prange(n):
        if not selected[a]:
            continue
        sx = 0.0
        sy = 0.0
        present = 0.0
        held_sum = 0.0
        for k in range(offsets[a], offsets[a + 1]):
            b = nbr[k]
            c = -vol[b] * 4.0 / (rho[a] + rho[b]) * dwr[k]
            if _held(b, kind, parent, held):
                held_sum += c
                continue
            present += c
            sx += c * rx[k]
            sy += c * ry[k]
        s = math.sqrt(sx * sx + sy * sy)
        if present < min_fill * 2.0 * full_sum / rho[a] or s == 0.0:
            continue
        extra[a] = s / delta - held_sum
        nx[a] = sx / s
        ny[a] = sy / s
        done[a] = True
    return extra, nx, ny, done


@njit(cache=True, parallel=True)
def extrapolated_surface_acceleration(offsets, nbr, rx, ry, dwr, vol, rho, p, kind, parent,
                                      held, selected, nx, ny, delta, moment):
    """-(1/rho) grad P on the ``selected`` free-surface particles (the first ones, fluid) with
    the missing neighbours' pressure extrapolated to P = 0 at ``delta`` above the particle
    along (nx, ny) (:func:`surface_extrapolation`; held neighbours count as missing), m/s^2:
    the difference form sum_b V_b (P_b - P_a) grad W over the present neighbours plus the
    missing ones', -(P_a / delta) (moment n - sum_b V_b s_n grad W), where ``moment`` is the
    full lattice's sum V (r_b - r_a) . n grad W along n (1 for an exact kernel)."""
    nf = selected.shape[0]
    ax = np.zeros(nf)
    ay = np.zeros(nf)
    for a in prange(nf):
        if not selected[a]:
            continue
        gx = 0.0
        gy = 0.0
        mx = 0.0
        my = 0.0
        for k in range(offsets[a], offsets[a + 1]):
            b = nbr[k]
            if _held(b, kind, parent, held):
                continue
            f = vol[b] * dwr[k]
            gx += f * (p[b] - p[a]) * rx[k]
            gy += f * (p[b] - p[a]) * ry[k]
            s_n = -(rx[k] * nx[a] + ry[k] * ny[a])  # (r_b - r_a) . n
            mx += f * s_n * rx[k]
            my += f * s_n * ry[k]
        q = p[a] / delta
        gx -= q * (moment * nx[a] - mx)
        gy -= q * (moment * ny[a] - my)
        ax[a] = -gx / rho[a]
        ay[a] = -gy / rho[a]
    return ax, ay

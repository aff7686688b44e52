"""Front speeds of a full-depth lock exchange from two-layer shallow-water theory.

The one place the project takes its reference front speeds from (``docs/references.md`` section 2).
Rigid lid, depth H, heavy fluid rho_h behind the gate, light rho_l ahead, no mixing. In the
non-Boussinesq lock exchange (Lowe, Rottman & Linden 2005, JFM 537; 0.61 <= rho_l/rho_h <= 1
covers the paper's cases) the solution has no internal bore:

- the light front runs into the heavy fluid as Benjamin's (1968) energy-conserving current of
  half the depth, at U_l = 1/2 sqrt(g'_h H) with g'_h = g (rho_h - rho_l) / rho_h;
- behind it the two layers are half and half, the heavy one moving forward at U_l;
- an expansion wave of the slow characteristic family carries that state to the dense
  front, where Benjamin's condition for a dense current of depth h in the light ambient
  closes it: U_d^2 = g'_l H (h/H)(1 - h/H)(2 - h/H) / (1 + h/H), g'_l = g (rho_h - rho_l)
  / rho_l.

For 1300 / 1000 kg/m3 and H = 0.25 m: U_d = 0.446 m/s at h = 0.43 H, U_l = 0.376 m/s (the
numbers of docs/references.md section 2, which :mod:`tests.unit.test_theory` checks). In the
Boussinesq limit both fronts run at 1/2 sqrt(g' H) at half depth.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

G = 9.81
"""Gravitational acceleration of the project's scenes, m/s^2."""


@dataclass(frozen=True)
class LockExchangeFronts:
    """Front speeds (m/s) and the dense front's depth fraction h/H."""

    dense_speed: float
    dense_depth: float
    light_speed: float


def benjamin_speed(eta: float, g_prime: float, depth: float) -> float:
    """Benjamin's (1968) energy-conserving speed of a current filling eta of the depth, m/s."""
    return math.sqrt(g_prime * depth * eta * (1.0 - eta) * (2.0 - eta) / (1.0 + eta))


def _flux(state, rho_h, rho_l, gdepth):
    """Fluxes of the rigid-lid two-layer equations in (eta, q), q = rho_h u_h - rho_l u_l,
    with zero net volume flux (u_h = (1 - eta) s, u_l = -eta s, s = u_h - u_l)."""
    eta, q = state
    s = q / (rho_h * (1.0 - eta) + rho_l * eta)
    return np.array([eta * (1.0 - eta) * s,
                     0.5 * rho_h * (1.0 - eta) ** 2 * s * s - 0.5 * rho_l * eta * eta * s * s
                     + (rho_h - rho_l) * gdepth * eta])


def _slow_direction(state, rho_h, rho_l, gdepth):
    """dq/deta along the slow characteristic family (the smaller eigenvalue)."""
    jac = np.empty((2, 2))
    for j, d in enumerate((1e-7, 1e-7 * max(1.0, abs(state[1])))):
        e = np.zeros(2)
        e[j] = d
        jac[:, j] = (_flux(state + e, rho_h, rho_l, gdepth)
                     - _flux(state - e, rho_h, rho_l, gdepth)) / (2 * d)
    w, v = np.linalg.eig(jac)
    r = v[:, int(np.argmin(w.real))].real
    return r[1] / r[0]


def lock_exchange_fronts(rho_heavy: float, rho_light: float, depth: float,
                         g: float = G) -> LockExchangeFronts:
    """Dense and light front speeds of a full-depth lock release (see the module docstring).

    Raises ``ValueError`` unless rho_heavy > rho_light > 0 and depth > 0.
    """
    if not (rho_heavy > rho_light > 0.0) or depth <= 0.0:
        raise ValueError("need rho_heavy > rho_light > 0 and depth > 0")
    gh = g * (rho_heavy - rho_light) / rho_heavy
    gl = g * (rho_heavy - rho_light) / rho_light
    u_light = 0.5 * math.sqrt(gh * depth)
    gdepth = g * depth
    state = np.array([0.5, 2.0 * u_light * 0.5 * (rho_heavy + rho_light)])

    def mismatch(st):
        eta = st[0]
        u_heavy = (1.0 - eta) * st[1] / (rho_heavy * (1.0 - eta) + rho_light * eta)
        return u_heavy - benjamin_speed(eta, gl, depth)

    step = -1e-3
    prev = mismatch(state)
    if abs(prev) < 1e-12 * u_light:
        return LockExchangeFronts(benjamin_speed(0.5, gl, depth), 0.5, u_light)
    while state[0] > 0.05:
        # one RK4 step of dq/deta along the expansion wave
        k1 = _slow_direction(state, rho_heavy, rho_light, gdepth)
        k2 = _slow_direction(state + 0.5 * step * np.array([1, k1]), rho_heavy, rho_light,
                             gdepth)
        k3 = _slow_direction(state + 0.5 * step * np.array([1, k2]), rho_heavy, rho_light,
                             gdepth)
        k4 = _slow_direction(state + step * np.array([1, k3]), rho_heavy, rho_light, gdepth)
        new = state + step * np.array([1.0, (k1 + 2 * k2 + 2 * k3 + k4) / 6.0])
        cur = mismatch(new)
        if np.sign(cur) != np.sign(prev):
            frac = prev / (prev - cur)  # linear interpolation of the crossing
            eta = float(state[0] + frac * (new[0] - state[0]))
            return LockExchangeFronts(benjamin_speed(eta, gl, depth), eta, u_light)
        state, prev = new, cur
    raise ValueError("no dense front found on the expansion wave (density ratio outside the "
                     "two-layer theory's range)")


def dense_front_speed(rho_heavy: float, rho_light: float, depth: float, g: float = G) -> float:
    """The dense front's speed of :func:`lock_exchange_fronts`, m/s."""
    return lock_exchange_fronts(rho_heavy, rho_light, depth, g).dense_speed


# -- the gallery's analytic references


def ritter_front(T):
    """Dam-break surge front of shallow-water theory (Ritter 1892) in Martin & Moyce's
    scaling, Z = z/a = 1 + sqrt(2) T with T = t sqrt(2 g/a): the front of an ideal fluid on a
    dry frictionless bed runs at 2 sqrt(g a). An upper bound for the real surge."""
    return 1.0 + math.sqrt(2.0) * np.asarray(T, dtype=float)


def standing_wave_period(length: float, depth: float, mode: int = 1, g: float = G) -> float:
    """Period (s) of the linear standing wave of ``mode`` half wavelengths in a closed tank
    of ``length`` and still-water ``depth`` (m): omega^2 = g k tanh(k d), k = mode pi / L."""
    k = mode * math.pi / length
    return 2.0 * math.pi / math.sqrt(g * k * math.tanh(k * depth))


def interfacial_wave_period(length: float, h_lower: float, h_upper: float,
                            rho_lower: float, rho_upper: float, mode: int = 1,
                            g: float = G) -> float:
    """Period (s) of the linear internal seiche of ``mode`` half wavelengths on the interface
    of two layers (lower: depth ``h_lower`` m, density ``rho_lower`` kg/m3; upper: ``h_upper``,
    ``rho_upper``, with a free surface on top) in a closed tank of ``length`` m.

    The two-layer dispersion relation with a free surface (Lamb, Hydrodynamics, section 231),
    with c_i = coth(k h_i), k = mode pi / L,

        omega^4 (rho_l c_l c_u + rho_u) - omega^2 rho_l g k (c_l + c_u)
            + (rho_l - rho_u) g^2 k^2 = 0,

    has a fast (surface) root and a slow (interfacial) root; this is the slow one. It tends to
    the rigid-lid value omega^2 = g k (rho_l - rho_u) / (rho_l c_l + rho_u c_u) as
    rho_u -> rho_l, and to one layer's surface wave as rho_u -> 0."""
    if not rho_lower > rho_upper >= 0.0:
        raise ValueError(f"an internal seiche needs rho_lower > rho_upper >= 0, got "
                         f"{rho_lower} and {rho_upper}")
    k = mode * math.pi / length
    cl, cu = 1.0 / math.tanh(k * h_lower), 1.0 / math.tanh(k * h_upper)
    a = rho_lower * cl * cu + rho_upper
    b = rho_lower * g * k * (cl + cu)
    c = (rho_lower - rho_upper) * g * g * k * k
    # the smaller root of a w^2 - b w + c, written to avoid cancellation
    w2 = 2.0 * c / (b + math.sqrt(b * b - 4.0 * a * c))
    return 2.0 * math.pi / math.sqrt(w2)


def rayleigh_taylor_growth_rate(rho_heavy: float, rho_light: float, wavenumber: float,
                                nu: float = 0.0, g: float = G) -> float:
    """Linear growth rate (1/s) of a Rayleigh-Taylor perturbation of ``wavenumber`` k (1/m)
    with both fluids of kinematic viscosity ``nu`` (m2/s): n = sqrt(A g k + nu^2 k^4) - nu k^2,
    A = (rho_h - rho_l)/(rho_h + rho_l) the Atwood number (Chandrasekhar 1961, chapter X, the
    equal-kinematic-viscosity approximation; sqrt(A g k) when inviscid). A perturbation of
    amplitude a0 released at rest grows as a0 cosh(n t) while k a stays small."""
    if not rho_heavy > rho_light > 0.0:
        raise ValueError(f"Rayleigh-Taylor needs rho_heavy > rho_light > 0, got {rho_heavy} "
                         f"and {rho_light}")
    atwood = (rho_heavy - rho_light) / (rho_heavy + rho_light)
    k2 = wavenumber * wavenumber
    return math.sqrt(atwood * g * wavenumber + nu * nu * k2 * k2) - nu * k2


# -- the free surface's share of a lock exchange's front speed


def free_surface_bed_velocity(times, edges, phi, depth, points, dispersive=True, g=G):
    """Bed velocity of the free surface's linear response to a baroclinic pressure, m/s.

    The two-layer theory above has a rigid lid. Under a free surface the same release also
    drives the tank's surface seiche: the heavy column's extra hydrostatic pressure pushes
    water out of the lock at every depth, and the flow sloshes between the end walls. Depth
    integrating the linear momentum equation of a column holding a heavy layer of thickness h
    under light fluid gives the forcing as an equivalent surface elevation -phi/g, with

        phi = g (rho_h - rho_l) h^2 / (2 rho_bar H)   (m^2/s^2, rho_bar the column's mean),

    so each standing mode eta_n cos(k_n x) of a tank of length L (k_n = n pi / L, walls at
    x = edges[0] and edges[-1]) obeys

        a_n'' + omega_n^2 a_n = -(omega_n^2 / g) phi_n(t),

    with omega_n^2 = g k_n tanh(k_n H) (``dispersive``; g H k_n^2 in the shallow-water limit)
    and phi_n the mode's share of phi. The volume flux follows from d(eta)/dt = -dQ/dx, and
    the flow at the bed from the mode's cosh(k z) profile (the depth mean when not
    dispersive). The surface displacement stays small (phi/g ~ 3 cm for the paper's tank), so
    the linear response holds; its effect on the heavy fluid is second order and left out.

    ``times`` (s, increasing) and ``phi`` (frames x bins, on the bins ``edges``, m) give the
    forcing, interpolated linearly in time between frames; ``points`` is a sequence of
    (t, x) at which the bed velocity is returned (s, m). Each mode is advanced exactly over
    steps short against its period with the forcing held at the step's midpoint value.
    """
    times = np.asarray(times, dtype=float)
    edges = np.asarray(edges, dtype=float)
    phi = np.atleast_2d(np.asarray(phi, dtype=float))
    if phi.shape != (times.size, edges.size - 1):
        raise ValueError(f"phi must be (frames, bins) = ({times.size}, {edges.size - 1}), "
                         f"got {phi.shape}")
    x0, length = float(edges[0]), float(edges[-1] - edges[0])
    nbin = edges.size - 1
    k = np.arange(1, nbin + 1) * math.pi / length
    om2 = g * k * np.tanh(k * depth) if dispersive else g * depth * k * k
    om = np.sqrt(om2)
    # each mode's share of phi: exact integrals of cos(k (x - x0)) over every bin
    cell = (np.sin(np.outer(k, edges[1:] - x0)) - np.sin(np.outer(k, edges[:-1] - x0))) / k[:, None]
    share = (2.0 / length) * phi @ cell.T  # (frames, modes)
    bed = k / np.sinh(k * depth) if dispersive else np.full(nbin, 1.0 / depth)
    points = sorted((float(t), float(x), i) for i, (t, x) in enumerate(points))
    out = np.empty(len(points))
    a = np.zeros(nbin)
    rate = np.zeros(nbin)
    t_now = float(times[0])
    step = 0.1 / float(om.max())
    for t_want, x_want, i in points:
        while t_now < t_want - 1e-12:
            dt = min(step, t_want - t_now)
            f = np.array([np.interp(t_now + 0.5 * dt, times, share[:, j]) for j in range(nbin)])
            rest = -f / g  # the mode's equilibrium under this forcing
            c, s = np.cos(om * dt), np.sin(om * dt)
            a, rate = rest + (a - rest) * c + rate / om * s, -(a - rest) * om * s + rate * c
            t_now += dt
        flux = -rate * np.sin(k * (x_want - x0)) / k
        out[i] = float(np.sum(flux * bed))
    return out


def baroclinic_pressure(thickness, rho_heavy, rho_light, depth, g=G):
    """phi = g (rho_h - rho_l) h^2 / (2 rho_bar H), m^2/s^2, of heavy layers of thickness h
    (m, clipped to [0, H]) under light fluid: the forcing of :func:`free_surface_bed_velocity`."""
    h = np.clip(np.asarray(thickness, dtype=float), 0.0, depth)
    rho_bar = rho_light + (rho_heavy - rho_light) * h / depth
    return g * (rho_heavy - rho_light) * h * h / (2.0 * rho_bar * depth)

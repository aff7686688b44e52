"""Two-layer lock-exchange theory (mfisph.theory) against docs/references.md section 2."""

import math

import pytest

from mfisph.theory import benjamin_speed, dense_front_speed, lock_exchange_fronts


def test_paper_tank_matches_references():
    """1300 / 1000 kg/m3, H = 0.25 m: dense front 0.446 m/s at ~0.43 H, light front 0.376 m/s
    (docs/references.md section 2, the two-layer non-Boussinesq estimate)."""
    f = lock_exchange_fronts(1300.0, 1000.0, 0.25)
    assert f.dense_speed == pytest.approx(0.446, abs=0.002)
    assert f.dense_depth == pytest.approx(0.43, abs=0.01)
    assert f.light_speed == pytest.approx(0.376, abs=0.001)
    # the dense front is Benjamin's current in the light fluid at that depth
    gl = 9.81 * 300.0 / 1000.0
    assert f.dense_speed == pytest.approx(benjamin_speed(f.dense_depth, gl, 0.25), rel=1e-9)


def test_boussinesq_limit_is_half_depth_at_half_sqrt_g_prime_h():
    """Equal densities in the limit: both fronts at 1/2 sqrt(g' H), half the depth each."""
    f = lock_exchange_fronts(1001.0, 1000.0, 0.25)
    half = 0.5 * math.sqrt(9.81 * 1.0 / 1001.0 * 0.25)
    assert f.light_speed == pytest.approx(half, rel=1e-9)
    assert f.dense_speed == pytest.approx(half, rel=2e-3)
    assert f.dense_depth == pytest.approx(0.5, abs=2e-3)


def test_dense_front_outruns_light_front_and_thins_with_density_ratio():
    """Non-Boussinesq asymmetry (Lowe et al. 2005): the dense front is the faster one and the
    shallower, more so as the density ratio grows."""
    prev = None
    for rho in (1050.0, 1300.0, 2000.0):
        f = lock_exchange_fronts(rho, 1000.0, 0.25)
        assert f.dense_speed > f.light_speed
        if prev is not None:
            assert f.dense_depth < prev.dense_depth
        prev = f
    assert dense_front_speed(1300.0, 1000.0, 0.5) == pytest.approx(
        dense_front_speed(1300.0, 1000.0, 0.25) * math.sqrt(2.0), rel=1e-6)


@pytest.mark.parametrize("args", [(1000.0, 1300.0, 0.25), (1300.0, 1000.0, 0.0),
                                  (1300.0, -1.0, 0.25)])
def test_bad_input_raises(args):
    with pytest.raises(ValueError):
        lock_exchange_fronts(*args)


def test_interfacial_wave_has_its_two_known_limits():
    """No upper fluid: the lower layer's own surface wave. A small density step: the rigid-lid
    interfacial wave omega^2 = g k (rho_l - rho_u) / (rho_l coth k h_l + rho_u coth k h_u), to
    the order of the step."""
    from mfisph.theory import interfacial_wave_period, standing_wave_period

    assert interfacial_wave_period(1.0, 0.2, 0.3, 1000.0, 0.0) == pytest.approx(
        standing_wave_period(1.0, 0.2), rel=1e-12)
    k, hl, hu, rl, ru = math.pi / 0.5, 0.15, 0.1, 1001.0, 1000.0
    lid = 2 * math.pi / math.sqrt(9.81 * k * (rl - ru) / (rl / math.tanh(k * hl)
                                                         + ru / math.tanh(k * hu)))
    assert interfacial_wave_period(0.5, hl, hu, rl, ru) == pytest.approx(lid, rel=1e-3)
    # under a free surface the interface oscillates a little slower than under a lid
    assert interfacial_wave_period(0.5, hl, hu, 1300.0, 1000.0) > 2 * math.pi / math.sqrt(
        9.81 * k * 300.0 / (1300.0 / math.tanh(k * hl) + 1000.0 / math.tanh(k * hu)))
    with pytest.raises(ValueError, match="rho_lower > rho_upper"):
        interfacial_wave_period(0.5, hl, hu, 1000.0, 1000.0)


def test_rayleigh_taylor_rate_is_the_atwood_rate_less_viscosity():
    from mfisph.theory import rayleigh_taylor_growth_rate

    k = 2 * math.pi
    # docs/references.md section 4: A = 0.286, sqrt(A g k) = 1.34 1/s for the 1.8 / 1.0 box
    assert rayleigh_taylor_growth_rate(1.8, 1.0, k, 0.0, g=1.0) == pytest.approx(1.34, abs=5e-3)
    slow = rayleigh_taylor_growth_rate(1.8, 1.0, k, 0.00235, g=1.0)
    assert 1.2 < slow < 1.34
    # viscosity damps short waves hardest: the rate has a maximum in k
    rates = [rayleigh_taylor_growth_rate(1.8, 1.0, kk, 0.01, g=1.0) for kk in (1, 10, 100)]
    assert rates[1] > rates[0] and rates[1] > rates[2]
    with pytest.raises(ValueError, match="rho_heavy > rho_light"):
        rayleigh_taylor_growth_rate(1.0, 1.8, k)


def _one_mode(length, depth, amplitude, nbin=100):
    edges = [length * i / nbin for i in range(nbin + 1)]
    import numpy as np

    xc = 0.5 * (np.array(edges[1:]) + np.array(edges[:-1]))
    k = math.pi / length
    phi = np.vstack([amplitude * np.cos(k * xc)] * 2)
    return np.array(edges), phi, k


@pytest.mark.parametrize("dispersive", [True, False])
def test_free_surface_response_to_one_mode_switched_on_is_the_forced_oscillator(dispersive):
    """phi = A cos(k x) from t = 0 on: a(t) = -(A/g)(1 - cos w t), Q = -a' sin(k x)/k, the bed
    velocity Q k / sinh(k H) (depth mean Q / H in the shallow-water limit)."""
    from mfisph.theory import G, free_surface_bed_velocity

    length, depth, amp = 1.0, 0.25, 0.3
    edges, phi, k = _one_mode(length, depth, amp)
    w = math.sqrt(G * k * math.tanh(k * depth)) if dispersive else k * math.sqrt(G * depth)
    pts = [(t, 0.3) for t in (0.2, 0.5, 1.0, 2.0)]
    u = free_surface_bed_velocity([0.0, 5.0], edges, phi, depth, pts, dispersive=dispersive)
    bed = k / math.sinh(k * depth) if dispersive else 1.0 / depth
    for (t, x), got in zip(pts, u):
        rate = -(amp / G) * w * math.sin(w * t)
        assert got == pytest.approx(-rate * math.sin(k * x) / k * bed, rel=1e-4)


def test_free_surface_response_shallow_limit_is_the_linear_dam_break():
    """A step of the equivalent elevation phi/g (d) at mid-tank in the shallow-water limit: two
    waves at sqrt(g H) carry the flux d sqrt(g H)/2 away from the high side, the flow at the
    step is d/(2 H) sqrt(g H) until a reflection returns."""
    import numpy as np

    from mfisph.theory import G, free_surface_bed_velocity

    length, depth, d, nbin = 4.0, 0.25, 0.02, 400
    edges = np.linspace(0.0, length, nbin + 1)
    xc = 0.5 * (edges[1:] + edges[:-1])
    phi = np.vstack([np.where(xc < 2.0, G * d, 0.0)] * 2)
    c = math.sqrt(G * depth)
    u = free_surface_bed_velocity([0.0, 2.0], edges, phi, depth, [(0.5, 2.0), (0.5, 3.5)],
                                  dispersive=False)
    assert u[0] == pytest.approx(d / (2 * depth) * c, rel=0.03)
    assert abs(u[1]) < 0.02 * u[0]  # the wave (at 2 + 0.78 m) has not reached x = 3.5 m


def test_baroclinic_pressure_of_a_full_heavy_column():
    """A column all heavy: phi = g (rho_h - rho_l) H / (2 rho_h); none: 0; clipped to [0, H]."""
    from mfisph.theory import G, baroclinic_pressure

    assert baroclinic_pressure(0.25, 1300.0, 1000.0, 0.25) == pytest.approx(
        G * 300.0 * 0.25 / (2 * 1300.0))
    assert baroclinic_pressure(0.3, 1300.0, 1000.0, 0.25) == baroclinic_pressure(
        0.25, 1300.0, 1000.0, 0.25)
    assert baroclinic_pressure(0.0, 1300.0, 1000.0, 0.25) == 0.0

"""The scan-region free-surface test (Marrone et al. 2010) and the kernel-gradient-corrected
divergence, on lattices whose answer is known."""

import dataclasses

import numpy as np
from conftest import SCENES

from mfisph import load_scene
from mfisph.physics import terms as T
from mfisph.physics.kernels import KERNELS, kernel_w
from mfisph.physics.operators import corrected_velocity_divergence, velocity_divergence
from mfisph.physics.surfaces import scan_region_surface
from mfisph.simulation.model import Model


def still_tank(dx=0.02, **numerics):
    sc = load_scene(SCENES / "still_tank.yaml").with_run_options(dx=dx, turbulence="off")
    sc = dataclasses.replace(sc, numerics=sc.numerics.replace(**numerics))
    return Model.from_scene(sc)


def scan_flags(m):
    nb, geom = m.locate("neighbours")
    ps = m.particles
    rx, ry, _, dwr = geom
    return scan_region_surface(*nb, rx, ry, dwr, ps.vol, ps.nfluid, 2.0 * m.h / 3.0,
                               T.ScanRegionSurface.LAMBDA_SURFACE,
                               T.ScanRegionSurface.LAMBDA_INTERIOR)


def test_the_scan_flags_the_top_row_of_the_lattice_and_nothing_else():
    m = still_tank()
    ps = m.particles
    flags, lam = scan_flags(m)
    y = ps.y[:ps.nfluid]
    top = y > 0.18
    assert flags[top].all() and not flags[~top].any()
    # a full support's moment matrix is the identity to the kernel's lattice sum (0.997);
    # the top row's is cut in half along the vertical
    deep = y < 0.1
    np.testing.assert_allclose(lam[deep & (ps.x[:ps.nfluid] > 0.1) & (ps.x[:ps.nfluid] < 0.4)],
                               0.997, atol=2e-3)
    assert np.all((lam[top] > 0.45) & (lam[top] < 0.6))


def test_a_top_particle_pushed_into_the_row_below_stays_on_the_surface():
    # the fill test misses it (0.4 dx down, its support is 0.91 full); the scan sees that
    # nothing covers it from above
    m = still_tank()
    ps = m.particles
    nf = ps.nfluid
    a = int(np.argmin(np.hypot(ps.x[:nf] - 0.25, ps.y[:nf] - 0.19)))
    ps.y[a] -= 0.4 * m.dx
    flags, _ = scan_flags(m)
    assert flags[a]
    nb, geom = m.locate("neighbours")
    w0 = kernel_w(0.0, m.h, KERNELS[m.numerics.kernel])
    fill_flags = T.FreeSurface(0.9, m.n0, True, m.dx, (0.0, -9.81)).detect(
        ps, nb, geom, w0, ps.kind == 0)
    assert not fill_flags[a]


def test_a_vacancy_in_the_bulk_is_not_a_surface_and_a_lone_particle_is():
    m = still_tank()
    ps = m.particles
    nf = ps.nfluid
    # empty one lattice site deep in the water: its neighbours' supports lose a particle, but
    # each has fluid on every side
    hole = int(np.argmin(np.hypot(ps.x[:nf] - 0.25, ps.y[:nf] - 0.1)))
    ps.x[hole], ps.y[hole] = 0.25, 1.0  # far above the tank: a lone particle
    flags, lam = scan_flags(m)
    assert flags[hole] and lam[hole] == 0.0
    others = np.ones(nf, bool)
    others[hole] = False
    assert flags[others].sum() == int(np.sum((ps.y[:nf] > 0.18) & others))


def test_the_corrected_divergence_is_exact_for_a_linear_velocity_on_any_support():
    # u = A r on a jittered lattice, walls at rest excluded by giving the field to every
    # particle: the plain SPH sum is off by the support's disorder and by half at the top
    # row; the corrected one returns tr A to round-off wherever the moment matrix is regular
    m = still_tank(initial_jitter=0.2)
    ps = m.particles
    nb, geom = m.locate("neighbours")
    a11, a12, a21, a22 = 0.7, -0.3, 0.4, 0.5
    u = a11 * ps.x + a12 * ps.y
    v = a21 * ps.x + a22 * ps.y
    args = (*nb, geom[0], geom[1], geom[3], ps.vol, u, v)
    corrected = corrected_velocity_divergence(*args, 0.25)
    plain = velocity_divergence(*args)
    nf = ps.nfluid
    np.testing.assert_allclose(corrected[:nf], a11 + a22, rtol=1e-10)
    top = ps.y[:nf] > 0.18
    assert np.all(np.abs(plain[:nf][top] - (a11 + a22)) > 0.1)
    assert np.abs(plain[:nf][~top] - (a11 + a22)).max() > 1e-3


def test_detection_and_divergence_resolve_from_the_numerics():
    assert type(still_tank().surface) is T.FreeSurface
    assert isinstance(still_tank(free_surface_detection="scan").surface, T.ScanRegionSurface)
    assert not still_tank().source.corrected
    assert still_tank(divergence_form="corrected").source.corrected
    attrs = still_tank(free_surface_detection="scan").numerics.as_attrs()
    assert attrs["numerics_free_surface_detection"] == "scan"
    assert "numerics_free_surface_threshold" not in attrs  # dry walls: nothing reads it

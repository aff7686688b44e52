"""Lock exchange at dx = 0.02 m (paper section 5), turbulence on and off, and 0.01 m.

Known answers (docs/references.md section 2): the dense front's head speed (bottom-row front,
least squares over 0.3-1.0 s, :func:`mfisph.analysis.measures.head_speed`) approaches the two-layer
non-Boussinesq estimate (:mod:`mfisph.theory`: 0.446 m/s for a 0.25 m deep tank) as dx
shrinks, and the front reaches the far wall before 2.155 s. Volume of each fluid is
conserved; no particle leaves the tank.
"""

import numpy as np
import pytest
from conftest import SCENES

from mfisph import load_scene, run
from mfisph.analysis.measures import (
    energy_gain,
    fluid_volumes,
    free_surface_drift,
    front_series,
    head_speed,
    theory_head_speed,
)
from mfisph.defaults import NU_WATER
from mfisph.io.trajectory import open_trajectory


@pytest.fixture(scope="module", params=["on", "off"])
def lock(request, tmp_path_factory):
    out = tmp_path_factory.mktemp("lock") / f"le_{request.param}.nc"
    scene = load_scene(SCENES / "lock_exchange.yaml").with_run_options(
        dx=0.02, turbulence=request.param)
    run(scene, out, progress=False)
    return request.param, open_trajectory(out)


@pytest.fixture(scope="module")
def lock_fine(tmp_path_factory):
    out = tmp_path_factory.mktemp("lock") / "le_fine.nc"
    scene = load_scene(SCENES / "lock_exchange.yaml").with_run_options(dx=0.01, t_end=1.1)
    run(scene, out, progress=False)
    return open_trajectory(out)


@pytest.fixture(scope="module")
def releases(lock_fine, tmp_path_factory):
    """The release with SPS to 1.1 s, outputs every 0.04 / 0.05 (the scene's) / 0.0625 s, at
    dx = 0.02 and 0.01. The physics is the same; only the steps that land on output times
    move, and that alone moves one run's head speed by 1-6 points (``Numerics``,
    ``density_timescale``), so convergence is judged on the median of the three."""
    import dataclasses

    runs = {}
    for dx in (0.02, 0.01):
        runs[dx] = []
        for interval in (0.04, 0.05, 0.0625):
            if dx == 0.01 and interval == 0.05:
                ds = lock_fine
            else:
                out = tmp_path_factory.mktemp("lock") / f"le_{dx:g}_out{interval:g}.nc"
                sc = load_scene(SCENES / "lock_exchange.yaml").with_run_options(dx=dx,
                                                                               t_end=1.1)
                assert sc.output_interval == 0.05
                run(dataclasses.replace(sc, output_interval=interval), out, progress=False)
                ds = open_trajectory(out)
            runs[dx].append(ds)
    return runs


@pytest.fixture(scope="module")
def spread(releases):
    """Head-speed errors against the theory for each run's depth, by dx."""
    return {dx: [head_speed(ds) / theory_head_speed(ds) - 1.0 for ds in runs]
            for dx, runs in releases.items()}


def test_the_release_creates_no_energy(releases):
    """A viscous release in a closed tank can only lose mechanical energy: no frame of the six
    runs rises above its start by 0.1 % of the released potential energy (measured: 0.00 % in
    all six; at cfl 0.1 with ``wall_density = integrated`` 0.3 % and 1.6 % at dx = 0.02 and
    0.01, and with the earlier h = 1.3 dx set 1.5 % and 2.7 %, ``docs/results.md``)."""
    gains = {dx: [f"{energy_gain(ds):.2%}" for ds in runs] for dx, runs in releases.items()}
    assert all(energy_gain(ds) < 1e-3 for runs in releases.values() for ds in runs), gains


def test_head_speed_approaches_the_two_layer_theory(lock, spread):
    """The head speed at dx = 0.02 is within 20 % of the two-layer theory for the run's own
    depth (measured to 2.155 s: -7.7 % with SPS, -7.7 % without), and the median error over
    the three output intervals shrinks from dx = 0.02 to 0.01 (measured: -7.6 % and -4.7 %),
    to within 7 % at dx = 0.01 (the project's target is 5 %; the bound leaves room for the
    run-to-run spread of 1-6 points)."""
    mode, ds = lock
    err = head_speed(ds) / theory_head_speed(ds) - 1.0
    assert abs(err) < 0.2, f"head speed {head_speed(ds):.3f} m/s, {err:+.1%} vs theory"
    if mode == "on":
        coarse, fine = (float(np.median(spread[dx])) for dx in (0.02, 0.01))
        assert abs(fine) < 0.07, f"median at dx = 0.01: {fine:+.1%}"
        assert abs(fine) < abs(coarse), f"medians: dx = 0.01 {fine:+.1%}, 0.02 {coarse:+.1%}"


def test_front_reaches_far_wall(lock):
    _, ds = lock
    xf = front_series(ds)
    assert xf[-1] > 0.9, f"front at {xf[-1]:.3f} m at t = 2.155 s"


def test_volume_conserved_and_nothing_escapes(lock):
    _, ds = lock
    vol = fluid_volumes(ds)
    assert np.all(np.abs(vol - vol[0]) <= 1e-12 + 0.01 * vol[0])
    m = ds["kind"].values == 0
    x, y = ds["x"].values[:, m], ds["y"].values[:, m]
    assert np.all((x > 0) & (x < 1.0) & (y > 0)), "a fluid particle crossed a wall face"


def test_eddy_viscosity_only_with_turbulence(lock):
    mode, ds = lock
    if mode == "off":
        assert "nu_t" not in ds
        assert ds.attrs["turbulence_model"] == "none"
        return
    t = ds["time"].values
    k = int(np.argmin(np.abs(t - 1.08)))
    nu = ds["nu_t"].values[k][ds["kind"].values == 0] / NU_WATER
    # paper 5.5: nu_T/nu peaks at ~50 at dx = 0.01; at dx = 0.02 the filter (Cs dx)^2 is 4x
    # larger, so the peak is expected above it, and it must sit far above the laminar level
    assert 10 < nu.max() < 1000
    flags = ds["flags"].values[k][ds["kind"].values == 0]
    interface = (flags & 2) > 0
    assert interface.any()
    # eddy viscosity is concentrated at the interface, as in the paper's Fig 4
    assert np.median(nu[interface]) > np.median(nu[~interface])


def _release(scene, dx, tmp_path_factory, t_end=1.1):
    out = tmp_path_factory.mktemp("lock") / f"{scene}_{dx:g}.nc"
    run(load_scene(SCENES / f"{scene}.yaml").with_run_options(dx=dx, t_end=t_end), out,
        progress=False)
    return open_trajectory(out)


@pytest.fixture(scope="module")
def lids(tmp_path_factory):
    return {dx: _release("lock_exchange_lid", dx, tmp_path_factory) for dx in (0.02, 0.01)}


def test_under_a_rigid_lid_the_head_speed_approaches_the_two_layer_theory(lids):
    """The two-layer theory has a rigid lid; under one the paper's release is the flow it
    describes. Measured: -9.9 % at dx = 0.02 (theory for the 0.26 m the lattice holds),
    -7.9 % at 0.01 (and +0.7 % at 0.005, not run here): the error shrinks with dx. At dx =
    0.01 this is one of the noisiest numbers of the project (-16.1 ... -0.7 % when only the
    output interval moves, ``docs/results.md``)."""
    errs = {dx: head_speed(ds) / theory_head_speed(ds) - 1.0 for dx, ds in lids.items()}
    assert abs(errs[0.02]) < 0.25, errs
    assert abs(errs[0.01]) < abs(errs[0.02]), errs
    assert all(free_surface_drift(ds) == 0.0 for ds in lids.values())


def test_the_free_surface_seiche_carries_the_long_lock_ahead(tmp_path_factory):
    """With a free surface the release also drives the tank's seiche, which the rigid-lid
    theory leaves out: in the 2 m tank of the 0.5 m lock its flow at the bed carries the front
    forward (linear response, :func:`mfisph.theory.free_surface_bed_velocity`), in the paper's
    1 m tank it nearly cancels over the fit window. The model does not use the front's
    speed, so the free-surface run less the drift must come close to the same release under
    a lid. Measured at dx = 0.02: long lock 0.499 m/s free, 0.400 under the lid, drift
    +0.069 m/s (dx = 0.01: 0.498, 0.427, +0.069); paper's tank drift -0.006 m/s."""
    free = _release("lock_exchange_long_lock", 0.02, tmp_path_factory)
    lid = _release("lock_exchange_long_lock_lid", 0.02, tmp_path_factory)
    drift = free_surface_drift(free)
    u_free, u_lid = head_speed(free), head_speed(lid)
    assert drift > 0.04, f"drift {drift:+.3f} m/s"
    assert abs(u_free - drift - u_lid) < 0.5 * abs(u_free - u_lid), (u_free, u_lid, drift)


def test_a_density_ratio_of_ten_releases_no_faster_than_a_dam_break(tmp_path):
    """10000 over 1000 kg/m3 at dx = 0.01 m, the first 0.2 s: no particle may outrun Ritter's
    dam-break front, 2 sqrt(g H) (a release into vacuum, the fastest a column of depth H
    collapses), and none leaves the tank, with no deep row clamped (``pressure_floor =
    near_surface``). With the interface's pair pressure the mean of the two
    (``interface_pressure = mean``) instead of density-weighted, this release blew up at
    t = 0.04 s (a speed of 22.6 m/s) unless the floor clamped the deep rows too."""
    import dataclasses

    sc = load_scene(SCENES / "lock_exchange.yaml").with_run_options(dx=0.01, t_end=0.2)
    fluids = [dataclasses.replace(f, density=10000.0) if f.name == "heavy" else f
              for f in sc.fluids]
    out = tmp_path / "ratio10.nc"
    run(dataclasses.replace(sc, fluids=fluids), out, progress=False)
    ds = open_trajectory(out)
    fl = (ds["kind"] == 0).values
    depth = float(ds["y"].values[0, fl].max() + 0.5 * ds.attrs["dx"] - ds.attrs["tank_ymin"])
    speed = np.hypot(ds["u"].values[:, fl], ds["v"].values[:, fl])
    assert float(ds["time"].values[-1]) == pytest.approx(0.2)
    assert speed.max() < 2.0 * np.sqrt(9.81 * depth), speed.max()
    assert np.sum(ds.attrs["n_lost_particles"]) == 0
    assert int(ds.attrs["n_deep_clamp_steps"]) == 0

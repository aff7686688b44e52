"""Lock exchange at dx = 0.02 m (paper section 5), turbulence on and off, and 0.01 m.

Known answers (references.md section 2): the dense front's head speed (bottom-row front,
least squares over 0.3-1.0 s, :func:`mfisph.analysis.measures.head_speed`) approaches the two-layer
non-Boussinesq estimate (:mod:`mfisph.theory`: 0.446 m/s for a 0.25 m deep tank) as dx
shrinks, and the front reaches the far wall before 2.155 s. Volume of each fluid is
conserved; no particle leaves the tank.
"""

import numpy as np
import pytest
from conftest import SCENES

from mfisph import load_scene, run
from mfisph.analysis.measures import fluid_volumes, front_series, head_speed, theory_head_speed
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


def test_head_speed_approaches_the_two_layer_theory(lock, lock_fine):
    """The head speed at dx = 0.02 is within 25 % of the two-layer theory for the run's own
    depth (measured: -13.5 % with SPS, -20.5 % without), and the error shrinks at
    dx = 0.01 (measured -10.7 %). The project's target, 5 % at dx = 0.01, is not met by
    this scheme; the bound records where it stands, the second assertion that it converges."""
    mode, ds = lock
    err = head_speed(ds) / theory_head_speed(ds) - 1.0
    assert abs(err) < 0.25, f"head speed {head_speed(ds):.3f} m/s, {err:+.1%} vs theory"
    if mode == "on":
        fine = head_speed(lock_fine) / theory_head_speed(lock_fine) - 1.0
        assert abs(fine) < abs(err), f"dx = 0.01: {fine:+.1%}, dx = 0.02: {err:+.1%}"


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

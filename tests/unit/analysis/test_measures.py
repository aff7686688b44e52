"""The public analysis API (`mfisph.front`, `grid`, `interface`) on states with known answers:
the starting lattices of the stratified tank and the lock exchange, and a linear field."""

import numpy as np
import pytest
from conftest import SCENES

from mfisph import front, grid, interface, load_scene, open_trajectory, run


@pytest.fixture(scope="module")
def stratified(tmp_path_factory):
    out = tmp_path_factory.mktemp("api") / "strat.nc"
    scene = load_scene(SCENES / "stratified_rest.yaml").with_run_options(dx=0.02, t_end=0.02)
    run(scene, out, progress=False)
    ds = open_trajectory(out).load()
    yield ds
    ds.close()


def test_interface_of_the_starting_lattice_is_the_heavy_layer_in_every_bin(stratified):
    """0.125 m of heavy fluid at dx = 0.02 is six rows, 0.12 m; the column top of the
    13-row tank is 0.25 + dx/2. Every bin must read the same: bins hold whole columns."""
    prof = interface(stratified, 0.0)
    np.testing.assert_allclose(prof["interface_height"], 0.12, rtol=1e-5)
    np.testing.assert_allclose(prof["surface_height"], 0.26, rtol=1e-5)
    assert float(prof["x"].min()) > 0.0 and float(prof["x"].max()) < 0.5


def test_grid_reproduces_a_linear_field_inside_the_fluid(stratified):
    """Shepard-normalised SPH interpolation on a uniform lattice is exact for a linear field
    wherever the kernel support lies inside the fluid; cells away from fluid are NaN."""
    ds = stratified.copy(deep=True)
    x, y = ds["x"].values, ds["y"].values
    ds["u"].values[:] = (0.3 * x - 0.2 * y + 0.05).astype(ds["u"].dtype)
    ds["v"].values[:] = 0.0
    g = grid(ds, 0.0)
    h = float(ds.attrs["h"])
    xx, yy = np.meshgrid(g["x"].values, g["y"].values)
    inner = (xx > 2 * h) & (xx < 0.5 - 2 * h) & (yy > 2 * h) & (yy < 0.25 - 2 * h)
    assert inner.sum() > 10
    np.testing.assert_allclose(g["u"].values[inner], (0.3 * xx - 0.2 * yy + 0.05)[inner],
                               atol=1e-5)
    np.testing.assert_allclose(g["speed"].values[inner], np.abs(g["u"].values[inner]),
                               atol=1e-6)
    assert np.isnan(g["u"].values[yy > 0.25 + 2 * h]).all()
    assert g.attrs["grid_cell_m"] == pytest.approx(0.02)


def test_front_starts_at_the_lock_gate_and_carries_the_theory_speed(tmp_path):
    out = tmp_path / "le.nc"
    scene = load_scene(SCENES / "lock_exchange.yaml").with_run_options(dx=0.02, t_end=0.02)
    run(scene, out, progress=False)
    ds = open_trajectory(out)
    xf = front(ds)
    assert xf.dims == ("time",)
    assert float(xf.isel(time=0)) == pytest.approx(0.25, abs=0.02)
    assert 0.3 < xf.attrs["theory_head_speed_m_s"] < 0.6
    ds.close()


def test_energy_gain_is_the_rise_above_the_start_over_the_released_potential_energy(
        stratified):
    """Every fluid particle lowered by d with no motion releases M g d and gains nothing;
    given a uniform speed with 1.5 M g d of kinetic energy it is 0.5 M g d above its start:
    a gain of 0.5 of the released energy, whatever the densities."""
    from mfisph.analysis.measures import energy_gain

    ds = stratified.copy(deep=True)
    assert ds.sizes["time"] >= 2
    d, g = 0.01, 9.81
    for k in range(1, ds.sizes["time"]):
        ds["y"].values[k] = ds["y"].values[0] - d
        ds["u"].values[k] = 0.0
        ds["v"].values[k] = 0.0
    assert energy_gain(ds) == pytest.approx(0.0, abs=1e-6)
    ds["u"].values[-1] = np.sqrt(2 * 1.5 * g * d)
    assert energy_gain(ds) == pytest.approx(0.5, rel=1e-3)

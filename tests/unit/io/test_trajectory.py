"""The trajectory file follows the data contract and passes a real CF checker."""

import numpy as np
import pytest
import xarray as xr
from conftest import SCENES, cf_findings, run_scene

from mfisph import load_scene, run
from mfisph.analysis.measures import column_profile, frame_index
from mfisph.case.particles import build_particles
from mfisph.io.trajectory import open_trajectory, partial_path


@pytest.fixture(scope="module")
def short_run(tmp_path_factory):
    return run_scene(tmp_path_factory, "lock_exchange", dx=0.02, t_end=0.1)


def test_contract_variables_and_attributes(short_run):
    ds = xr.open_dataset(short_run)
    for v in ("x", "y", "u", "v", "p", "rho", "nu_t", "fluid", "kind", "flags"):
        assert v in ds, v
    assert ds["x"].dims == ("time", "particle")
    assert ds["particle"].attrs["cf_role"] == "trajectory_id"
    assert ds.attrs["featureType"] == "trajectory"
    assert ds.attrs["Conventions"] == "CF-1.11"
    for a in ("n_steps", "wall_time_s", "n_particles", "dx", "h", "numerics_kernel",
              "numerics_ppe_rtol", "numerics_cfl", "numerics_free_surface_threshold"):
        assert a in ds.attrs, a
    assert ds["time"].values[0] == 0.0
    assert ds["time"].values[-1] == pytest.approx(0.1)
    assert not partial_path(short_run).exists()
    ds.close()


def test_cf_checker_passes(short_run, tmp_path):
    assert cf_findings(short_run, tmp_path) == []


def test_time_is_seconds_that_xarray_selects_by_default(short_run):
    """`ds.sel(time=0.05, method="nearest")` with xarray's defaults: no datetime decoding."""
    with xr.open_dataset(short_run) as ds:
        assert ds["time"].dtype == np.float64
        assert float(ds.sel(time=0.052, method="nearest")["time"]) == pytest.approx(0.05)


def test_walls_are_stored_once(short_run):
    """The wall and dummy particles never move: their positions are on the ``solid``
    dimension, once, and equal the lattice the run starts from; only their pressure is a
    per-frame variable. The per-frame variables hold the fluid particles only."""
    scene = load_scene(SCENES / "lock_exchange.yaml").with_run_options(dx=0.02)
    ps = build_particles(scene, 0.02, 3)
    with xr.open_dataset(short_run) as ds:
        assert ds["solid_x"].dims == ("solid",)
        assert ds.sizes["particle"] == ps.nfluid
        assert ds.sizes["solid"] == ps.n - ps.nfluid
        assert np.array_equal(ds["solid_x"].values, ps.x[ps.nfluid:].astype(np.float32))
        assert np.array_equal(ds["solid_kind"].values, ps.kind[ps.nfluid:])
        assert (ds["kind"].values == 0).all()
        assert ds["solid_p"].dims == ("time", "solid")
        assert np.isfinite(ds["solid_p"].values).all()
        # the walls hold the water up: the bed's wall row carries hydrostatic pressure
        bed = (ds["solid_kind"].values == 1) & (np.abs(ds["solid_x"].values - 0.5) < 0.1) \
            & (ds["solid_y"].values < 0)
        p_bed = float(ds["solid_p"].values[-1][bed].mean())
        assert 0.7 * 1000 * 9.81 * 0.2 < p_bed < 1.4 * 1300 * 9.81 * 0.2


def test_open_trajectory_rejects_foreign_files(tmp_path):
    bad = tmp_path / "bad.nc"
    bad.write_bytes(b"not a netcdf file at all")
    with pytest.raises(ValueError, match="not a readable NetCDF"):
        open_trajectory(bad)
    other = tmp_path / "other.nc"
    xr.Dataset({"a": ("z", np.arange(3))}).to_netcdf(other)
    with pytest.raises(ValueError, match="not an mfisph trajectory"):
        open_trajectory(other)


def test_a_time_with_no_frame_is_refused(tmp_path):
    """`mfisph analyse fields --times 9.0` on a run that ends at 2.155 s used to fall back to
    the last frame silently: a time with no frame within half an output interval is an error
    naming the times the run holds."""
    import subprocess
    import sys

    from conftest import ROOT

    out = tmp_path / "le.nc"
    run(load_scene(SCENES / "lock_exchange.yaml").with_run_options(dx=0.05, t_end=0.2), out,
        progress=False)
    ds = open_trajectory(out)
    assert frame_index(ds, 0.1) == int(np.argmin(np.abs(ds["time"].values - 0.1)))
    with pytest.raises(ValueError, match="no output frame at t = 9 s"):
        frame_index(ds, 9.0)
    proc = subprocess.run([sys.executable, "-m", "mfisph.cli", "analyse", "fields", str(out),
                           "--out", str(tmp_path / "f.nc"), "--times", "9.0"], cwd=ROOT,
                          capture_output=True, text=True, timeout=300)
    assert proc.returncode == 2
    assert "no output frame at t = 9 s" in proc.stderr
    assert len(proc.stderr.strip().splitlines()) == 1


def test_free_surface_height_is_the_column_top_on_a_still_tank():
    """One definition of the free surface (the column top: highest centre + dx/2): on the
    starting lattice of the still tank it is the water depth, 0.2 m, in every bin."""
    scene = load_scene(SCENES / "still_tank.yaml").with_run_options(dx=0.02)
    ps = build_particles(scene, 0.02, 3)
    fl = ps.kind == 0
    edges = np.linspace(0.0, 0.5, 11)
    top = column_profile(ps.x, ps.y, fl, edges, 0.02)
    assert np.allclose(top, 0.2)


def test_attributes_never_claim_a_setting_that_has_no_effect(short_run):
    """`compression_only` acts only with the summed-density source: with the default
    continuity source it is not written, while every setting that acts is."""
    from mfisph.defaults import Numerics

    ds = xr.open_dataset(short_run)
    num = Numerics()
    assert num.ppe_source == "continuity"
    assert "numerics_compression_only" not in ds.attrs
    assert "numerics_density_reinit" in ds.attrs and "numerics_cfl" in ds.attrs
    assert "numerics_compression_only" in num.replace(ppe_source="density").as_attrs()
    # a closed box levels its pressure to a minimum of 0: no floor can act there
    assert "numerics_pressure_floor" in ds.attrs
    assert "numerics_pressure_floor" not in num.as_attrs(free_surface=False)

"""The trajectory file follows the data contract and passes a real CF checker."""

import shutil
import subprocess

import numpy as np
import pytest
import xarray as xr
from conftest import SCENES

from mfisph import load_scene, run
from mfisph.analysis.measures import column_profile, frame_index
from mfisph.case.particles import build_particles
from mfisph.io.trajectory import open_trajectory, partial_path


@pytest.fixture(scope="module")
def short_run(tmp_path_factory):
    out = tmp_path_factory.mktemp("out") / "le.nc"
    scene = load_scene(SCENES / "lock_exchange.yaml").with_run_options(dx=0.02, t_end=0.1)
    run(scene, out, progress=False)
    return out


def test_contract_variables_and_attributes(short_run):
    ds = xr.open_dataset(short_run, decode_times=False)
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


@pytest.mark.skipif(shutil.which("compliance-checker") is None, reason="no CF checker")
def test_cf_checker_passes(short_run, tmp_path):
    report = tmp_path / "cf.json"
    subprocess.run(["compliance-checker", "-t", "cf:1.11", "-f", "json", "-o", str(report),
                    str(short_run)], capture_output=True, text=True, timeout=300)
    import json

    data = json.loads(report.read_text())
    res = data["cf:1.11"]
    # no error and no warning (the "normal" criteria: high and medium priorities)
    high = [m for m in res.get("high_priorities", []) + res.get("medium_priorities", [])
            if m.get("value", [1, 1])[0] < m.get("value", [1, 1])[1]]
    assert not high, [m["name"] + ": " + "; ".join(m["msgs"]) for m in high]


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

    ds = xr.open_dataset(short_run, decode_times=False)
    num = Numerics()
    assert num.ppe_source == "continuity"
    assert "numerics_compression_only" not in ds.attrs
    assert "numerics_density_reinit" in ds.attrs and "numerics_cfl" in ds.attrs
    assert "numerics_compression_only" in num.replace(ppe_source="density").as_attrs()

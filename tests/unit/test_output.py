"""The trajectory file follows the data contract and passes a real CF checker."""

import shutil
import subprocess

import numpy as np
import pytest
import xarray as xr
from conftest import SCENES

from mfisph import load_scene, run
from mfisph.output import open_trajectory, partial_path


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
    high = [m for m in res.get("high_priorities", []) if m.get("value", [1, 1])[0] <
            m.get("value", [1, 1])[1]]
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

"""The whole DAG at CI resolution: every figure made, every product CF-clean, the notebook
runs on the outputs, and the SLURM profile resolves the same DAG."""

import os
import subprocess
import sys
from pathlib import Path

import numpy as np
import pytest
from conftest import cf_findings

ROOT = Path(__file__).resolve().parents[2]
RES = ROOT / "results" / "ci"
SNAKEMAKE = [sys.executable, "-m", "snakemake"]


@pytest.fixture(scope="module")
def pipeline():
    proc = subprocess.run(SNAKEMAKE + ["-j2", "all", "validate", "gallery", "spread", "projection",
                                       "surface", "budget",
                                       "--configfile", "config/ci.yaml"],
                          cwd=ROOT, capture_output=True, text=True, timeout=3000)
    assert proc.returncode == 0, proc.stderr[-3000:]
    return RES


FIGS = ["fig1_interface_profiles", "fig2_velocity_fields", "fig3_pressure",
        "fig4_eddy_viscosity", "fig5_no_turbulence", "fig6_ramp_setup", "fig7_ramp_snapshots",
        "fig8_ramp_velocity", "front_position", "energy_budget"]


def test_every_figure(pipeline):
    for name in FIGS:
        for ext in ("png", "pdf"):
            f = pipeline / "figures" / f"{name}.{ext}"
            assert f.exists() and f.stat().st_size > 5000, f
    assert (pipeline / "figures" / "lock_exchange.gif").exists()


@pytest.mark.parametrize("kind", ["runs", "front", "profiles", "fields", "energy"])
def test_cf_compliance_of_every_product_kind(pipeline, kind, tmp_path):
    f = sorted((pipeline / kind).glob("*.nc"))[0]
    assert cf_findings(f, tmp_path) == []


def test_time_selects_by_seconds_with_xarray_defaults(pipeline):
    """Simulated time is a duration in plain seconds: every file kind opens with xarray's
    defaults and selects by a float time."""
    import xarray as xr

    for kind in ("runs", "front", "profiles", "fields"):
        with xr.open_dataset(sorted((pipeline / kind).glob("*.nc"))[0]) as ds:
            assert ds["time"].dtype == np.float64, kind
            times = ds["time"].values
            want = times[len(times) // 2] + 0.01 * (times[-1] - times[0]) / len(times)
            assert float(ds.sel(time=want, method="nearest")["time"]) == times[len(times) // 2]


def test_notebook_executes_on_ci_outputs(pipeline):
    import nbformat
    from nbclient import NotebookClient

    nb = nbformat.read(ROOT / "notebooks" / "analysis.ipynb", as_version=4)
    os.environ["MFISPH_RESULTS"] = str(pipeline)
    NotebookClient(nb, timeout=600, kernel_name="python3",
                   resources={"metadata": {"path": str(ROOT)}}).execute()
    outputs = [o for c in nb.cells for o in c.get("outputs", [])]
    text = "".join(o.get("text", "") for o in outputs)
    assert "front speed (0.3-1.0 s)" in text
    # the plots render when executed (three figure cells, each an image output)
    images = [o for o in outputs if "image/png" in o.get("data", {})]
    assert len(images) >= 3


def test_validation_table_against_two_layer_theory(pipeline):
    """One row per swept case (two densities, free surface and lid), each with its two-layer
    theory speed (mfisph.theory for the run's densities and depth), a finite head speed and
    the free surface's drift (0 exactly under the lid); the plot is drawn."""
    import csv

    from mfisph.theory import dense_front_speed

    with open(pipeline / "validate" / "froude.csv") as fh:
        rows = list(csv.DictReader(fh))
    assert len(rows) == 4
    assert sorted(r["lid"] for r in rows) == ["False", "False", "True", "True"]
    for r in rows:
        if r["lid"] == "True":
            assert float(r["free_surface_drift"]) == 0.0
        assert np.isfinite(float(r["free_surface_drift"]))
        theory = dense_front_speed(float(r["rho_heavy"]), float(r["rho_light"]),
                                   float(r["depth_m"]))
        assert float(r["theory_speed"]) == pytest.approx(theory, rel=1e-9)
        assert 0.0 < float(r["head_speed"]) < 2.0 * theory
    assert (pipeline / "validate" / "froude.png").stat().st_size > 5000


def test_spread_table_moves_only_the_output_times(pipeline):
    """One row per scene and output interval of the CI config, each run the same release with
    its own interval (the file's attribute); each row's error is recomputed from its
    trajectory, and each scene's median and range are those of its rows; the plot is drawn."""
    import csv

    from mfisph.analysis.measures import head_speed, theory_head_speed
    from mfisph.io.trajectory import open_trajectory

    with open(pipeline / "spread" / "head_speed_spread.csv") as fh:
        rows = list(csv.DictReader(fh))
    assert sorted((r["scene"], float(r["output_interval_s"])) for r in rows) == [
        ("lock_exchange", 0.05), ("lock_exchange", 0.08),
        ("lock_exchange_lid", 0.05), ("lock_exchange_lid", 0.08)]
    errors = {}
    for r in rows:
        with open_trajectory(r["run"]) as ds:
            assert float(ds.attrs["output_interval"]) == float(r["output_interval_s"])
            assert ds.attrs["scene"] == r["scene"]
            err = head_speed(ds) / theory_head_speed(ds) - 1.0
        assert float(r["error"]) == pytest.approx(err, abs=1e-12)
        errors.setdefault(r["scene"], []).append(err)
    for r in rows:
        mine = errors[r["scene"]]
        assert float(r["median_error_at_dx"]) == pytest.approx(np.median(mine), abs=1e-12)
        assert float(r["spread_at_dx"]) == pytest.approx(max(mine) - min(mine), abs=1e-12)
    assert (pipeline / "spread" / "head_speed_spread.png").stat().st_size > 5000


@pytest.mark.parametrize("study, setting, values", [
    ("projection", "projection", ("compact", "exact")),
    ("surface", "free_surface_pressure", ("dirichlet", "extrapolated"))])
def test_comparison_tables_run_each_case_with_each_value(pipeline, study, setting, values):
    """Each scene and resolution of the CI config once per value of the study's setting (the
    file's own attribute says which), the still scenes measured against u = 0 from their
    trajectories, the releases against the theory; the plot is drawn."""
    import csv

    from mfisph.io.trajectory import open_trajectory

    with open(pipeline / study / f"{study}.csv") as fh:
        rows = list(csv.DictReader(fh))
    assert sorted((r["scene"], float(r["dx"]), r[setting]) for r in rows) == sorted(
        (scene, 0.04, v) for scene in ("still_tank", "stratified_rest", "lock_exchange")
        for v in values)
    from mfisph.studies.projection import common_overrides

    # the config block's `numerics:` reaches every run of its study (surface: force_factor 0.1,
    # the step the Dirichlet rows survive), and the study names it
    held = {"surface": {"force_factor": 0.1}}.get(study, {})
    assert common_overrides([r["run"] for r in rows], setting) == held
    for r in rows:
        with open_trajectory(r["run"]) as ds:
            assert ds.attrs[f"numerics_{setting}"] == r[setting]
            m = ds["kind"].values == 0
            speed = np.hypot(ds["u"].values[:, m], ds["v"].values[:, m])
        if r["scene"] == "lock_exchange":
            assert r["case"] == "release" and np.isfinite(float(r["head_speed_error"]))
        else:
            assert r["case"] == "still"
            assert float(r["peak_speed"]) == pytest.approx(speed.max(), rel=1e-12)
    assert (pipeline / study / f"{study}.png").stat().st_size > 5000


def test_gallery_table_and_figures(pipeline):
    """One row per gallery run with its reference figures filled in, one figure per case."""
    import csv

    from mfisph.theory import standing_wave_period

    with open(pipeline / "gallery" / "gallery.csv") as fh:
        rows = {r["case"]: r for r in csv.DictReader(fh)}
    assert set(rows) == {"dam_break", "standing_wave", "internal_seiche", "rayleigh_taylor",
                         "three_layer_rest"}
    assert np.isfinite(float(rows["three_layer_rest"]["pressure_error"]))
    assert rows["dam_break"]["finished"] == "True"
    assert "T=2.547" in rows["dam_break"]["errors_at_T"]
    sw = rows["standing_wave"]
    assert float(sw["theory_period_s"]) == pytest.approx(
        standing_wave_period(float(sw["length_m"]), float(sw["depth_m"])), rel=1e-9)
    for case in rows:
        assert (pipeline / "gallery" / f"{case}.png").stat().st_size > 5000


def test_slurm_profile_resolves_dag():
    proc = subprocess.run(SNAKEMAKE + ["-n", "--workflow-profile", "profiles/slurm",
                                       "--configfile", "config/ci.yaml", "--forceall"],
                          cwd=ROOT, capture_output=True, text=True, timeout=600)
    assert proc.returncode == 0, proc.stderr[-3000:]
    assert "simulate" in proc.stdout + proc.stderr


def test_bad_config_value_names_the_key(tmp_path):
    bad = tmp_path / "bad.yaml"
    bad.write_text((ROOT / "config" / "ci.yaml").read_text().replace(
        'turbulence: "off"', 'turbulence: "sometimes"'))
    proc = subprocess.run(SNAKEMAKE + ["-n", "--configfile", str(bad)], cwd=ROOT,
                          capture_output=True, text=True, timeout=600)
    assert proc.returncode != 0
    assert "turbulence" in proc.stderr + proc.stdout


def test_products_of_all_runs_combine_and_positions_are_coordinates(pipeline):
    """Each product names its run, dx and turbulence as coordinates, so the front files of
    every run open as one dataset along `run`; in a trajectory x and y are coordinates."""
    import xarray as xr

    files = sorted((pipeline / "front").glob("le_*.nc"))
    ds = xr.open_mfdataset(files, combine="nested", concat_dim="run")
    assert ds.sizes["run"] == len(files)
    assert sorted(ds["run"].values) == sorted(f.name[:-3] for f in files)
    assert set(ds["turbulence"].values) == {"on", "off"}
    assert ds["dx"].sel(run="le_dx0.04_on") == 0.04
    assert ds["front_x"].dims == ("run", "time")
    traj = xr.open_dataset(pipeline / "runs" / "le_dx0.04_on.nc")
    assert "x" in traj.coords and "y" in traj.coords and "x" in traj["u"].coords


def test_budget_table_adds_up_to_the_frames_energy(pipeline):
    """The budget target at CI resolution: one row per configured dx; the per-step energy
    changes summed over the run equal the energy change its own output frames show (two
    independent accounts of E = kinetic + potential); the work of the step's accelerations
    closes the change to round-off (no shifting, no guard event at this resolution); the
    settling of the first 0.1 s is a loss that shrinks as dx falls."""
    import csv

    import yaml

    from mfisph.analysis.measures import energy_budget
    from mfisph.io.trajectory import open_trajectory
    from mfisph.studies.budget import budget_path, read_budget

    with open(ROOT / "config" / "ci.yaml") as fh:
        dxs = yaml.safe_load(fh)["budget"]["dx"]
    with open(pipeline / "budget" / "budget.csv") as fh:
        rows = list(csv.DictReader(fh))
    assert sorted(float(r["dx"]) for r in rows) == sorted(dxs)
    for r in rows:
        ds = open_trajectory(r["run"])
        ek, ep, _ = energy_budget(ds)
        frames = float(ek[-1] + ep[-1])
        released = float(r["released_pe"])
        steps = float(read_budget(budget_path(r["run"]))["energy_change"].sum())
        assert abs(steps - frames) < 1e-6 * released, (steps, frames)
        assert abs(float(r["residual"])) < 1e-9 * released
    by_dx = sorted(rows, key=lambda r: -float(r["dx"]))
    settling = [float(r["settling"]) for r in by_dx]
    assert all(s < 0.0 for s in settling) and abs(settling[-1]) < abs(settling[0])
    assert (pipeline / "budget" / "budget.png").stat().st_size > 5000

"""Nothing lost, nothing silent (issue 5): resume after SIGKILL equals an uninterrupted run
bitwise, results are identical with 1 and 2 threads, bad input gets one line and exit 2."""

import os
import signal
import subprocess
import sys
import time

import netCDF4
import numpy as np
import pytest
from conftest import ROOT, SCENES

from mfisph.io.trajectory import partial_path

SCENE = str(SCENES / "lock_exchange.yaml")
ARGS = ["--dx", "0.03", "--t-end", "1.2", "--progress", "off"]


def _run(out, *extra, env=None, check=True):
    cmd = [sys.executable, "-m", "mfisph.cli", "run", SCENE, *ARGS, "--out", str(out), *extra]
    return subprocess.run(cmd, capture_output=True, text=True, env=env, cwd=ROOT,
                          check=check, timeout=600)


COUNTS = ("n_wall_corrections", "n_deep_clamped", "n_deep_clamp_steps", "n_deep_negative",
          "n_deep_negative_steps")


def _arrays(path):
    """The trajectory's fields and the safety nets' counters (which a resumed run must
    carry through its checkpoint)."""
    with netCDF4.Dataset(path) as ds:
        out = {v: ds[v][:].filled(np.nan) if hasattr(ds[v][:], "filled") else ds[v][:]
               for v in ("time", "x", "y", "u", "v", "p", "rho", "flags",
                         "wall_corrections", "deep_clamp_steps", "deep_negative_steps")}
        out |= {c: np.array(getattr(ds, c)) for c in COUNTS}
        return out


def _same(a, b):
    for k in a:
        assert a[k].shape == b[k].shape, k
        assert np.array_equal(a[k], b[k], equal_nan=True), f"{k} differs"


@pytest.fixture(scope="module")
def reference(tmp_path_factory):
    out = tmp_path_factory.mktemp("ref") / "ref.nc"
    _run(out)
    return _arrays(out)


def test_resume_after_sigkill_is_bitwise_identical(reference, tmp_path):
    out = tmp_path / "killed.nc"
    cmd = [sys.executable, "-m", "mfisph.cli", "run", SCENE, *ARGS, "--out", str(out),
           "--checkpoint-every", "0"]
    proc = subprocess.Popen(cmd, cwd=ROOT, stdout=subprocess.DEVNULL,
                            stderr=subprocess.DEVNULL)
    ckpt = tmp_path / "killed.nc.checkpoint.npz"
    deadline = time.time() + 300
    # kill it hard as soon as it has written a checkpoint (mid-run, frames on disk)
    while time.time() < deadline and proc.poll() is None:
        if ckpt.exists() and ckpt.stat().st_size > 0:
            break
        time.sleep(0.02)
    os.kill(proc.pid, signal.SIGKILL)
    if proc.wait() != -signal.SIGKILL:
        pytest.skip("the run finished before it could be killed")
    assert not out.exists(), "a killed run must not leave a final file"
    assert (tmp_path / "killed.nc.partial").exists()
    res = _run(out)
    assert out.exists() and not ckpt.exists()
    _same(reference, _arrays(out))
    assert "wrote" in res.stderr


def test_the_run_reports_its_safety_nets_as_the_output_counts_them(tmp_path):
    """With the floor that clamps deep rows, so that this short run needs both nets; the deep
    rows it clamped are the deep negative ones the output counts for every floor."""
    out = tmp_path / "nets.nc"
    res = _run(out, "--set", "pressure_floor=everywhere")
    with netCDF4.Dataset(out) as ds:
        guard, deep, steps = int(ds.n_wall_corrections), int(ds.n_deep_clamp_steps), int(ds.n_steps)
        assert (int(ds.n_deep_negative_steps), int(ds.n_deep_negative)) == \
            (deep, int(ds.n_deep_clamped))
        # the per-frame running counts start at 0, never fall, and end at the totals
        for name, total in (("wall_corrections", guard), ("deep_clamp_steps", deep),
                            ("deep_negative_steps", int(ds.n_deep_negative_steps))):
            series = ds[name][:]
            assert series[0] == 0 and np.all(np.diff(series) >= 0) and series[-1] == total
    assert guard + deep > 0, "this short run is expected to need a net (else pick another)"
    line = [ln for ln in res.stderr.splitlines() if "safety nets" in ln]
    assert len(line) == 1
    if guard:
        assert f"put back {guard} particle" in line[0]
    if deep:
        assert f"deep row in {deep} of {steps} steps" in line[0]


def test_same_result_with_one_and_two_threads(reference, tmp_path):
    env = dict(os.environ, NUMBA_NUM_THREADS="1")
    out = tmp_path / "one.nc"
    _run(out, env=env)
    _same(reference, _arrays(out))  # the reference ran with the default 2 threads


def test_same_result_with_another_threading_layer(reference, tmp_path):
    """mfisph puts OpenMP first; the workqueue layer (always available) gives the same
    answer bitwise, and each file records the layer and thread count that ran it."""
    out = tmp_path / "wq.nc"
    _run(out, env=dict(os.environ, NUMBA_THREADING_LAYER="workqueue"))
    _same(reference, _arrays(out))
    with netCDF4.Dataset(out) as ds:
        assert ds.getncattr("numba_threading_layer") == "workqueue"
        assert int(ds.getncattr("numba_threads")) == int(os.environ["NUMBA_NUM_THREADS"])


def test_openmp_is_the_first_threading_layer():
    """Importing mfisph puts OpenMP first unless the user chose an order."""
    code = "import mfisph.physics.kernels, numba; print(numba.config.THREADING_LAYER_PRIORITY)"
    env = {k: v for k, v in os.environ.items() if k != "NUMBA_THREADING_LAYER_PRIORITY"}
    out = subprocess.run([sys.executable, "-c", code], env=env, capture_output=True,
                         text=True, check=True).stdout
    assert out.strip() == "['omp', 'tbb', 'workqueue']"
    env["NUMBA_THREADING_LAYER_PRIORITY"] = "workqueue omp tbb"
    out = subprocess.run([sys.executable, "-c", code], env=env, capture_output=True,
                         text=True, check=True).stdout
    assert out.strip() == "['workqueue', 'omp', 'tbb']"


def test_existing_result_is_never_overwritten(tmp_path):
    out = tmp_path / "keep.nc"
    out.write_bytes(b"precious")
    res = _run(out, check=False)
    assert res.returncode == 2
    assert out.read_bytes() == b"precious"
    assert "exists" in res.stderr and len(res.stderr.strip().splitlines()) == 1


@pytest.mark.parametrize("args, needle", [
    (["run", "nope.yaml", "--out", "x.nc"], "scene file not found"),
    (["run", SCENE, "--dx", "-0.01", "--out", "x.nc"], "dx must be positive"),
    (["run", SCENE, "--dx", "nan", "--out", "x.nc"], "dx must be positive"),
    (["run", SCENE, "--dx", "0.5", "--out", "x.nc"], "too large"),
    (["run", SCENE, "--t-end", "0", "--out", "x.nc"], "t_end must be positive"),
    (["run", SCENE, "--output-interval", "0", "--out", "x.nc"],
     "output_interval must be positive"),
    (["run", SCENE, "--set", "kernel=gauss", "--out", "x.nc"], "kernel"),
    (["run", SCENE, "--set", "bogus=1", "--out", "x.nc"], "unknown numerical parameter"),
    (["run", SCENE, "--set", "ppe_rebuild_every=0", "--out", "x.nc"], "ppe_rebuild_every"),
    (["run", SCENE, "--set", "cfl=-1", "--out", "x.nc"], "cfl must be positive"),
    (["run", SCENE, "--set", "wall_guard=ture", "--out", "x.nc"], "wall_guard: 'ture' is not a"),
    (["run", SCENE, "--out", "/proc/forbidden/x.nc"], "cannot"),
    (["analyse", "front", str(SCENES / "lock_exchange.yaml"), "--out", "f.nc"],
     "not a readable NetCDF"),
    (["analyse", "front", "energy", "t.nc", "--out", "f.nc"], "one path per product"),
    (["analyse", "front", "front", "t.nc", "--out", "f.nc", "g.nc"], "named twice"),
])
def test_bad_input_gets_one_line_and_exit_2(args, needle, tmp_path):
    res = subprocess.run([sys.executable, "-m", "mfisph.cli", *args], capture_output=True,
                         text=True, cwd=tmp_path, timeout=300)
    assert res.returncode == 2, res.stderr
    lines = res.stderr.strip().splitlines()
    assert len(lines) == 1, res.stderr
    assert needle in lines[0]
    assert "Traceback" not in res.stderr


def test_allow_divergence_records_the_outcome_and_exits_0(tmp_path):
    """A sweep that probes stability records a diverged run explicitly (no `|| true` in the
    rules): the status file says diverged, names the cause, and the frames stay in .partial."""
    import json

    status = tmp_path / "s.json"
    out = tmp_path / "x.nc"
    res = subprocess.run([sys.executable, "-m", "mfisph.cli", "run", SCENE, "--dx", "0.05",
                          "--t-end", "0.3", "--set", "max_speed=1e-6", "--out", str(out),
                          "--progress", "off", "--allow-divergence", str(status)],
                         capture_output=True, text=True, cwd=ROOT, timeout=300)
    assert res.returncode == 0, res.stderr
    rec = json.loads(status.read_text())
    assert rec["outcome"] == "diverged" and "max_speed" in rec["message"]
    assert not out.exists() and partial_path(out).exists()
    with netCDF4.Dataset(partial_path(out)) as ds:  # the failed run's nets are counted too
        assert all(int(getattr(ds, c)) >= 0 for c in COUNTS)
    res = subprocess.run([sys.executable, "-m", "mfisph.cli", "run", SCENE, "--dx", "0.05",
                          "--t-end", "0.3", "--set", "max_speed=1e-6", "--out", str(out),
                          "--progress", "off", "--no-resume"],
                         capture_output=True, text=True, cwd=ROOT, timeout=300)
    assert res.returncode == 1 and "run failed" in res.stderr

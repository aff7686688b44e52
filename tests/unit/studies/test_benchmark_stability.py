"""The benchmark and stability machinery on tiny runs (the real sweeps are pipeline targets)."""

import csv

import numpy as np
import pytest
from conftest import SCENES

from mfisph import load_scene, run
from mfisph.studies import benchmark as bench
from mfisph.studies import stability as stress


@pytest.fixture(scope="module")
def tiny(tmp_path_factory):
    d = tmp_path_factory.mktemp("tiny")
    files = []
    for dx in (0.04, 0.03):  # at h = 1.5 dx, dx = 0.05 leaves five particles across the depth
        out = d / f"le_{dx}.nc"
        run(load_scene(SCENES / "lock_exchange.yaml").with_run_options(dx=dx, t_end=0.3),
            out, progress=False)
        files.append(out)
    return d, files


def test_benchmark_table_and_plot(tiny):
    d, files = tiny
    rows = bench.summarise(files, files[-1], d / "t.csv", times=(0.2, 0.3))
    assert rows[-1]["front_err_vs_finest_m"] == 0.0  # the reference against itself
    assert rows[0]["front_err_vs_finest_m"] > 0.0
    for r in rows:
        assert r["steps"] > 0 and r["wall_time_s"] > 0 and r["particle_steps_per_s"] > 0
        assert r["peak_memory_mb"] > 0
        assert r["time_ppe_solve_s"] > 0
    bench.pareto_plot(rows, d / "p.png")
    assert (d / "p.png").stat().st_size > 5000
    with open(d / "t.csv") as fh:
        assert len(list(csv.DictReader(fh))) == 2


def test_stress_classification(tiny, tmp_path):
    d, files = tiny
    rows = stress.summarise(files, tmp_path / "s.csv", tmp_path / "s.png")
    assert all(r["outcome"] == "stable" for r in rows)
    assert all(r["volume_change"] == 0.0 for r in rows)
    # a run that stopped early is classified from its .partial as diverged
    scene = load_scene(SCENES / "lock_exchange.yaml").with_run_options(dx=0.05, t_end=0.3)
    import dataclasses

    bad = dataclasses.replace(scene, numerics=scene.numerics.replace(max_speed=0.05))
    from mfisph import RunFailed

    with pytest.raises(RunFailed, match="exceeds max_speed"):
        run(bad, tmp_path / "bad.nc", progress=False)
    row = stress.classify(tmp_path / "bad.nc")
    assert row["outcome"] == "diverged" and "max_speed" in row["failure"]
    assert row["t_reached"] < 0.3


def test_scaling_table_and_exponent(tmp_path):
    """The table has a row per size with its phase split summing to about the step time, and
    the fitted exponent is a number. Its value is a timing: on a loaded machine the small case
    can take as long as the large one, so only the benchmark target's own runs quote it."""
    rows, expo = bench.scaling(SCENES / "lock_exchange.yaml", tmp_path / "s.csv",
                               tmp_path / "s.png", dxs=(0.05, 0.025), warmup=3, steps=4,
                               repeats=2)
    assert rows[1]["n_fluid"] > 3 * rows[0]["n_fluid"]
    assert np.isfinite(expo)
    for r in rows:
        phases = sum(r[k] for k in r if k.startswith("ms_") and k != "ms_per_step_median"
                     and not k.startswith("ms_per_step"))
        assert 0.5 * r["ms_per_step_median"] < phases <= 1.05 * r["ms_per_step_max"]
        # the peak is the whole test process's (earlier tests included), so only its
        # presence is checked here; the CLI runs the sizes in a fresh process
        assert r["peak_rss_mb"] > 0 and np.isfinite(r["bytes_per_particle"])
    assert (tmp_path / "s.png").stat().st_size > 5000


def test_thread_speedup_rows(tmp_path):
    """One row per thread count with the phases summing to the step (less the Python
    between them), and a speedup row that is their ratio; the thread count is restored."""
    import numba

    most = numba.get_num_threads()
    rows = bench.thread_speedup(SCENES / "lock_exchange.yaml", tmp_path / "t.csv", dx=0.05,
                                warmup=2, steps=2, repeats=2)
    assert numba.get_num_threads() == most
    one, many, ratio = rows
    assert one["threads"] == 1 and many["threads"] == numba.config.NUMBA_NUM_THREADS
    for r in (one, many):
        phases = sum(v for k, v in r.items() if k.startswith("ms_")
                     and k not in ("ms_per_step", "ms_other"))
        assert 0.0 < phases <= r["ms_per_step"]
        assert abs(phases + r["ms_other"] - r["ms_per_step"]) < 1e-9 * r["ms_per_step"] + 1e-9
    assert ratio["ms_per_step"] == one["ms_per_step"] / many["ms_per_step"]
    for probe in ("probe_compute_ms", "probe_stream_ms"):
        assert one[probe] > 0.0 and many[probe] > 0.0
        assert ratio[probe] == one[probe] / many[probe]
    assert (tmp_path / "t.csv").exists()


def test_thread_speedup_needs_two_threads(tmp_path):
    """With one thread there is nothing to compare: one line naming the setting, exit 2."""
    import os
    import subprocess
    import sys

    env = dict(os.environ, NUMBA_NUM_THREADS="1")
    res = subprocess.run([sys.executable, "-m", "mfisph.cli", "thread-speedup",
                          str(SCENES / "lock_exchange.yaml"), "--dx", "0.05",
                          "--out", str(tmp_path / "t.csv")],
                         env=env, capture_output=True, text=True)
    assert res.returncode == 2
    assert "NUMBA_NUM_THREADS is 1" in res.stderr and len(res.stderr.strip().splitlines()) == 1
    assert not (tmp_path / "t.csv").exists()


def test_setting_speed_rows(tmp_path):
    """One row per value of the choice, in the order of ``CHOICES``, each with its PPE
    iterations and phases that fit inside its step, all from the same start."""
    from mfisph.defaults import CHOICES

    rows = bench.setting_speed(SCENES / "lock_exchange.yaml", tmp_path / "s.csv",
                               "ppe_row_order", dx=0.05, t_start=0.05, steps=2, repeats=2)
    assert [r["ppe_row_order"] for r in rows] == list(CHOICES["ppe_row_order"])
    assert len({r["t_start"] for r in rows}) == 1
    for r in rows:
        phases = sum(v for k, v in r.items() if k.startswith("ms_") and k != "ms_per_step")
        assert 0.0 < phases <= r["ms_per_step"] and r["ppe_iterations_per_step"] > 0
    assert (tmp_path / "s.csv").exists()


def test_setting_speed_names_a_setting_that_is_not_a_choice(tmp_path):
    import subprocess
    import sys

    res = subprocess.run([sys.executable, "-m", "mfisph.cli", "setting-speed",
                          str(SCENES / "lock_exchange.yaml"), "--setting", "cfl", "--dx", "0.05",
                          "--out", str(tmp_path / "s.csv")], capture_output=True, text=True)
    assert res.returncode == 2
    assert "'cfl' is not one" in res.stderr and len(res.stderr.strip().splitlines()) == 1
    assert not (tmp_path / "s.csv").exists()

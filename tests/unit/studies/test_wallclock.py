"""``mfisph wallclock`` on a tiny run: the row describes the run it timed."""

import csv

import pytest
from conftest import SCENES

from mfisph.studies import wallclock


def test_row_counts_the_whole_process_and_the_physics(tmp_path):
    out = tmp_path / "w.csv"
    row = wallclock.wallclock(SCENES / "lock_exchange.yaml", out, 0.05, t_end=0.1,
                              threads=1, repeats=2)
    walls = [float(w) for w in row["wall_s_all"].split()]
    assert len(walls) == 2 and row["wall_s_median"] == pytest.approx(sum(walls) / 2, abs=0.06)
    assert row["steps"] > 0 and row["n_particles"] > row["n_fluid"] > 0
    assert row["particle_steps_per_s"] == pytest.approx(
        row["n_particles"] * row["steps"] / row["wall_s_median"])
    assert row["ppe_iterations_per_step"] > 0
    # the head-speed window (0.3-1.0 s) is beyond this run's end: no speed, and so no error
    assert row["head_speed"] != row["head_speed"]
    assert 0.3 < row["theory_speed"] < 0.6
    assert row["energy_gain"] >= 0.0
    with open(out) as fh:
        assert len(list(csv.DictReader(fh))) == 1
    assert "dx 0.05" in wallclock.describe(row)


def test_a_failing_run_is_reported_not_timed(tmp_path):
    with pytest.raises(RuntimeError, match="mfisph run failed"):
        wallclock.wallclock(SCENES / "lock_exchange.yaml", tmp_path / "w.csv", 0.05,
                            t_end=0.1, threads=1, repeats=1, sets=("no_such_setting=1",))
    assert not (tmp_path / "w.csv").exists()

"""The budget study (mfisph.studies.budget): its sums add the run's own per-step budget, and a
budget that misses the first steps is refused rather than summed."""

import numpy as np
import pytest
from conftest import SCENES

from mfisph import load_scene
from mfisph.simulation.runner import run
from mfisph.studies.budget import TERMS, budget_path, read_budget, summarise


def test_sums_split_the_run_at_the_settling_time(tmp_path):
    """A short lock exchange: the settling and the later sums partition the per-step energy
    change, and the pressure's split adds up to its work (w_p = t_old + t_new + t_walls +
    w_p_other, the budget's definition) in every row's sums."""
    out = tmp_path / "le.nc"
    scene = load_scene(SCENES / "lock_exchange.yaml").with_run_options(dx=0.04, t_end=0.3)
    run(scene, out, progress=False, energy_budget=budget_path(out))
    (row,) = summarise([out], tmp_path / "b.csv", tmp_path / "b.png", settle=0.1)
    b = read_budget(budget_path(out))
    assert row["settling"] + row["energy_change"] == pytest.approx(b["energy_change"].sum())
    late = b["t"] - b["dt"] >= 0.1 - 1e-12
    w_p = b["w_p"][late].sum()
    assert row["t_old"] + row["t_new"] + row["t_walls"] + row["w_p_other"] == pytest.approx(w_p)
    assert set(TERMS) <= set(row) and np.isfinite([row[k] for k in TERMS]).all()
    assert (tmp_path / "b.png").stat().st_size > 5000


def test_a_budget_that_starts_late_is_refused(tmp_path):
    p = tmp_path / "x.budget.csv"
    p.write_text("step,t,dt,energy_change\n12,0.50,0.01,0.0\n13,0.51,0.01,0.0\n")
    with pytest.raises(ValueError, match="starts at t = 0.49 s"):
        read_budget(p)

"""The per-step energy budget (mfisph.simulation.budget): it closes, it only observes."""

import csv
import dataclasses

import numpy as np
import pytest
from conftest import SCENES

from mfisph import load_scene, run
from mfisph.io.trajectory import open_trajectory
from mfisph.simulation.budget import EnergyBudget, NoBudget
from mfisph.simulation.model import Model


def scene(projection, position_update="central", **opts):
    sc = load_scene(SCENES / "lock_exchange.yaml").with_run_options(dx=0.04, turbulence="on",
                                                                    **opts)
    return dataclasses.replace(sc, numerics=sc.numerics.replace(
        projection=projection, position_update=position_update))


@pytest.mark.parametrize("projection, position_update",
                         [("compact", "central"), ("exact", "central"),
                          ("compact", "projected")])
def test_the_energy_change_is_the_work_of_the_viscous_and_pressure_terms(projection,
                                                                          position_update):
    # dE = W_visc + W_p + w_update exactly on every step where neither shifting nor the wall
    # guard moves a particle (w_update = 0 with the central position update); and the
    # pressure's work splits into the terms against the source's divergence plus the rest
    m = Model.from_scene(scene(projection, position_update))
    assert isinstance(m.budget, NoBudget)
    m.budget = EnergyBudget()
    for _ in range(40):
        m.step(m.time_step(10.0)[0])
    assert m.wall_corrections == 0
    rows = m.budget.rows
    assert len(rows) == 40 and [r["step"] for r in rows] == list(range(40))
    scale = max(abs(r["energy_change"]) + abs(r["w_p"]) + abs(r["w_visc"]) for r in rows)
    assert scale > 0
    for r in rows:
        assert abs(r["residual"]) < 1e-9 * scale
        assert (r["w_update"] == 0.0) == (position_update == "central")
        parts = r["t_old"] + r["t_new"] + r["t_walls"] + r["w_p_other"]
        assert parts == pytest.approx(r["w_p"], rel=1e-12, abs=1e-15 * scale)
    # the release turns potential into kinetic energy: the step's work is not all zero
    assert sum(abs(r["w_p"]) for r in rows) > 0


def test_the_budget_only_observes_and_is_written_as_csv(tmp_path):
    sc = scene("compact", t_end=0.2)
    a = run(sc, tmp_path / "a.nc", progress=False)
    b = run(sc, tmp_path / "b.nc", progress=False, energy_budget=tmp_path / "b.csv")
    with open_trajectory(a.path) as da, open_trajectory(b.path) as db:
        for name in ("x", "y", "u", "v", "p"):
            assert np.array_equal(da[name].values, db[name].values), name
    with open(tmp_path / "b.csv") as fh:
        rows = list(csv.DictReader(fh))
    assert len(rows) == b.n_steps
    assert float(rows[-1]["t"]) == pytest.approx(0.2, abs=1e-9)
    assert not (tmp_path / "b.csv.tmp").exists()

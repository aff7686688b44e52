"""Dam break of a square water column (gallery, config/scenes/dam_break.yaml) at dx = 0.01 m.

Known answers (docs/references.md section 4): the surge front on the bed follows Martin & Moyce's
(1952) measurement, Z = z/a against T = t sqrt(2 g/a), and never outruns Ritter's
shallow-water front Z = 1 + sqrt(2) T. The run goes on through the impact on the far wall
and the run-up to T = 8 with no particle lost.
"""

import numpy as np
import pytest
from conftest import SCENES

from mfisph import load_scene, run
from mfisph.io.trajectory import open_trajectory
from mfisph.studies.gallery import DamBreak
from mfisph.studies.reference_data import MARTIN_MOYCE_1952
from mfisph.theory import ritter_front

DX = 0.01
"""m: the test resolution. At h = 1.5 dx the 0.2 m column is ten particles wide at dx = 0.02,
where the surge runs 12.5 % behind Martin & Moyce at T = 3.4."""


@pytest.fixture(scope="module")
def dam(tmp_path_factory):
    out = tmp_path_factory.mktemp("dam") / "dam_break.nc"
    run(load_scene(SCENES / "dam_break.yaml").with_run_options(dx=DX), out, progress=False)
    return out


def test_surge_front_follows_martin_and_moyce(dam):
    """Within 10 % of Martin & Moyce for 2.5 <= T <= 3.4 (measured at dx = 0.01: -0.0 % and
    -5.7 %). Earlier, their front lags every simulation by 10-15 % (the gate's opening);
    later the surge meets the far wall."""
    row = DamBreak().row(dam)
    assert row["finished"] and row["T_reached"] >= 8.0
    assert row["max_error_vs_martin_moyce"] <= DamBreak.tolerance
    ds = open_trajectory(dam)
    T, Z, a = DamBreak.series(ds)
    assert a == pytest.approx(0.2)
    sel = (MARTIN_MOYCE_1952["T"] >= 2.5) & (MARTIN_MOYCE_1952["T"] <= 3.4)
    zs = np.interp(MARTIN_MOYCE_1952["T"][sel], T, Z)
    np.testing.assert_allclose(zs, MARTIN_MOYCE_1952["Z"][sel], rtol=0.10)
    ds.close()


def test_surge_never_outruns_ritter_and_meets_the_far_wall(dam):
    ds = open_trajectory(dam)
    T, Z, a = DamBreak.series(ds)
    dx = float(ds.attrs["dx"])
    assert np.all(Z <= ritter_front(T) + dx / a)
    assert Z[T > 5.0].min() >= 5.0 - dx / a  # the far wall, 1 m = 5 a, reached and held
    assert list(np.atleast_1d(ds.attrs["n_lost_particles"])) == [0]
    ds.close()

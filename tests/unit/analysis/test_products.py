"""mfisph.analysis.products: several products from one read of a trajectory."""

import numpy as np
import pytest
import xarray as xr
from conftest import SCENES

from mfisph import load_scene, run
from mfisph.analysis import products
from mfisph.cli.analyse import PRODUCT_NAMES


@pytest.fixture(scope="module")
def traj(tmp_path_factory):
    out = tmp_path_factory.mktemp("products") / "le.nc"
    run(load_scene(SCENES / "lock_exchange.yaml").with_run_options(dx=0.05, t_end=0.2), out,
        progress=False)
    return out


def test_the_command_offers_exactly_the_products_the_library_makes():
    assert tuple(PRODUCT_NAMES) == tuple(products.PRODUCTS)


def test_a_failing_product_leaves_none_written(traj, tmp_path):
    """The profiles at a time the run does not hold fail; the front, computed first, is not
    written either, so a rerun finds no partial set of products."""
    outs = {"front": tmp_path / "f.nc", "profiles": tmp_path / "p.nc"}
    with pytest.raises(ValueError, match="no output frame at t = 9 s"):
        products.make_products(traj, outs, times=(9.0,))
    assert not any(p.exists() for p in outs.values())
    assert list(tmp_path.iterdir()) == []


def test_outputs_may_not_collide_with_each_other_or_the_trajectory(traj, tmp_path):
    with pytest.raises(ValueError, match="same file"):
        products.make_products(traj, {"front": tmp_path / "x.nc", "energy": tmp_path / "x.nc"})
    with pytest.raises(ValueError, match="trajectory itself"):
        products.make_products(traj, {"front": traj})


def test_one_read_writes_every_product_with_its_run_identity(traj, tmp_path):
    outs = {name: tmp_path / f"{name}.nc" for name in products.PRODUCTS}
    products.make_products(traj, outs, times=(0.1, 0.2))
    for name, path in outs.items():
        with xr.open_dataset(path) as ds:
            assert ds["run"].item() == "le" and ds.attrs["Conventions"] == "CF-1.11", name
            if "time" in ds.dims and name in ("profiles", "fields"):
                np.testing.assert_allclose(ds["time"].values, [0.1, 0.2], atol=1e-9)

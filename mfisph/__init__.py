"""mfisph: turbulence multi-fluid incompressible SPH after Pu, Huang, Shao & Hussain (2016).

Quick start::

    from mfisph import load_scene, run, open_trajectory, front, grid, interface
    scene = load_scene("config/scenes/lock_exchange.yaml").with_run_options(dx=0.02)
    run(scene, "le.nc")
    ds = open_trajectory("le.nc")
    front(ds).plot()                          # dense-front position against time, m
    grid(ds, 1.08)["speed"].plot()            # gridded speed at t = 1.08 s, m/s
    interface(ds, 1.08)["interface_height"]   # interface height along x, m
"""

from mfisph._version import __version__  # noqa: E402
from mfisph.analysis.measures import front, grid, interface  # noqa: E402
from mfisph.case.scene import Scene, SceneError, load_scene  # noqa: E402
from mfisph.io.trajectory import open_trajectory  # noqa: E402
from mfisph.simulation.runner import RunFailed, run  # noqa: E402

__all__ = ["Scene", "SceneError", "load_scene", "run", "RunFailed", "open_trajectory", "front",
           "grid", "interface", "__version__"]

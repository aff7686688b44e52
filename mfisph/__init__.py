"""mfisph: turbulence multi-fluid incompressible SPH after Pu, Huang, Shao & Hussain (2016).

Quick start::

    from mfisph import load_scene, run
    scene = load_scene("config/scenes/lock_exchange.yaml").with_run_options(dx=0.02)
    run(scene, "le.nc")
"""

__version__ = "0.1.0"

from .scene import Scene, SceneError, load_scene  # noqa: E402
from .simulation import RunFailed, run  # noqa: E402

__all__ = ["Scene", "SceneError", "load_scene", "run", "RunFailed", "__version__"]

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

import os as _os
import sys as _sys

from mfisph._version import __version__

# Numba's threading layer, OpenMP first (Numba's own order is TBB, OpenMP, workqueue). Measured
# on the dx = 0.005 lock exchange, 2 threads, alternating in one sitting (`mfisph scaling`):
# 46.6 / 57.0 ms per step with OpenMP against 69.6 / 70.5 with TBB (every phase slower), and
# the workqueue layer's V-cycle 1.4x OpenMP's. The pair loops and the solver reduce in a fixed
# order, so every layer and thread count gives the same answer bitwise. A user's own
# NUMBA_THREADING_LAYER(_PRIORITY) is kept.
_LAYERS = "omp tbb workqueue"
if "NUMBA_THREADING_LAYER_PRIORITY" not in _os.environ:
    _os.environ["NUMBA_THREADING_LAYER_PRIORITY"] = _LAYERS
    if "numba" in _sys.modules:  # imported before mfisph: its config has read the default
        _sys.modules["numba"].config.THREADING_LAYER_PRIORITY = _LAYERS.split()

# The public names, imported when first used (PEP 562): reading a scene or a trajectory
# does not load the solver (Numba kernels, pyamg).
_PUBLIC = {
    "Scene": "mfisph.case.scene", "SceneError": "mfisph.case.scene",
    "load_scene": "mfisph.case.scene",
    "run": "mfisph.simulation.runner", "RunFailed": "mfisph.simulation.runner",
    "open_trajectory": "mfisph.io.trajectory",
    "front": "mfisph.analysis.measures", "grid": "mfisph.analysis.measures",
    "interface": "mfisph.analysis.measures",
}

__all__ = [*_PUBLIC, "__version__"]


def __getattr__(name):
    if name in _PUBLIC:
        import importlib

        return getattr(importlib.import_module(_PUBLIC[name]), name)
    raise AttributeError(f"module 'mfisph' has no attribute {name!r}")


def __dir__():
    return sorted(__all__)

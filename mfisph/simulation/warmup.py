"""Compile the step's Numba kernels ahead of the runs, in two halves that can run side by side.

Every kernel is compiled with ``cache=True``, so a process that finds them in Numba's cache
loads them in about a second; the first process to need them compiles them: ~34 s on one
core for a default run (the compiled Krylov solve, V-cycle and Gauss-Seidel of :mod:`mfisph.ppe.amg`
about half of it, the pair kernels of the step the other half). When a pipeline starts two
runs at once, both compile everything. :func:`warm_up` compiles one half, so two processes,
one per half, fill the cache in about the time of the larger half:

- ``"solver"``: the default solver (AMG-preconditioned BiCGSTAB; CG with ``ppe_system =
  symmetric``) on a small Poisson system assembled as the PPE is
  (:func:`mfisph.ppe.pressure.assemble`'s CSR arrays: int64 indices, float64 values);
- ``"step"``: a few steps of a small two-fluid tank with a free surface and SPS at dx = 0.04,
  every other default, and the PPE solved by SuperLU (``ppe_solver = direct``), which compiles
  every pair kernel of a default step but none of the solver's.

The result of either is only the cache: a run that starts without it compiles what it needs, as
before. Options off the default path (shifting, other wall or gradient forms, a closed box)
still compile in the first run that uses them.
"""

from __future__ import annotations

import time

import numpy as np

PARTS = ("solver", "step")


def _poisson(n: int):
    """The 5-point negative Laplacian on an n x n grid with one Dirichlet corner, as CSR arrays
    of the PPE's types, and a right-hand side."""
    import scipy.sparse as sp

    one = sp.diags([-np.ones(n - 1), 2.0 * np.ones(n), -np.ones(n - 1)], [-1, 0, 1])
    a = (sp.kron(sp.identity(n), one) + sp.kron(one, sp.identity(n))).tocsr()
    a = a + sp.csr_matrix(([1.0], ([0], [0])), shape=a.shape)  # anchored: non-singular
    a.sort_indices()
    rhs = np.sin(np.linspace(0.0, 3.0, n * n))
    return (a.indptr.astype(np.int64), a.indices.astype(np.int64), a.data.astype(np.float64),
            rhs)


def _solver():
    from mfisph.defaults import Numerics
    from mfisph.ppe.pressure import PressureSolver

    num = Numerics()
    solver = PressureSolver.from_numerics(num)
    indptr, indices, data, rhs = _poisson(48)
    for step in range(2):  # a rebuild, then a solve on the swapped-in matrix
        solver.solve(indptr, indices, data, rhs, step)


_SCENE = {
    # a small two-fluid tank with a free surface and SPS: the paths of a default pipeline run
    "name": "warm_up",
    "dx": 0.04,
    "fluids": {"heavy": {"density": 1300.0, "viscosity": 1.0e-6},
               "light": {"density": 1000.0, "viscosity": 1.0e-6}},
    "walls": [{"box": [[-0.2, -0.2], [0.0, 0.4]]}, {"box": [[-0.2, -0.2], [0.8, 0.0]]},
              {"box": [[0.6, -0.2], [0.8, 0.4]]}],
    "blocks": [{"fluid": "heavy", "box": [[0.0, 0.0], [0.2, 0.2]]},
               {"fluid": "light", "box": [[0.2, 0.0], [0.6, 0.2]]}],
    "turbulence": {"model": "sps", "cs": 0.1},
    "time": {"end": 0.1, "output_interval": 0.05},
}


def _step():
    import dataclasses

    from mfisph.case.scene import scene_from_dict
    from mfisph.simulation.model import Model

    scene = scene_from_dict(_SCENE, "<warm-up>")
    scene = dataclasses.replace(scene, numerics=scene.numerics.replace(ppe_solver="direct"))
    m = Model.from_scene(scene)
    for _ in range(3):
        m.step(m.time_step(1.0)[0])


def warm_up(part: str) -> dict:
    """Compile (or load from the cache) the kernels of ``part`` (one of :data:`PARTS`); returns
    the report: the part and the wall seconds it took (~1 s when the cache held them)."""
    if part not in PARTS:
        raise ValueError(f"unknown warm-up part {part!r}: choose one of {', '.join(PARTS)}")
    t0 = time.perf_counter()
    (_solver if part == "solver" else _step)()
    return {"part": part, "seconds": round(time.perf_counter() - t0, 3)}

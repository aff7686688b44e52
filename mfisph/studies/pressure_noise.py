"""How much the pressure changes from one step to the next (``mfisph pressure-noise``).

The PPE's solution is mostly hydrostatic, which the previous step's pressure already carries,
so a warm start should leave little to solve; what it leaves, and what the particles feel as
noise, is the part of the pressure that changes every step. This study runs a scene to
``t_start`` and then records, step by step, over the fluid particles:

- ``rms_p`` and ``rms_dp``: the root mean square of the pressure and of its change since the
  last step (Pa);
- ``deep_mean_p``: the mean pressure of the deepest quarter of the fluid (the particles in the
  lowest quarter of its extent along gravity when the recording starts, the same particles
  throughout), whose jumps show a change of the whole level;
- ``previous_solution_residual``: ||b - A p_prev|| / ||b|| of the step's PPE with the last
  solution as its start (1 would mean the start solved nothing), and the step's iterations.

The steps are the model's own, with the run's time-step rule, but taken in a plain loop: no
output landings, no checks for lost particles (a run that loses one is not measured here).
"""

from __future__ import annotations

import numpy as np
import scipy.sparse as sp

from mfisph.io.tables import write_rows


def _deep(ps, gravity):
    """The fluid particles in the lowest quarter of the fluid's extent along gravity."""
    nf = ps.nfluid
    g = np.asarray(gravity, float)
    down = g / np.linalg.norm(g)
    depth = ps.x[:nf] * down[0] + ps.y[:nf] * down[1]  # grows downwards
    lo, hi = depth.min(), depth.max()
    return depth >= hi - 0.25 * (hi - lo)


_NO_LANDING = 1e9
"""Time left to any landing (s) that the recorded steps pass to the step rule: none lands."""


def pressure_noise(scene_path, out_csv, dx, t_start=0.5, steps=20, turbulence=None,
                   numerics=None):
    """Run ``scene_path`` at ``dx`` (m; with the ``numerics`` overrides, a dict) to ``t_start``
    (s), then record ``steps`` steps (module docstring) into ``out_csv``, one row per step.
    Returns (rows, summary): the summary holds the medians over the recorded steps (Pa, and
    the residual and iterations) and ``deep_mean_jump_std``, the standard deviation of the
    deep mean pressure's step-to-step jumps (Pa). The compact projection only: the exact one
    has no warm-started solve to measure."""
    from mfisph.case.scene import load_scene
    from mfisph.ppe.pressure import PressureSolver
    from mfisph.simulation.model import Model

    if steps < 2:
        raise ValueError(f"pressure-noise: --steps must be at least 2, got {steps}")
    if t_start < 0:
        raise ValueError(f"pressure-noise: --t-start must be >= 0, got {t_start}")
    scene = load_scene(scene_path).with_run_options(dx=dx, turbulence=turbulence)
    scene = scene.with_numerics(**(numerics or {}))
    if not scene.gravity or not np.any(scene.gravity):
        raise ValueError("pressure-noise: the scene has no gravity, so no depth to sort by")
    model = Model.from_scene(scene)
    ps = model.particles
    nf = ps.nfluid
    solver = model.solver
    if not isinstance(solver, PressureSolver):
        raise ValueError("pressure-noise: needs the compact projection (projection = compact); "
                         "the exact one has no warm-started solve")
    start_residual = []
    solve = solver.solve

    def solve_recording(indptr, indices, data, rhs, step=0):
        guess = solver.guess
        n = rhs.shape[0]
        bnorm = float(np.linalg.norm(rhs))
        if guess is not None and guess.shape[0] == n and bnorm > 0.0:
            A = sp.csr_matrix((data, indices, indptr), shape=(n, n))
            start_residual.append(float(np.linalg.norm(rhs - A @ guess)) / bnorm)
        else:
            start_residual.append(np.nan)
        return solve(indptr, indices, data, rhs, step)

    t = 0.0
    while t < t_start * (1 - 1e-12):
        dt, _ = model.time_step(t_start - t)
        model.step(dt)
        t += dt
    solver.solve = solve_recording
    rows, prev = [], ps.p[:nf].copy()
    deep = _deep(ps, scene.gravity)
    try:
        for _ in range(steps):
            dt, _ = model.time_step(_NO_LANDING)
            info, _ = model.step(dt)
            t += dt
            p = ps.p[:nf]
            rows.append({"step": model.steps_done, "t": t, "dt": dt,
                         "rms_p": float(np.sqrt(np.mean(p * p))),
                         "rms_dp": float(np.sqrt(np.mean((p - prev) ** 2))),
                         "deep_mean_p": float(np.mean(p[deep])),
                         "previous_solution_residual": start_residual[-1],
                         "ppe_iterations": int(info.ppe_iterations)})
            prev = p.copy()
    finally:
        del solver.solve  # the class's method again
    write_rows(rows, out_csv, first="step")
    level = np.array([r["deep_mean_p"] for r in rows])
    summary = {k: float(np.nanmedian([r[k] for r in rows]))
               for k in ("rms_p", "rms_dp", "deep_mean_p", "previous_solution_residual",
                         "ppe_iterations")}
    summary["deep_mean_jump_std"] = float(np.std(np.diff(level)))
    summary["t_end"] = t
    return rows, summary

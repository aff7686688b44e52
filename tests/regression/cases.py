"""The regression tier's cases: small runs whose final state is stored in this folder.

A change that moves any particle by more than ``ATOL`` (m, m/s) in these runs changes the
answer: if that is intended (a scheme change), regenerate the stored states with

    python tests/regression/cases.py

and say why in the commit. A pure refactor must leave them untouched.
"""

from pathlib import Path

import numpy as np

HERE = Path(__file__).resolve().parent
SCENES = HERE.parents[1] / "config" / "scenes"

CASES = {
    # name: (scene, dx, turbulence, t_end)
    "lock_exchange_dx0.04_sps": ("lock_exchange", 0.04, "on", 0.3),
    "ramp_dx0.04_sps": ("ramp_three_fluid", 0.04, "on", 0.2),
    "dam_break_dx0.04": ("dam_break", 0.04, "off", 0.2),
}
ATOL = 1e-6
"""Largest allowed difference of a position (m) or velocity (m/s) from the stored state.
The runs are deterministic (fixed reduction order, mfisph/ppe/amg.py) and the file stores float32,
whose last bit at 1 m is 6e-8 m; any change of the scheme moves particles by far more."""


def final_state(case, workdir):
    """Run ``case`` and return its last frame: x, y, u, v, p of the fluid particles and
    ``solid_p``, the pressure of the wall and dummy particles."""
    from mfisph import load_scene, run
    from mfisph.io.trajectory import open_trajectory

    scene, dx, turb, t_end = CASES[case]
    out = Path(workdir) / f"{case}.nc"
    sc = load_scene(SCENES / f"{scene}.yaml").with_run_options(dx=dx, turbulence=turb,
                                                               t_end=t_end)
    run(sc, out, progress=False, overwrite=True)
    ds = open_trajectory(out)
    state = {v: ds[v].values[-1].astype(np.float64)
             for v in ("x", "y", "u", "v", "p", "solid_p")}
    state["time"] = float(ds["time"].values[-1])
    ds.close()
    return state


def stored(case):
    with np.load(HERE / f"{case}.npz") as z:
        return {k: z[k] for k in z.files}


if __name__ == "__main__":
    import tempfile

    with tempfile.TemporaryDirectory() as tmp:
        for name in CASES:
            st = final_state(name, tmp)
            np.savez_compressed(HERE / f"{name}.npz", **st)
            print(f"stored {name}: {st['x'].size} particles at t = {st['time']} s")

"""Checkpoint files: everything a killed run needs to continue bitwise, written atomically.

``<out>.checkpoint.npz`` holds the particle fields, the terms' state
(:meth:`~mfisph.simulation.model.Model.state_dict`), the clock (t, step), the output
schedule's position (frame, next_out), the wall time spent so far and the run fingerprint;
a checkpoint whose fingerprint differs from the run's (another scene, dx or setting) is
ignored.
"""

from __future__ import annotations

import hashlib
import json
import os
from pathlib import Path

import numpy as np

from mfisph._version import __version__

FIELDS = ("x", "y", "u", "v", "p", "rho")


def fingerprint(attrs) -> str:
    """A short hash of a run's defining attributes (all but the scene file's path)."""
    keep = {k: v for k, v in attrs.items() if k != "scene_file"}
    return hashlib.sha256(json.dumps(keep, sort_keys=True, default=str).encode()).hexdigest()[:16]


def checkpoint_path(out) -> Path:
    p = Path(out)
    return p.with_name(p.name + ".checkpoint.npz")


def save(path, model, clock: dict, fingerprint: str):
    """Write the checkpoint to a temporary file, fsync it, then rename it over ``path``."""
    ps = model.particles
    tmp = path.with_name(path.name + ".tmp")
    with open(tmp, "wb") as fh:
        np.savez(fh, **{f: getattr(ps, f) for f in FIELDS}, **model.state_dict(), **clock,
                 fingerprint=fingerprint, version=__version__)
        fh.flush()
        os.fsync(fh.fileno())
    os.replace(tmp, path)


def load(path, fingerprint: str):
    """The checkpoint's arrays as a dict, or None if it is unreadable or of another run."""
    try:
        with np.load(path) as z:
            if str(z["fingerprint"]) != fingerprint:
                return None
            return {k: z[k] for k in z.files}
    except Exception:
        return None


def restore(model, state):
    """Put a loaded checkpoint's particle fields and term state back into ``model``."""
    for name in FIELDS:
        getattr(model.particles, name)[:] = state[name]
    model.load_state(state)

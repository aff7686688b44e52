"""mfisph.simulation.warmup: the two halves fill Numba's cache, so that a default run of the
lock exchange afterwards compiles nothing."""

import json
import os
import subprocess
import sys

import pytest
from conftest import SCENES

from mfisph.simulation.warmup import PARTS, warm_up

# the paper's lock exchange with SPS and every default (the AMG solver), a few steps at
# dx = 0.04, then every kernel of the package it used: a cache miss means the kernel was
# compiled in this process
_RUN_AND_COUNT = """
import json, sys
from numba.core.registry import CPUDispatcher
from mfisph import load_scene
from mfisph.simulation.model import Model
scene = load_scene(sys.argv[1]).with_run_options(dx=0.04, turbulence="on")
m = Model.from_scene(scene)
for _ in range(3):
    m.step(m.time_step(1.0)[0])
used, missed = [], []
for name in list(sys.modules):
    if not name.startswith("mfisph."):
        continue
    for attr, obj in vars(sys.modules[name]).items():
        if isinstance(obj, CPUDispatcher) and obj.__module__ == name and obj.signatures:
            used.append(attr)
            if sum(obj.stats.cache_misses.values()):
                missed.append(attr)
print(json.dumps({"used": used, "missed": missed}))
"""


def _env(cache):
    return {**os.environ, "NUMBA_CACHE_DIR": str(cache), "NUMBA_NUM_THREADS": "1"}


def test_both_halves_leave_nothing_for_a_default_run_to_compile(tmp_path):
    cache = tmp_path / "numba"
    procs = [subprocess.Popen([sys.executable, "-m", "mfisph.cli", "warm-up", part,
                               "--report", str(tmp_path / f"{part}.json")],
                              env=_env(cache), stderr=subprocess.PIPE, text=True)
             for part in PARTS]  # side by side, as the pipeline runs them
    for p in procs:
        _, err = p.communicate(timeout=900)
        assert p.returncode == 0, err
    for part in PARTS:
        report = json.loads((tmp_path / f"{part}.json").read_text())
        assert report["part"] == part and report["seconds"] > 0
    out = subprocess.run([sys.executable, "-c", _RUN_AND_COUNT,
                          str(SCENES / "lock_exchange.yaml")], env=_env(cache),
                         capture_output=True, text=True, timeout=900)
    assert out.returncode == 0, out.stderr[-2000:]
    counts = json.loads(out.stdout.strip().splitlines()[-1])
    assert "_bicgstab" in counts["used"] and "pair_geometry" in counts["used"]
    assert counts["missed"] == []


def test_an_unknown_part_is_refused():
    with pytest.raises(ValueError, match="solver, step"):
        warm_up("everything")

import os
import sys
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]
SCENES = ROOT / "config" / "scenes"
os.environ.setdefault("NUMBA_NUM_THREADS", "2")
sys.path.insert(0, str(ROOT))


def cf_findings(path, tmp_path):
    """What the IOOS checker at ``-c normal`` (high and medium priorities) finds in ``path``,
    less the findings that are the checker's limits rather than the file's:

    - section 5.1 asks a coordinate variable *named* ``time`` for ``standard_name = time``,
      which would demand a ``seconds since <epoch>`` unit; simulated time is a duration and is
      stored in plain seconds (see ``mfisph.io.trajectory.TIME_ATTRS``);
    - section 9.1 recognises a timeSeries only by latitude/longitude station coordinates, which
      a laboratory tank does not have, and calls the series a point.

    Returns one string per remaining finding (an empty list when the file is clean).
    """
    import json
    import shutil
    import subprocess

    if shutil.which("compliance-checker") is None:
        import pytest

        pytest.skip("no CF checker")
    out = tmp_path / f"cf_{Path(path).stem}.json"
    subprocess.run(["compliance-checker", "-t", "cf:1.11", "-f", "json", "-o", str(out),
                    str(path)], capture_output=True, text=True, timeout=600)
    res = json.loads(out.read_text())["cf:1.11"]
    found = []
    for m in res.get("high_priorities", []) + res.get("medium_priorities", []):
        if m["value"][0] >= m["value"][1]:
            continue
        msgs = [msg for msg in m["msgs"] if not (
            msg.startswith("Coordinate variable 'time' should have standard_name='time'")
            or "is detected as a point" in msg)]
        found += [f"{m['name']}: {msg}" for msg in msgs]
    return found


def run_scene(tmp_path_factory, scene, **options):
    """Run ``config/scenes/<scene>.yaml`` with ``options`` (those of
    ``Scene.with_run_options``: dx, t_end, ...) into a fresh temporary folder; returns the
    trajectory's path."""
    from mfisph import load_scene, run

    out = tmp_path_factory.mktemp(scene) / f"{scene}.nc"
    run(load_scene(SCENES / f"{scene}.yaml").with_run_options(**options), out, progress=False)
    return out


def gallery_row(tmp_path_factory, scene, dx, case):
    """Run ``config/scenes/<scene>.yaml`` at ``dx`` (m) and return the gallery's own row for
    it (``case`` is the :mod:`mfisph.studies.gallery` class that measures the scene)."""
    return case().row(run_scene(tmp_path_factory, scene, dx=dx))

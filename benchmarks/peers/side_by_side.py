"""mfisph against SPlisHSPlasH's DFSPH on the paper's lock exchange, in one sitting.

    python benchmarks/peers/side_by_side.py --splash-python VENV/bin/python --dx 0.005 \
        --repeats 2 --out results/peers

Runs the two codes alternately (mfisph, DFSPH, mfisph, DFSPH, ...) as whole processes on
the same threads, so their timings share the machine's state, and writes
``OUT/side_by_side.csv`` (one row per run) and ``OUT/side_by_side.md`` (medians). Each code
gets the same lattice (650 / 2500 / 10000 fluid particles at dx = 0.02 / 0.01 / 0.005),
densities 1300 / 1000 kg/m3 and nu = 1e-6 m2/s; mfisph runs the scene as the pipeline does
(SPS on), DFSPH (``splash_lock_exchange.py``) its cubic kernel with support 2 dx, CFL 0.5 and
a 0.05 % density error. Front: the largest x of a heavy particle with y < 1.5 dx, for both
codes, at the first frame or step at or after 1.08 and 2.155 s.

SPlisHSPlasH lives in its own environment (``pip install pysplishsplash==2.19.0``); its wheel
bundles a libGLdispatch that clashes with the system's, so the system one is preloaded.
"""

from __future__ import annotations

import argparse
import csv
import json
import os
import statistics
import subprocess
import sys
import time
from pathlib import Path

HERE = Path(__file__).resolve().parent
ROOT = HERE.parents[1]
GL = "/lib/x86_64-linux-gnu/libGLdispatch.so.0"
PROBES = (1.08, 2.155)


def front_of_mfisph(path, dx):
    """Largest x of a heavy fluid particle with y < 1.5 dx at the first frame >= each probe."""
    import numpy as np

    from mfisph.io.trajectory import open_trajectory

    ds = open_trajectory(path)
    t = ds["time"].values
    fluid = ds["kind"].values == 0
    rho0 = ds["rho"].values[0]
    heavy = fluid & (rho0 > 0.5 * (rho0[fluid].min() + rho0[fluid].max()))
    out = {}
    for tp in PROBES:
        k = int(np.argmax(t >= tp - 1e-9))
        x, y = ds["x"].values[k], ds["y"].values[k]
        sel = heavy & (y < 1.5 * dx)
        out[tp] = float(x[sel].max())
    return out


def run_mfisph(dx, threads, workdir):
    out = Path(workdir) / f"mfisph_dx{dx}.nc"
    summary = Path(workdir) / f"mfisph_dx{dx}.json"
    env = dict(os.environ, NUMBA_NUM_THREADS=str(threads))
    scene = ROOT / "config" / "scenes" / "lock_exchange.yaml"
    cmd = [sys.executable, "-m", "mfisph.cli", "run", str(scene),
           "--dx", str(dx), "--turbulence", "on", "--out", str(out), "--overwrite",
           "--no-resume", "--progress", "off", "--summary", str(summary)]
    t0 = time.perf_counter()
    proc = subprocess.run(cmd, env=env, capture_output=True, text=True)
    wall = time.perf_counter() - t0
    if proc.returncode != 0:
        tail = "\n".join((proc.stderr or proc.stdout).strip().splitlines()[-5:])
        raise SystemExit(f"DFSPH run failed (exit {proc.returncode}): {tail}")
    s = json.loads(summary.read_text())
    fronts = front_of_mfisph(out, dx)
    return {"code": "mfisph", "dx": dx, "n_fluid": s["n_fluid"], "steps": s["n_steps"],
            "wall_s": wall, "us_per_particle_step": 1e6 * wall / s["n_steps"] / s["n_fluid"],
            "front_1.08": fronts[1.08], "front_2.155": fronts[2.155]}


def run_splash(python, dx, threads, workdir):
    outdir = Path(workdir).resolve() / f"dfsph_dx{dx}"
    env = dict(os.environ, OMP_NUM_THREADS=str(threads))
    if Path(GL).exists():
        env["LD_PRELOAD"] = GL
    cmd = [python, str(HERE / "splash_lock_exchange.py"), "--dx", str(dx), "--method",
           "dfsph", "--outdir", str(outdir)]
    t0 = time.perf_counter()
    proc = subprocess.run(cmd, env=env, capture_output=True, text=True)
    wall = time.perf_counter() - t0
    if proc.returncode != 0:
        tail = "\n".join((proc.stderr or proc.stdout).strip().splitlines()[-5:])
        raise SystemExit(f"DFSPH run failed (exit {proc.returncode}): {tail}")
    s = json.loads((outdir / "summary.json").read_text())
    return {"code": "SPlisHSPlasH DFSPH 2.19.0", "dx": dx, "n_fluid": s["n_fluid"],
            "steps": s["steps"], "wall_s": wall,
            "us_per_particle_step": 1e6 * wall / s["steps"] / s["n_fluid"],
            "front_1.08": s["fronts"]["1.080"], "front_2.155": s["fronts"]["2.155"]}


def main(argv=None):
    p = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    p.add_argument("--splash-python", required=True, help="python of the pysplishsplash venv")
    p.add_argument("--dx", type=float, nargs="+", default=[0.005])
    p.add_argument("--repeats", type=int, default=2)
    p.add_argument("--threads", type=int, default=2)
    p.add_argument("--out", default="results/peers")
    a = p.parse_args(argv)
    out = Path(a.out)
    out.mkdir(parents=True, exist_ok=True)
    rows = []
    for dx in a.dx:
        for _ in range(a.repeats):
            rows.append(run_mfisph(dx, a.threads, out))
            rows.append(run_splash(a.splash_python, dx, a.threads, out))
            for r in rows[-2:]:
                print(f"{r['code']:28s} dx {dx}: {r['wall_s']:.1f} s, {r['steps']} steps, "
                      f"front {r['front_1.08']:.3f} m at 1.08 s", flush=True)
    with open(out / "side_by_side.csv", "w", newline="") as f:
        w = csv.DictWriter(f, fieldnames=list(rows[0]))
        w.writeheader()
        w.writerows(rows)
    lines = ["| code | dx (m) | fluid particles | steps | wall time, whole process (s) | "
             "us per particle-step | front at 1.08 s (m) | front at 2.155 s (m) |",
             "|---|---|---|---|---|---|---|---|"]
    for dx in a.dx:
        for code in dict.fromkeys(r["code"] for r in rows):
            sel = [r for r in rows if r["code"] == code and r["dx"] == dx]
            med = {k: statistics.median(r[k] for r in sel)
                   for k in ("wall_s", "us_per_particle_step", "front_1.08", "front_2.155",
                             "steps")}
            lines.append(f"| {code} | {dx} | {sel[0]['n_fluid']} | {med['steps']:.0f} | "
                         f"{med['wall_s']:.1f} | {med['us_per_particle_step']:.2f} | "
                         f"{med['front_1.08']:.3f} | {med['front_2.155']:.3f} |")
    (out / "side_by_side.md").write_text("\n".join(lines) + "\n")
    print("\n".join(lines))
    return 0


if __name__ == "__main__":
    sys.exit(main())

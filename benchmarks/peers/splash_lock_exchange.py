"""2-D two-fluid lock exchange (Pu et al. 2016, sec. 5) with SPlisHSPlasH
Python bindings (PyPI pysplishsplash 2.19.0), headless.

True 2-D: SPlisHSPlasH's "sim2D": true (particles in z=0, 2-D kernels).
Two fluid models (materials) with density0 1300 / 1000; standard viscosity
nu=1e-6; tank = inverted UnitBox wall 1.0 x 0.4 m (volume-map boundary,
Bender et al. 2019) or Akinci 2012 boundary particles (--boundary 0).
Particle spacing dx = 2*particleRadius.

Front: largest x of a heavy particle with y < 1.5*dx (and, "_lowhalf", with
y < H/2) at the first step with
t >= 0.5, 1.0, 1.08, 2.155 s.  Summary JSON in <outdir>/summary.json.

Needs (bundled-libGLdispatch clash, segfault on import otherwise):
  export LD_PRELOAD=/lib/x86_64-linux-gnu/libGLdispatch.so.0
Run:
  OMP_NUM_THREADS=2 python splash_lock_exchange.py --dx 0.01 --method dfsph \
      --outdir OUT_splash_dx0.01
"""
import argparse
import json
import math
import os
import sys
import time

import numpy as np
import pysplishsplash as sph

L, H, L_LOCK, WALL_TOP = 1.0, 0.25, 0.25, 0.4
TF = 2.155
T_PROBE = [0.5, 1.0, 1.08, 2.155]
METHODS = {'wcsph': 0, 'pcisph': 1, 'pbf': 2, 'iisph': 3, 'dfsph': 4}


def make_scene(a):
    r = 0.5 * a.dx
    ny = int(math.ceil(H / a.dx - 1e-9))   # the same lattice as mfisph's fluid
    nlock = int(math.ceil(L_LOCK / a.dx - 1e-9))
    htop, xlock = ny * a.dx, nlock * a.dx
    cfg = {
        "pause": False, "sim2D": True, "particleRadius": r,
        "simulationMethod": METHODS[a.method],
        "gravitation": [0, -9.81, 0],
        "cflMethod": 1, "cflFactor": a.cfl, "cflMaxTimeStepSize": 0.005,
        "timeStepSize": 1e-4,
        "boundaryHandlingMethod": a.boundary,
        "stopAt": TF, "enablePartioExport": False, "enableVTKExport": False,
        "enableRigidBodyExport": False, "enableStateExport": False,
        "dataExportFPS": 0,
        "DFSPH": {"minIterations": 2, "maxIterations": 100,
                  "maxError": a.max_error, "maxIterationsV": 100,
                  "maxErrorV": 0.1, "enableDivergenceSolver": True},
        "IISPH": {"minIterations": 2, "maxIterations": 100,
                  "maxError": a.max_error},
    }
    mats = []
    for fid, rho in (("heavy", 1300.0), ("light", 1000.0)):
        mats.append({"id": fid, "density0": rho, "viscosityMethod": 1,
                     "Standard viscosity": {"viscosity": 1.0e-6},
                     "colorMapType": 0})
    res = [int(round(L / a.dx)) + 4, int(round(WALL_TOP / a.dx)) + 4, 2]
    box = {"geometryFile": os.path.join(a.datadir, "models", "UnitBox.obj"),
           "translation": [0.5 * L, 0.5 * WALL_TOP, 0],
           "rotationAxis": [1, 0, 0], "rotationAngle": 0,
           "scale": [L, WALL_TOP, 1], "isDynamic": False, "isWall": True,
           "mapInvert": True, "mapThickness": 0.0, "mapResolution": res,
           "samplingMode": 1}
    # denseMode 0 puts the first particle at start + 2r, so shift start by
    # -r to get cell centres (i+.5)dx (checked in the log: xmin = r)
    blocks = [
        {"id": "heavy", "denseMode": 0, "start": [-r, -r, -1.0],
         "end": [xlock + r, htop + r, 1.0]},
        {"id": "light", "denseMode": 0, "start": [xlock - r, -r, -1.0],
         "end": [L + r, htop + r, 1.0]},
    ]
    return {"Configuration": cfg, "Materials": mats, "RigidBodies": [box],
            "FluidBlocks": blocks}


def main():
    p = argparse.ArgumentParser()
    p.add_argument("--dx", type=float, default=0.02)
    p.add_argument("--method", choices=sorted(METHODS), default="dfsph")
    p.add_argument("--boundary", type=int, default=2,
                   help="0 Akinci2012 particles, 1 Koschier2017 density "
                   "maps, 2 Bender2019 volume maps")
    p.add_argument("--cfl", type=float, default=0.5)
    p.add_argument("--max-error", type=float, default=0.05,
                   help="density error tolerance in percent")
    p.add_argument("--tf", type=float, default=TF)
    p.add_argument("--outdir", default="splash_out")
    a = p.parse_args()
    a.datadir = os.path.join(os.path.dirname(sys.executable), "data")
    # SPlisHSPlasH resolves a relative scene path against its executable's folder
    a.outdir = os.path.abspath(a.outdir)
    os.makedirs(a.outdir, exist_ok=True)
    scene = make_scene(a)
    scene["Configuration"]["stopAt"] = a.tf
    scene_file = os.path.join(a.outdir, "lock_exchange.json")
    with open(scene_file, "w") as f:
        json.dump(scene, f, indent=1)

    base = sph.Exec.SimulatorBase()
    t0 = time.perf_counter()
    base.init(["splash", "--no-gui", "--no-initial-pause", "--no-cache",
               "--stopAt", str(a.tf), "--output-dir", a.outdir, scene_file],
              "lockx")
    base.initSimulation()
    sim = sph.Simulation.getCurrent()
    tm = sph.TimeManager.getCurrent()
    fms = {sim.getFluidModel(k).getId(): sim.getFluidModel(k)
           for k in range(sim.numberOfFluidModels())}

    def positions(fm):
        n = fm.numActiveParticles()
        return np.array([fm.getPosition(i) for i in range(n)]).reshape(n, 3)

    ph, pl = positions(fms["heavy"]), positions(fms["light"])
    n_fluid = len(ph) + len(pl)
    info = dict(n_heavy=len(ph), n_light=len(pl),
                xmin=float(min(ph[:, 0].min(), pl[:, 0].min())),
                ymin=float(min(ph[:, 1].min(), pl[:, 1].min())),
                ymax=float(max(ph[:, 1].max(), pl[:, 1].max())),
                heavy_xmax=float(ph[:, 0].max()),
                zspan=float(np.ptp(np.r_[ph[:, 2], pl[:, 2]])),
                is2D=bool(sim.is2DSimulation()),
                kernel=[str(e.name) for e in sim.getEnumValues(
                    sph.Simulation.KERNEL_METHOD)][
                        sim.getValueInt(sph.Simulation.KERNEL_METHOD)],
                grad_kernel=[str(e.name) for e in sim.getEnumValues(
                    sph.Simulation.GRAD_KERNEL_METHOD)][
                        sim.getValueInt(sph.Simulation.GRAD_KERNEL_METHOD)],
                support_radius=sim.getSupportRadius())
    print("init:", info, flush=True)
    state = dict(steps=0, fronts={}, t_loop0=None)

    def cb():
        if state["t_loop0"] is None:
            state["t_loop0"] = time.perf_counter()
        state["steps"] += 1
        t = tm.getTime()
        for tp in T_PROBE:
            key = f"{tp:.3f}"
            if key not in state["fronts"] and t >= tp - 1e-9:
                x = positions(fms["heavy"])
                sel = x[:, 1] < 1.5 * a.dx
                state["fronts"][key] = float(x[sel, 0].max()) if sel.any() \
                    else float("nan")
                state["fronts"][key + "_t"] = float(t)
                low = x[:, 1] < 0.5 * H
                state["fronts"][key + "_lowhalf"] = float(x[low, 0].max())

    base.setTimeStepCB(cb)
    t1 = time.perf_counter()
    base.runSimulation()
    t2 = time.perf_counter()
    t_end = tm.getTime()
    base.cleanup()
    steps = state["steps"]
    loop = t2 - t1
    summary = dict(
        peer=f"SPlisHSPlasH 2.19.0 (pysplishsplash) {a.method}",
        dx=a.dx, method=a.method, boundary=a.boundary, cfl=a.cfl,
        max_error_percent=a.max_error, n_fluid=n_fluid, steps=steps,
        t_end=t_end, setup_s=t1 - t0, wall_loop_s=loop,
        mean_dt=t_end / max(steps, 1),
        us_per_step=1e6 * loop / max(steps, 1),
        us_per_fluid_particle_step=1e6 * loop / max(steps, 1) / n_fluid,
        fronts=state["fronts"], init=info,
        omp_threads=os.environ.get("OMP_NUM_THREADS"))
    print(json.dumps(summary, indent=1))
    with open(os.path.join(a.outdir, "summary.json"), "w") as f:
        json.dump(summary, f, indent=1)


if __name__ == "__main__":
    main()

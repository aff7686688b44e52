"""Derived CF NetCDF products of a trajectory: front series, profiles, gridded fields, energy.

:func:`make_products` reads one trajectory once and writes each product asked for as a small
CF-1.11 file, atomically (``.partial`` then rename), after all of them have been computed. The
pipeline calls it through ``mfisph analyse``.
"""

from __future__ import annotations

import datetime as _dt
import os
from pathlib import Path

import numpy as np
import xarray as xr

from mfisph._version import __version__
from mfisph.analysis.measures import (
    HEAD_WINDOW,
    column_profile,
    energy_budget,
    fluid_extent,
    fluid_mask,
    frame_index,
    free_surface_drift,
    front_series,
    grid_fields,
    head_speed,
    heavy_thickness,
    snapshot_times,
    theory_head_speed,
)
from mfisph.case.particles import Kind
from mfisph.defaults import NU_WATER
from mfisph.io.trajectory import TIME_ATTRS, open_trajectory

RHO_W = 1000.0
G = 9.81


def _attrs(src: xr.Dataset, title: str) -> dict:
    now = _dt.datetime.now(_dt.timezone.utc).strftime("%Y-%m-%dT%H:%M:%SZ")
    keep = {k: v for k, v in src.attrs.items() if k.startswith(("numerics_", "dx", "scene",
                                                                 "turbulence", "smagorinsky",
                                                                 "fluid_", "snapshots",
                                                                 "output_interval"))}
    keep.update({
        "Conventions": "CF-1.11",
        "title": title,
        "institution": "mfisph",
        "source": f"mfisph {__version__}",
        "history": f"{now} derived by mfisph {__version__} from a trajectory of scene "
                   f"{src.attrs.get('scene', '')}",
        "references": src.attrs.get("references", ""),
    })
    return keep


def _time_coord(t):
    return xr.DataArray(np.asarray(t, dtype=float), dims="time",
                        attrs=dict(TIME_ATTRS))


def _identify(res: xr.Dataset, src: xr.Dataset, traj) -> xr.Dataset:
    """Scalar coordinates that say which run a product comes from -- ``run`` (the
    trajectory's name), ``dx``, ``turbulence`` -- so that products of many runs combine:
    ``xr.open_mfdataset(files, combine="nested", concat_dim="run")``."""
    turb = "on" if src.attrs.get("turbulence_model", "none") != "none" else "off"
    res = res.assign_coords(
        run=xr.DataArray(Path(traj).name.removesuffix(".nc"),
                         attrs={"long_name": "run (trajectory file name)"}),
        dx=xr.DataArray(float(src.attrs["dx"]),
                        attrs={"long_name": "particle spacing", "units": "m"}),
        turbulence=xr.DataArray(turb, attrs={"long_name": "SPS turbulence closure on/off"}))
    if res.attrs.get("featureType") == "timeSeries":
        res["run"].attrs["cf_role"] = "timeseries_id"  # CF 9: the one series' identifier
    res.attrs["run_fingerprint"] = src.attrs.get("run_fingerprint", "")
    return res


def _write(ds: xr.Dataset, out):
    out = Path(out)
    out.parent.mkdir(parents=True, exist_ok=True)
    tmp = out.with_name(out.name + ".partial")
    enc = {v: {"_FillValue": None} for v in ds.coords}
    for v in ds.data_vars:
        if ds[v].dtype.kind == "f":
            enc[v] = {"_FillValue": np.float32(np.nan) if ds[v].dtype == np.float32
                      else np.nan, "zlib": True, "complevel": 1}
    ds.to_netcdf(tmp, encoding=enc, format="NETCDF4")
    os.replace(tmp, out)


def _frames(ds, times):
    """Frames at ``times`` (s); None: the run's scene snapshots (``snapshots`` attribute)."""
    if times is None:
        times = snapshot_times(ds)
    return [frame_index(ds, s) for s in times]


def make_products(traj, outs, times=None, cell=None, heavy=0):
    """Several products of one trajectory, read once: ``outs`` maps a product name
    (a key of :data:`PRODUCTS`: front, profiles, fields, energy) to its output path."""
    unknown = sorted(set(outs) - set(PRODUCTS))
    if unknown:
        raise ValueError(f"unknown product(s) {', '.join(unknown)}; choose from "
                         f"{', '.join(PRODUCTS)}")
    paths = [Path(o).resolve() for o in outs.values()]
    if len(set(paths)) != len(paths):
        raise ValueError("two products would be written to the same file")
    if Path(traj).resolve() in paths:
        raise ValueError(f"{traj}: an output path is the trajectory itself")
    ds = open_trajectory(traj)
    try:
        # every product before any file: a failing one leaves no partial set behind
        made = {name: _identify(PRODUCTS[name](ds, times=times, cell=cell, heavy=heavy), ds,
                                traj) for name in outs}
    finally:
        ds.close()
    for name, res in made.items():
        _write(res, outs[name])


def front_dataset(ds, heavy=0) -> xr.Dataset:
    """The dense front's position on the bed against time (``front_x``, m), with its head
    speed, the two-layer theory's and what the free surface's seiche adds to the theory
    (:func:`~mfisph.analysis.measures.free_surface_drift`) as attributes (m/s)."""
    xf = front_series(ds, heavy=heavy)
    res = xr.Dataset(
        {"front_x": ("time", xf, {"long_name": "dense-front position on the bed (heavy "
                                  "fraction 0.5 of the particles below 2 dx)", "units": "m"})},
        coords={"time": _time_coord(ds["time"].values),
                # where the series is measured: on the bed (CF 9: a timeSeries is located)
                "y": ((), 0.0, {"standard_name": "projection_y_coordinate", "units": "m",
                                "axis": "Y", "long_name": "height of the bed, where the "
                                "front is measured"})},
        attrs=_attrs(ds, "Dense-front position of an mfisph run") | {
            "featureType": "timeSeries",
            "head_speed_m_s": head_speed(ds, heavy, xf=xf),
            "theory_head_speed_m_s": theory_head_speed(ds, heavy),
            "free_surface_drift_m_s": free_surface_drift(ds, heavy, xf=xf),
            "head_speed_window_s": f"{HEAD_WINDOW[0]:g} - {HEAD_WINDOW[1]:g} (least squares)",
            "fluid_x_end_m": fluid_extent(ds)[1]})
    return res


def _column_edges(lo, hi, dx):
    """Bin edges from ``lo`` to ``hi`` (m) that each hold a whole number of lattice columns:
    width 2 dx (dx where that gives fewer than 10 bins), the last bin the remainder, so a
    layer of uniform thickness reads the same in every bin."""
    w = 2 * dx if (hi - lo) / (2 * dx) >= 10 else dx
    n = int(np.floor((hi - lo) / w + 1e-6))
    edges = lo + w * np.arange(n + 1)
    return np.append(edges, hi) if hi - edges[-1] > 1e-6 * w else edges


def profiles_dataset(ds, times=None, heavy=0, bins=None) -> xr.Dataset:
    """Heavy-fluid thickness (interface height, m) and free-surface height (m) along x at
    ``times`` (s; default the scene's snapshots), in bins of whole lattice columns
    (:func:`_column_edges`) unless ``bins`` is given."""
    dx = float(ds.attrs["dx"])
    fluid_x = ds["x"].values[0][fluid_mask(ds)]
    lo, hi = float(fluid_x.min()) - 0.5 * dx, float(fluid_x.max()) + 0.5 * dx
    edges = _column_edges(lo, hi, dx) if bins is None else np.linspace(lo, hi, bins + 1)
    nb = len(edges) - 1
    xc = 0.5 * (edges[1:] + edges[:-1])
    ks = _frames(ds, times)
    fl = ds["fluid"].values
    kind = ds["kind"].values
    thick = np.empty((len(ks), nb))
    surf = np.empty((len(ks), nb))
    for i, k in enumerate(ks):
        x, y = ds["x"].values[k], ds["y"].values[k]
        thick[i] = heavy_thickness(x, y, fl, kind, heavy, edges, dx)
        surf[i] = column_profile(x, y, kind == Kind.FLUID, edges, dx)
    res = xr.Dataset(
        {"interface_height": (("time", "x"), thick,
                              {"long_name": "heavy-fluid thickness (area of heavy particles "
                               "per unit length): the interface height", "units": "m"}),
         "surface_height": (("time", "x"), surf,
                            {"long_name": "free-surface height (the column top: highest "
                             "particle centre + dx/2)", "units": "m"})},
        coords={"time": _time_coord(np.asarray(ds["time"].values)[ks]),
                "x": ("x", xc, {"standard_name": "projection_x_coordinate", "units": "m",
                                "axis": "X", "long_name": "x"})},
        attrs=_attrs(ds, "Interface and free-surface profiles of an mfisph run"))
    return res


def fields_dataset(ds, times=None, cell=None) -> xr.Dataset:
    """u, v, speed (m/s), p/(rho_w g) (m) and nu_T/nu on a regular grid of ``cell`` (m;
    default dx) by SPH interpolation with the solver's kernel, at ``times`` (s)."""
    dx = float(ds.attrs["dx"])
    h = float(ds.attrs["h"])
    cell = cell or dx
    m0 = fluid_mask(ds)
    fx = ds["x"].values[0][m0]
    fy = ds["y"].values[0][m0]
    xa, xb = float(fx.min()) - 0.5 * dx, float(fx.max()) + 0.5 * dx
    ya, yb = 0.0, float(fy.max()) + 0.1
    xe = np.arange(xa, xb + 1e-9, cell)
    ye = np.arange(ya, yb + 1e-9, cell)
    ks = _frames(ds, times)
    kernel = str(ds.attrs.get("numerics_kernel", "wendland_c2"))
    names = ["u", "v", "speed", "p_norm"] + (["nu_ratio"] if "nu_t" in ds else [])
    data = {n: [] for n in names}
    for k in ks:
        x, y = ds["x"].values[k][m0], ds["y"].values[k][m0]
        vals = {"u": ds["u"].values[k][m0].astype(float),
                "v": ds["v"].values[k][m0].astype(float),
                "p_norm": ds["p"].values[k][m0].astype(float) / (RHO_W * G)}
        if "nu_t" in ds:
            vals["nu_ratio"] = ds["nu_t"].values[k][m0].astype(float) / NU_WATER
        vol = np.full(x.shape, dx * dx)
        xc, yc, f = grid_fields(x, y, vals, vol, h, xe, ye, kernel=kernel)
        f["speed"] = np.hypot(f["u"], f["v"])
        for n in names:
            data[n].append(f[n])
    meta = {
        "u": ("sea_water_x_velocity", "velocity along x", "m s-1"),
        "v": ("upward_sea_water_velocity", "upward velocity", "m s-1"),
        "speed": ("sea_water_speed", "speed", "m s-1"),
        "p_norm": (None, "pressure normalised by rho_w g (rho_w = 1000 kg m-3)", "m"),
        "nu_ratio": (None, "eddy viscosity over the laminar viscosity of water "
                     "(1e-6 m2 s-1)", "1"),
    }
    vars_ = {}
    for n in names:
        std, long, units = meta[n]
        a = {"long_name": long, "units": units}
        if std:
            a["standard_name"] = std
        vars_[n] = (("time", "y", "x"), np.asarray(data[n], dtype=np.float32), a)
    res = xr.Dataset(
        vars_,
        coords={"time": _time_coord(np.asarray(ds["time"].values)[ks]),
                "x": ("x", xc, {"standard_name": "projection_x_coordinate", "units": "m",
                                "axis": "X", "long_name": "x"}),
                "y": ("y", yc, {"standard_name": "projection_y_coordinate", "units": "m",
                                "axis": "Y", "long_name": "y"})},
        attrs=_attrs(ds, "Particle fields of an mfisph run interpolated to a grid")
        | {"grid_cell_m": cell, "interpolation": "Shepard-normalised SPH sum with the "
           "solver's kernel; cells with kernel sum < 0.5 are outside the fluid (NaN)"})
    return res


def energy_dataset(ds) -> xr.Dataset:
    """Kinetic, potential (relative to t = 0) and dissipated energy per unit width."""
    ek, ep, lost = energy_budget(ds)
    res = xr.Dataset(
        {"kinetic_energy": ("time", ek, {"long_name": "kinetic energy of the fluid per unit "
                                         "width", "units": "J m-1"}),
         "potential_energy": ("time", ep, {"long_name": "potential energy relative to the "
                                           "initial state, per unit width", "units": "J m-1"}),
         "dissipated_energy": ("time", lost, {"long_name": "mechanical energy lost "
                                              "(-(E_k + E_p)), per unit width",
                                              "units": "J m-1"})},
        coords={"time": _time_coord(ds["time"].values)},
        attrs=_attrs(ds, "Energy budget of an mfisph run"))
    return res


PRODUCTS = {
    "front": lambda ds, times, cell, heavy: front_dataset(ds, heavy),
    "profiles": lambda ds, times, cell, heavy: profiles_dataset(ds, times, heavy),
    "fields": lambda ds, times, cell, heavy: fields_dataset(ds, times, cell),
    "energy": lambda ds, times, cell, heavy: energy_dataset(ds),
}
"""Product name -> its dataset from an open trajectory, snapshot ``times`` (s, None: the
scene's), grid ``cell`` (m, None: dx) and the ``heavy`` fluid index (each takes what it uses)."""

"""CF-1.11 trajectory NetCDF: the project's data contract.

One file per run, ``featureType = "trajectory"`` in the orthogonal multidimensional
representation: dimensions ``time`` (unlimited) and ``particle`` (the fluid particles), plus
``solid`` for the wall and dummy particles, which never move: their positions are written once
(``solid_x``, ``solid_y``) and only their pressure every frame. Frames are appended with
netCDF4 as the run goes and synced to disk after each, into ``<out>.partial``; the file is
renamed to ``<out>`` only when the run has finished, so a crashed or killed run never leaves a
truncated file where a good one was.
"""

from __future__ import annotations

import datetime as _dt
import os
from pathlib import Path

import netCDF4
import numpy as np

from mfisph._version import __version__
from mfisph.case.particles import Kind

TIME_ATTRS = {"units": "s", "long_name": "simulated time since release"}
"""Simulated time is a duration from the release, not a date: plain seconds with no epoch or
calendar, so ``xr.open_dataset(f).sel(time=1.08, method="nearest")`` works with xarray's
defaults (a ``seconds since <epoch>`` unit makes xarray decode datetimes, and the epoch would be
an invented date). CF section 4.4 is about time coordinates referenced to a date; the one
finding of the IOOS checker on these files is its section 5.1 rule that a coordinate *named*
``time`` carry ``standard_name = time`` (which in turn demands an epoch)."""

KIND_MEANINGS = " ".join(k.name.lower() for k in Kind)
FLAG_MEANINGS = "free_surface interface lost"

PAPER = ("Pu, J. H., Huang, Y., Shao, S. and Hussain, K. (2016): Three-Gorges Dam fine "
         "sediment pollutant transport: turbulence SPH model simulation of multi-fluid flows. "
         "J. Applied Fluid Mechanics 9(1), 1-10.")

_FIELDS = {
    # name: (standard_name or None, long_name, units)
    "x": ("projection_x_coordinate", "particle x position (along the tank)", "m"),
    "y": ("projection_y_coordinate", "particle height above the tank bottom", "m"),
    "u": ("sea_water_x_velocity", "particle velocity along x", "m s-1"),
    "v": ("upward_sea_water_velocity", "particle upward velocity", "m s-1"),
    "p": ("sea_water_pressure", "gauge pressure (0 at the free surface)", "Pa"),
    "rho": ("sea_water_density", "number-density estimate rho0 n / n0 used by the PPE",
            "kg m-3"),
    "nu_t": (None, "SPS eddy viscosity (Smagorinsky, paper eq 15)", "m2 s-1"),
}


def partial_path(path) -> Path:
    p = Path(path)
    return p.with_name(p.name + ".partial")


def open_run(path):
    """(dataset, finished?, failure message) for a run's output, or for its ``.partial`` where
    the run stopped (the sweeps record a diverged run as a result)."""
    p = Path(path)
    src = p if p.exists() else partial_path(p)
    ds = open_trajectory(src)
    return ds, p.exists(), str(ds.attrs.get("failure", ""))


def _clean_attr(v):
    if isinstance(v, bool):
        return int(v)
    if v is None:
        return ""
    if isinstance(v, (list, tuple)):
        return np.asarray(v, dtype=float) if all(
            isinstance(x, (int, float)) for x in v) else ", ".join(map(str, v))
    return v


COUNTERS = {
    "wall_corrections": "fluid particles the wall guard has put back so far (cumulative)",
    "deep_clamp_steps": "steps so far in which the pressure floor clamped a deep row "
                        "(cumulative; deep: not within one support of the free surface)",
    "deep_negative_steps": "steps so far in which a deep row's solved pressure was negative, "
                           "clamped or not (cumulative)",
}
"""The safety nets' running counts and the deep negative pressures', one value per frame
(their totals are also the file's ``n_wall_corrections``, ``n_deep_clamp_steps`` and
``n_deep_negative_steps`` attributes)."""


class TrajectoryWriter:
    """Append frames of a run to ``<path>.partial``; :meth:`finish` renames it to ``path``.

    Parameters
    ----------
    path : path-like
        The final file name.
    particles : Particles
        Static per-particle data (fluid index, kind) is written once.
    attrs : dict
        Global attributes (scene, numerics, run options).
    fluid_names : sequence of str
        Names for the ``fluid`` flag values.
    fields : sequence of str
        Per-frame variables to write (``nu_t`` only when turbulence is on).
    resume_frames : int or None
        Reopen an existing ``.partial`` and continue at this frame index.
    """

    def __init__(self, path, particles, attrs, fluid_names, fields, resume_frames=None):
        self.path = Path(path)
        self.tmp = partial_path(self.path)
        self.fields = tuple(fields)
        if resume_frames is not None and self.tmp.exists():
            self.ds = netCDF4.Dataset(self.tmp, "a")
            self.frame = int(resume_frames)
            self._define_counters()
            return
        self.tmp.parent.mkdir(parents=True, exist_ok=True)
        if self.tmp.exists():
            self.tmp.unlink()
        self.ds = netCDF4.Dataset(self.tmp, "w", format="NETCDF4")
        self.frame = 0
        self._define_static(particles, fluid_names)
        self._define_fields(particles.nfluid, particles.n - particles.nfluid)
        self._set_global_attrs(attrs)
        self.ds.sync()

    def _define_static(self, particles, fluid_names):
        """Dimensions, time, and what never changes: particle id, fluid and kind of the fluid
        particles; position and kind of the solid (wall and dummy) particles."""
        ds = self.ds
        nf = particles.nfluid
        ds.createDimension("time", None)
        ds.createDimension("particle", nf)
        ds.createDimension("solid", particles.n - nf)
        t = ds.createVariable("time", "f8", ("time",))
        for k, v in TIME_ATTRS.items():
            t.setncattr(k, v)
        pid = ds.createVariable("particle", "i4", ("particle",))
        pid.cf_role = "trajectory_id"
        pid.long_name = "fluid particle index"
        pid[:] = np.arange(nf, dtype=np.int32)
        fl = ds.createVariable("fluid", "i1", ("particle",))
        fl.long_name = "fluid of the particle"
        fl.flag_values = np.arange(len(fluid_names), dtype=np.int8)
        fl.flag_meanings = " ".join(s.replace(" ", "_") for s in fluid_names)
        fl[:] = particles.fluid[:nf].astype(np.int8)
        for name, dim, sl in (("kind", "particle", slice(0, nf)),
                              ("solid_kind", "solid", slice(nf, None))):
            kd = ds.createVariable(name, "i1", (dim,))
            kd.long_name = f"{dim} kind"
            kd.flag_values = np.array([0, 1, 2], dtype=np.int8)
            kd.flag_meanings = KIND_MEANINGS
            kd[:] = particles.kind[sl].astype(np.int8)
        for name in ("x", "y"):
            std, long, units = _FIELDS[name]
            var = ds.createVariable(f"solid_{name}", "f4", ("solid",))
            var.standard_name = std
            var.long_name = long.replace("particle", "wall or dummy particle")
            var.units = units
            var[:] = getattr(particles, name)[nf:].astype(np.float32)

    def _define_fields(self, n, n_solid):
        """The per-frame variables: x, y, u, v, p, rho[, nu_t] and the flags of the fluid
        particles, the pressure of the solid ones."""
        ds = self.ds
        for name in self.fields:
            std, long, units = _FIELDS[name]
            var = ds.createVariable(name, "f4", ("time", "particle"), zlib=True,
                                    complevel=1, shuffle=True, chunksizes=(1, n),
                                    fill_value=np.float32(np.nan))
            if std:
                var.standard_name = std
            var.long_name = long
            var.units = units
            # x and y are the positions of the other variables: auxiliary coordinates, so
            # xarray and cf_xarray attach them
            var.coordinates = "time particle" if name in ("x", "y") else "time particle x y"
        std, long, units = _FIELDS["p"]
        sp = ds.createVariable("solid_p", "f4", ("time", "solid"), zlib=True, complevel=1,
                               shuffle=True, chunksizes=(1, max(n_solid, 1)),
                               fill_value=np.float32(np.nan))
        sp.standard_name = std
        sp.long_name = "gauge pressure of the wall and dummy particles (paper 4.1)"
        sp.units = units
        sp.coordinates = "time solid_x solid_y"
        fg = ds.createVariable("flags", "i1", ("time", "particle"), zlib=True, complevel=1,
                               chunksizes=(1, n), fill_value=False)
        fg.long_name = ("free-surface (paper 4.2) and interface (paper 4.3) particles, and "
                        "fluid particles that left the domain (removed, frozen where they left)")
        fg.flag_masks = np.array([1, 2, 4], dtype=np.int8)
        fg.flag_meanings = FLAG_MEANINGS
        fg.coordinates = "time particle x y"
        self._define_counters()

    def _define_counters(self):
        """The safety nets' running counts on ``time`` (also on resuming a ``.partial`` written
        before they existed: its earlier frames then hold the fill value)."""
        for name, long in COUNTERS.items():
            if name not in self.ds.variables:
                var = self.ds.createVariable(name, "i4", ("time",))
                var.long_name = long
                var.units = "1"

    def _set_global_attrs(self, attrs):
        ds = self.ds
        now = _dt.datetime.now(_dt.timezone.utc).strftime("%Y-%m-%dT%H:%M:%SZ")
        base = {
            "Conventions": "CF-1.11",
            "featureType": "trajectory",
            "title": f"mfisph run of scene {attrs.get('scene', '')}",
            "institution": "mfisph",
            "source": f"mfisph {__version__} (multi-fluid ISPH with SPS turbulence)",
            "history": f"{now} created by mfisph {__version__}",
            "references": PAPER,
            "comment": "Orthogonal multidimensional trajectory representation of the fluid "
                       "particles; the wall and dummy particles, which never move, are on the "
                       "solid dimension (positions once, pressure per frame).",
        }
        base.update(attrs)
        for k, v in base.items():
            ds.setncattr(k, _clean_attr(v))

    def write(self, t, particles, diag):
        """Append one frame at simulated time ``t`` (s) and sync it to disk."""
        k = self.frame
        ds = self.ds
        ds["time"][k] = t
        ps = particles
        nf = ps.nfluid
        data = {"x": ps.x[:nf], "y": ps.y[:nf], "u": ps.u[:nf], "v": ps.v[:nf], "p": ps.p[:nf]}
        rho = ps.rho[:nf].copy()
        if diag is not None and diag.density is not None:
            rho[:] = diag.density
        data["rho"] = rho
        if "nu_t" in self.fields:
            nu = np.zeros(nf)
            if diag is not None and diag.nu_t is not None:
                nu[:] = diag.nu_t
            data["nu_t"] = nu
        for name in self.fields:
            ds[name][k, :] = data[name].astype(np.float32)
        ds["solid_p"][k, :] = ps.p[nf:].astype(np.float32)
        flags = np.zeros(nf, dtype=np.int8)
        if diag is not None:
            if diag.surface is not None:
                flags |= diag.surface.astype(np.int8)
            if diag.interface is not None:
                flags |= (diag.interface.astype(np.int8) << 1)
            if diag.lost is not None:
                flags |= (diag.lost.astype(np.int8) << 2)
        ds["flags"][k, :] = flags
        for name in COUNTERS:
            ds[name][k] = getattr(diag, name, 0) if diag is not None else 0
        self.frame += 1
        ds.sync()

    def set_attrs(self, **attrs):
        for k, v in attrs.items():
            self.ds.setncattr(k, _clean_attr(v))

    def close(self):
        if self.ds is not None and self.ds.isopen():
            self.ds.close()

    def finish(self, **attrs):
        """Write the run figures, close, and move the file into place atomically."""
        self.set_attrs(**attrs)
        self.close()
        os.replace(self.tmp, self.path)


def open_trajectory(path):
    """Open a run with xarray (time in float seconds, as stored).

    Raises ``ValueError`` with one line when the file is not an mfisph trajectory.
    """
    import xarray as xr

    p = Path(path)
    if not p.is_file():
        raise ValueError(f"no such file: {p}")
    try:
        ds = xr.open_dataset(p)
    except Exception as exc:  # netCDF4/h5 raise many types for corrupt files
        raise ValueError(f"{p}: not a readable NetCDF file ({type(exc).__name__})") from None
    missing = [v for v in ("x", "y", "u", "v", "p", "kind", "fluid", "solid_x", "solid_y")
               if v not in ds]
    if missing or ds.attrs.get("featureType") != "trajectory":
        ds.close()
        what = ", ".join(missing) or "featureType"
        raise ValueError(f"{p}: not an mfisph trajectory file (missing {what})")
    return ds

"""Derived quantities from a trajectory: front position, interface and free-surface profiles,
particle -> grid fields, the energy budget. Plain functions over NumPy arrays / xarray
datasets; the pipeline's analysis rules call them through ``mfisph analyse ...``.
"""

from __future__ import annotations

import numpy as np
from numba import njit, prange

from mfisph.case.particles import Kind
from mfisph.physics.kernels import KERNELS, kernel_w

HEAD_WINDOW = (0.3, 1.0)
"""Fit window of the dense front's head speed, s: after the release's acceleration (a few
sqrt(H/g') ~ 0.3 s) and before the front feels the far wall (docs/references.md section 2)."""


def fluid_mask(ds):
    """The fluid particles of a trajectory (``kind`` = :attr:`Kind.FLUID`)."""
    return ds["kind"].values == Kind.FLUID


def bottom_front(x, y, fluid_mask, heavy_mask, dx):
    """Dense-front position on the bed, m (docs/references.md section 2; ``mfisph health``):
    the largest x where the heavy fraction of the fluid particles with y < 2 dx, binned by
    dx, is still >= 0.5, interpolated to the 0.5 crossing between bin centres."""
    near = fluid_mask & (y < 2 * dx)
    if not near.any():
        return np.nan
    edges = np.arange(0.0, x[fluid_mask].max() + dx, dx)
    nall, _ = np.histogram(x[near], edges)
    nh, _ = np.histogram(x[near & heavy_mask], edges)
    frac = np.where(nall > 0, nh / np.maximum(nall, 1), 0.0)
    good = np.nonzero(frac >= 0.5)[0]
    if not len(good):
        return np.nan
    j = good[-1]
    if j + 1 < len(frac) and nall[j + 1] > 0:
        return float(0.5 * (edges[j] + edges[j + 1])
                     + (frac[j] - 0.5) / max(frac[j] - frac[j + 1], 1e-12) * dx)
    return float(edges[j + 1])


def front_series(ds, heavy=0):
    """:func:`bottom_front` at every output time, m (``heavy``: the dense fluid's index)."""
    kind = ds["kind"].values
    fluid = ds["fluid"].values
    isf = kind == Kind.FLUID
    dx = float(ds.attrs["dx"])
    xs, ys = ds["x"].values, ds["y"].values
    return np.array([bottom_front(xs[k], ys[k], isf, isf & (fluid == heavy), dx)
                     for k in range(xs.shape[0])])


FAR_WALL_FRACTION = 0.85
"""The head-speed fit stops where the front has covered this fraction of the fluid's starting
length: closer, it feels the far wall (fast currents of the density sweep get there before
1 s)."""


def fluid_extent(ds) -> tuple:
    """(x_start, x_end) of the fluid at t = 0, m: its particles' outer faces (the end walls'
    inner faces where the fluid fills the tank)."""
    isf = fluid_mask(ds)
    half = 0.5 * float(ds.attrs["dx"])
    x = ds["x"].values[0][isf]
    return float(x.min()) - half, float(x.max()) + half


def _fit_frames(ds, xf, window):
    """The frames the head-speed fit uses: inside ``window``, before the front passes
    :data:`FAR_WALL_FRACTION` of the fluid's length, with a front."""
    t = ds["time"].values
    x0, x1 = fluid_extent(ds)
    near_wall = xf > x0 + FAR_WALL_FRACTION * (x1 - x0)
    t_stop = t[np.argmax(near_wall)] if near_wall.any() else np.inf
    return ((t >= window[0] - 1e-9) & (t <= window[1] + 1e-9) & (t < t_stop)
            & np.isfinite(xf))


def head_speed(ds, heavy=0, window=HEAD_WINDOW, xf=None):
    """Least-squares slope of :func:`front_series` over ``window`` (cut where the front passes
    :data:`FAR_WALL_FRACTION` of the tank length), m/s; NaN with fewer than 3 frames.
    ``xf``: the run's front series when the caller has it already."""
    t = ds["time"].values
    xf = front_series(ds, heavy) if xf is None else xf
    sel = _fit_frames(ds, xf, window)
    return float(np.polyfit(t[sel], xf[sel], 1)[0]) if sel.sum() >= 3 else np.nan


DRIFT_BIN = 0.02
"""Width (m, at least 2 dx) of the columns over which :func:`free_surface_drift` measures the
heavy layer: wide enough that a column's particle count is a smooth thickness, narrow against
the tank's first seiche modes."""


def free_surface_drift(ds, heavy=0, window=HEAD_WINDOW, xf=None):
    """What the free surface's seiche adds to the head speed of :func:`head_speed`, m/s
    (0 under a lid): the rigid-lid theory of :func:`theory_head_speed` plus this is the
    reference of a release under a free surface.

    The run's own heavy-layer thickness drives the linear surface response of
    :func:`mfisph.theory.free_surface_bed_velocity`; the bed velocity it gives along the
    run's front path, integrated in time, is the displacement the seiche adds to the front,
    and the drift is the change that displacement makes to the fitted slope (same frames,
    same least squares). The seiche is a tank-scale wave, so the heavy layer's smaller-scale
    errors hardly enter; how the front reacts to the flow at the bed is taken as one to one.
    ``xf``: the run's front series when the caller has it already.
    """
    from mfisph.theory import baroclinic_pressure, free_surface_bed_velocity

    if not int(ds.attrs.get("free_surface", 1)):
        return 0.0
    t = ds["time"].values
    xf = front_series(ds, heavy) if xf is None else xf
    sel = _fit_frames(ds, xf, window)
    if sel.sum() < 3:
        return np.nan
    dx = float(ds.attrs["dx"])
    x0, x1 = fluid_extent(ds)
    nbin = max(int(round((x1 - x0) / max(DRIFT_BIN, 2 * dx))), 1)
    edges = np.linspace(x0, x1, nbin + 1)
    dens = np.atleast_1d(ds.attrs["fluid_densities"]).astype(float)
    isf = fluid_mask(ds)
    depth = float(ds["y"].values[0][isf].max()) + 0.5 * dx
    g = float(np.hypot(*np.atleast_1d(ds.attrs["gravity"]).astype(float)))
    fluid = ds["fluid"].values
    kind = ds["kind"].values
    xs, ys = ds["x"].values, ds["y"].values
    h = np.array([heavy_thickness(xs[k], ys[k], fluid, kind, heavy, edges, dx)
                  for k in range(len(t))])
    phi = baroclinic_pressure(h, float(dens[heavy]), float(dens.min()), depth, g)
    track = np.isfinite(xf) & (t <= t[sel][-1] + 1e-9)
    u_bed = free_surface_bed_velocity(t, edges, phi, depth, zip(t[track], xf[track]), g=g)
    shift = np.concatenate([[0.0], np.cumsum(0.5 * (u_bed[1:] + u_bed[:-1])
                                             * np.diff(t[track]))])
    moved = np.full_like(xf, np.nan)
    moved[track] = xf[track] + shift
    ts = t[sel]
    return float(np.polyfit(ts, moved[sel], 1)[0] - np.polyfit(ts, xf[sel], 1)[0])


def theory_head_speed(ds, heavy=0):
    """Two-layer dense-front speed (:mod:`mfisph.theory`) for the run's fluids and depth, m/s:
    the heavy fluid ``heavy`` against the lightest, depth = the starting fluid's top face."""
    from mfisph.theory import dense_front_speed

    dens = np.atleast_1d(ds.attrs["fluid_densities"]).astype(float)
    isf = fluid_mask(ds)
    depth = float(ds["y"].values[0][isf].max()) + 0.5 * float(ds.attrs["dx"])
    g = float(np.hypot(*np.atleast_1d(ds.attrs["gravity"]).astype(float)))
    return dense_front_speed(float(dens[heavy]), float(dens.min()), depth, g)


def frame_index(ds, t: float) -> int:
    """Index of the output frame at simulated time ``t`` (s): the nearest one, which must lie
    within half an output interval of ``t``; otherwise ``ValueError`` naming the times held."""
    times = np.asarray(ds["time"].values, dtype=float)
    k = int(np.argmin(np.abs(times - t)))
    interval = float(ds.attrs.get("output_interval", np.inf))
    if abs(times[k] - t) > 0.5 * interval + 1e-9:
        raise ValueError(f"no output frame at t = {t:g} s (the run holds {len(times)} frames "
                         f"from {times[0]:g} to {times[-1]:g} s every {interval:g} s)")
    return k


def snapshot_times(ds) -> tuple:
    """The run's scene snapshot times, s (the ``snapshots`` attribute of a trajectory and of
    every product); ``ValueError`` when the scene names none."""
    raw = ds.attrs.get("snapshots", "")
    times = () if isinstance(raw, str) else tuple(float(t) for t in np.atleast_1d(raw))
    if not times:
        raise ValueError("the run's scene names no snapshot times; pass them explicitly "
                         "(--times)")
    return times


def column_profile(x, y, select, edges, dx):
    """Height of the top of the selected particles in each x bin, m (NaN where empty): the
    highest particle centre plus dx/2, the face of its lattice cell (for the free surface:
    the column top; on the starting lattice of a still tank, exactly its depth)."""
    idx = np.digitize(x[select], edges) - 1
    out = np.full(len(edges) - 1, np.nan)
    ys = y[select]
    ok = (idx >= 0) & (idx < len(out))
    np.fmax.at(out, idx[ok], ys[ok] + 0.5 * dx)
    return out


def heavy_thickness(x, y, fluid, kind, heavy, edges, dx):
    """Heavy-fluid thickness along x: area of heavy particles in the bin / bin width, m."""
    m = (kind == Kind.FLUID) & (fluid == heavy)
    counts, _ = np.histogram(x[m], bins=edges)
    return counts * dx * dx / np.diff(edges)


def fluid_volumes(ds):
    """Volume per fluid (m^2 per unit width) at each frame, from n_f dx^2.

    Particles carry a constant volume, so this is exact bookkeeping of what is in the tank:
    a particle that left the tank is not counted.
    """
    dx = float(ds.attrs["dx"])
    fluid = ds["fluid"].values
    kind = ds["kind"].values
    walls = ds.attrs
    xs, ys = ds["x"].values, ds["y"].values
    x0, y0, x1, y1 = (walls.get("tank_xmin", -np.inf), walls.get("tank_ymin", -np.inf),
                      walls.get("tank_xmax", np.inf), walls.get("tank_ymax", np.inf))
    nfl = int(fluid.max()) + 1
    out = np.zeros((xs.shape[0], nfl))
    for k in range(xs.shape[0]):
        inside = (xs[k] >= x0) & (xs[k] <= x1) & (ys[k] >= y0) & (ys[k] <= y1)
        for f in range(nfl):
            out[k, f] = np.count_nonzero((kind == Kind.FLUID) & (fluid == f) & inside) * dx * dx
    return out


@njit(cache=True, parallel=True)
def _kernel_values(r, h, code):
    out = np.empty(r.shape[0])
    for i in prange(r.shape[0]):
        out[i] = kernel_w(r[i], h, code)
    return out


def grid_fields(x, y, values: dict, vol, h, xe, ye, kernel="wendland_c2", min_shepard=0.5):
    """SPH interpolation of particle fields onto cell centres of the grid ``xe`` x ``ye``.

    f(x_g) = sum_b V_b f_b W(x_g - x_b) / sum_b V_b W(x_g - x_b) (Shepard-normalised, same
    kernel as the solver); cells whose kernel sum sum_b V_b W < ``min_shepard`` are outside
    the fluid and masked (NaN). The weights form one sparse matrix (grid cells x particles,
    from a k-d tree's pairs within 2h), so every field is one sparse product. Returns
    (xc, yc, {name: 2-D array [y, x]}).
    """
    import scipy.sparse as sp
    from scipy.spatial import cKDTree

    code = KERNELS[kernel]
    xc = 0.5 * (xe[1:] + xe[:-1])
    yc = 0.5 * (ye[1:] + ye[:-1])
    X, Y = np.meshgrid(xc, yc)
    pts = np.column_stack([X.ravel(), Y.ravel()])
    pairs = cKDTree(pts).sparse_distance_matrix(cKDTree(np.column_stack([x, y])), 2.0 * h,
                                                output_type="coo_matrix")
    w = _kernel_values(np.ascontiguousarray(pairs.data), h, code) * vol[pairs.col]
    W = sp.csr_matrix((w, (pairs.row, pairs.col)), shape=(len(pts), len(x)))
    shep = np.asarray(W.sum(axis=1)).ravel()
    mask = shep < min_shepard
    out = {}
    for k, v in values.items():
        f = W @ np.asarray(v, dtype=float)
        f = np.where(mask, np.nan, f / np.where(shep > 0, shep, 1.0))
        out[k] = f.reshape(X.shape)
    return xc, yc, out


def energy_budget(ds, g=9.81):
    """Kinetic and potential energy of the fluid per unit width (J/m) at each frame.

    Potential energy is measured from the initial state: E_p(t) - E_p(0). The work done by
    viscosity and the SPS stress is the loss -d(E_k + E_p), reported as ``dissipated``.
    """
    dx = float(ds.attrs["dx"])
    fl = ds["fluid"].values
    kind = ds["kind"].values
    dens = np.asarray(ds.attrs["fluid_densities"], dtype=float).ravel()
    m = kind == Kind.FLUID
    mass = dens[fl[m]] * dx * dx
    u, v, y = ds["u"].values[:, m], ds["v"].values[:, m], ds["y"].values[:, m]
    ek = 0.5 * (mass * (u * u + v * v)).sum(axis=1)
    ep = (mass * g * y).sum(axis=1)
    ep = ep - ep[0]
    return ek, ep, -(ek + ep)


def energy_gain(ds):
    """Largest rise of the fluid's mechanical energy above its start, max_t (E_k + E_p)(t) -
    (E_k + E_p)(0), as a fraction of the potential energy released, -min_t E_p(t) (of
    :func:`energy_budget`); NaN where no potential energy is released. A closed tank's
    energy can only fall (viscosity, the SPS stress), so any gain is made by the scheme."""
    ek, ep, _ = energy_budget(ds)
    released = -float(ep.min())
    return float((ek + ep).max()) / released if released > 0 else np.nan


__all__ = [
    "bottom_front", "front_series", "head_speed", "frame_index", "front", "interface", "grid",
    "theory_head_speed", "free_surface_drift", "column_profile", "heavy_thickness",
    "fluid_volumes", "grid_fields",
    "energy_budget", "energy_gain", "fluid_mask", "HEAD_WINDOW",
]


# -- the public analysis API: xarray in, xarray out


def front(ds, heavy=0):
    """Dense-front position on the bed against time, m (:func:`front_series`), as an
    ``xarray.DataArray``; ``attrs`` hold the head speed and the theory's (m/s)."""
    from mfisph.analysis.products import front_dataset

    res = front_dataset(ds, heavy)
    return res["front_x"].assign_attrs(
        {k: res.attrs[k] for k in ("head_speed_m_s", "theory_head_speed_m_s",
                                   "free_surface_drift_m_s", "head_speed_window_s")})


def interface(ds, time, heavy=0):
    """Interface height (heavy-fluid thickness) and free-surface height along x at
    ``time`` (s), m, as an ``xarray.Dataset``."""
    from mfisph.analysis.products import profiles_dataset

    return profiles_dataset(ds, [time], heavy).isel(time=0)


def grid(ds, time, cell=None):
    """u, v, speed (m/s), p/(rho_w g) (m) and nu_T/nu (with turbulence) on a grid of
    ``cell`` (m, default dx) at ``time`` (s), as an ``xarray.Dataset`` over (y, x)."""
    from mfisph.analysis.products import fields_dataset

    return fields_dataset(ds, [time], cell).isel(time=0)

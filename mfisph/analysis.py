"""Derived quantities from a trajectory: front position, interface and free-surface profiles,
particle -> grid fields, the energy budget. Plain functions over NumPy arrays / xarray
datasets; the pipeline's analysis rules call them through ``mfisph analyse ...``.
"""

from __future__ import annotations

import numpy as np

from .defaults import NU_WATER
from .kernels import KERNELS


def _frame(ds, k):
    return {v: ds[v].values[k] for v in ("x", "y", "u", "v", "p") if v in ds}


def front_position(x, y, fluid, kind, heavy, y_max=None, quantile=0.995):
    """Dense-front position, m: the ``quantile`` of the x of heavy-fluid particles near the bed.

    A high quantile rather than the maximum, so one stray particle does not set the front;
    ``y_max`` (default: all heights) limits it to particles within that height of the bed.
    """
    m = (kind == 0) & (fluid == heavy)
    if y_max is not None:
        m &= y < y_max
    if not m.any():
        return np.nan
    return float(np.quantile(x[m], quantile))


def front_series(ds, heavy=0, quantile=0.995):
    """Front position (m) at every output time of a trajectory dataset."""
    fluid = ds["fluid"].values
    kind = ds["kind"].values
    xs = ds["x"].values
    ys = ds["y"].values
    return np.array([front_position(xs[k], ys[k], fluid, kind, heavy, quantile=quantile)
                     for k in range(xs.shape[0])])


def column_profile(x, y, select, edges, dx):
    """Height of the top of the selected particles in each x bin, m (NaN where empty).

    The top is the highest particle centre plus dx/2, the face of its lattice cell.
    """
    idx = np.digitize(x[select], edges) - 1
    out = np.full(len(edges) - 1, np.nan)
    ys = y[select]
    for b in range(len(edges) - 1):
        sel = ys[idx == b]
        if sel.size:
            out[b] = np.quantile(sel, 0.95) + 0.5 * dx
    return out


def heavy_thickness(x, y, fluid, kind, heavy, edges, dx):
    """Heavy-fluid thickness along x: area of heavy particles in the bin / bin width, m."""
    m = (kind == 0) & (fluid == heavy)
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
            out[k, f] = np.count_nonzero((kind == 0) & (fluid == f) & inside) * dx * dx
    return out


def grid_fields(x, y, values: dict, vol, h, xe, ye, kernel="wendland_c2", min_shepard=0.5):
    """SPH interpolation of particle fields onto cell centres of the grid ``xe`` x ``ye``.

    f(x_g) = sum_b V_b f_b W(x_g - x_b) / sum_b V_b W(x_g - x_b) (Shepard-normalised, same
    kernel as the solver); cells whose kernel sum sum_b V_b W < ``min_shepard`` are outside
    the fluid and masked (NaN). Returns (xc, yc, {name: 2-D array [y, x]}).
    """
    from scipy.spatial import cKDTree

    from .kernels import kernel_w

    code = KERNELS[kernel]
    xc = 0.5 * (xe[1:] + xe[:-1])
    yc = 0.5 * (ye[1:] + ye[:-1])
    X, Y = np.meshgrid(xc, yc)
    pts = np.column_stack([X.ravel(), Y.ravel()])
    tree = cKDTree(np.column_stack([x, y]))
    lists = tree.query_ball_point(pts, 2.0 * h)
    shep = np.zeros(len(pts))
    acc = {k: np.zeros(len(pts)) for k in values}
    wfun = np.vectorize(lambda r: kernel_w(r, h, code))
    for g, nb in enumerate(lists):
        if not nb:
            continue
        nb = np.asarray(nb)
        r = np.hypot(x[nb] - pts[g, 0], y[nb] - pts[g, 1])
        w = wfun(r) * vol[nb]
        shep[g] = w.sum()
        for k, v in values.items():
            acc[k][g] = np.dot(w, v[nb])
    out = {}
    mask = shep < min_shepard
    for k in values:
        f = np.where(mask, np.nan, acc[k] / np.where(shep > 0, shep, 1.0))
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
    m = kind == 0
    mass = dens[fl[m]] * dx * dx
    u, v, y = ds["u"].values[:, m], ds["v"].values[:, m], ds["y"].values[:, m]
    ek = 0.5 * (mass * (u * u + v * v)).sum(axis=1)
    ep = (mass * g * y).sum(axis=1)
    ep = ep - ep[0]
    return ek, ep, -(ek + ep)


def nu_ratio(nu_t):
    """Eddy viscosity normalised by the laminar viscosity of water (paper Fig 4)."""
    return nu_t / NU_WATER


def hydrostatic_error(ds, k, depth, rho=1000.0, g=9.81, below=0.75):
    """Relative max and mean error of p against rho g (H - y) over the lower part of a still
    single-fluid tank (``below`` of the depth), at frame k."""
    m = ds["kind"].values == 0
    y = ds["y"].values[k][m]
    p = ds["p"].values[k][m]
    sel = y < below * depth
    ex = rho * g * (depth - y[sel])
    err = np.abs(p[sel] - ex) / (rho * g * depth)
    return float(err.max()), float(err.mean())


__all__ = [
    "front_position", "front_series", "column_profile", "heavy_thickness", "fluid_volumes",
    "grid_fields", "energy_budget", "nu_ratio", "hydrostatic_error", "_frame",
]

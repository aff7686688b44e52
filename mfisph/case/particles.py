"""Fill a scene with particles: fluid lattices in the blocks, wall + dummy layers in the walls.

Everything sits on one square lattice of spacing dx with nodes at ((i + 1/2) dx, (j + 1/2) dx),
so a wall face on a multiple of dx lies exactly dx/2 from the first fluid row and dx/2 from the
first wall row, and every particle starts a lattice distance from its neighbours. Sloped walls
become lattice staircases (roughness dx); this is a documented choice, not an accident.

Solid particles are the lattice nodes inside the walls within ``layers * dx`` of a fluid-side
node; those within 1.5 dx are *wall* particles (they carry pressure, paper 4.1), the rest are
*dummy* particles that complete the kernel support and take their pressure from their nearest
wall particle (their ``parent``).
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field
from enum import IntEnum

import numpy as np

_EPS = 1e-9


def _tree(points):
    """A k-d tree of ``points`` (SciPy's, imported here: the analysis commands read
    :class:`Kind` from this module and need no tree)."""
    from scipy.spatial import cKDTree

    return cKDTree(points)


def _segments(shape):
    v = shape.array()
    return v[:-1], v[1:]


def points_in_shape(points: np.ndarray, shape, strict: bool = False) -> np.ndarray:
    """Which points lie inside the closed polygon ``shape``.

    strict=False counts points on the boundary (within 1e-9 of the scale) as inside; this is
    how a block [0, 0.25] filled at dx = 0.02 gets its centre at 0.25, as the paper's counts
    imply (650 fluid particles at dx = 0.02). strict=True counts them as outside.
    """
    pts = np.asarray(points, dtype=float).reshape(-1, 2)
    verts = shape.array()
    scale = max(1.0, float(np.abs(verts).max()))
    lo = verts.min(axis=0) - 2 * _EPS * scale
    hi = verts.max(axis=0) + 2 * _EPS * scale
    near = np.all((pts >= lo) & (pts <= hi), axis=1)  # outside the bounding box: outside
    result = np.zeros(pts.shape[0], dtype=bool)
    if near.any():
        result[near] = _in_polygon(pts[near], shape, scale, strict)
    return result


def _in_polygon(pts, shape, scale, strict):
    """:func:`points_in_shape` for points inside the polygon's bounding box."""
    a, b = _segments(shape)
    px, py = pts[:, 0:1], pts[:, 1:2]
    ax, ay, bx, by = a[:, 0], a[:, 1], b[:, 0], b[:, 1]
    crosses = ((ay > py) != (by > py)) & (
        px < (bx - ax) * (py - ay) / np.where(by != ay, by - ay, 1.0) + ax)
    inside = (np.count_nonzero(crosses, axis=1) % 2) == 1
    ex, ey = bx - ax, by - ay
    L2 = ex * ex + ey * ey
    t = np.clip(((px - ax) * ex + (py - ay) * ey) / np.where(L2 > 0, L2, 1.0), 0.0, 1.0)
    d2 = (px - ax - t * ex) ** 2 + (py - ay - t * ey) ** 2
    on_edge = d2.min(axis=1) <= (_EPS * scale) ** 2
    return (inside & ~on_edge) if strict else (inside | on_edge)


def lattice(xmin, ymin, xmax, ymax, dx):
    """Lattice nodes ((i + 1/2) dx, (j + 1/2) dx) covering the box, as an (n, 2) array."""
    i0 = math.floor(xmin / dx - 0.5) - 1
    i1 = math.ceil(xmax / dx - 0.5) + 1
    j0 = math.floor(ymin / dx - 0.5) - 1
    j1 = math.ceil(ymax / dx - 0.5) + 1
    xs = (np.arange(i0, i1 + 1) + 0.5) * dx
    ys = (np.arange(j0, j1 + 1) + 0.5) * dx
    X, Y = np.meshgrid(xs, ys)
    return np.column_stack([X.ravel(), Y.ravel()])


def lattice_in_shape(shape, dx, strict=False):
    x0, y0, x1, y1 = shape.bounds()
    pts = lattice(x0, y0, x1, y1, dx)
    return pts[points_in_shape(pts, shape, strict=strict)]


class Kind(IntEnum):
    """What a particle is (the ``kind`` array; ``flag_values`` of the output's kind)."""

    FLUID = 0
    WALL = 1  # the solid row next to the fluid: a PPE unknown (paper 4.1)
    DUMMY = 2  # the rows behind it: copy the pressure of their wall particle


KIND_FLUID, KIND_WALL, KIND_DUMMY = int(Kind.FLUID), int(Kind.WALL), int(Kind.DUMMY)
"""Plain-int copies of :class:`Kind` for the Numba kernels."""


@dataclass
class Particles:
    """Struct of arrays for all particles, fluid first, then wall, then dummy.

    Units: m, m/s, Pa, kg/m^3, m^2/s. ``fluid`` is -1 for solid particles; ``parent`` is the
    wall particle a dummy copies its pressure from (-1 otherwise).
    """

    x: np.ndarray
    y: np.ndarray
    u: np.ndarray
    v: np.ndarray
    p: np.ndarray
    rho: np.ndarray
    rho0: np.ndarray
    nu: np.ndarray
    vol: np.ndarray
    kind: np.ndarray
    fluid: np.ndarray
    parent: np.ndarray
    nfluid: int
    nwall: int
    ndummy: int

    @property
    def n(self) -> int:
        return self.x.shape[0]


def build_particles(scene, dx: float, layers: int) -> Particles:
    """Particles for ``scene`` at spacing ``dx`` (m) with ``layers`` rows of solid particles."""
    fluid_pts, fluid_id = [], []
    taken = np.zeros((0, 2))
    for blk in scene.blocks:
        pts = lattice_in_shape(blk.shape, dx)
        if len(taken):
            # a node on the edge shared by two blocks goes to the first block
            d, _ = _tree(taken).query(pts, distance_upper_bound=0.25 * dx)
            pts = pts[~np.isfinite(d)]
        fluid_pts.append(pts)
        fluid_id.append(np.full(len(pts), blk.fluid, dtype=np.int32))
        taken = np.vstack([taken, pts])
    fpts = np.vstack(fluid_pts) if fluid_pts else np.zeros((0, 2))
    fid = np.concatenate(fluid_id)

    nodes, solid = _tank_nodes(scene, dx)
    open_nodes = nodes[~solid]
    snodes = nodes[solid]
    if len(open_nodes) == 0:
        raise ValueError("the walls fill the whole tank")
    dist, _ = _tree(open_nodes).query(snodes)
    keep = dist <= layers * dx + 1e-6 * dx
    snodes, dist = snodes[keep], dist[keep]
    is_wall = dist <= 1.5 * dx + 1e-6 * dx
    wpts, dpts = snodes[is_wall], snodes[~is_wall]
    parent = np.full(len(fpts) + len(wpts) + len(dpts), -1, dtype=np.int64)
    if len(dpts):
        _, near = _tree(wpts).query(dpts)
        parent[len(fpts) + len(wpts):] = len(fpts) + near

    allp = np.vstack([fpts, wpts, dpts])
    n = len(allp)
    nf, nw, nd = len(fpts), len(wpts), len(dpts)
    kind = np.concatenate([np.full(nf, KIND_FLUID), np.full(nw, KIND_WALL),
                           np.full(nd, KIND_DUMMY)]).astype(np.int8)
    fluid = np.concatenate([fid, np.full(nw + nd, -1, dtype=np.int32)])
    dens = np.array([f.density for f in scene.fluids])
    visc = np.array([f.viscosity for f in scene.fluids])
    rho0 = np.where(fluid >= 0, dens[np.maximum(fluid, 0)], dens.min())
    nu = np.where(fluid >= 0, visc[np.maximum(fluid, 0)], 0.0)
    return Particles(
        x=allp[:, 0].copy(), y=allp[:, 1].copy(), u=np.zeros(n), v=np.zeros(n), p=np.zeros(n),
        rho=rho0.copy(), rho0=rho0.astype(float), nu=nu.astype(float),
        vol=np.full(n, dx * dx), kind=kind, fluid=fluid, parent=parent,
        nfluid=nf, nwall=nw, ndummy=nd)


def solid_normals(scene, dx: float, ps: Particles):
    """Unit normals of the solid particles, pointing out of the wall (into the tank): from
    each solid particle towards the nearest lattice node that is not solid (the mean
    direction where several are equally near: a staircase step, a corner). Returns (nx, ny)
    over the solid particles (index i is particle nfluid + i)."""
    nodes, solid = _tank_nodes(scene, dx)
    open_nodes = nodes[~solid]
    pts = np.c_[ps.x[ps.nfluid:], ps.y[ps.nfluid:]]
    d, idx = _tree(open_nodes).query(pts, k=8)
    tie = d <= d[:, :1] + 1e-6 * dx
    vec = (open_nodes[idx] - pts[:, None, :]) / d[..., None] * tie[..., None]
    s = vec.sum(axis=1)
    norm = np.hypot(s[:, 0], s[:, 1])
    norm[norm == 0.0] = np.inf
    return s[:, 0] / norm, s[:, 1] / norm


def solid_layers(numerics, dx) -> int:
    """Rows of solid particles: the scene's choice, or enough to cover the support 2h."""
    if numerics.wall_layers > 0:
        return int(numerics.wall_layers)
    return int(math.ceil(2.0 * numerics.h_over_dx - 1e-9))


@dataclass
class SolidCells:
    """Which dx x dx lattice cells are solid: cell (i, j) spans [x0 + i dx, x0 + (i+1) dx) x
    [y0 + j dx, ...) around lattice node ((i + 1/2) dx, (j + 1/2) dx), solid when that node
    lies strictly inside a wall. The union of solid cells, with the staircase's convex tips
    cut off, is the wall as the particles see it: flat walls exactly, with every face dx/2
    from the nearest fluid and wall rows; a 45 degree slope between its wall row and the
    line halfway to its first fluid row.

    A tip is the outer corner of a solid cell whose two neighbours on that side (in x and in
    y) are not solid. Every cell of a 45 degree staircase has one, and the tips lie on the
    line of the first fluid row (on the ramp at dx = 0.01, x + y = 0.75 m; the wall row is
    x + y = 0.74 m, dx/sqrt 2 away), so the plain staircase reached into that row, between
    its nodes, and a particle there that moved a hair towards the slope was inside the wall.
    The tip's quadrant keeps only |x'| + |y'| <= dx/2 (x', y' from the node, the halfway
    line); between two wall cells, where they meet at a corner on the wall row, the face
    stays the staircase's. Flat walls and the tank's inner corners have no tips.
    """

    x0: float
    y0: float
    dx: float
    solid: np.ndarray  # (nx, ny) bool
    tips: np.ndarray = field(init=False, repr=False)  # (nx, ny, 4) bool, see _TIP_QUADRANTS

    def __post_init__(self):
        self.tips = _convex_tips(self.solid)

    def _locate(self, x, y):
        """(on the grid, i, j, x', y', quadrant) of each point: its cell and its offset
        from the cell's node in units of dx, for the points on the grid."""
        fx = (np.asarray(x, dtype=float) - self.x0) / self.dx
        fy = (np.asarray(y, dtype=float) - self.y0) / self.dx
        i = np.floor(fx).astype(np.int64)
        j = np.floor(fy).astype(np.int64)
        nx, ny = self.solid.shape
        on = (i >= 0) & (i < nx) & (j >= 0) & (j < ny)
        i, j = i[on], j[on]
        lx = fx[on] - i - 0.5
        ly = fy[on] - j - 0.5
        return on, i, j, lx, ly, 2 * (ly >= 0.0) + (lx >= 0.0)

    def contains(self, x, y):
        on, i, j, lx, ly, quadrant = self._locate(x, y)
        out = np.zeros(on.shape, dtype=bool)
        cut = self.tips[i, j, quadrant] & (np.abs(lx) + np.abs(ly) > 0.5)
        out[on] = self.solid[i, j] & ~cut
        return out

    def tip_normal(self, x, y):
        """The outward unit normal (nx, ny) of the cut face of the tip quadrant each point
        lies in (0, 0 for a point in no tip quadrant of a solid cell)."""
        on, i, j, lx, ly, quadrant = self._locate(x, y)
        nx = np.zeros(on.shape)
        ny = np.zeros(on.shape)
        tip = self.solid[i, j] & self.tips[i, j, quadrant]
        side = np.array(_TIP_QUADRANTS, dtype=float) / math.sqrt(2.0)
        nx[on] = np.where(tip, side[quadrant, 0], 0.0)
        ny[on] = np.where(tip, side[quadrant, 1], 0.0)
        return nx, ny


_TIP_QUADRANTS = ((-1, -1), (1, -1), (-1, 1), (1, 1))
"""The (x, y) side of each quadrant index 2 (y' >= 0) + (x' >= 0) of :attr:`SolidCells.tips`."""


def _convex_tips(solid):
    """(nx, ny, 4) bool: quadrant q of solid cell (i, j) is a convex tip when its neighbours
    on that side in x and in y are both not solid (off the grid counts as not solid)."""
    s = np.pad(solid, 1, constant_values=False)
    open_x = {-1: ~s[:-2, 1:-1], 1: ~s[2:, 1:-1]}
    open_y = {-1: ~s[1:-1, :-2], 1: ~s[1:-1, 2:]}
    tips = np.zeros(solid.shape + (4,), dtype=bool)
    for q, (sx, sy) in enumerate(_TIP_QUADRANTS):
        tips[..., q] = solid & open_x[sx] & open_y[sy]
    return tips


def _tank_nodes(scene, dx: float):
    """Lattice nodes strictly inside the walls' bounding box, and which lie in a wall."""
    box = scene.tank_bounds()
    nodes = lattice(*box, dx)
    inbox = ((nodes[:, 0] > box[0]) & (nodes[:, 0] < box[2])
             & (nodes[:, 1] > box[1]) & (nodes[:, 1] < box[3]))
    nodes = nodes[inbox]
    solid = np.zeros(len(nodes), dtype=bool)
    for w in scene.walls:
        solid |= points_in_shape(nodes, w, strict=True)
    return nodes, solid


def solid_cells(scene, dx: float) -> SolidCells:
    nodes, solid = _tank_nodes(scene, dx)
    i = np.rint(nodes[:, 0] / dx - 0.5).astype(np.int64)
    j = np.rint(nodes[:, 1] / dx - 0.5).astype(np.int64)
    i0, j0 = int(i.min()), int(j.min())
    grid = np.zeros((int(i.max()) - i0 + 1, int(j.max()) - j0 + 1), dtype=bool)
    grid[i[solid] - i0, j[solid] - j0] = True
    return SolidCells(x0=i0 * dx, y0=j0 * dx, dx=dx, solid=grid)

"""Cell-linked-list neighbour search (Numba), returning a CSR neighbour list.

``offsets[i]:offsets[i+1]`` indexes ``nbr`` for the neighbours j != i of particle i with
|r_i - r_j| < radius. The order is fixed by the particle indices (cells are visited in a fixed
order and particles are sorted stably), so every per-particle sum that loops over it gives
bitwise-identical results for any number of threads.

The search runs twice per step (at r_t and at r*). A Verlet list (candidates within
radius + skin, filtered by the current distance, rebuilt once a particle has moved half the
skin) does not pay at this time step: at dx = 0.005 (11 088 particles, 2 threads) the filter
alone costs 1.2-1.5 ms against 1.5 ms for this search, and with cfl = 0.2 the fastest particle
moves 0.3 dx per step (h = 1.5 dx), so a skin of 0.5-1 dx is used up within 1-3 steps.
"""

from __future__ import annotations

import numpy as np
from numba import njit, prange


@njit(cache=True)
def _cell_index(x, y, xmin, ymin, size, ncx, ncy):
    n = x.shape[0]
    cell = np.empty(n, dtype=np.int64)
    for i in range(n):
        cx = int((x[i] - xmin) / size)
        cy = int((y[i] - ymin) / size)
        cx = min(max(cx, 0), ncx - 1)
        cy = min(max(cy, 0), ncy - 1)
        cell[i] = cy * ncx + cx
    return cell


@njit(cache=True)
def _scan_one(i, x, y, xs, ys, radius2, cell, order, start, ncx, ncy, buf):
    """Particle i's pass over its 3 x 3 cells: writes its neighbours into ``buf[i, :]``
    (as many as fit) and returns how many it has."""
    cap = buf.shape[1]
    xi = x[i]
    yi = y[i]
    c = cell[i]
    cx = c % ncx
    cy = c // ncx
    k = 0
    for dy in range(-1, 2):
        yy = cy + dy
        if yy < 0 or yy >= ncy:
            continue
        for dx in range(-1, 2):
            xx = cx + dx
            if xx < 0 or xx >= ncx:
                continue
            cc = yy * ncx + xx
            for s in range(start[cc], start[cc + 1]):
                j = order[s]
                if j == i:
                    continue
                rx = xi - xs[s]
                ry = yi - ys[s]
                # branch-free: write every candidate, advance past the neighbours only
                # (an unpredictable branch per candidate costs more than the store)
                if k < cap:
                    buf[i, k] = j
                k += rx * rx + ry * ry < radius2
    return k


@njit(cache=True, parallel=True)
def _scan_buffer(x, y, xs, ys, radius2, cell, order, start, ncx, ncy, buf, counts):
    """One pass over the 3 x 3 cells of every particle into a fixed-width buffer
    ``buf[i, :]``. ``xs, ys`` are the positions in cell order (``x[order]``), so each cell's
    candidates are read contiguously. ``counts[i]`` is the exact neighbour count even where
    it exceeds the width, so an overflow is redone once with a buffer wide enough.

    The per-particle pass is its own compiled function: written inline in the ``prange``
    body, the loop ran 1.6x slower (dx = 0.005 lock exchange, 11 088 particles: 5.8 against
    3.5 ms on one thread, 3.1 against 2.0 ms on two)."""
    for i in prange(x.shape[0]):
        counts[i] = _scan_one(i, x, y, xs, ys, radius2, cell, order, start, ncx, ncy, buf)


@njit(cache=True, parallel=True)
def _compact(buf, offsets, nbr):
    for i in prange(offsets.shape[0] - 1):
        o = offsets[i]
        for k in range(offsets[i + 1] - o):
            nbr[o + k] = buf[i, k]


_WIDTH = 48
"""Neighbour slots per particle of the search buffer (a lattice at h = 1.5 dx has 24; a
particle with more makes the search run once more with a buffer of the exact width)."""


def find_neighbours(x: np.ndarray, y: np.ndarray, radius: float):
    """All pairs closer than ``radius`` (m), as CSR arrays ``(offsets, nbr)``.

    Cells have the size of ``radius``, so each particle scans its own and the 8 adjacent
    cells, once, into a fixed-width buffer (twice where a particle has more than ``_WIDTH``
    neighbours). Particles outside the initial bounding box are clamped into border cells,
    which keeps the search correct (only slower) for escaped particles.
    """
    x = np.ascontiguousarray(x, dtype=np.float64)
    y = np.ascontiguousarray(y, dtype=np.float64)
    n = x.shape[0]
    if n == 0:
        return np.zeros(1, np.int64), np.zeros(0, np.int64)
    xmin, ymin = float(x.min()), float(y.min())
    ncx = max(1, int((float(x.max()) - xmin) / radius) + 1)
    ncy = max(1, int((float(y.max()) - ymin) / radius) + 1)
    cell = _cell_index(x, y, xmin, ymin, radius, ncx, ncy)
    order = np.argsort(cell, kind="stable")
    start = np.zeros(ncx * ncy + 1, dtype=np.int64)
    np.cumsum(np.bincount(cell, minlength=ncx * ncy), out=start[1:])
    r2 = radius * radius
    offsets = np.zeros(n + 1, dtype=np.int64)
    buf = np.empty((n, _WIDTH), dtype=np.int64)
    xs, ys = x[order], y[order]
    _scan_buffer(x, y, xs, ys, r2, cell, order, start, ncx, ncy, buf, offsets[1:])
    widest = int(offsets[1:].max())
    if widest > _WIDTH:
        buf = np.empty((n, widest), dtype=np.int64)
        _scan_buffer(x, y, xs, ys, r2, cell, order, start, ncx, ncy, buf, offsets[1:])
    np.cumsum(offsets, out=offsets)
    nbr = np.empty(offsets[-1], dtype=np.int64)
    _compact(buf, offsets, nbr)
    return offsets, nbr


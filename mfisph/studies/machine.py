"""What the machine itself gives a second thread: two probe kernels with nothing of the solver
in them, timed beside the step (:func:`mfisph.studies.benchmark.thread_speedup`).

A speed-up of the step below 2x is only a shortfall of the code where the machine can do 2x.
On a virtual machine two vCPUs can share a physical core or a power budget, so the ceiling is
measured, not assumed:

- :func:`compute_probe`: every thread evaluates a scalar recurrence over its share of the
  items; no memory is read or written but one value per item, so the time is the cores'
  arithmetic alone (the ceiling of any kernel bound by its arithmetic);
- :func:`stream_probe`: ``a = a + s b`` over two arrays of 64 MB each, several times any
  last-level cache of the machines here (the ceiling of a kernel bound by main memory).

Both split their work in equal shares whatever the thread count, so with two real cores and
no shared limit each would take half the time on two threads.
"""

from __future__ import annotations

import time

import numpy as np
from numba import njit, prange

COMPUTE_ITEMS = 840
"""Items of the compute probe: a multiple of every thread count from 1 to 8 (equal shares)."""

COMPUTE_REPS = 3_000
"""Recurrence steps per item (tens of ms per call on one thread)."""

STREAM_LENGTH = 8_000_000
"""Elements of each stream array (64 MB of float64)."""


@njit(cache=True, parallel=True)
def _compute(items, reps, out):
    """out[i] = the recurrence s <- 0.999999 s + sin(i + 1e-6 k) for k < reps (dimensionless)."""
    for i in prange(items):
        s = 0.0
        for k in range(reps):
            s = s * 0.999999 + np.sin(i + k * 1e-6)
        out[i] = s


@njit(cache=True, parallel=True)
def _stream(a, b, scale):
    """a <- a + scale b, element by element."""
    for i in prange(a.shape[0]):
        a[i] = a[i] + scale * b[i]


def compute_probe(repeats: int = 3) -> float:
    """Median wall time (s) of the compute probe at Numba's current thread count."""
    out = np.zeros(COMPUTE_ITEMS)
    _compute(COMPUTE_ITEMS, 1, out)  # compiled or loaded before the clock starts
    times = []
    for _ in range(repeats):
        t0 = time.perf_counter()
        _compute(COMPUTE_ITEMS, COMPUTE_REPS, out)
        times.append(time.perf_counter() - t0)
    return float(np.median(times))


def stream_probe(repeats: int = 5) -> float:
    """Median wall time (s) of one pass of the stream probe at Numba's current thread count."""
    a = np.zeros(STREAM_LENGTH)
    b = np.ones(STREAM_LENGTH)
    _stream(a, b, 0.5)  # compiled, and every page touched, before the clock starts
    times = []
    for _ in range(repeats):
        t0 = time.perf_counter()
        _stream(a, b, 0.5)
        times.append(time.perf_counter() - t0)
    return float(np.median(times))

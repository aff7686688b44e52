"""The process's allocator: keep freed memory for the next step (glibc only).

Every step allocates its pair arrays, neighbour list and PPE arrays afresh and frees them at
its end. glibc's malloc serves a block above its mmap threshold with a fresh ``mmap`` and
unmaps it on ``free``, so each step's large arrays are page-faulted in again, page by page
(the kernel zeroes each 4 kB page). The threshold adapts upwards to the blocks freed, but only
up to 32 MB: at 10^4 particles every array stays below it and the step makes ~40 page faults,
while at 1.6e5 particles (dx = 0.00125 lock exchange, 36-61 MB per array) it made ~2.5e4 per
step and the neighbour search, the assembly and the rest paid for them: 642 against 384 ms per
step with the threshold and the trim threshold raised (``mfisph scaling ... --dx 0.00125``,
5.2e6 against 1.8e5 page faults, peak resident memory 0.79 against 1.01 GB). Results are
bitwise the same: only where the memory comes from changes.
"""

from __future__ import annotations

import ctypes
import ctypes.util

_M_TRIM_THRESHOLD = -1
_M_MMAP_THRESHOLD = -3
KEEP_BYTES = 1 << 30
"""Blocks below this (1 GiB) come from the heap, and up to this much freed memory at its top is
kept rather than returned to the system."""

_held = None


def hold_freed_memory() -> bool:
    """Raise glibc's mmap and trim thresholds to :data:`KEEP_BYTES` (once per process);
    returns whether the allocator took them (False off glibc, where nothing changes)."""
    global _held
    if _held is None:
        _held = False
        name = ctypes.util.find_library("c")
        try:
            libc = ctypes.CDLL(name)
            mallopt = libc.mallopt
        except (OSError, AttributeError, TypeError):
            return _held
        mallopt.argtypes = (ctypes.c_int, ctypes.c_int)
        _held = bool(mallopt(_M_MMAP_THRESHOLD, KEEP_BYTES)
                     and mallopt(_M_TRIM_THRESHOLD, KEEP_BYTES))
    return _held

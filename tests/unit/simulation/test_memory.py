"""mfisph.simulation.memory: the allocator keeps freed memory (glibc), once per process."""

import platform

import numpy as np
import pytest

from mfisph.simulation.memory import hold_freed_memory


@pytest.mark.skipif(platform.libc_ver()[0] != "glibc", reason="glibc's mallopt only")
def test_glibc_takes_the_thresholds_once_and_arrays_stay_intact():
    assert hold_freed_memory() is True
    assert hold_freed_memory() is True  # a second call changes nothing
    a = np.arange(5_000_000, dtype=np.float64)  # 40 MB: above glibc's largest own threshold
    b = a.copy()
    del a
    c = np.empty(5_000_000)
    c[:] = 1.0
    assert b[-1] == 4_999_999.0 and c.sum() == 5_000_000.0

"""The machine probes compute what they say, whatever the thread count."""

import math

import numba
import numpy as np
import pytest

from mfisph.studies import machine


def test_compute_probe_is_its_recurrence():
    out = np.zeros(4)
    machine._compute(4, 50, out)
    for i in range(4):
        s = 0.0
        for k in range(50):
            s = s * 0.999999 + math.sin(i + k * 1e-6)
        assert out[i] == pytest.approx(s, rel=1e-12)


def test_stream_probe_adds_the_scaled_array():
    a = np.arange(10.0)
    b = np.full(10, 2.0)
    machine._stream(a, b, 0.5)
    assert np.array_equal(a, np.arange(10.0) + 1.0)


def test_probes_return_a_time_and_leave_the_thread_count():
    most = numba.get_num_threads()
    numba.set_num_threads(1)
    try:
        assert machine.compute_probe(repeats=1) > 0.0
        assert machine.stream_probe(repeats=1) > 0.0
        assert numba.get_num_threads() == 1
    finally:
        numba.set_num_threads(most)

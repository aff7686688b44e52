"""Kernel normalisation and gradient consistency on a regular lattice (every kernel)."""

import math

import numpy as np
import pytest

from mfisph.physics.kernels import KERNELS, kernel_dw, kernel_w


@pytest.mark.parametrize("name", sorted(KERNELS))
@pytest.mark.parametrize("hdx", [1.2, 1.3, 1.5])
def test_lattice_sums(name, hdx):
    code = KERNELS[name]
    dx = 0.01
    h = hdx * dx
    rng = range(-6, 7)
    s = 0.0
    mxx = 0.0
    mxy = 0.0
    gx = 0.0
    for i in rng:
        for j in rng:
            rx, ry = -i * dx, -j * dx  # r_a - r_b with a at the origin
            r = math.hypot(rx, ry)
            s += kernel_w(r, h, code) * dx * dx
            if r > 0:
                f = kernel_dw(r, h, code) / r * dx * dx
                mxx += -f * rx * rx
                mxy += -f * rx * ry
                gx += f * rx
    # partition of unity and first-moment identity, to lattice-sampling accuracy
    assert s == pytest.approx(1.0, abs=0.03)
    assert mxx == pytest.approx(1.0, abs=0.04)
    assert abs(mxy) < 1e-12
    assert abs(gx) < 1e-9


@pytest.mark.parametrize("name", sorted(KERNELS))
def test_integral_is_one_and_derivative_matches(name):
    code = KERNELS[name]
    h = 1.0
    r = np.linspace(0, 2.0, 4001)
    w = np.array([kernel_w(x, h, code) for x in r])
    integral = np.trapezoid(2 * np.pi * r * w, r)
    assert integral == pytest.approx(1.0, rel=1e-6)
    dw = np.array([kernel_dw(x, h, code) for x in r[1:-1]])
    fd = (w[2:] - w[:-2]) / (r[2] - r[0])
    assert np.max(np.abs(dw - fd)) < 1e-4 * np.max(np.abs(dw))
    assert kernel_w(2.0, h, code) == 0.0 and kernel_w(2.5, h, code) == 0.0

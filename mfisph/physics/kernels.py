"""Smoothing kernels W(r, h) and dW/dr in two dimensions (Numba).

Each kernel has support radius 2h and is normalised so that its integral over the plane is 1.
Kernels are selected by an integer code so the particle loops stay branch-light:
``KERNELS[name]`` gives that code.
"""

from __future__ import annotations

import math

from numba import njit

KERNELS = {"wendland_c2": 0, "cubic_spline": 1}


@njit(cache=True, inline="always")
def kernel_w(r, h, code):
    """W(r, h), 1/m^2. ``code`` 0: quintic Wendland C2; 1: cubic B-spline (Monaghan 1992)."""
    q = r / h
    if code == 0:
        if q >= 2.0:
            return 0.0
        t = 1.0 - 0.5 * q
        return 7.0 / (4.0 * math.pi * h * h) * t * t * t * t * (2.0 * q + 1.0)
    if q >= 2.0:
        return 0.0
    a = 10.0 / (7.0 * math.pi * h * h)
    if q < 1.0:
        return a * (1.0 - 1.5 * q * q + 0.75 * q * q * q)
    t = 2.0 - q
    return a * 0.25 * t * t * t


@njit(cache=True, inline="always")
def kernel_dw(r, h, code):
    """dW/dr, 1/m^3 (non-positive). Same codes as :func:`kernel_w`."""
    q = r / h
    if q >= 2.0:
        return 0.0
    if code == 0:
        t = 1.0 - 0.5 * q
        return 7.0 / (4.0 * math.pi * h * h * h) * (-5.0 * q * t * t * t)
    a = 10.0 / (7.0 * math.pi * h * h * h)
    if q < 1.0:
        return a * (-3.0 * q + 2.25 * q * q)
    t = 2.0 - q
    return -a * 0.75 * t * t

"""The SPH model: kernels, neighbour search, pair sums (Numba) and the step's term objects."""

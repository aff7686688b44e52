"""The pressure Poisson equation: the unified system (assembly) and its AMG-preconditioned solve."""

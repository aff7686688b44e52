# Verification: one fluid at rest in an open tank. Exact answer: p = rho g (H - y), u = 0.
# H is the top face of the particle lattice, 0.2 m.
name: still_tank
description: Hydrostatic still water, 0.5 m x 0.2 m, free surface
dx: 0.01
fluids:
  water: {density: 1000.0, viscosity: 1.0e-6}
walls:
  - {box: [[-0.1, -0.1], [0.0, 0.35]]}
  - {box: [[-0.1, -0.1], [0.6, 0.0]]}
  - {box: [[0.5, -0.1], [0.6, 0.35]]}
blocks:
  - {fluid: water, box: [[0.0, 0.0], [0.5, 0.2]]}
turbulence: {model: none}
time: {end: 1.0, output_interval: 0.1}

# The long-lock release (lock_exchange_long_lock.yaml: 0.5 m lock, 2 m tank) under a rigid
# lid at y = 0.25 m, for the validation sweep: without the free surface's seiche the dense
# front's slumping speed must not depend on the lock length (compare lock_exchange_lid.yaml).
name: lock_exchange_long_lock_lid
description: Two-fluid lock exchange with a 0.5 m lock in a 2 m tank under a rigid lid
dx: 0.01
gravity: [0.0, -9.81]
free_surface: false
fluids:
  heavy: {density: 1300.0, viscosity: 1.0e-6}
  light: {density: 1000.0, viscosity: 1.0e-6}
walls:
  - {name: left wall, box: [[-0.1, -0.1], [0.0, 0.35]]}
  - {name: bed, box: [[-0.1, -0.1], [2.1, 0.0]]}
  - {name: right wall, box: [[2.0, -0.1], [2.1, 0.35]]}
  - {name: lid, box: [[-0.1, 0.25], [2.1, 0.35]]}
blocks:
  - {fluid: heavy, box: [[0.0, 0.0], [0.5, 0.25]]}
  - {fluid: light, box: [[0.5, 0.0], [2.0, 0.25]]}
turbulence: {model: sps, cs: 0.1}
time:
  end: 1.2
  output_interval: 0.05

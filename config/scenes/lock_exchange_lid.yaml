# The paper's lock exchange (lock_exchange.yaml) under a rigid lid: the same tank, fluids and
# lock, closed at y = 0.25 m by a solid lid, so no free surface (the pressure level is pinned).
# The two-layer theory of mfisph.theory is a rigid-lid theory: this is the scene it describes
# exactly, without the free surface's seiche (see lock_exchange_long_lock.yaml).
name: lock_exchange_lid
description: Two-fluid lock exchange of Pu et al. (2016) section 5 under a rigid lid
dx: 0.01
gravity: [0.0, -9.81]
free_surface: false
fluids:
  heavy: {density: 1300.0, viscosity: 1.0e-6}
  light: {density: 1000.0, viscosity: 1.0e-6}
walls:
  - {name: left wall, box: [[-0.1, -0.1], [0.0, 0.35]]}
  - {name: bed, box: [[-0.1, -0.1], [1.1, 0.0]]}
  - {name: right wall, box: [[1.0, -0.1], [1.1, 0.35]]}
  - {name: lid, box: [[-0.1, 0.25], [1.1, 0.35]]}
blocks:
  - {fluid: heavy, box: [[0.0, 0.0], [0.25, 0.25]]}
  - {fluid: light, box: [[0.25, 0.0], [1.0, 0.25]]}
turbulence: {model: sps, cs: 0.1}
time:
  end: 1.2
  output_interval: 0.05

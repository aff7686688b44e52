# Lock exchange over a horizontal bed: Pu et al. (2016) section 5.1.
# Tank 1.0 m long; heavy fluid (1300 kg/m3) in 0 <= x <= 0.25 m, light fluid (1000 kg/m3)
# in the remaining 0.75 m; both 0.25 m deep with a free surface; released at t = 0.
# Walls are solid boxes; the side walls stand 0.15 m above the water for the splash.
name: lock_exchange
description: Two-fluid lock exchange, Pu et al. (2016) section 5 (Rottman & Simpson 1983 set-up)
dx: 0.01
gravity: [0.0, -9.81]
free_surface: true
fluids:
  heavy: {density: 1300.0, viscosity: 1.0e-6}
  light: {density: 1000.0, viscosity: 1.0e-6}
walls:
  - {name: left wall, box: [[-0.1, -0.1], [0.0, 0.4]]}
  - {name: bed, box: [[-0.1, -0.1], [1.1, 0.0]]}
  - {name: right wall, box: [[1.0, -0.1], [1.1, 0.4]]}
blocks:
  - {fluid: heavy, box: [[0.0, 0.0], [0.25, 0.25]]}
  - {fluid: light, box: [[0.25, 0.0], [1.0, 0.25]]}
turbulence: {model: sps, cs: 0.1}
time:
  end: 2.155
  output_interval: 0.05
  snapshots: [1.08, 2.155]

# Lock exchange with a lock twice as long, for the validation sweep (`snakemake -j2 validate`):
# heavy fluid (1300 kg/m3) in 0 <= x <= 0.5 m, light fluid (1000 kg/m3) in the remaining
# 1.5 m of a 2.0 m tank, both 0.25 m deep with a free surface. During the slumping phase the
# dense front's speed of a full-depth release does not depend on the lock length (the
# expansion wave reflects from the back wall and reaches the front only after ~3 lock lengths
# of travel), so it must match the 0.25 m lock and the two-layer theory.
name: lock_exchange_long_lock
description: Two-fluid lock exchange with a 0.5 m lock in a 2 m tank
dx: 0.01
gravity: [0.0, -9.81]
free_surface: true
fluids:
  heavy: {density: 1300.0, viscosity: 1.0e-6}
  light: {density: 1000.0, viscosity: 1.0e-6}
walls:
  - {name: left wall, box: [[-0.1, -0.1], [0.0, 0.4]]}
  - {name: bed, box: [[-0.1, -0.1], [2.1, 0.0]]}
  - {name: right wall, box: [[2.0, -0.1], [2.1, 0.4]]}
blocks:
  - {fluid: heavy, box: [[0.0, 0.0], [0.5, 0.25]]}
  - {fluid: light, box: [[0.5, 0.0], [2.0, 0.25]]}
turbulence: {model: sps, cs: 0.1}
time:
  end: 1.2
  output_interval: 0.05

# Lock exchange with a lock twice as long, for the validation sweep (`snakemake -j2 validate`):
# heavy fluid (1300 kg/m3) in 0 <= x <= 0.5 m, light fluid (1000 kg/m3) in the remaining
# 1.5 m of a 2.0 m tank, both 0.25 m deep with a free surface. Under a rigid lid the dense
# front's slumping speed would not depend on the lock length; under this free surface the
# release also drives the tank's seiche, whose flow at the bed carries the front forward by
# ~0.07 m/s over 0.3-1.0 s here (against ~-0.005 m/s in the paper's 1 m tank):
# `mfisph.analysis.measures.free_surface_drift` gives it for each run.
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

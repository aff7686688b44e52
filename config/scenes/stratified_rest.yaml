# Verification: two fluids stably stratified at rest (docs/references.md section 3): 0.125 m of
# 1300 kg/m3 under 0.125 m of 1000 kg/m3. Exact answer: piecewise-linear hydrostatic
# pressure with a kink at y = 0.125 m (2820 Pa at the bed), velocity exactly zero.
name: stratified_rest
description: Two layers at rest, heavy under light, free surface
dx: 0.01
fluids:
  heavy: {density: 1300.0, viscosity: 1.0e-6}
  light: {density: 1000.0, viscosity: 1.0e-6}
walls:
  - {box: [[-0.1, -0.1], [0.0, 0.4]]}
  - {box: [[-0.1, -0.1], [0.6, 0.0]]}
  - {box: [[0.5, -0.1], [0.6, 0.4]]}
blocks:
  - {fluid: heavy, box: [[0.0, 0.0], [0.5, 0.125]]}
  - {fluid: light, box: [[0.0, 0.125], [0.5, 0.25]]}
turbulence: {model: none}
time: {end: 1.0, output_interval: 0.1}

# Gallery: three fluids stably stratified at rest, the densities of the paper's ramp tank:
# 0.1 m of 1400 kg/m3 under 0.1 m of 1200 kg/m3 under 0.1 m of 1000 kg/m3. Exact answer:
# piecewise-linear hydrostatic pressure with kinks at y = 0.1 and 0.2 m (3531.6 Pa at the
# bed), velocity exactly zero, every interface where it started.
name: three_layer_rest
description: Three layers at rest (1400 / 1200 / 1000 kg/m3), free surface
dx: 0.01
fluids:
  bottom: {density: 1400.0, viscosity: 1.0e-6}
  middle: {density: 1200.0, viscosity: 1.0e-6}
  top: {density: 1000.0, viscosity: 1.0e-6}
walls:
  - {box: [[-0.1, -0.1], [0.0, 0.45]]}
  - {box: [[-0.1, -0.1], [0.6, 0.0]]}
  - {box: [[0.5, -0.1], [0.6, 0.45]]}
blocks:
  - {fluid: bottom, box: [[0.0, 0.0], [0.5, 0.1]]}
  - {fluid: middle, box: [[0.0, 0.1], [0.5, 0.2]]}
  - {fluid: top, box: [[0.0, 0.2], [0.5, 0.3]]}
turbulence: {model: none}
time: {end: 2.0, output_interval: 0.05}

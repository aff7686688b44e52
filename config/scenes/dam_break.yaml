# Gallery: the dam break of Martin & Moyce (1952), square column (n^2 = 1). A column of water
# a = 0.2 m wide and high collapses along a 1 m tank; the surge front z against time, scaled
# as Z = z/a and T = t sqrt(2 g/a), is compared with their data (docs/references.md section 4).
# The front reaches the far wall at Z = 5 (T ~ 4) and runs up it; the run goes to T = 8.
name: dam_break
description: Dam break, 0.2 x 0.2 m water column in a 1 m tank (Martin & Moyce 1952)
dx: 0.01
fluids:
  water: {density: 1000.0, viscosity: 1.0e-6}
walls:
  - {name: left wall, box: [[-0.1, -0.1], [0.0, 0.6]]}
  - {name: bed, box: [[-0.1, -0.1], [1.1, 0.0]]}
  - {name: right wall, box: [[1.0, -0.1], [1.1, 0.6]]}
blocks:
  - {fluid: water, box: [[0.0, 0.0], [0.2, 0.2]]}
turbulence: {model: none}
time: {end: 0.81, output_interval: 0.01}

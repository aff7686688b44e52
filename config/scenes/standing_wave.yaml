# Gallery: a standing wave in a closed tank, first mode (half a wavelength across the 1 m
# tank). The water starts at rest with its surface at y = 0.5 + 0.02 cos(pi x) m; linear
# theory gives the period 2 pi / sqrt(g k tanh(k d)), k = pi/L, d = 0.5 m: 1.182 s, and a
# viscous decay of 1e-5 per period at nu = 1e-6, so the amplitude lost is the scheme's.
name: standing_wave
description: First-mode standing wave, 1 m tank, 0.5 m deep, amplitude 0.02 m
dx: 0.01
fluids:
  water: {density: 1000.0, viscosity: 1.0e-6}
walls:
  - {name: left wall, box: [[-0.1, -0.1], [0.0, 0.8]]}
  - {name: bed, box: [[-0.1, -0.1], [1.1, 0.0]]}
  - {name: right wall, box: [[1.0, -0.1], [1.1, 0.8]]}
blocks:
  # the cosine surface as a closed polygon: the bed, then 41 points from x = 1 back to x = 0
  - fluid: water
    polygon:
      - [0.0, 0.0]
      - [1.0, 0.0]
      - [1.0, 0.48]
      - [0.975, 0.48006]
      - [0.95, 0.48025]
      - [0.925, 0.48055]
      - [0.9, 0.48098]
      - [0.875, 0.48152]
      - [0.85, 0.48218]
      - [0.825, 0.48295]
      - [0.8, 0.48382]
      - [0.775, 0.48479]
      - [0.75, 0.48586]
      - [0.725, 0.48701]
      - [0.7, 0.48824]
      - [0.675, 0.48955]
      - [0.65, 0.49092]
      - [0.625, 0.49235]
      - [0.6, 0.49382]
      - [0.575, 0.49533]
      - [0.55, 0.49687]
      - [0.525, 0.49843]
      - [0.5, 0.5]
      - [0.475, 0.50157]
      - [0.45, 0.50313]
      - [0.425, 0.50467]
      - [0.4, 0.50618]
      - [0.375, 0.50765]
      - [0.35, 0.50908]
      - [0.325, 0.51045]
      - [0.3, 0.51176]
      - [0.275, 0.51299]
      - [0.25, 0.51414]
      - [0.225, 0.51521]
      - [0.2, 0.51618]
      - [0.175, 0.51705]
      - [0.15, 0.51782]
      - [0.125, 0.51848]
      - [0.1, 0.51902]
      - [0.075, 0.51945]
      - [0.05, 0.51975]
      - [0.025, 0.51994]
      - [0.0, 0.52]
      - [0.0, 0.0]
turbulence: {model: none}
time: {end: 4.0, output_interval: 0.02}

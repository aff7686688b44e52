# A gravity current descending a 45 degree ramp into a two-layer stratified tank:
# Pu et al. (2016) section 6.1 (after Monaghan et al. 1999).
#
# What the paper gives: lock fluid 1200 kg/m3 in a lock 0.5 m long and 0.25 m deep; a
# horizontal section and a 45 degree ramp; the left end of the tank 0.75 m from the bottom
# (foot) of the ramp; a bottom layer 0.23 m deep of 1400 kg/m3 under fresh water
# (1000 kg/m3); dx = 0.01 m gives 9041 particles (lock + light + heavy).
#
# What we chose, and why:
# - The lock (0 <= x <= 0.5 m) sits on a horizontal shelf; the ramp starts at the end of the
#   lock and falls 0.25 m at 45 degrees, so its foot is at x = 0.75 m, 0.75 m from the left
#   end as the paper says. The shelf height, 0.25 m, is the lock depth, and it must be at
#   least the 0.23 m bottom layer, or the dense layer would flood the lock.
# - The free surface is level at y = 0.5 m: the lock fluid fills 0.25 <= y <= 0.5 over the
#   shelf, fresh water fills the rest above the bottom layer.
# - The tank length is the one free number: the fluid area is 0.5 L - 0.15625 m2 for a tank
#   L long, and 9041 particles at dx = 0.01 (0.9041 m2) give L = 2.12 m. `mfisph info`
#   reports 9050 here (0.1 % more) (the staircase ramp holds a few more nodes than the exact triangle).
# - The ramp is a lattice staircase of step dx, like every wall in mfisph; its 45 degree face
#   runs through the first fluid row, and the wall guard works on the staircase (the solid
#   lattice cells) with its tips cut at the line halfway between the wall row and that fluid
#   row, not on the exact polygon (which made the dx = 0.01 run diverge).
# - The side walls stand 0.4 m above the water: at dx = 0.02 a splash particle at the left
#   wall rose 0.15 m at t = 3.34 s and left a tank whose walls stopped at 0.65 m.
name: ramp_three_fluid
description: Gravity current down a 45 degree ramp into a two-layer tank, Pu et al. (2016) section 6
dx: 0.01
gravity: [0.0, -9.81]
free_surface: true
fluids:
  lock: {density: 1200.0, viscosity: 1.0e-6}
  fresh: {density: 1000.0, viscosity: 1.0e-6}
  bottom: {density: 1400.0, viscosity: 1.0e-6}
walls:
  - {name: left wall, box: [[-0.1, -0.1], [0.0, 0.9]]}
  - {name: shelf and ramp, polygon: [[0.0, 0.0], [0.0, 0.25], [0.5, 0.25], [0.75, 0.0], [0.0, 0.0]]}
  - {name: bed, box: [[-0.1, -0.1], [2.22, 0.0]]}
  - {name: right wall, box: [[2.12, -0.1], [2.22, 0.9]]}
blocks:
  - {fluid: lock, box: [[0.0, 0.25], [0.5, 0.5]]}
  - {fluid: bottom, polygon: [[0.75, 0.0], [2.12, 0.0], [2.12, 0.23], [0.52, 0.23], [0.75, 0.0]]}
  - {fluid: fresh, polygon: [[0.5, 0.25], [0.52, 0.23], [2.12, 0.23], [2.12, 0.5], [0.5, 0.5], [0.5, 0.25]]}
turbulence: {model: sps, cs: 0.1}
time:
  end: 3.4
  output_interval: 0.05
  snapshots: [3.0, 3.4]
# The step is the defaults' (`mfisph/defaults.py`). A shorter step runs too (cfl 0.05 to 3.4 s, 2724 steps)
# since the density term corrects over at least the body-force step (density_timescale); with
# --set density_timescale=step the dx = 0.01 run at cfl 0.05 diverged at t = 2.24 s.

# Same DAG as config/config.yaml at reduced resolution and length, for CI (a few minutes on
# 2 cores). Results go to their own folder so they never mix with the paper-resolution ones.
results: results/ci
runs:
  - {name: le_dx0.04_on,  scene: lock_exchange,    dx: 0.04, turbulence: "on",  t_end: 0.6, times: [0.4, 0.6]}
  - {name: le_dx0.03_on,  scene: lock_exchange,    dx: 0.03, turbulence: "on",  t_end: 0.6, times: [0.4, 0.6]}
  - {name: le_dx0.02_on,  scene: lock_exchange,    dx: 0.02, turbulence: "on",  t_end: 0.6, times: [0.4, 0.6]}
  - {name: le_dx0.02_off, scene: lock_exchange,    dx: 0.02, turbulence: "off", t_end: 0.6, times: [0.4, 0.6]}
  - {name: ramp_dx0.04_on, scene: ramp_three_fluid, dx: 0.04, turbulence: "on", t_end: 0.4, times: [0.3, 0.4]}
figures:
  resolutions: [le_dx0.04_on, le_dx0.03_on, le_dx0.02_on]
  reference: le_dx0.02_on
  no_turbulence: le_dx0.02_off
  ramp: ramp_dx0.04_on
benchmark:
  extra_dx: [0.05]
  knob_dx: [0.04]
  cfl: [0.1]
  ppe_rtol: [1.0e-4]
  scaling_dx: [0.05, 0.04]
  scaling_steps: 5
  ppe_dx: 0.04
  threads_dx: 0.04
  threads_steps: 3
  setting_dx: 0.04
  setting_t_start: 0.05
  ppe_t_capture: 0.05
  ppe_systems: 3
  timing_dx: 0.04
  timing_threads: 2
  timing_repeats: 1
stress:
  dx: 0.04
  t_end: 0.3
  cfl_dx: [0.04]
  cfl: [0.1, 0.4]
  heavy_density: [1300, 3000]
  jitter: [0.2]
spread:
  scenes: [lock_exchange, lock_exchange_lid]
  dx: [0.04]
  t_end: 0.8
  output_interval: [0.05, 0.08]
validate:
  dx: 0.04
  t_end: 0.8
  heavy_density: [1300, 2000]
  scenes: [lock_exchange, lock_exchange_lid]
projection:  # every scene of config.yaml's `projection:` (the scene lists merge key by key)
  scenes:
    still_tank: [0.04]
    stratified_rest: [0.04]
    lock_exchange: [0.04]
  t_end: {still_tank: 0.5, stratified_rest: 0.5, lock_exchange: 0.8}
surface:  # every scene of config.yaml's `surface:` (the scene lists merge key by key)
  scenes:
    still_tank: [0.04]
    stratified_rest: [0.04]
    lock_exchange: [0.04]
  t_end: {still_tank: 0.5, stratified_rest: 0.5, lock_exchange: 0.8}
gallery:
  dam_break: [0.02]
  standing_wave: [0.04]
  internal_seiche: [0.02]
  rayleigh_taylor: [0.04]
  three_layer_rest: [0.04]
budget:  # the scene and the settling window of config.yaml's `budget:`
  dx: [0.04, 0.02]
  t_end: 0.4

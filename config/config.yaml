# The paper's runs (Pu et al. 2016). Every run is a row: scene x dx x turbulence.
# `snakemake -j2` makes everything; `snakemake -j2 --configfile config/ci.yaml` the same DAG
# at reduced resolution.
results: results
# Snapshot times (Figs 1-5 at 1.08 and 2.155 s, Figs 7-8 at 3.0 and 3.4 s) come from each
# scene file's time.snapshots; a run row may set its own `times:`.
runs:
  - {name: le_dx0.02_on,  scene: lock_exchange,    dx: 0.02,  turbulence: "on"}
  - {name: le_dx0.01_on,  scene: lock_exchange,    dx: 0.01,  turbulence: "on"}
  - {name: le_dx0.005_on, scene: lock_exchange,    dx: 0.005, turbulence: "on"}
  - {name: le_dx0.01_off, scene: lock_exchange,    dx: 0.01,  turbulence: "off"}
  - {name: ramp_dx0.01_on, scene: ramp_three_fluid, dx: 0.01, turbulence: "on"}
# which runs feed which figure
figures:
  resolutions: [le_dx0.02_on, le_dx0.01_on, le_dx0.005_on]   # Figs 1, 2
  reference: le_dx0.01_on                                    # Figs 3, 4, 5 (overlay), GIF
  no_turbulence: le_dx0.01_off                               # Fig 5
  ramp: ramp_dx0.01_on                                       # Figs 6-8
# `snakemake -j2 benchmark`: run time against error. The resolution sweep reuses the
# main lock-exchange runs above and adds these spacings; the knobs are swept at knob_dx.
benchmark:
  extra_dx: [0.0141, 0.0071]
  knob_dx: [0.02, 0.01]
  cfl: [0.1, 0.2, 0.4]
  ppe_rtol: [1.0e-4, 1.0e-8]
  # per-step cost against particle count (2.5e3 to 1.6e5 fluid particles), both thread counts
  scaling_dx: [0.01, 0.0071, 0.005, 0.0035, 0.0025, 0.0018, 0.00125]
  scaling_steps: 40
  # one thread against two, per phase, alternating blocks of threads_steps steps in one process
  threads_dx: 0.005
  threads_steps: 20
  # the PPE's row orders (ppe_row_order) alternating in blocks of threads_steps steps in one process,
  # from setting_t_start (s) of the lock exchange at setting_dx
  setting_dx: 0.005
  setting_t_start: 1.0
  # PPE solver routes timed on 20 consecutive systems of this run after t_capture (s)
  ppe_dx: 0.005
  ppe_t_capture: 0.5
  ppe_systems: 20
  # `snakemake -j2 timing`: whole-process wall time of this lock exchange (SPS on, to the
  # main runs' end), median of timing_repeats runs one after another on timing_threads threads
  timing_dx: 0.005
  timing_threads: 2
  timing_repeats: 3
# `snakemake -j2 stress`: the stability envelope
stress:
  dx: 0.02
  t_end: 1.0
  cfl_dx: [0.02, 0.01]
  cfl: [0.05, 0.1, 0.2, 0.4]
  heavy_density: [1010, 1100, 1300, 2000, 3000, 5000]
  jitter: [0.1, 0.2]
  long_t_end: 20.0
# `snakemake -j2 validate`: dense-front Froude number against the two-layer theory, over the
# heavy density (light fluid 1000 kg/m3), the lock length and the lid (the four scenes)
validate:
  dx: 0.01
  t_end: 1.2
  heavy_density: [1050, 1100, 1300, 1600, 2000, 3000]
  scenes: [lock_exchange, lock_exchange_long_lock, lock_exchange_lid, lock_exchange_long_lock_lid]
# `snakemake -j2 spread`: the lock exchange with SPS (free surface and lid) at each dx, once per
# output interval (only the steps that land on output times move), to read how much one run's
# head speed means
spread:
  scenes: [lock_exchange, lock_exchange_lid]
  dx: [0.02, 0.01, 0.005]
  t_end: 1.1
  output_interval: [0.04, 0.05, 0.0625, 0.08, 0.1]
# `snakemake -j2 projection`: each scene at each resolution with the compact PPE and with the
# exact projection (numerics `projection`; mfisph/studies/projection.py); `still`: the scenes
# that start at rest (exact answer u = 0), the others are lock releases; t_end per scene
# (default: the scene's)
projection:
  scenes:
    still_tank: [0.02, 0.01]
    stratified_rest: [0.01]
    lock_exchange: [0.02, 0.01]
  still: [still_tank, stratified_rest]
  t_end: {still_tank: 5.0, stratified_rest: 5.0, lock_exchange: 2.155}
# `snakemake -j2 surface`: P = 0 on the free surface against the surface rows extrapolated to the
# water line (numerics `free_surface_pressure`), the same study and keys as `projection:`, plus
# `numerics:`, overrides for every run of the study: both surfaces at the body-force step the
# Dirichlet rows survive (with the default force_factor, 0.15, they diverge within 0.5 s)
surface:
  scenes:
    still_tank: [0.02, 0.01]
    stratified_rest: [0.01]
    lock_exchange: [0.02, 0.01, 0.005]
  still: [still_tank, stratified_rest]
  t_end: {still_tank: 5.0, stratified_rest: 5.0, lock_exchange: 2.155}
  numerics: {force_factor: 0.1}
# `snakemake -j2 gallery`: standard scenes against published data (mfisph/studies/gallery.py),
# scene -> the resolutions to run it at
gallery:
  dam_break: [0.02, 0.01, 0.005]
  standing_wave: [0.02, 0.01]
  internal_seiche: [0.01, 0.005]
  rayleigh_taylor: [0.02, 0.01]
  three_layer_rest: [0.02, 0.01]
# `snakemake -j2 budget`: where the lock exchange's mechanical energy goes, from the per-step
# energy budget (mfisph/studies/budget.py): the scene at each dx, SPS on, to t_end; the first
# `settle` seconds are summed apart (the column settling onto its bed)
budget:
  scene: lock_exchange
  dx: [0.02, 0.01, 0.005]
  t_end: 1.0
  settle: 0.1

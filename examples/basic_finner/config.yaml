# The Army-Navy Basic Finner, run through OpenFOAM by the workflow (docs/cfd.md):
#   snakemake --directory examples/basic_finner cfd
# Geometry: Dupuis, DRDC Valcartier TM 2002-136 (2002), and the replots cited in
# examples/basic_finner/README.md: a 10 deg (half-angle) cone 2.836 d long, cylinder to 10 d,
# four 1 d x 1 d fins (span from the body surface) flush with the base, wedge section from a
# sharp leading edge to a 0.08 d blunt trailing edge; d = 30 mm; moment centre 5.5 d.
exports:
  manifest: cases.csv            # written from the cfd matrix
  half_domain: true              # a half model cut at the pitch plane (symmetry patch)
  frame:
    freestream_at_zero_alpha: [1, 0, 0]
    lift_at_zero_alpha: [0, 0, 1]
freestream:                      # sea level, ICAO standard atmosphere
  pressure: 101325 Pa
  temperature: 288.15 K
  gamma: 1.4
  gas_constant: 287.05 J/(kg*K)
reference:
  area: 706.858347 mm^2          # pi d^2 / 4
  length: 30 mm                  # d
  moment_center: [165 mm, 0 mm, 0 mm]   # 5.5 d from the nose tip (Dupuis' reference point)
geometry:
  fin_count: 4
  root_chord: 30 mm
  tip_chord: 30 mm
  span: 30 mm                    # from the body surface
  leading_edge_sweep_length: 0 mm
  body_radius_at_fins: 15 mm
  fin_trailing_edge_from_nose: 300 mm
  nose_tip: [0 mm, 0 mm, 0 mm]
  fin_thickness: 2.4 mm          # 0.08 d at the trailing edge
  fin_section: wedge
  fin_roll: 45 deg               # x configuration: no fin in the symmetry plane
  body:
    nose_shape: cone
    nose_length: 85.08 mm        # 2.836 d
    length: 300 mm               # 10 d
    diameter: 30 mm
    boattail_length: 0 mm        # none: the base is the cylinder's
    aft_diameter: 30 mm
convergence:
  window: 100                    # the last 100 iterations of every force history
  max_relative_drift: 0.01
  on_failure: warn               # keep a drifting case, flagged in fits/cases.csv
tables:
  alpha_deg: {min: -5, max: 5, step: 0.5}
  mach: {min: 0.2, max: 0.8, step: 0.05}
cfd:
  alpha_deg: [0, 2.5, 5]
  mach: [0.2, 0.3, 0.4, 0.5, 0.6, 0.7, 0.8]
  points:                        # the three cases tvcaero suggest proposed for the 21 above
    - {alpha_deg: 8, mach: 0.4}    # (docs/design.md, "Running the suggestions")
    - {alpha_deg: 7.5, mach: 0.75}
    - {alpha_deg: 7.5, mach: 0.6}
  cases: openfoam
  template: null                 # the built-in case template (tvcaero/cfd/template)
  experiment: experiment.csv     # published measurements (experiment.md says where each is from)
  mesh:
    upstream: 8                  # body lengths
    downstream: 16
    radial: 8
    background_cell: 240 mm      # 8 d at level 0
    surface_level: [5, 6]
    fin_level: 7
    feature_level: 7
    wake_level: 4
    level: 1                     # 50 097 cells in the half domain (grid study: docs/cfd.md)
    ratio: 1.4142135623730951    # sqrt(2) between grid levels
  solver:
    iterations: 400
    residual: 1.0e-5
    threads: 1
    mem_mb: 2000
    runtime: 60
    turbulence: kOmegaSST
    intensity: 0.001
    viscosity_ratio: 1
  grid_study:
    alpha_deg: 5
    mach: 0.5
    levels: [0, 1, 2]
design:                          # tvcaero envelope / suggest (docs/design.md): the next cases
  envelope:
    source: box                  # a wind-tunnel model: where it is tested, not a flight
    alpha_deg: [0, 8]
    mach: [0.2, 0.8]
  feasible:
    alpha_deg: [0.5, 10]
    mach: [0.2, 0.8]
  fit_weighting: none            # the design is for the unweighted fits fit/ publishes

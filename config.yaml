# tvcaero configuration: every key is described in workflow/schemas/config.schema.yaml and in
# the README. Dimensional values are strings with units (any unit pint knows).
exports:
  manifest: cfd_exports/cases.csv
  allow_outside: false         # true accepts exports outside the manifest's folder (../, absolute paths, links out)
  report_files:
    pattern: "*.out"           # only files named like this are read as Fluent report files; another report file stops the run
  su2:
    config: null               # each SU2 history's .cfg, a path from its folder; null: the .cfg beside it
  openfoam:                    # OpenFOAM cases only (README "From OpenFOAM")
    function_object: null      # the function object to read where a case has several (its postProcessing/ folder name)
    reference_values: {}       # fallback rhoInf, magUInf, Aref, lRef, CofR, liftDir, dragDir, pitchAxis of forceCoeffs files, e.g. {rhoInf: 1.225 kg/m^3}
  half_domain: true            # the model was cut at the symmetry plane: double the in-plane forces and the pitching moment; the out-of-plane force and the roll/yaw moments of the half model cancel on the full rocket and are dropped, not doubled
  frame:                       # unit vectors in the export's coordinates
    freestream_at_zero_alpha: [1, 0, 0]   # the flow direction at α = 0 (the nose points against it)
    lift_at_zero_alpha: [0, 0, 1]         # lift direction at α = 0; positive α tilts the flow toward it
freestream:                    # defaults for every case (the paper: sea level)
  pressure: 101325 Pa
  temperature: 288.15 K
  gamma: 1.4
  gas_constant: 287.05 J/(kg*K)
reference:
  area: 0.5 ft^2               # S_ref, combined planform area of two fins
  length: 0.5 ft               # d, reference body diameter
  moment_center: [5 ft, 0 ft, 0 ft]   # the point C_M is taken about (the CG with a full motor), in the export's coordinates
geometry:                      # fin set and CG for the damping terms (paper Section IV)
  fin_count: 4
  root_chord: 8 in
  tip_chord: 4 in
  span: 6 in                         # s, one fin, root to tip
  leading_edge_sweep_length: 4 in    # axial distance from the root leading edge to the tip leading edge
  body_radius_at_fins: 3 in          # r_t
  fin_trailing_edge_from_nose: 96 in # x_l
  nose_tip: [0 ft, 0 ft, 0 ft]       # in the export's coordinates; x_CG = 60 in, from here to reference.moment_center along the flow at α = 0
damping:                       # choices the corrected formulas leave open
  fin_count_factor: true       # lift slope of N/2 fins in the pitch plane (Eq 11 as printed is one fin)
  body_interference: true      # times 1 + r_t/(s + r_t), which the paper omits
report_definitions: {}         # Fluent report-file columns by name, e.g. drag-force: {kind: force, direction: wind_drag}
fluent_reference_values:       # what Fluent normalised coefficient report definitions with (here its defaults)
  area: 1 m^2
  length: 1 m
  density: 1.225 kg/m^3
  velocity: 1 m/s
convergence:                   # report-file histories
  window: 200                  # average over the last N iterations or time steps
  max_relative_drift: 0.005    # relative change of the window mean between its halves; above it the case fails
  on_failure: stop             # or warn: keep the case, flagged in fits/cases.csv and crossed out in the figures
tables:                        # lookup tables in fits/tables/ (a regular Mach x alpha grid; negative alpha by symmetry)
  alpha_deg: {min: -5, max: 5, step: 0.5}
  mach: {min: 0.2, max: 0.7, step: 0.05}
model:                         # what the evaluator may be used for
  max_mach: 0.9                # AeroModel refuses a higher Mach; below 1 (the models are subsonic)
fit:                           # what the fits are fitted to and must achieve (README "Choosing a model", "Quality gates")
  models: {CL: paper, CD: paper, CM: paper}   # or karman_tsien, laitone (CL, CM), quadratic, pg_mach (CD), or an expression such as "A*alpha/(B + sqrt(1 - mach**2))"
  max_alpha_deg: 15            # largest |alpha| [deg] of a case (the models are small-angle forms); the manifest refuses a row beyond it
  model_form_percent: 0        # model-form uncertainty [%] of the prediction band, growing outside the fitted range (docs/uncertainty.md)
  selection:
    min_delta_aicc: 2          # another candidate replaces fit.models only if its AICc is lower by more than this and its leave-one-out MRE is lower (fits/model_comparison.md says which and why)
  quality:
    max_mre_percent: 5         # a fit whose mean relative error exceeds this [%] is not published
    on_failure: stop           # or warn: publish it, flagged in fits/coefficients.json (quality) and the log
    outlier_false_alarm: 0.005 # the per-case outlier test (studentised leave-one-out residual, Bonferroni): nominal chance that clean data stop a run (measured: under 1 %)
montecarlo:                    # snakemake montecarlo (not in the default run); docs/montecarlo.md
  flights: 10000               # N closed-loop flights (fits/montecarlo/ holds this run; a test flies 6)
  chunk: 500                   # flights per job (one process each): the unit a killed run resumes from
  seed: 1
  roughness: 0.15 ft           # z0 of the log-law wind shear below 1000 ft (MIL-F-8785C)
  dispersions:                 # each input: {distribution: normal, sigma[, mean]} or {distribution: uniform, low, high}
    wind_speed: {distribution: uniform, low: 0 m/s, high: 5 m/s}       # at 20 ft
    gust_amplitude: {distribution: uniform, low: 0 m/s, high: 5 m/s}   # 1-cosine gust (MIL-HDBK-1797)
    impulse: {distribution: normal, sigma: 1 %}                        # motor total impulse
    burn_time: {distribution: normal, sigma: 1 %}
    dry_mass: {distribution: normal, sigma: 2 %}
    cg: {distribution: normal, sigma: 10 mm}                           # airframe CG, aft
    actuator_lag: {distribution: normal, sigma: 10 %}
    misalignment_pitch: {distribution: normal, sigma: 0.25 deg}
    misalignment_yaw: {distribution: normal, sigma: 0.25 deg}
design:                        # tvcaero envelope / tvcaero suggest, snakemake suggest (not in the default run); docs/design.md
  envelope:
    source: flight             # the closed-loop TVC flight in JSBSim; or montecarlo (its flights), or box (alpha_deg x mach below)
    crosswind: 10 m/s          # the flight's crosswind (toward the east, across the northward launch)
    weighting: dynamic_pressure  # or time: each powered step by its duration (times q)
    min_mach: 0.1              # steps below (on and just off the rail) are left out
    alpha_deg: [0, 10]         # the box (source: box)
    mach: [0.2, 0.7]
    flights: 5                 # source: montecarlo: its first rows re-flown, each an equal share
    runs: fits/montecarlo/runs.csv  # the Monte Carlo's runs (snakemake montecarlo writes them)
  feasible:                    # the cases the solver can run: a grid of candidates
    alpha_deg: [0.5, 15]       # at most fit.max_alpha_deg
    mach: [0.1, 0.9]
    alpha_step_deg: 0.5
    mach_step: 0.05
  loads: [CL, CM]              # the fitted coefficients whose envelope error the next cases reduce
  discrepancy_percent: 1       # least size [%] of what no candidate represents (the cases' residual scatter when larger)
  correlation: [2.0, 0.15]     # its correlation lengths: alpha [deg], Mach
  scatter_percent: 0.5         # a CFD case's scatter [%]
  target_half_width_percent: 2 # stop when every load's envelope 95 % half-width [%] is below this

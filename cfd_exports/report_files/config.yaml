# The bundled example's second form: the same 18 cases as Fluent report files, a folder per
# case. Run it with
#   snakemake --configfile cfd_exports/report_files/config.yaml
# (these keys override config.yaml's; everything else is shared).
exports:
  manifest: cfd_exports/report_files/cases.csv
report_definitions:                # what each report file column measured
  drag-force: {kind: force, direction: wind_drag}
  lift-force: {kind: force, direction: wind_lift}
  cm-pitch: {kind: moment_coefficient, axis: [0, 1, 0], center: [0 m, 0 m, 0 m]}
fluent_reference_values:           # Fluent's defaults, which the moment coefficient used
  area: 1 m^2
  length: 1 m
  density: 1.225 kg/m^3
  velocity: 1 m/s
convergence:
  window: 200
  max_relative_drift: 0.005

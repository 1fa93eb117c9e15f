# tvcaero configuration: every key is described in workflow/schemas/config.schema.yaml and in
# the README. Dimensional values are strings with units (any unit pint knows).
exports:
  manifest: cfd_exports/cases.csv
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

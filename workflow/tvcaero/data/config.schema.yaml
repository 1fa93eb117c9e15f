$schema: "https://json-schema.org/draft/2020-12/schema"
title: tvcaero pipeline configuration (config.yaml)
description: >-
  Every key of config.yaml. Dimensional values are strings with units, read with pint
  ("0.5 ft^2", "101325 Pa"); unknown keys are errors.
type: object
additionalProperties: false
required: [exports, reference, geometry]
$defs:
  unit_vector:
    type: array
    items: {type: number}
    minItems: 3
    maxItems: 3
  direction:
    description: wind_drag or wind_lift (the case's own wind axes at its alpha), or a fixed vector in the export's frame.
    oneOf:
      - enum: [wind_drag, wind_lift]
      - $ref: "#/$defs/unit_vector"
  report_definition:
    type: object
    additionalProperties: false
    required: [kind]
    properties:
      kind:
        enum: [force, force_coefficient, moment, moment_coefficient]
        description: What the report definition measured; coefficients are turned back into loads with fluent_reference_values.
      direction:
        $ref: "#/$defs/direction"
        description: The force's direction (force kinds only).
      axis:
        $ref: "#/$defs/unit_vector"
        description: The moment's axis in the export's frame (moment kinds only).
      center:
        type: array
        description: The moment centre in the export's coordinates [length] (moment kinds only).
        items: {$ref: "#/$defs/quantity"}
        minItems: 3
        maxItems: 3
  grid_axis:
    type: object
    additionalProperties: false
    required: [min, max, step]
    properties:
      min: {type: number, description: First grid value.}
      max: {type: number, description: Last grid value; max - min must be a whole number of steps.}
      step: {type: number, exclusiveMinimum: 0, description: Grid spacing.}
  quantity:
    type: string
    description: A number followed by a unit, e.g. "0.5 ft" or "101325 Pa".
    pattern: "^\\s*[-+]?(\\d+\\.?\\d*|\\.\\d+)([eE][-+]?\\d+)?\\s*\\S.*$"
properties:
  exports:
    type: object
    description: Where the Fluent exports are and how they relate to the rocket.
    additionalProperties: false
    required: [manifest, half_domain, frame]
    properties:
      manifest:
        type: string
        description: Path of cases.csv (columns file, alpha_deg, mach, optional pressure_pa, temperature_k), relative to the working directory.
      allow_outside:
        type: boolean
        default: false
        description: >-
          Accept manifest entries outside the manifest's folder (../, absolute paths, symbolic
          links out of it). Off by default, so that a manifest reads only the exports beside it.
      report_files:
        type: object
        description: How the Fluent report files of a case are recognised.
        additionalProperties: false
        default: {}
        properties:
          pattern:
            type: string
            minLength: 1
            default: "*.out"
            description: >-
              Shell pattern (fnmatch, case-sensitive) of a report file's name. Only files that
              match are read as report files; a report file that does not match (a
              lift-rfile.out.bak) stops the run, and every other file is read as a Forces
              report or transcript.
      su2:
        type: object
        description: How the configuration file of an SU2 history is found.
        additionalProperties: false
        default: {}
        properties:
          config:
            type: [string, "null"]
            minLength: 1
            default: null
            description: >-
              Path of every SU2 history's .cfg, from the history's folder (e.g. su2.cfg or
              ../common/run.cfg). Null (the default): the .cfg of the history's name beside it,
              else the one .cfg beside it.
      openfoam:
        type: object
        description: How OpenFOAM cases (forces / forceCoeffs function-object output) are read.
        additionalProperties: false
        default: {}
        properties:
          function_object:
            type: [string, "null"]
            minLength: 1
            default: null
            description: >-
              The function object to read (its folder name under postProcessing/) where a case
              has several; optional when each case has one.
          reference_values:
            type: object
            description: >-
              Fallback reference values of forceCoeffs files, used only where neither the
              file's header nor the function object's dictionary in the case's system/ gives
              them (rhoInf is never in a header).
            default: {}
            propertyNames:
              enum: [rhoInf, magUInf, Aref, lRef, CofR, liftDir, dragDir, pitchAxis]
            additionalProperties:
              description: >-
                rhoInf [density], magUInf [velocity], Aref [area], lRef [length]: quantities;
                CofR: a point [length] x3; liftDir, dragDir, pitchAxis: unit vectors.
              oneOf:
                - $ref: "#/$defs/quantity"
                - type: array
                  items: {$ref: "#/$defs/quantity"}
                  minItems: 3
                  maxItems: 3
                - $ref: "#/$defs/unit_vector"
      half_domain:
        type: boolean
        description: >-
          True if the CFD model was cut at the symmetry plane. In-plane forces and the
          pitching moment are doubled; the out-of-plane force and the roll and yaw moments
          cancel on the full rocket and are dropped.
      frame:
        type: object
        description: Unit vectors in the export's coordinates.
        additionalProperties: false
        required: [freestream_at_zero_alpha, lift_at_zero_alpha]
        properties:
          freestream_at_zero_alpha:
            $ref: "#/$defs/unit_vector"
            description: Flow direction at alpha = 0 (the nose points against it).
          lift_at_zero_alpha:
            $ref: "#/$defs/unit_vector"
            description: Lift direction at alpha = 0; positive alpha tilts the flow toward it.
  freestream:
    type: object
    description: Freestream state of every case unless its manifest row overrides it. Defaults are sea level (the paper).
    additionalProperties: false
    default: {}
    properties:
      pressure:
        $ref: "#/$defs/quantity"
        description: Static pressure p [pressure].
        default: 101325 Pa
      temperature:
        $ref: "#/$defs/quantity"
        description: Static temperature T [temperature].
        default: 288.15 K
      gamma:
        type: number
        exclusiveMinimum: 1
        maximum: 1.67
        description: Ratio of specific heats [-]; a perfect gas has 1 < gamma <= 5/3 (monatomic).
        default: 1.4
      gas_constant:
        $ref: "#/$defs/quantity"
        description: Specific gas constant R [J/(kg*K)].
        default: 287.05 J/(kg*K)
  reference:
    type: object
    description: Reference quantities of every coefficient.
    additionalProperties: false
    required: [area, length, moment_center]
    properties:
      area:
        $ref: "#/$defs/quantity"
        description: S_ref [area], the paper's combined planform area of two fins; between 1e-12 and 1e12 m^2.
      length:
        $ref: "#/$defs/quantity"
        description: d [length], the reference body diameter; between 1e-6 and 1e6 m.
      moment_center:
        type: array
        description: The point C_M is taken about (the CG with a full motor), in the export's coordinates [length].
        items: {$ref: "#/$defs/quantity"}
        minItems: 3
        maxItems: 3
  geometry:
    type: object
    description: >-
      The fin set and mass properties the damping terms (paper Section IV, Eqs 7-14) are
      computed from. Lengths are strings with units.
    additionalProperties: false
    required: [fin_count, root_chord, tip_chord, span, leading_edge_sweep_length,
               body_radius_at_fins, fin_trailing_edge_from_nose, nose_tip]
    properties:
      fin_count:
        type: integer
        minimum: 1
        description: N, the number of fins (equally spaced) [-].
      root_chord:
        $ref: "#/$defs/quantity"
        description: c_r, fin root chord [length].
      tip_chord:
        $ref: "#/$defs/quantity"
        description: c_t, fin tip chord [length]; 0 for a delta fin.
      span:
        $ref: "#/$defs/quantity"
        description: s, span of one fin from root to tip [length].
      leading_edge_sweep_length:
        $ref: "#/$defs/quantity"
        description: x_t, axial distance from the root leading edge to the tip leading edge [length].
      body_radius_at_fins:
        $ref: "#/$defs/quantity"
        description: r_t, body-tube radius at the fins [length].
      fin_trailing_edge_from_nose:
        $ref: "#/$defs/quantity"
        description: x_l, distance from the nose tip to the fins' root trailing edge [length].
      fin_thickness:
        $ref: "#/$defs/quantity"
        description: >-
          Fin thickness at its thickest chord station [length]; needed by the CFD set-up
          (cfd block), which builds the fins' surface.
      fin_section:
        enum: [flat, wedge]
        description: >-
          The fins' section for the CFD surface: flat (constant thickness, square edges) or
          wedge (sharp leading edge, thickness growing linearly to fin_thickness at a blunt
          trailing edge).
      fin_roll:
        $ref: "#/$defs/quantity"
        description: >-
          Angle of the first fin about the body axis from the lift direction at zero alpha
          [angle]; the others follow every 360/fin_count degrees. 45 deg puts a four-fin set
          in the x configuration, no fin in the pitch plane (the half model's symmetry plane). Default 45 deg.
      body:
        type: object
        description: >-
          The body of revolution (nose, cylinder, optional boattail), along the flow at zero
          alpha from nose_tip: drives the CFD surface and the Barrowman estimate of the centre
          of pressure. Optional unless the cfd block is set.
        additionalProperties: false
        required: [nose_shape, nose_length, length, diameter]
        properties:
          nose_shape:
            enum: [cone, tangent_ogive, von_karman]
            description: The nose profile (tvcaero.aero.shape cites each formula).
          nose_length:
            $ref: "#/$defs/quantity"
            description: Nose length from the tip to the start of the cylinder [length].
          length:
            $ref: "#/$defs/quantity"
            description: Body length from the nose tip to the base [length].
          diameter:
            $ref: "#/$defs/quantity"
            description: Cylinder diameter [length]; twice geometry.body_radius_at_fins.
          boattail_length:
            $ref: "#/$defs/quantity"
            description: Length of a conical boattail ending at the base [length]; absent or 0 for none.
          aft_diameter:
            $ref: "#/$defs/quantity"
            description: Base diameter at the end of the boattail [length].
      nose_tip:
        type: array
        description: >-
          The nose tip in the export's coordinates [length]. x_CG, the distance from the nose
          tip to the CG with a full motor, is derived from it: (reference.moment_center -
          nose_tip) . exports.frame.freestream_at_zero_alpha; the moment centre must lie on that
          axis, aft of the nose tip. (geometry.cg_from_nose of older configs is refused with the
          nose_tip that gives the same x_CG.)
        items: {$ref: "#/$defs/quantity"}
        minItems: 3
        maxItems: 3
  damping:
    type: object
    description: Choices the corrected damping formulas leave open (docs/damping-formulas.md).
    additionalProperties: false
    default: {}
    properties:
      fin_count_factor:
        type: boolean
        default: true
        description: >-
          Multiply the single-fin lift slope (Eq 11) by N/2, the fins' worth that lift in the
          pitch plane for N >= 3 equally spaced fins. The paper's Eq 11 as printed is one fin.
      body_interference:
        type: boolean
        default: true
        description: >-
          Multiply the fin lift slope by the body-interference factor 1 + r_t/(s + r_t)
          (Barrowman; OpenRocket techdoc Eq 3.56), which the paper omits.
  report_definitions:
    type: object
    description: >-
      What each Fluent report-file column measured (a report file does not say), by report
      definition name; per-zone columns name(zone) are summed. Columns not listed are logged
      and ignored.
    default: {}
    additionalProperties: {$ref: "#/$defs/report_definition"}
  fluent_reference_values:
    type: object
    description: >-
      The reference values Fluent normalised its coefficients with (Report > Reference
      Values); needed only when a report definition is a coefficient.
    additionalProperties: false
    required: [area, length, density, velocity]
    properties:
      area: {$ref: "#/$defs/quantity", description: "Fluent's reference area [area]."}
      length: {$ref: "#/$defs/quantity", description: "Fluent's reference length [length]."}
      density: {$ref: "#/$defs/quantity", description: "Fluent's reference density [density]."}
      velocity: {$ref: "#/$defs/quantity", description: "Fluent's reference velocity [velocity]."}
  convergence:
    type: object
    description: The iteration window of report-file histories and the convergence check.
    additionalProperties: false
    default: {}
    properties:
      window:
        type: integer
        minimum: 2
        default: 200
        description: Average over the last N iterations or time steps [-].
      max_relative_drift:
        type: number
        exclusiveMinimum: 0
        default: 0.005
        description: Largest allowed change of the window mean between its two halves, relative to the case's load scale [-].
      on_failure:
        enum: [stop, warn]
        default: stop
        description: stop the run on an unconverged case, or keep it, flagged in fits/cases.csv and drawn with a distinct marker.
  tables:
    type: object
    description: The regular Mach x alpha grid of the lookup tables in fits/tables/ (negative alpha by symmetry); at most 10^6 cells.
    additionalProperties: false
    default: {}
    properties:
      alpha_deg:
        $ref: "#/$defs/grid_axis"
        description: Angle-of-attack axis [deg].
        default: {min: -5, max: 5, step: 0.5}
      mach:
        $ref: "#/$defs/grid_axis"
        description: Mach axis [-]; below 1.
        default: {min: 0.2, max: 0.7, step: 0.05}
  model:
    type: object
    description: What the evaluator (AeroModel, the tables, the RocketPy surface) may be used for.
    additionalProperties: false
    default: {}
    properties:
      max_mach:
        type: number
        exclusiveMinimum: 0
        exclusiveMaximum: 1
        default: 0.9
        description: >-
          The highest Mach number the model is evaluated at [-], written into
          fits/coefficients.json (validity.max_mach). AeroModel refuses a higher Mach, the
          lookup-table grid (tables.mach.max) must not pass it, and a fit whose Prandtl-Glauert
          denominator B + sqrt(1 - M^2) is zero at or below it is refused. Below 1: the models
          are subsonic.
  fit:
    type: object
    description: How the models are fitted to the cases and what a fit must achieve to be published.
    additionalProperties: false
    default: {}
    properties:
      models:
        type: object
        description: >-
          The model fitted to each coefficient (written to fits/coefficients.json as model and
          formula): a built-in candidate (CL and CM paper, karman_tsien, laitone; CD paper,
          quadratic, pg_mach) or an expression in alpha [deg] and mach whose other names are
          parameters, e.g. "A*alpha/(B + sqrt(1 - mach**2))". Every run also fits all built-in
          candidates and writes fits/model_comparison.csv and .md; the selected model is the one
          given here.
        additionalProperties: false
        default: {}
        properties:
          CL:
            type: string
            minLength: 1
            default: paper
            description: The C_L model, paper (Eq 3), karman_tsien, laitone or an expression.
          CD:
            type: string
            minLength: 1
            default: paper
            description: The C_D model, paper (Eq 4), quadratic, pg_mach or an expression.
          CM:
            type: string
            minLength: 1
            default: paper
            description: The C_M model, paper (Eq 6), karman_tsien, laitone or an expression.
      model_form_percent:
        type: number
        minimum: 0
        default: 0
        description: >-
          The model-form uncertainty [%] of the prediction band of a new CFD case (beside the
          cases' residual scatter): a relative standard deviation inside the fitted range of
          alpha and Mach, growing outside it by 1 + g, g the distance outside in units of the
          fitted range (fits/coefficients.json, prediction; docs/uncertainty.md). 0: none.
      selection:
        type: object
        description: >-
          The selection rule between the configured model (fit.models) and the other built-in
          candidates of fits/model_comparison.md, which states the outcome and why.
        additionalProperties: false
        default: {}
        properties:
          min_delta_aicc:
            type: number
            minimum: 0
            default: 2
            description: >-
              Another candidate replaces the configured model only if its AICc is lower by
              more than this and its exact leave-one-out MRE is lower too (a very large value,
              such as 1e9, keeps the configured model always).
      max_alpha_deg:
        type: number
        exclusiveMinimum: 0
        maximum: 90
        default: 15
        description: >-
          The largest |alpha| [deg] a case may have: the paper's forms (Eqs 3, 4, 6) are
          small-angle models, linear in alpha (C_M with a quadratic term). The manifest refuses a
          row beyond it, naming its line (a typo such as 400 for 4.00?).
      quality:
        type: object
        description: >-
          The quality gate of each fit, checked before anything is published. A fit whose mean
          relative error exceeds max_mre_percent stops the run, naming the cases with the
          largest leave-one-out errors (the likely outliers), or, with on_failure warn, is
          published flagged in fits/coefficients.json (quality) and the log.
        additionalProperties: false
        default: {}
        properties:
          max_mre_percent:
            type: number
            exclusiveMinimum: 0
            default: 5
            description: The largest mean relative error [%] a published fit may have (the MRE of fits/regression_table.md).
          on_failure:
            enum: [stop, warn]
            default: stop
            description: stop the run when a fit exceeds max_mre_percent, or publish it flagged.
          outlier_false_alarm:
            type: number
            exclusiveMinimum: 0
            exclusiveMaximum: 1
            default: 0.005
            description: >-
              The per-case outlier test (externally studentised leave-one-out residual on the
              relative scale, Bonferroni threshold over every case tested): the probability
              that a run on clean data stops at it. A case beyond the threshold stops the run
              (or, with on_failure warn, is published flagged), named with its file, alpha,
              Mach, value and what the other cases predict.
  cfd:
    type: object
    description: >-
      The OpenFOAM run matrix set up and run by the workflow (snakemake cfd; docs/cfd.md):
      the surface from geometry, one mesh for the matrix, one case per (alpha, Mach) of the
      matrix at the freestream block's pressure and temperature, with function objects written
      from reference. The case folders are the manifest's exports (exports.manifest is written
      from the matrix). Absent: the exports come from elsewhere and no CFD is run.
    additionalProperties: false
    required: [alpha_deg, mach]
    properties:
      alpha_deg:
        type: array
        items: {type: number}
        minItems: 1
        description: The matrix's angles of attack [deg].
      mach:
        type: array
        items: {type: number, exclusiveMinimum: 0, exclusiveMaximum: 1}
        minItems: 1
        description: The matrix's Mach numbers [-]; every alpha is run at every Mach.
      points:
        type: array
        default: []
        description: >-
          Single cases beyond the product alpha_deg x mach, on the same mesh and numerics: the
          cases tvcaero suggest proposed that the user accepted (docs/design.md, "Running the
          suggestions"). Each joins the manifest and the fits after the product's cases, in
          this order.
        items:
          type: object
          additionalProperties: false
          required: [alpha_deg, mach]
          properties:
            alpha_deg: {type: number, description: "The case's angle of attack [deg]."}
            mach: {type: number, exclusiveMinimum: 0, exclusiveMaximum: 1, description: "The case's Mach number [-]."}
      cases:
        type: string
        default: openfoam
        description: Folder of the case folders, from the manifest's folder.
      experiment:
        type: ["null", string]
        default: null
        description: >-
          A CSV of measurements (columns quantity, mach, value, uncertainty, source_key,
          how_obtained, note; quantities CN_alpha, x_cp, CD0, Clp), from the manifest's folder:
          snakemake cfd then writes validation.md and validation.csv beside the manifest, the
          fitted CFD model against it and against the Barrowman and damping estimates. null: no
          comparison.
      template:
        type: ["null", string]
        default: null
        description: >-
          A folder of case files (0/, constant/, system/) that replace the built-in template's
          files of the same path (tvcaero/cfd/template); placeholders @name are filled in
          (docs/cfd.md lists them). null: the built-in template.
      mesh:
        type: object
        additionalProperties: false
        default: {}
        description: >-
          The background box (blockMesh) and the snappyHexMesh refinement. Sizes of the box in
          body lengths; level scales every cell by 1/ratio**level (the grid study's levels).
        properties:
          upstream: {type: number, exclusiveMinimum: 0, default: 8, description: "Box ahead of the nose tip [body lengths]."}
          downstream: {type: number, exclusiveMinimum: 0, default: 16, description: "Box aft of the base [body lengths]."}
          radial: {type: number, exclusiveMinimum: 0, default: 8, description: "Box half-height and width from the axis [body lengths]."}
          background_cell: {$ref: "#/$defs/quantity", description: "Background cell size at level 0 [length]; default 8 body diameters."}
          surface_level: {type: array, items: {type: integer, minimum: 0}, minItems: 2, maxItems: 2, default: [5, 6], description: "snappyHexMesh (min max) refinement level at the body."}
          fin_level: {type: integer, minimum: 0, default: 7, description: "snappyHexMesh refinement level at the fins."}
          feature_level: {type: integer, minimum: 0, default: 7, description: "snappyHexMesh refinement level at the feature edges."}
          wake_level: {type: integer, minimum: 0, default: 4, description: "Refinement level in a box around the body and one body length of wake."}
          level: {type: integer, default: 0, description: "Grid level of the matrix's mesh."}
          ratio: {type: number, exclusiveMinimum: 1, default: 1.4142135623730951, description: "Refinement ratio between grid levels (Roache's r)."}
      solver:
        type: object
        additionalProperties: false
        default: {}
        description: >-
          rhoSimpleFoam's iterations and residual target, the solve jobs' cores and cluster
          resources, and the turbulence model with its freestream values.
        properties:
          iterations: {type: integer, minimum: 1, default: 400, description: "SIMPLE iterations of every case."}
          residual: {type: number, exclusiveMinimum: 0, default: 1.0e-5, description: "Initial-residual target of every equation; the case stops early when all are below."}
          threads: {type: integer, minimum: 1, default: 1, description: "Cores of a solve job; above 1, decomposePar and mpirun -np threads."}
          mem_mb: {type: integer, minimum: 1, default: 2000, description: "Memory of a solve job [MB] (cluster resources)."}
          runtime: {type: integer, minimum: 1, default: 60, description: "Wall time of a solve job [min] (cluster resources)."}
          turbulence: {enum: [kOmegaSST, laminar], default: kOmegaSST, description: "RANS model (kOmegaSST with Spalding wall functions) or laminar."}
          intensity: {type: number, exclusiveMinimum: 0, default: 0.001, description: "Freestream turbulence intensity I [-] (k = 1.5 (I V)^2)."}
          viscosity_ratio: {type: number, exclusiveMinimum: 0, default: 1, description: "Freestream eddy-viscosity ratio mu_t/mu [-] (omega = rho k / (mu ratio))."}
      grid_study:
        type: object
        additionalProperties: false
        description: >-
          One case solved on three grid levels (snakemake cfd_grid): Roache's grid
          convergence index of its coefficients.
        required: [alpha_deg, mach]
        properties:
          alpha_deg: {type: number, description: "The case's angle of attack [deg]."}
          mach: {type: number, exclusiveMinimum: 0, exclusiveMaximum: 1, description: "The case's Mach number [-]."}
          levels: {type: array, items: {type: integer}, minItems: 3, maxItems: 3, default: [-1, 0, 1], description: "Coarse, medium, fine grid levels."}
  montecarlo:
    type: object
    description: >-
      The Monte Carlo of the closed-loop flight (snakemake montecarlo, tvcaero montecarlo
      --config; docs/montecarlo.md): how many flights, in chunks of how many (one Snakemake job
      each), the seed, the wind's surface roughness and the dispersion of each input.
    additionalProperties: false
    default: {}
    properties:
      flights: {type: integer, minimum: 1, default: 100, description: Number of flights N.}
      chunk: {type: integer, minimum: 1, default: 50, description: Flights per job (one process each).}
      seed: {type: integer, minimum: 0, default: 1, description: The seed of every draw (flight i draws from SeedSequence(seed, spawn_key=(i,))).}
      roughness:
        $ref: "#/$defs/quantity"
        description: Surface roughness z0 of MIL-F-8785C's log-law wind shear (default 0.15 ft).
      dispersions:
        type: object
        description: >-
          Any of wind_speed (at 20 ft), wind_toward, gust_amplitude, gust_toward, gust_onset,
          gust_half_duration, impulse, burn_time, dry_mass, inertia, actuator_lag, rate_limit
          (relative: a fraction or "1 %"), cg (offset, aft), misalignment_pitch,
          misalignment_yaw; each {distribution: normal, sigma: X[, mean: X]} or
          {distribution: uniform, low: X, high: X}, X with a unit; unlisted ones keep their
          defaults (docs/montecarlo.md).
        default: {}
        additionalProperties:
          type: object
          additionalProperties: false
          required: [distribution]
          properties:
            distribution: {enum: [normal, uniform]}
            mean: {type: [string, number]}
            sigma: {type: [string, number]}
            low: {type: [string, number]}
            high: {type: [string, number]}
  design:
    type: object
    description: >-
      Where to run the next CFD cases (tvcaero envelope, tvcaero suggest, snakemake suggest;
      docs/design.md): the envelope where the model is used, the feasible cases, the loads
      whose error counts, the discrepancy the candidates cannot represent and the stopping
      target.
    additionalProperties: false
    default: {}
    properties:
      envelope:
        type: object
        additionalProperties: false
        default: {}
        description: Where the model is used (tvcaero envelope), a flight or a box.
        properties:
          source:
            enum: [flight, montecarlo, box]
            default: flight
            description: >-
              flight: the example's closed-loop TVC flight (JSBSim) in a crosswind, its powered
              phase; montecarlo: the first `flights` flights of the Monte Carlo (`runs`),
              re-flown, their powered phases pooled, each flight an equal share; box: a
              uniform grid over alpha_deg x mach.
          crosswind: {$ref: "#/$defs/quantity", default: "10 m/s", description: The flight's crosswind (toward the east, across the northward launch).}
          weighting: {enum: [time, dynamic_pressure], default: dynamic_pressure, description: "Each step of the flight weighted by its duration, or by its duration times the dynamic pressure."}
          min_mach: {type: number, minimum: 0, exclusiveMaximum: 1, default: 0.1, description: Steps below this Mach (on and just off the rail) are left out.}
          alpha_deg: {type: array, items: {type: number, minimum: 0}, minItems: 2, maxItems: 2, default: [0, 10], description: "The box's alpha range [deg] (source: box)."}
          mach: {type: array, items: {type: number, minimum: 0, exclusiveMaximum: 1}, minItems: 2, maxItems: 2, default: [0.2, 0.7], description: "The box's Mach range (source: box)."}
          flights: {type: integer, minimum: 1, default: 5, description: "How many of the Monte Carlo's flights, its first rows, are re-flown (source: montecarlo; each takes seconds)."}
          runs: {type: string, minLength: 1, default: fits/montecarlo/runs.csv, description: "The Monte Carlo's runs.csv (source: montecarlo; snakemake montecarlo writes it)."}
      feasible:
        type: object
        additionalProperties: false
        default: {}
        description: The cases the solver can run, a grid of candidates.
        properties:
          alpha_deg: {type: array, items: {type: number, exclusiveMinimum: 0}, minItems: 2, maxItems: 2, default: [0.5, 15], description: "alpha range [deg] (at most fit.max_alpha_deg)."}
          mach: {type: array, items: {type: number, exclusiveMinimum: 0, exclusiveMaximum: 1}, minItems: 2, maxItems: 2, default: [0.1, 0.9], description: The Mach range.}
          alpha_step_deg: {type: number, exclusiveMinimum: 0, default: 0.5, description: "The candidates' alpha step [deg]."}
          mach_step: {type: number, exclusiveMinimum: 0, default: 0.05, description: "The candidates' Mach step."}
      loads:
        type: array
        items: {enum: [CL, CD, CM]}
        minItems: 1
        uniqueItems: true
        default: [CL, CM]
        description: The fitted coefficients whose envelope error the next cases reduce.
      discrepancy_percent: {type: number, exclusiveMinimum: 0, default: 1, description: "The least standard deviation [%] of what no candidate model represents, relative to the load (the cases' relative residual scatter about the fits when larger)."}
      correlation: {type: array, items: {type: number, exclusiveMinimum: 0}, minItems: 2, maxItems: 2, default: [2.0, 0.15], description: "The discrepancy's correlation lengths: alpha [deg], Mach."}
      scatter_percent: {type: number, minimum: 0, default: 0.5, description: "A CFD case's scatter about the truth [%] (iterative and discretisation error)."}
      target_half_width_percent: {type: number, exclusiveMinimum: 0, default: 2, description: "Stop when every load's envelope 95 % half-width [%] is below this."}
      fit_weighting:
        enum: [none, envelope]
        default: none
        description: >-
          The fit the design is for. none: the paper's unweighted least squares, the fit the
          pipeline publishes. envelope: least squares weighted by each case's share of the
          envelope (its nearest envelope points' weight, 5 % spread evenly), which targets the
          loads' error over the envelope but is not what the pipeline's fit block makes
          (docs/design.md, "The fit the design is for").

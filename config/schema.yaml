$schema: "https://json-schema.org/draft/2020-12/schema"
description: configuration of the tether reproduction workflow
type: object
definitions:
  positive: {type: number, exclusiveMinimum: 0}
properties:
  run:
    description: name of the run directory data/<run>/ that receives every output
    type: string
    pattern: "^[A-Za-z0-9][A-Za-z0-9_-]*$"
  steady:
    description: settings of every `tether steady` job
    type: object
    properties:
      # the accepted ranges of the matching `tether steady` options (tether.cli.steady)
      order: {type: integer, minimum: 6, maximum: 32}
      mesh_tol: {type: number, minimum: 1.0e-16, maximum: 1.0e-3}
      tol: {type: number, minimum: 1.0e-16, maximum: 1.0e-3}
      max_panels: {type: integer, minimum: 12, maximum: 1000}
      bo_step: {type: number, exclusiveMinimum: 0, maximum: 5000}
      # optional: the thin-tether settings of config/range.yaml (tether steady
      # --thin-tethers, --predictor, --max-bo-step, --max-bo-step-fraction,
      # --path-mesh-tol, --residual-target)
      thin_tethers: {type: boolean}
      predictor: {enum: [secant, aligned]}
      max_bo_step: {type: number, exclusiveMinimum: 0, maximum: 5000}
      max_bo_step_fraction: {type: number, exclusiveMinimum: 0, maximum: 1}
      path_mesh_tol: {type: number, minimum: 1.0e-16, maximum: 1.0e-3}
      residual_target: {type: number, minimum: 1.0e-16, maximum: 1.0e-3}
    required: [order, mesh_tol, tol, max_panels, bo_step]
    additionalProperties: false
  chains:
    description: continuation chains, one per excess area; each Bo is one job
    type: array
    minItems: 1
    items:
      type: object
      properties:
        delta: {$ref: "#/definitions/positive"}
        bo:
          type: array
          minItems: 1
          items: {type: number, minimum: 0}
      required: [delta, bo]
      additionalProperties: false
  fig1:
    type: object
    properties:
      enabled: {type: boolean}
      delta: {$ref: "#/definitions/positive"}
      bo: {type: number, minimum: 0}
      t_end: {type: [number, "null"]}
      tol: {$ref: "#/definitions/positive"}
      dt_max: {$ref: "#/definitions/positive"}
      filter_order: {type: integer, minimum: 0}
      scheme: {enum: [ros2, ros34pw2]}
      snapshots: {type: array, items: {type: number, minimum: 0}}
      continued_t_end: {$ref: "#/definitions/positive"}
      rest_wall: {$ref: "#/definitions/positive"}
      rest_max_grid: {type: integer, minimum: 16, maximum: 4096}
    required: [enabled, delta, bo]
  fig2:
    type: object
    properties:
      delta: {$ref: "#/definitions/positive"}
      bo: {type: array, items: {type: number, minimum: 0}, minItems: 1}
    required: [delta, bo]
  fig3:
    type: object
    properties:
      top:
        type: object
        properties:
          delta: {$ref: "#/definitions/positive"}
          bo: {type: number, minimum: 0}
        required: [delta, bo]
      bottom:
        type: object
        properties:
          bo: {type: number, minimum: 0}
          delta: {type: array, items: {$ref: "#/definitions/positive"}, minItems: 1}
        required: [bo, delta]
    required: [top, bottom]
  fit:
    type: object
    properties:
      min_aspect_ratio: {type: number, minimum: 0}
      bootstrap: {type: integer, minimum: 10}
      lambda_tolerance: {$ref: "#/definitions/positive"}
      full_run_tolerance: {$ref: "#/definitions/positive"}
    required: [min_aspect_ratio, bootstrap]
  benchmarks:
    type: object
    properties:
      bie:
        type: object
        properties:
          repeats: {type: integer, minimum: 1}
          quick: {type: boolean}
        required: [repeats, quick]
        additionalProperties: false
      reach:
        type: object
        properties:
          deltas: {type: array, items: {$ref: "#/definitions/positive"}}
          bo_max: {$ref: "#/definitions/positive"}
          wall_limit: {$ref: "#/definitions/positive"}
        required: [deltas, bo_max, wall_limit]
      evolve_hard:
        type: object
        properties:
          max_wall: {$ref: "#/definitions/positive"}
          tol: {$ref: "#/definitions/positive"}
          filter_order: {type: integer, minimum: 0}
          max_grid: {type: integer, minimum: 64}
          cases:
            type: array
            items:
              type: object
              properties:
                delta: {$ref: "#/definitions/positive"}
                bo: {type: number, minimum: 0}
                t_end: {$ref: "#/definitions/positive"}
              required: [delta, bo, t_end]
              additionalProperties: false
        required: [max_wall, tol, filter_order, max_grid, cases]
        additionalProperties: false
    required: [bie]
  range:
    description: the experimental range (config/range.yaml; target `range`)
    type: object
    properties:
      sweep_table:
        description: the default run's table of states, drawn beside the range's
        type: string
      onset:
        description: the tether onset, one continuation from Bo = 0 per excess area
        type: object
        properties:
          deltas: {type: array, items: {$ref: "#/definitions/positive"}, minItems: 1}
          min_aspect_ratio: {$ref: "#/definitions/positive"}
          bo_max: {$ref: "#/definitions/positive"}
          resolution: {$ref: "#/definitions/positive"}
        required: [deltas, min_aspect_ratio, bo_max, resolution]
        additionalProperties: false
      stall_study:
        description: Delta and Bond numbers of the states the stall diagnosis reads
        type: object
        properties:
          delta: {$ref: "#/definitions/positive"}
          bo: {type: array, items: {type: number, minimum: 0}, minItems: 3}
        required: [delta, bo]
        additionalProperties: false
      checks:
        description: what every state of the range must pass
        type: object
        properties:
          residual: {$ref: "#/definitions/positive"}
          mesh_difference: {$ref: "#/definitions/positive"}
          area_volume: {$ref: "#/definitions/positive"}
          thinnest_radius: {$ref: "#/definitions/positive"}
          chain_cpu_seconds: {$ref: "#/definitions/positive"}
        required: [residual, mesh_difference, area_volume, thinnest_radius,
                   chain_cpu_seconds]
        additionalProperties: false
      asymptote_max_radius:
        description: states with r below this enter the fit of 2 r^2 gamma_j against r
        $ref: "#/definitions/positive"
    required: [sweep_table, onset, stall_study, checks, asymptote_max_radius]
    additionalProperties: false
required: [run, steady, chains, fig1, fig2, fig3, fit, benchmarks]

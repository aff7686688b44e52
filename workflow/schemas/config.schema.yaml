$schema: "https://json-schema.org/draft/2020-12/schema"
description: mfisph pipeline configuration
type: object
required: [results, runs, figures]
additionalProperties: false
properties:
  results: {type: string, minLength: 1}
  runs:
    type: array
    minItems: 1
    items:
      type: object
      required: [name, scene, dx, turbulence]
      additionalProperties: false
      properties:
        name: {type: string, pattern: "^[A-Za-z0-9_.-]+$"}
        scene: {type: string, pattern: "^[A-Za-z0-9_.-]+$"}
        dx: {type: number, exclusiveMinimum: 0, maximum: 0.1}
        turbulence: {enum: ["on", "off"]}
        t_end: {type: number, exclusiveMinimum: 0}
        times: {type: array, minItems: 1, items: {type: number, exclusiveMinimum: 0}}
  benchmark:
    type: object
    additionalProperties: false
    properties:
      extra_dx: {type: array, items: {type: number, exclusiveMinimum: 0}}
      knob_dx: {type: array, items: {type: number, exclusiveMinimum: 0}}
      cfl: {type: array, items: {type: number, exclusiveMinimum: 0}}
      ppe_rtol: {type: array, items: {type: number, exclusiveMinimum: 0}}
      scaling_dx: {type: array, minItems: 2, items: {type: number, exclusiveMinimum: 0}}
      scaling_steps: {type: integer, minimum: 1}
      ppe_dx: {type: number, exclusiveMinimum: 0}
      threads_dx: {type: number, exclusiveMinimum: 0}
      threads_steps: {type: integer, minimum: 1}
      setting_dx: {type: number, exclusiveMinimum: 0}
      setting_t_start: {type: number, minimum: 0}
      ppe_t_capture: {type: number, minimum: 0}
      ppe_systems: {type: integer, minimum: 2}
      timing_dx: {type: number, exclusiveMinimum: 0}
      timing_threads: {type: integer, minimum: 1}
      timing_repeats: {type: integer, minimum: 1}
  stress:
    type: object
    additionalProperties: false
    properties:
      dx: {type: number, exclusiveMinimum: 0}
      t_end: {type: number, exclusiveMinimum: 0}
      cfl_dx: {type: array, items: {type: number, exclusiveMinimum: 0}}
      cfl: {type: array, items: {type: number, exclusiveMinimum: 0}}
      heavy_density: {type: array, items: {type: number, exclusiveMinimum: 0}}
      jitter: {type: array, items: {type: number, minimum: 0}}
      long_t_end: {type: number, exclusiveMinimum: 0}
  validate:
    type: object
    additionalProperties: false
    properties:
      dx: {type: number, exclusiveMinimum: 0}
      t_end: {type: number, exclusiveMinimum: 0}
      heavy_density: {type: array, items: {type: number, exclusiveMinimum: 0}}
      scenes: {type: array, items: {type: string, pattern: "^[A-Za-z0-9_.-]+$"}}
  spread:
    type: object
    additionalProperties: false
    properties:
      scenes: {type: array, minItems: 1, items: {type: string, pattern: "^[A-Za-z0-9_.-]+$"}}
      dx: {type: array, items: {type: number, exclusiveMinimum: 0}}
      t_end: {type: number, exclusiveMinimum: 0}
      output_interval: {type: array, minItems: 2, items: {type: number, exclusiveMinimum: 0}}
  gallery:
    type: object
    additionalProperties: false
    properties:
      dam_break: {type: array, items: {type: number, exclusiveMinimum: 0}}
      standing_wave: {type: array, items: {type: number, exclusiveMinimum: 0}}
      internal_seiche: {type: array, items: {type: number, exclusiveMinimum: 0}}
      rayleigh_taylor: {type: array, items: {type: number, exclusiveMinimum: 0}}
      three_layer_rest: {type: array, items: {type: number, exclusiveMinimum: 0}}
  projection:
    type: object
    additionalProperties: false
    properties:
      scenes:
        type: object
        additionalProperties: {type: array, minItems: 1, items: {type: number, exclusiveMinimum: 0}}
        propertyNames: {pattern: "^[A-Za-z0-9_.-]+$"}
      still: {type: array, items: {type: string, pattern: "^[A-Za-z0-9_.-]+$"}}
      t_end:
        type: object
        additionalProperties: {type: number, exclusiveMinimum: 0}
      numerics:  # numerics overrides for every run of the study (`mfisph run --set K=V`)
        type: object
        additionalProperties: {type: [number, string, boolean]}
        propertyNames: {pattern: "^[a-z0-9_]+$"}
  surface:  # the same shape as projection:
    $ref: "#/properties/projection"
  budget:
    type: object
    additionalProperties: false
    properties:
      scene: {type: string, pattern: "^[A-Za-z0-9_.-]+$"}
      dx: {type: array, minItems: 1, items: {type: number, exclusiveMinimum: 0}}
      t_end: {type: number, exclusiveMinimum: 0}
      settle: {type: number, minimum: 0}
  figures:
    type: object
    required: [resolutions, reference, no_turbulence, ramp]
    additionalProperties: false
    properties:
      resolutions: {type: array, minItems: 1, items: {type: string}}
      reference: {type: string}
      no_turbulence: {type: string}
      ramp: {type: string}

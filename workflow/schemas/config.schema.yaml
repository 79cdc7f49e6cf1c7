$schema: "https://json-schema.org/draft/2020-12/schema"
description: r3energy configuration (config/config.yaml)
type: object
definitions:
  vec3:
    type: array
    items: {type: number}
    minItems: 3
    maxItems: 3
  range:
    type: array
    items: {type: number}
    minItems: 2
    maxItems: 2
  positive: {type: number, exclusiveMinimum: 0}
  nonneg: {type: number, minimum: 0}
  limits:
    type: object
    properties:
      velocity: {$ref: "#/definitions/positive"}
      acceleration: {$ref: "#/definitions/positive"}
      deceleration: {$ref: "#/definitions/positive"}
      jerk: {$ref: "#/definitions/positive"}
    required: [velocity, acceleration, deceleration, jerk]
    additionalProperties: false
  trajectory:
    type: object
    properties:
      kind: {enum: [joint_scurve, cartesian_scurve]}
      cycle: {$ref: "#/definitions/positive"}
      samples: {type: integer, minimum: 2, default: 300}
      limits: {$ref: "#/definitions/limits"}
    required: [kind, cycle, limits]
    allOf:
      - if: {properties: {kind: {const: joint_scurve}}}
        then:
          properties:
            reference_alpha:
              type: array
              items: {type: number}
              minItems: 2
              maxItems: 2
            home: {$ref: "#/definitions/vec3"}
            target: {$ref: "#/definitions/vec3"}
            return_at: {$ref: "#/definitions/positive"}
          required: [reference_alpha, home, target, return_at]
      - if: {properties: {kind: {const: cartesian_scurve}}}
        then:
          properties:
            waypoints:
              type: array
              items: {$ref: "#/definitions/vec3"}
              minItems: 2
            dwell: {$ref: "#/definitions/nonneg"}
          required: [waypoints, dwell]
properties:
  robot:
    type: object
    properties:
      a: {$ref: "#/definitions/vec3"}
      d: {$ref: "#/definitions/vec3"}
      alpha: {$ref: "#/definitions/vec3"}
      masses:
        type: object
        properties:
          mE1: {$ref: "#/definitions/nonneg"}
          m1: {$ref: "#/definitions/nonneg"}
          mE2: {$ref: "#/definitions/nonneg"}
          m2: {$ref: "#/definitions/nonneg"}
          mE3: {$ref: "#/definitions/nonneg"}
          mC: {$ref: "#/definitions/nonneg"}
        required: [mE1, m1, mE2, m2, mE3, mC]
        additionalProperties: false
      base_inertia: {type: number, minimum: 0, default: 0.0}
      gravity: {type: number, default: 9.81}
    required: [a, d, alpha, masses]
    additionalProperties: false
  trajectories:
    type: object
    minProperties: 1
    propertyNames: {pattern: "^[A-Za-z0-9_-]+$"}
    additionalProperties: {$ref: "#/definitions/trajectory"}
  path:
    type: object
    default: {}
    properties:
      max_step: {type: number, exclusiveMinimum: 0, maximum: 3.2, default: 0.25}
      min_hadamard: {type: number, minimum: 0, maximum: 1, default: 1.0e-3}
    additionalProperties: false
  sweep:
    type: object
    default: {}
    properties:
      alpha1: {$ref: "#/definitions/range", default: [-3.1415926536, 3.1415926536]}
      alpha2: {$ref: "#/definitions/range", default: [-3.1415926536, 3.1415926536]}
      grid:
        type: array
        items: {type: integer, minimum: 2}
        minItems: 2
        maxItems: 2
        default: [100, 100]
      objective: {enum: [absolute, signed, motoring], default: absolute}
required: [robot, trajectories]

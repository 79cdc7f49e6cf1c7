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
  vec3pos:
    type: array
    items: {type: number, exclusiveMinimum: 0}
    minItems: 3
    maxItems: 3
  vec3nonneg:
    type: array
    items: {type: number, minimum: 0}
    minItems: 3
    maxItems: 3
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
      min_condition: {type: number, minimum: 0, maximum: 1, default: 1.0e-3}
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
  rig:
    type: object
    properties:
      seed: {type: integer, minimum: 0}
      servo_rate: {type: number, minimum: 200, default: 1000}
      cycles_per_run: {type: integer, minimum: 1, default: 5}
      settle: {type: number, minimum: 0, default: 0.5}
      axes:
        type: object
        properties:
          gear_ratio: {$ref: "#/definitions/vec3pos"}
          encoder_counts_per_rev:
            type: array
            items: {type: integer, minimum: 1}
            minItems: 3
            maxItems: 3
          torque_constant: {$ref: "#/definitions/vec3pos"}
          continuous_current: {$ref: "#/definitions/vec3pos"}
          rotor_inertia: {$ref: "#/definitions/vec3nonneg"}
          coulomb_friction: {$ref: "#/definitions/vec3nonneg"}
          viscous_friction: {$ref: "#/definitions/vec3nonneg"}
          gear_efficiency:
            type: array
            items: {type: number, exclusiveMinimum: 0, maximum: 1}
            minItems: 3
            maxItems: 3
          torque_limit: {$ref: "#/definitions/vec3pos"}
        required: [gear_ratio, encoder_counts_per_rev, torque_constant, continuous_current,
                   rotor_inertia, coulomb_friction, viscous_friction, gear_efficiency, torque_limit]
        additionalProperties: false
      controller:
        type: object
        properties:
          bandwidth_hz: {$ref: "#/definitions/positive"}
          damping: {$ref: "#/definitions/positive"}
          integral_hz: {$ref: "#/definitions/nonneg"}
          velocity_window: {type: integer, minimum: 1}
          velocity_filter_hz: {$ref: "#/definitions/positive"}
          torque_filter_hz: {$ref: "#/definitions/positive"}
        required: [bandwidth_hz, damping, integral_hz, velocity_window, velocity_filter_hz, torque_filter_hz]
        additionalProperties: false
      variation:
        type: object
        properties:
          friction_drift: {$ref: "#/definitions/nonneg"}
          start_jitter: {$ref: "#/definitions/nonneg"}
        required: [friction_drift, start_jitter]
        additionalProperties: false
      noise:
        type: object
        properties:
          torque_percent: {$ref: "#/definitions/nonneg"}
        required: [torque_percent]
        additionalProperties: false
      logger:
        type: object
        properties:
          interval_ms:
            type: array
            items: {type: integer, minimum: 1}
            minItems: 2
            maxItems: 2
          mean_interval_ms: {$ref: "#/definitions/positive"}
          lead: {$ref: "#/definitions/range"}
          tail: {$ref: "#/definitions/range"}
          host_start_ms: {$ref: "#/definitions/range"}
          quantize: {type: boolean}
        required: [interval_ms, mean_interval_ms, lead, tail, host_start_ms, quantize]
        additionalProperties: false
      signal_sets:
        type: array
        minItems: 1
        items:
          type: array
          minItems: 1
          maxItems: 4
          items: {type: string, pattern: "^AXIS[0-2] (position|velocity|torque)$"}
      sessions:
        type: object
        propertyNames: {pattern: "^[A-Za-z0-9_-]+$"}
        additionalProperties:
          type: object
          properties:
            alpha: {type: array, items: {type: number}, minItems: 2, maxItems: 2}
            trajectory: {type: string}
          required: [alpha, trajectory]
          additionalProperties: false
    required: [seed, axes, controller, variation, noise, logger, signal_sets, sessions]
    additionalProperties: false
  signal:
    type: object
    default: {}
    properties:
      resample_hz: {type: number, exclusiveMinimum: 0, default: 200.0}
      interpolation: {enum: [linear, pchip, cubic], default: cubic}
      max_gap_ms: {type: number, exclusiveMinimum: 0, default: 100.0}
      min_quality: {type: number, minimum: 0, maximum: 1, default: 0.8}
      max_lag_s: {type: number, exclusiveMinimum: 0, default: 0.5}
    additionalProperties: false
required: [robot, trajectories]

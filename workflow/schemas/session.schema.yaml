$schema: "https://json-schema.org/draft/2020-12/schema"
description: session.yaml beside the ACR-View logs of one session (simulated or real)
type: object
definitions:
  positive: {type: number, exclusiveMinimum: 0}
  # every number in a physical range: a value outside it is a typo or a unit slip (mm for m,
  # g for kg), refused where it is read rather than carried into a model that would still run
  length: {type: number, minimum: -10, maximum: 10}
  mass: {type: number, minimum: 0, maximum: 1000}
properties:
  trajectory: {type: string, minLength: 1, description: "the trajectory of the config the robot ran"}
  robot_id:
    type: string
    pattern: "^[A-Za-z0-9_][A-Za-z0-9_.-]{0,99}$"
    default: lab
    description: "the robot the logs come from (a name by the session name rule); losses are pooled only over sessions of one robot; the simulated rig's sessions are robot simulated"
  alpha:
    description: torsion angles alpha1, alpha2 [rad] the logs were taken at
    type: array
    items: {type: number}
    minItems: 2
    maxItems: 2
  robot:
    description: optional overrides of the config's robot (a, d, masses, base_inertia)
    type: object
    default: {}
    properties:
      a: {type: array, items: {$ref: "#/definitions/length"}, minItems: 3, maxItems: 3, description: "DH link lengths [m], within ±10 m"}
      d: {type: array, items: {$ref: "#/definitions/length"}, minItems: 3, maxItems: 3, description: "DH offsets [m], within ±10 m"}
      masses:
        type: object
        description: point masses [kg] that differ from the config's
        additionalProperties: {$ref: "#/definitions/mass", description: "a mass of the config's robot.masses [kg], 0 to 1000"}
        propertyNames: {enum: [mE1, m1, mE2, m2, mE3, mC]}
      base_inertia: {type: number, minimum: 0, maximum: 1000, description: "base inertia about z0 [kg m²], 0 to 1000"}
    additionalProperties: false
  axes:
    description: AXIS0 = joint 1, AXIS1 = joint 2, AXIS2 = joint 3
    type: array
    minItems: 3
    maxItems: 3
    items:
      type: object
      description: one axis' drive train
      properties:
        gear_ratio: {type: number, minimum: 0.01, maximum: 10000, description: "motor turns per joint turn, 0.01 to 10000"}
        encoder_counts_per_rev: {type: integer, minimum: 1, maximum: 4294967296, description: "encoder counts per motor revolution, 1 to 2^32"}
        torque_constant: {type: number, minimum: 0.0001, maximum: 100, description: "N m / A at the motor, 0.0001 to 100"}
        continuous_current: {type: number, minimum: 0.001, maximum: 1000, description: "A, 0.001 to 1000"}
        gear_efficiency: {type: number, minimum: 0.05, maximum: 1, default: 1.0, description: "reducer efficiency (scales the torque reading), 0.05 to 1"}
        winding_resistance: {type: number, minimum: 0, maximum: 1000, description: "motor winding resistance [ohm] (optional, at most 1000): the copper loss R i^2 of the electrical energy"}
        velocity_delay_ms:
          description: >-
            how far the drive's actual-velocity reading lags the torque reading of the same poll
            [ms], 0 to 1000; a backward encoder difference over W servo periods of T ms lags by (W + 1) T / 2
          type: number
          minimum: 0
          maximum: 1000
          default: 0.0
      required: [gear_ratio, encoder_counts_per_rev, torque_constant, continuous_current]
      additionalProperties: false
required: [trajectory, alpha, axes]
additionalProperties: false

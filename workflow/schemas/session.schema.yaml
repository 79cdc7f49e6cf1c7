$schema: "https://json-schema.org/draft/2020-12/schema"
description: session.yaml beside the ACR-View logs of one session (simulated or real)
type: object
definitions:
  positive: {type: number, exclusiveMinimum: 0}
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
      a: {type: array, items: {type: number}, minItems: 3, maxItems: 3, description: "DH link lengths [m]"}
      d: {type: array, items: {type: number}, minItems: 3, maxItems: 3, description: "DH offsets [m]"}
      masses:
        type: object
        description: point masses [kg] that differ from the config's
        additionalProperties: {type: number, minimum: 0, description: "a mass of the config's robot.masses [kg]"}
        propertyNames: {enum: [mE1, m1, mE2, m2, mE3, mC]}
      base_inertia: {type: number, minimum: 0, description: "base inertia about z0 [kg m²]"}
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
        gear_ratio: {$ref: "#/definitions/positive", description: "motor turns per joint turn"}
        encoder_counts_per_rev: {type: integer, minimum: 1, description: "encoder counts per motor revolution"}
        torque_constant: {$ref: "#/definitions/positive", description: "N m / A at the motor"}
        continuous_current: {$ref: "#/definitions/positive", description: "A"}
        gear_efficiency: {type: number, exclusiveMinimum: 0, maximum: 1, default: 1.0, description: "reducer efficiency (scales the torque reading)"}
        winding_resistance: {type: number, minimum: 0, description: "motor winding resistance [ohm] (optional): the copper loss R i^2 of the electrical energy"}
        velocity_delay_ms:
          description: >-
            how far the drive's actual-velocity reading lags the torque reading of the same poll
            [ms]; a backward encoder difference over W servo periods of T ms lags by (W + 1) T / 2
          type: number
          minimum: 0
          default: 0.0
      required: [gear_ratio, encoder_counts_per_rev, torque_constant, continuous_current]
      additionalProperties: false
required: [trajectory, alpha, axes]
additionalProperties: false

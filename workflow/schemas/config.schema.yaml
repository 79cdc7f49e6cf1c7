$schema: "https://json-schema.org/draft/2020-12/schema"
description: >-
  r3energy configuration (config/config.yaml): the robot, the task trajectories, path following,
  the architecture sweep, the simulated rig and the signal stages. SI units throughout (m, kg, rad,
  s) unless a key says otherwise.
type: object
additionalProperties: false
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
  # the robot's numbers in a physical range (as in session.schema.yaml): outside it, a typo or a unit slip
  vec3length:
    type: array
    items: {type: number, minimum: -10, maximum: 10}
    minItems: 3
    maxItems: 3
  mass: {type: number, minimum: 0, maximum: 1000}
  limits:
    type: object
    description: jerk-limited move limits (ACR VEL/ACC/DEC/JRK), joint side (rad/s, rad/s², rad/s³) or along the path (m/s, m/s², m/s³)
    properties:
      velocity: {$ref: "#/definitions/positive", description: "peak velocity"}
      acceleration: {$ref: "#/definitions/positive", description: "peak acceleration"}
      deceleration: {$ref: "#/definitions/positive", description: "peak deceleration"}
      jerk: {$ref: "#/definitions/positive", description: "jerk"}
    required: [velocity, acceleration, deceleration, jerk]
    additionalProperties: false
  trajectory:
    type: object
    description: one task trajectory, a repeated cycle (its name is the key)
    properties:
      kind:
        description: "joint_scurve: Table I's joint moves of the reference architecture, mapped to a Cartesian path; cartesian_scurve: straight jerk-limited moves through waypoints; joint_file: the joint program a robot ran, from a file"
        enum: [joint_scurve, cartesian_scurve, joint_file]
      cycle: {$ref: "#/definitions/positive", description: "cycle time [s]"}
      samples: {type: integer, minimum: 2, default: 300, description: "samples of one cycle for the sweep's model"}
      sweep: {type: boolean, default: true, description: "false: a motion sessions run that is no task to design for (an identification program): the sweep and its report section leave it out"}
      limits: {$ref: "#/definitions/limits", description: "S-curve limits of every move (joint_scurve, cartesian_scurve)"}
      file: {type: string, minLength: 1, description: "(joint_file) CSV or Parquet of t, q1, q2, q3 [s, rad] over one cycle, t from 0 to cycle; a path relative to the working directory"}
      reference_alpha:
        description: "(joint_scurve, joint_file) alpha1, alpha2 of the reference architecture whose joint motion defines the path [rad]"
        type: array
        items: {type: number}
        minItems: 2
        maxItems: 2
      home: {$ref: "#/definitions/vec3", description: "(joint_scurve) DH joint angles at the start of the cycle [rad]"}
      target: {$ref: "#/definitions/vec3", description: "(joint_scurve) each joint's move from home, out and back [rad]"}
      return_at: {$ref: "#/definitions/positive", description: "(joint_scurve) start of the move back [s]"}
      waypoints:
        description: "(cartesian_scurve) end-point positions of the closed path [m]"
        type: array
        items: {$ref: "#/definitions/vec3"}
        minItems: 2
      dwell: {$ref: "#/definitions/nonneg", description: "(cartesian_scurve) rest after each move [s]"}
    required: [kind, cycle]
    allOf:
      - if: {properties: {kind: {const: joint_scurve}}}
        then:
          required: [reference_alpha, home, target, return_at, limits]
      - if: {properties: {kind: {const: joint_file}}}
        then:
          required: [reference_alpha, file]
      - if: {properties: {kind: {const: cartesian_scurve}}}
        then:
          required: [waypoints, dwell, limits]
properties:
  simulate:
    type: boolean
    default: true
    description: "run the simulated rig's sessions (rig.sessions) beside the measured ones under data/raw; false (snakemake --config simulate=false): the measured sessions only, no ground truth, no accuracy section"
  robot:
    type: object
    description: the 3R robot of the analytic model (distal DH, Eq. 1; point masses of Sec. 8.1)
    properties:
      a: {$ref: "#/definitions/vec3length", description: "DH link lengths a1..a3 [m], within ±10 m"}
      d: {$ref: "#/definitions/vec3length", description: "DH offsets d1..d3 [m], within ±10 m"}
      alpha: {$ref: "#/definitions/vec3", description: "DH torsion angles alpha1..alpha3 [rad] (alpha1, alpha2 are what a session or the sweep sets)"}
      masses:
        type: object
        description: point masses [kg] (Sec. 8.1, Fig. 9)
        properties:
          mE1: {$ref: "#/definitions/mass", description: "link 1, at the middle of its a-segment (0 to 1000)"}
          m1: {$ref: "#/definitions/mass", description: "servo + reducer of joint 2, at the origin of frame 1 (0 to 1000)"}
          mE2: {$ref: "#/definitions/mass", description: "link 2, at the middle of its a-segment (0 to 1000)"}
          m2: {$ref: "#/definitions/mass", description: "servo + reducer of joint 3, at the origin of frame 2 (0 to 1000)"}
          mE3: {$ref: "#/definitions/mass", description: "link 3, at the middle of its a-segment (0 to 1000)"}
          mC: {$ref: "#/definitions/mass", description: "load, at the origin of frame 3 (0 to 1000)"}
        required: [mE1, m1, mE2, m2, mE3, mC]
        additionalProperties: false
      base_inertia: {type: number, minimum: 0, maximum: 1000, default: 0.0, description: "rotational inertia of the rotating base about z0 [kg m²], 0 to 1000"}
      gravity: {type: number, minimum: -100, maximum: 100, default: 9.81, description: "gravity along -z0 [m/s²], within ±100"}
    required: [a, d, alpha, masses]
    additionalProperties: false
  trajectories:
    type: object
    description: the task trajectories by name (a session names one; the sweep runs every one)
    minProperties: 1
    propertyNames: {pattern: "^[A-Za-z0-9_-]{1,64}$", description: "a trajectory name: letters, digits, _ -, at most 64 characters"}
    additionalProperties: {$ref: "#/definitions/trajectory"}
  path:
    type: object
    description: path following (Algorithms 1, 2) for a Cartesian task and the sweep
    default: {}
    properties:
      max_step:
        type: number
        exclusiveMinimum: 0
        maximum: 3.2
        default: 0.25
        description: "largest distance [rad] of the nearest IK solution from the joint vector predicted from the previous sample; further is a branch jump (infeasible)"
      min_condition:
        type: number
        minimum: 0
        maximum: 1
        default: 1.0e-3
        description: "least inverse condition number 3 / (|J|_F |J^-1|_F) of the Jacobian (1: orthogonal); lower is a singularity (infeasible)"
    additionalProperties: false
  sweep:
    type: object
    description: the architecture sweep (Sec. 7, 8.3) of every trajectory
    default: {}
    properties:
      alpha1: {$ref: "#/definitions/range", default: [-3.1415926536, 3.1415926536], description: "domain of alpha1 [rad]"}
      alpha2: {$ref: "#/definitions/range", default: [-3.1415926536, 3.1415926536], description: "domain of alpha2 [rad]"}
      grid:
        description: points of the landscape grid along alpha1, alpha2
        type: array
        items: {type: integer, minimum: 2}
        minItems: 2
        maxItems: 2
        default: [100, 100]
      objective: {enum: [mechanical, absolute, signed, motoring, drive, electrical], default: mechanical, description: "cycle energy of the landscape, the cells' DE and Table VI: mechanical (= absolute, sum of |tau theta'|, Table V), signed (Eq. 16), motoring (only where the links are driven), drive (what the motors deliver, with the drive-train losses) or electrical (plus the copper loss)"}
      cells: {type: integer, minimum: 1, default: 4, description: "DE also runs from each of the cells x cells parts of the domain (Fig. 18: 4)"}
      de:
        type: object
        description: scipy.optimize.differential_evolution settings (vectorized)
        default: {}
        properties:
          seed: {type: integer, minimum: 0, default: 7741, description: "seed of the DE's numpy Generator"}
          popsize: {type: integer, minimum: 1, default: 20, description: "population size multiplier"}
          maxiter: {type: integer, minimum: 1, default: 300, description: "most generations"}
          tol: {$ref: "#/definitions/nonneg", default: 1.0e-4, description: "relative convergence tolerance"}
          mutation:
            description: "dithered mutation constant (low, high), each in [0, 2) (scipy's differential_evolution)"
            type: array
            items: {type: number, minimum: 0, exclusiveMaximum: 2}
            minItems: 2
            maxItems: 2
            default: [0.5, 1.0]
          recombination: {type: number, minimum: 0, maximum: 1, default: 0.7, description: "crossover probability"}
          penalty: {type: number, default: 1.0e+6, description: "objective of an infeasible architecture [J]"}
          strategy: {type: string, default: best1bin, description: "DE strategy"}
      robot:
        type: string
        pattern: "^([A-Za-z0-9_][A-Za-z0-9_.-]{0,99})?$"
        default: ""
        description: "the robot (session.yaml robot_id) whose pooled losses the drive and electrical objectives use; empty: the one robot that has measured sessions when there is exactly one, else simulated"
      objectives:
        description: "objectives whose DE optimum over the domain the sweep reports side by side: mechanical (the link's absolute energy), drive (with the drive-train losses), electrical (with the copper loss; skipped without a winding resistance)"
        type: array
        items: {enum: [mechanical, drive, electrical]}
        uniqueItems: true
        default: [mechanical, drive, electrical]
      compare:
        description: "Table VI: the two fixed architectures compared, [[alpha1, alpha2], [alpha1, alpha2]] [rad]"
        type: array
        items: {$ref: "#/definitions/range"}
        minItems: 2
        maxItems: 2
        default: [[-1.78, 3.49], [3.49, 1.78]]
      robust_tolerance_deg:
        description: "the build tolerance of the robust optimum [deg]: its whole neighbourhood of +- this in alpha1 and alpha2 is feasible and within 5 % of its energy"
        type: number
        exclusiveMinimum: 0
        maximum: 20
        default: 2.0
  drive:
    type: object
    description: the drive train between motor and link (joint side), identified per session (stage identify, in each session's job) and used by validate and the sweep
    default: {}
    additionalProperties: false
    properties:
      coulomb_speed: {$ref: "#/definitions/positive", default: 0.01, description: "joint speed [rad/s] over which the Coulomb friction's sign is smoothed (tanh): the first guess of identify, which fits it per axis from the logs' slow samples, and the value wherever it is not identified"}
      max_vif: {type: number, minimum: 1, default: 200.0, description: "variance inflation factor above which a parameter is reported not identifiable"}
      regenerative: {type: boolean, default: false, description: "true: energy the link feeds back to the drive is recovered (signed energy); false: it is dissipated (only the motoring part counts)"}
      parameters:
        type: object
        description: "joint-side values per axis that replace the identified ones in validate and the sweep"
        default: {}
        additionalProperties: false
        properties:
          rotor_inertia: {$ref: "#/definitions/vec3nonneg", description: "reflected rotor inertia N^2 Jm per axis [kg m^2]"}
          coulomb: {$ref: "#/definitions/vec3nonneg", description: "Coulomb friction N Tc per axis [N m]"}
          coulomb_speed: {$ref: "#/definitions/vec3pos", description: "joint speed over which the Coulomb friction's sign is smoothed, per axis [rad/s]"}
          viscous: {$ref: "#/definitions/vec3nonneg", description: "viscous friction N^2 B per axis [N m s/rad]"}
          efficiency:
            description: "gear efficiency per axis, in (0, 1]"
            type: array
            items: {type: number, exclusiveMinimum: 0, maximum: 1}
            minItems: 3
            maxItems: 3
      winding_resistance: {$ref: "#/definitions/vec3nonneg", description: "winding resistance per axis [ohm]: the copper loss and the electrical objective (no default)"}
  rig:
    type: object
    description: the simulated rig (pipeline simulate); nothing downstream reads its truth but the tests and the report's accuracy section
    properties:
      seed: {type: integer, minimum: 0, description: "seed of every run's numpy Generator"}
      servo_rate: {type: number, minimum: 200, maximum: 20000, default: 1000, description: "servo loop and integration rate [Hz], 200 to 20000"}
      cycles_per_run: {type: integer, minimum: 1, default: 5, description: "cycles of the trajectory in each run"}
      settle: {type: number, minimum: 0, maximum: 60, default: 0.5, description: "rest at home before anything is logged or moved [s], at most 60"}
      axes:
        type: object
        description: the drive train per axis (AXIS0 = joint 1), each a list of three
        properties:
          gear_ratio:
            description: motor turns per joint turn, 0.01 to 10000 (as in session.yaml)
            type: array
            items: {type: number, minimum: 0.01, maximum: 10000}
            minItems: 3
            maxItems: 3
          encoder_counts_per_rev:
            description: encoder counts per motor revolution
            type: array
            items: {type: integer, minimum: 1}
            minItems: 3
            maxItems: 3
          torque_constant:
            description: motor torque constant [N m / A], 0.0001 to 100
            type: array
            items: {type: number, minimum: 0.0001, maximum: 100}
            minItems: 3
            maxItems: 3
          continuous_current:
            description: "continuous current: the torque channels' 100 % [A], 0.001 to 1000"
            type: array
            items: {type: number, minimum: 0.001, maximum: 1000}
            minItems: 3
            maxItems: 3
          rotor_inertia: {$ref: "#/definitions/vec3nonneg", description: "rotor inertia at the motor [kg m²]"}
          coulomb_friction: {$ref: "#/definitions/vec3nonneg", description: "Coulomb friction at the motor [N m]"}
          viscous_friction: {$ref: "#/definitions/vec3nonneg", description: "viscous friction at the motor [N m s / rad]"}
          gear_efficiency:
            description: reducer efficiency, 0.05 to 1
            type: array
            items: {type: number, minimum: 0.05, maximum: 1}
            minItems: 3
            maxItems: 3
          torque_limit: {$ref: "#/definitions/vec3pos", description: "drive torque limit [% of continuous current]"}
          winding_resistance: {$ref: "#/definitions/vec3nonneg", description: "motor winding resistance [ohm], written into the simulated sessions' axes (the electrical objective's copper loss); none: not written"}
        required: [gear_ratio, encoder_counts_per_rev, torque_constant, continuous_current,
                   rotor_inertia, coulomb_friction, viscous_friction, gear_efficiency, torque_limit]
        additionalProperties: false
      controller:
        type: object
        description: PID per joint with velocity and acceleration feed-forward
        properties:
          bandwidth_hz: {$ref: "#/definitions/positive", description: "position loop bandwidth [Hz], tuned at the lightest joint inertia on the path"}
          damping: {$ref: "#/definitions/positive", description: "damping ratio"}
          integral_hz: {$ref: "#/definitions/nonneg", description: "integral corner [Hz]"}
          velocity_window: {type: integer, minimum: 1, description: "servo ticks of the encoder difference behind 'actual velocity'"}
          velocity_filter_hz: {$ref: "#/definitions/positive", description: "low-pass of the velocity the D term uses [Hz]"}
          torque_filter_hz: {$ref: "#/definitions/positive", description: "the drive's current loop: low-pass of the torque command [Hz]"}
        required: [bandwidth_hz, damping, integral_hz, velocity_window, velocity_filter_hz, torque_filter_hz]
        additionalProperties: false
      variation:
        type: object
        description: what changes from cycle to cycle
        properties:
          friction_drift: {$ref: "#/definitions/nonneg", description: "relative random walk of the friction per cycle"}
          start_jitter: {$ref: "#/definitions/nonneg", description: "standard deviation of each move's start [s]"}
        required: [friction_drift, start_jitter]
        additionalProperties: false
      noise:
        type: object
        description: sensor noise
        properties:
          torque_percent: {type: number, minimum: 0, maximum: 100, description: "standard deviation of the current reading [% continuous], at most 100"}
        required: [torque_percent]
        additionalProperties: false
      logger:
        type: object
        description: the ACR-View host logger
        properties:
          interval_ms:
            description: range of the host polling interval [ms]
            type: array
            items: {type: integer, minimum: 1}
            minItems: 2
            maxItems: 2
          mean_interval_ms: {$ref: "#/definitions/positive", description: "mean polling interval [ms] (about 33 records/s at 30)"}
          lead: {$ref: "#/definitions/range", description: "range of the log's start before the first cycle [s] (negative: after it)"}
          tail: {$ref: "#/definitions/range", description: "range of the log's end after the last cycle [s] (negative: before it)"}
          host_start_ms: {$ref: "#/definitions/range", description: "range of the host clock at the log's start [ms]"}
          quantize: {type: boolean, description: "encoder counts, velocity from encoder differences and printed precision; false: an ideal logger"}
        required: [interval_ms, mean_interval_ms, lead, tail, host_start_ms, quantize]
        additionalProperties: false
      program:
        type: object
        description: "the program the robot runs when it departs from the plan (off by default: the plan); each key on its own or combined"
        default: {}
        properties:
          limits_scale: {type: number, minimum: 0.5, maximum: 2.0, default: 1.0, description: "the moves' limits relative to the trajectory's (velocity, acceleration, deceleration, jerk)"}
          blend: {enum: [scurve, cosine, trapezoid], default: scurve, description: "the moves' blend (a joint_scurve trajectory's)"}
          start_delay: {type: number, minimum: 0, maximum: 1.0, default: 0.0, description: "every move starts this much later than planned [s]"}
          period_scale: {type: number, minimum: 0.9, maximum: 1.1, default: 1.0, description: "the program's cycle period relative to the trajectory's"}
          clock_drift_ppm: {type: number, minimum: -1000, maximum: 1000, default: 0.0, description: "how much faster the host clock runs than true time [ppm]"}
          gaps: {type: integer, minimum: 0, maximum: 50, default: 0, description: "polling gaps of 100-200 ms in each run"}
          cut_mid_cycle: {type: boolean, default: false, description: "each log starts and ends a quarter to a half period inside a cycle"}
        additionalProperties: false
      signal_sets:
        description: "the channels of each run (at most four), e.g. [AXIS0 velocity, AXIS0 torque, AXIS1 velocity, AXIS2 velocity]; one run per entry"
        type: array
        minItems: 1
        items:
          type: array
          minItems: 1
          maxItems: 4
          items: {type: string, pattern: "^AXIS[0-2] (position|velocity|torque)$"}
      sessions:
        type: object
        description: the simulated sessions by name (data/raw/{name})
        propertyNames: {pattern: "^[A-Za-z0-9_-]{1,100}$", description: "a session name: letters, digits, _ -, at most 100 characters"}
        additionalProperties:
          type: object
          description: one simulated session
          properties:
            alpha: {type: array, items: {type: number}, minItems: 2, maxItems: 2, description: "alpha1, alpha2 of the session's architecture [rad]"}
            trajectory: {type: string, description: "the trajectory it runs (a key of trajectories)"}
          required: [alpha, trajectory]
          additionalProperties: false
    required: [seed, axes, controller, variation, noise, logger, signal_sets, sessions]
    additionalProperties: false
  excitation:
    type: object
    description: "an identification program for a session's robot (pipeline excite; rule excitation for the sessions listed): one cycle of a windowed finite Fourier joint program, at rest at both ends, that makes the drive-train losses identifiable within the joint, speed, acceleration and torque limits below (docs/excitation.md)"
    default: {}
    additionalProperties: false
    properties:
      sessions: {type: array, items: {type: string, pattern: "^[A-Za-z0-9][A-Za-z0-9_.-]{0,63}$"}, maxItems: 64, uniqueItems: true, default: [], description: "the sessions whose robot gets a program: data/excitation/{session}.csv"}
      cycle: {type: number, minimum: 2, maximum: 120, default: 9.0, description: "one cycle of the program, its two dwells included [s]"}
      dwell: {type: number, minimum: 0.2, maximum: 10, default: 0.5, description: "at rest at the start and at the end of the cycle [s] (the segmentation finds the cycle's edges there)"}
      ramp: {type: number, minimum: 0.05, maximum: 5, default: 0.5, description: "the motion's window opens and closes over this long [s] (position, velocity, acceleration and jerk continuous)"}
      onset: {type: number, minimum: 0, maximum: 1, default: 0.1, description: "every joint at least this far from rest [rad] once the window has opened and until it closes: a log of one joint alone shows where the motion starts and ends"}
      harmonics: {type: integer, minimum: 1, maximum: 8, default: 4, description: "sine and cosine pairs per joint"}
      seed: {type: integer, minimum: 0, default: 1, description: "seed of the optimiser's random starts"}
      starts: {type: integer, minimum: 1, maximum: 8, default: 2, description: "random starts of the optimiser (SLSQP); the best that keeps every limit is written"}
      maxiter: {type: integer, minimum: 1, maximum: 1000, default: 150, description: "the optimiser's iterations per start"}
      joint_limits:
        description: "each joint's range [rad], lower and upper"
        type: array
        items: {type: array, items: {type: number, minimum: -6.3, maximum: 6.3}, minItems: 2, maxItems: 2}
        minItems: 3
        maxItems: 3
        default: [[-3.1, 3.1], [-3.1, 3.1], [-3.1, 3.1]]
      velocity: {$ref: "#/definitions/vec3pos", default: [4.0, 4.0, 4.0], description: "each joint's peak speed [rad/s]"}
      acceleration: {$ref: "#/definitions/vec3pos", default: [25.0, 25.0, 25.0], description: "each joint's peak acceleration [rad/s^2]"}
      rms_share: {type: number, exclusiveMinimum: 0, maximum: 1, default: 0.7, description: "the motor torque's rms over the cycle at most this share of each axis' continuous torque N Kt I_cont (below 1: a margin for losses above the prior's)"}
      peak_ratio: {type: number, exclusiveMinimum: 0, maximum: 3, default: 1.8, description: "the motor torque's peak at most this many times the continuous torque (at most 3)"}
      servo_period_ms: {type: number, minimum: 0.1, maximum: 20, default: 2.0, description: "the servo period the encoders are differenced over [ms]: the velocity reading's step"}
      log_interval_ms: {type: number, minimum: 1, maximum: 1000, default: 30.0, description: "the logger's interval [ms]"}
      current_noise: {type: number, exclusiveMinimum: 0, maximum: 0.1, default: 0.001, description: "the current reading's standard deviation, in shares of the continuous current"}
      measurement_s: {type: number, exclusiveMinimum: 0, maximum: 36000, default: 90.0, description: "the logs [s] of each axis' velocity and torque together (runs whose signal set logs both) that the printed intervals assume, for the program and for the task alike"}
  signal:
    type: object
    description: the signal stages (ingest -> resample -> segment -> synchronise -> energy)
    default: {}
    properties:
      resample_hz: {type: number, exclusiveMinimum: 0, default: 200.0, description: "rate of the uniform grid [Hz]"}
      interpolation: {enum: [linear, pchip, cubic], default: cubic, description: "interpolation onto the grid"}
      max_gap_ms: {type: number, exclusiveMinimum: 0, default: 100.0, description: "longer gaps between logged samples are flagged (NaN), not bridged [ms]"}
      min_quality: {type: number, minimum: 0, maximum: 1, default: 0.8, description: "least correlation of a cycle with the planned cycle"}
      max_lag_s: {type: number, exclusiveMinimum: 0, default: 0.5, description: "largest clock offset between two runs that synchronise looks for [s]"}
      max_log_records: {type: integer, minimum: 100, default: 200000, description: "a log holding more records is refused, before any job reads it (its size is checked at parse time: about 60 bytes a record)"}
    additionalProperties: false
required: [robot, trajectories]

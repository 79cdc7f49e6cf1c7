# The small test config: what the workflow tests run and what `snakemake -d .test` runs (about a
# minute cold). config/config.yaml with one simulated session of two cycles a run, a 20 x 20
# sweep grid, 2 x 2 DE cells and a short DE. Documented key by key in config/README.md.
robot:
  a: [0.15, 0.25, 0.2]
  d: [0.3, 0.04, 0.0]
  alpha: [-1.5707963268, 3.1415926536, 0.0]
  masses: {mE1: 0.56, m1: 2.3, mE2: 0.36, m2: 1.7, mE3: 0.17, mC: 0.0}
  base_inertia: 0.0
  gravity: 9.81
trajectories:
  table_i:
    kind: joint_scurve
    reference_alpha: [-1.5707963268, 3.1415926536]
    home: [0.0, -0.8, 2.5]
    target: [-2.09, 2.36, -1.22]
    return_at: 4.5
    limits: {velocity: 1.2, acceleration: 3.0, deceleration: 3.0, jerk: 15.0}
    cycle: 9.0
    samples: 300
  pick_and_place:
    kind: cartesian_scurve
    waypoints:
    - [0.35, -0.15, 0.35]
    - [0.35, -0.15, 0.2]
    - [0.35, -0.15, 0.35]
    - [0.35, 0.15, 0.35]
    - [0.35, 0.15, 0.2]
    - [0.35, 0.15, 0.35]
    dwell: 0.4
    limits: {velocity: 0.4, acceleration: 1.5, deceleration: 1.5, jerk: 15.0}
    cycle: 9.0
    samples: 300
path: {max_step: 0.25, min_condition: 0.001}
sweep:
  alpha1: [-3.1415926536, 3.1415926536]
  alpha2: [-3.1415926536, 3.1415926536]
  grid: [20, 20]
  objective: absolute
  cells: 2
  de:
    seed: 7741
    popsize: 8
    maxiter: 15
    tol: 1.0e-07
    mutation: [0.5, 1.0]
    recombination: 0.7
    penalty: 1.0e+6
  compare:
  - [-1.78, 3.49]
  - [3.49, 1.78]
rig:
  seed: 20220314
  servo_rate: 1000
  cycles_per_run: 2
  settle: 0.5
  axes:
    gear_ratio: [20.0, 20.0, 10.0]
    encoder_counts_per_rev: [65536, 65536, 65536]
    torque_constant: [0.123, 0.123, 0.094]
    continuous_current: [4.0, 4.0, 3.0]
    rotor_inertia: [5.5e-06, 5.5e-06, 2.6e-06]
    coulomb_friction: [0.0049, 0.0049, 0.0021]
    viscous_friction: [2.41e-05, 2.41e-05, 1.67e-05]
    gear_efficiency: [0.92, 0.92, 0.92]
    torque_limit: [300.0, 300.0, 300.0]
    winding_resistance: [1.7, 1.7, 2.9]
  controller: {bandwidth_hz: 8.0, damping: 0.8, integral_hz: 1.0, velocity_window: 4, velocity_filter_hz: 30.0,
    torque_filter_hz: 40.0}
  variation: {friction_drift: 0.05, start_jitter: 0.004}
  noise: {torque_percent: 0.05}
  logger:
    interval_ms: [16, 42]
    mean_interval_ms: 30.0
    lead: [0.5, 1.0]
    tail: [0.5, 1.0]
    host_start_ms: [10000, 900000]
    quantize: true
  program: {limits_scale: 1.0, blend: scurve, start_delay: 0.0, period_scale: 1.0, clock_drift_ppm: 0.0, gaps: 0,
    cut_mid_cycle: false}
  signal_sets:
  - [AXIS0 velocity, AXIS0 torque, AXIS1 velocity, AXIS2 velocity]
  - [AXIS1 velocity, AXIS1 torque, AXIS0 velocity, AXIS2 velocity]
  - [AXIS2 velocity, AXIS2 torque, AXIS0 velocity, AXIS1 velocity]
  - [AXIS0 velocity, AXIS0 torque, AXIS1 torque, AXIS2 torque]
  - [AXIS1 velocity, AXIS1 torque, AXIS0 torque, AXIS2 torque]
  - [AXIS2 velocity, AXIS2 torque, AXIS0 torque, AXIS1 torque]
  sessions:
    orthogonal:
      alpha: [-1.5707963268, 3.1415926536]
      trajectory: table_i
# a quick identification program (rule excitation, for the sessions a test lists)
excitation: {harmonics: 1, starts: 1, maxiter: 10}
signal: {resample_hz: 200.0, interpolation: cubic, max_gap_ms: 100.0, min_quality: 0.8, max_lag_s: 0.5}

# r3energy configuration: one documented file (validated by workflow/schemas/config.schema.yaml).
# SI units throughout: m, kg, rad, s.

# true: the simulated rig's sessions (rig.sessions) are made and analysed beside the measured ones
# under data/raw/; false (or `snakemake --config simulate=false`): your measured sessions only.
simulate: true

robot:
  # Distal DH parameters (Eq. 1). The paper's Table III is an image with no values in the text,
  # so a, d are assumed values of the prototype's scale (aluminium profile links, Sec. 3).
  a: [0.15, 0.25, 0.20]            # link lengths a1..a3 [m]
  d: [0.30, 0.04, 0.0]             # offsets d1..d3 [m]
  alpha: [-1.5707963268, 3.1415926536, 0.0]  # torsion angles [rad]: the orthogonal architecture
  # Point masses of Section 8.1 / Fig. 9 [kg]: link masses mE_i at the middle of link i's
  # a-segment; m1 = 1.4 + 0.9 (servo + reducer of joint 2) at the origin of frame 1;
  # m2 = 1.0 + 0.7 (joint 3) at the origin of frame 2; load mC at the origin of frame 3.
  masses: {mE1: 0.56, m1: 2.3, mE2: 0.36, m2: 1.7, mE3: 0.17, mC: 0.0}
  base_inertia: 0.0                # rotational inertia of the rotating base about z0 [kg m^2]
  gravity: 9.81                    # [m/s^2], along -z0

trajectories:
  table_i:
    # Table I: every joint of the reference architecture moves from its zero by `target` and
    # back, jerk-limited with common limits (ACR VEL/ACC/DEC/JRK), in a 9 s cycle.
    kind: joint_scurve
    reference_alpha: [-1.5707963268, 3.1415926536]
    # DH angles at Table I's zero. The DH zero of joint 3 is the stretched elbow, a singularity
    # of the orthogonal arm, so the motion starts from a bent elbow and a raised shoulder
    # (assumed; it keeps the path inside the workspace of most architectures of the domain).
    home: [0.0, -0.8, 2.5]
    target: [-2.09, 2.36, -1.22]     # Table I end positions relative to home [rad]
    return_at: 4.5                   # start of the move back [s]
    # The paper gives no values: chosen for a smooth move finishing well within 4.5 s
    # (joint side: rad/s, rad/s^2, rad/s^2, rad/s^3).
    limits: {velocity: 1.2, acceleration: 3.0, deceleration: 3.0, jerk: 15.0}
    cycle: 9.0                       # [s]
    samples: 300                     # samples of one cycle for the model (about 33/s, Sec. 4)
  pick_and_place:
    # A pick-and-place cycle defined in Cartesian space: straight jerk-limited moves through
    # the waypoints (closed: back to the first), dwelling after each move.
    kind: cartesian_scurve
    waypoints:
      - [0.35, -0.15, 0.35]          # above the pick point
      - [0.35, -0.15, 0.20]          # pick
      - [0.35, -0.15, 0.35]
      - [0.35, 0.15, 0.35]           # above the place point
      - [0.35, 0.15, 0.20]           # place
      - [0.35, 0.15, 0.35]
    dwell: 0.4                       # [s] after each move
    limits: {velocity: 0.4, acceleration: 1.5, deceleration: 1.5, jerk: 15.0}  # m/s, m/s^2, m/s^3
    cycle: 9.0
    samples: 300

path:
  # Path following (Algorithms 1, 2): an architecture is infeasible for a trajectory when the
  # nearest IK solution is more than max_step from the joint vector predicted from the previous
  # sample (q + q' h + q'' h^2 / 2: a branch jump, told from fast motion at any sampling), or
  # the Jacobian's inverse condition number 3 / (|J|_F |J^-1|_F) falls below min_condition (a
  # singularity; 1 for an orthogonal J).
  max_step: 0.25                   # [rad]
  min_condition: 1.0e-3

sweep:
  # The alpha domain searched for the least energy (Sec. 7, 8.3) and the landscape grid.
  alpha1: [-3.1415926536, 3.1415926536]
  alpha2: [-3.1415926536, 3.1415926536]
  grid: [100, 100]
  objective: mechanical             # mechanical (= absolute) | signed | motoring | drive | electrical
  cells: 4                         # DE also from each of the cells x cells parts of the domain (Fig. 18: 16)
  de:                              # scipy.optimize.differential_evolution, vectorized=True
    seed: 7741
    popsize: 20
    maxiter: 300
    tol: 1.0e-4                    # stop at a spread of the energies of 1e-4 of their mean (0.15 mJ of 1.5 J)
    mutation: [0.5, 1.0]
    recombination: 0.7
    penalty: 1.0e+6                # objective of an infeasible architecture [J]
  # Besides the landscape's objective: the DE optimum over the domain of each of these (the
  # report shows them side by side). mechanical = the link's absolute energy (the paper's),
  # drive = what the motors deliver with the drive-train losses, electrical = that plus the copper
  # loss (only when drive.winding_resistance or the sessions' axes give a resistance).
  objectives: [mechanical, drive, electrical]
  # Whose losses the drive and electrical objectives pool: a session.yaml robot_id. Empty: the
  # one robot that has measured sessions when there is exactly one, else the simulated rig's.
  robot: ""
  # Table VI: the two fixed architectures compared (alpha1, alpha2) [rad]
  compare: [[-1.78, 3.49], [3.49, 1.78]]
  # The robust optimum: the least energy over the architectures whose whole neighbourhood of
  # +- this many degrees in alpha1 and alpha2 (a build tolerance) can follow the path and stays
  # within 5 % of their own energy
  robust_tolerance_deg: 2.0

drive:
  # The drive train between motor and link (pipeline.model.drive, joint side): identified per
  # session from its logs (rule identify, data/processed/{session}/drive.parquet), then used by
  # validate (each session with the losses identified on the others) and the sweep (pooled over
  # every session).
  coulomb_speed: 0.01              # [rad/s] joint speed over which the Coulomb friction's sign is smoothed
  max_vif: 200.0                   # variance inflation above which a parameter is not identifiable
  regenerative: false              # true: energy the link feeds back is recovered (counted); false: dissipated
  # Optional joint-side values per axis that replace the identified ones in validate and the sweep
  # (rotor_inertia [kg m^2], coulomb [N m], viscous [N m s/rad], efficiency [1]), e.g.
  # parameters: {efficiency: [0.9, 0.9, 0.9]}
  parameters: {}
  # Optional winding resistance per axis [ohm] (with each session's torque constant and gear
  # ratio: the copper loss R i^2 and the electrical objective). No default: none is invented.
  # winding_resistance: [1.2, 1.2, 2.0]

excitation:
  # An identification program for a session's robot (`pipeline excite --session-yaml FILE --out
  # FILE.csv`, and the rule excitation for each session listed): one cycle of a windowed finite
  # Fourier joint program, at rest at both ends, designed so that identify can tell every loss
  # apart (docs/excitation.md). Run it on the robot, log it, and drop the logs into data/raw/.
  sessions: []                     # e.g. [cartesian]: data/excitation/cartesian.csv
  cycle: 9.0                       # [s], both dwells included
  dwell: 0.5                       # [s] at rest at the start and at the end of the cycle
  ramp: 0.5                        # [s] the motion's window opens and closes over this long
  onset: 0.1                       # [rad] each joint this far from rest once the window is open
  harmonics: 4                     # sine and cosine pairs per joint
  seed: 1
  starts: 2                        # random starts of the optimiser; the best within the limits is kept
  maxiter: 150
  joint_limits: [[-3.1, 3.1], [-3.1, 3.1], [-3.1, 3.1]]  # [rad] per joint: set your robot's
  velocity: [4.0, 4.0, 4.0]        # [rad/s] per joint
  acceleration: [25.0, 25.0, 25.0] # [rad/s^2] per joint (the torque limits bind first)
  rms_share: 0.7                   # motor torque rms <= 0.7 N Kt I_cont (a margin for the unknown losses)
  peak_ratio: 1.8                  # motor torque peak <= 1.8 N Kt I_cont (3 allowed)
  servo_period_ms: 2.0             # the encoders are differenced per servo period
  log_interval_ms: 30.0
  current_noise: 0.001             # the current reading's sd, share of the continuous current
  measurement_s: 90.0              # [s] of logs of each axis' velocity and torque together the printed
                                   # intervals assume (the 2 of 6 runs whose set logs both x 5 cycles x 9 s)

rig:
  # The simulated rig (pipeline simulate): the robot's rigid-body model plus a drive train,
  # servo loops and the ACR-View host logger. Nothing downstream may read its ground truth
  # (data/truth) except the tests and the report's accuracy section.
  seed: 20220314
  servo_rate: 1000                 # servo loop and integration rate [Hz] (RK4, torque held per tick)
  cycles_per_run: 5
  settle: 0.5                      # [s] at rest at home before anything is logged or moved
  axes:                            # per axis, AXIS0 = joint 1 (Sec. 8.1, Table IV)
    gear_ratio: [20.0, 20.0, 10.0]
    # 16-bit encoders: the prototype "contemplates high-resolution rotary encoders necessary for
    # accurate registration" (Sec. 3). With the SM motors' standard 2000-line encoders (8000
    # counts) the velocity quantisation alone spreads the elbow's |E| by 0.2 % a cycle.
    encoder_counts_per_rev: [65536, 65536, 65536]
    torque_constant: [0.123, 0.123, 0.094]      # [N m / A] at the motor
    continuous_current: [4.0, 4.0, 3.0]         # [A]
    rotor_inertia: [5.5e-6, 5.5e-6, 2.6e-6]     # [kg m^2] at the motor (Parker SM23-class)
    coulomb_friction: [0.0049, 0.0049, 0.0021]  # [N m] at the motor (Sec. 8.1)
    viscous_friction: [2.41e-5, 2.41e-5, 1.67e-5]  # [N m s / rad] at the motor (Sec. 8.1)
    gear_efficiency: [0.92, 0.92, 0.92]         # planetary reducers
    torque_limit: [300.0, 300.0, 300.0]         # [% of continuous current]
    # [ohm] winding resistance, of the order of the class's catalogue values (SM23: about 1.7,
    # SM16: about 2.9): written into the simulated sessions' axes, for the copper loss and the
    # electrical objective
    winding_resistance: [1.7, 1.7, 2.9]
  controller:
    # PID per joint with velocity and acceleration feed-forward. The feedback is tuned at the
    # lightest joint inertia met on the path (mass matrix diagonal + reflected rotor inertia), the
    # feed-forward uses the inertia at home. (Tuned at home, the base's loop ran up to the filter
    # corners where the arm is lighter and rang at 28 Hz on encoder quantisation.)
    bandwidth_hz: 8.0
    damping: 0.8
    integral_hz: 1.0
    velocity_window: 4             # servo ticks of the encoder difference behind "actual velocity"
                                   # (it lags the torque reading by (4 + 1) / 2 ticks: session.yaml
                                   # velocity_delay_ms, compensated by resample)
    velocity_filter_hz: 30.0       # low-pass of the velocity used by the D term
    torque_filter_hz: 40.0         # the drive's current loop: low-pass of the torque command
  variation:
    friction_drift: 0.05           # relative random walk of the friction from cycle to cycle
    start_jitter: 0.004            # [s] standard deviation of the start time of each move
  noise:
    # [% continuous] standard deviation of the drive's current reading (averaged over its current
    # loop). Base and elbow use 4-8 % of their continuous torque on Table I, so this noise is what
    # limits their per-cycle |E| at 33 records/s: at 0.1 % their error spreads by 0.2-0.3 % a cycle.
    torque_percent: 0.05
  logger:
    interval_ms: [16, 42]          # host polling interval range [ms] (Sec. 4, Table II)
    mean_interval_ms: 30.0         # about 33 records/s
    lead: [-2.0, 3.0]              # [s] log start before the first cycle (negative: after it)
    tail: [-2.0, 3.0]              # [s] log end after the last cycle (negative: before it)
    host_start_ms: [10000, 900000] # the host clock at the log start is arbitrary
    quantize: true                 # counts, velocity from encoder differences; false: ideal logger
  program:
    # What the robot runs when it departs from the plan (the signal stages must not rely on the
    # plan's timing): all off here, the robot runs the trajectory as configured.
    limits_scale: 1.0              # the moves' limits relative to the trajectory's
    blend: scurve                  # scurve | cosine | trapezoid
    start_delay: 0.0               # [s] every move starts this much late
    period_scale: 1.0              # the program's cycle period relative to the trajectory's
    clock_drift_ppm: 0.0           # host clock rate error
    gaps: 0                        # polling gaps of 100-200 ms a run
    cut_mid_cycle: false           # logs start and end inside a cycle
  # Signal sets of the six runs of a session (Sec. 6; the paper's second set names theta'2 twice,
  # theta'1 is taken): velocity and torque of one axis plus two more signals.
  signal_sets:
    - [AXIS0 velocity, AXIS0 torque, AXIS1 velocity, AXIS2 velocity]
    - [AXIS1 velocity, AXIS1 torque, AXIS0 velocity, AXIS2 velocity]
    - [AXIS2 velocity, AXIS2 torque, AXIS0 velocity, AXIS1 velocity]
    - [AXIS0 velocity, AXIS0 torque, AXIS1 torque, AXIS2 torque]
    - [AXIS1 velocity, AXIS1 torque, AXIS0 torque, AXIS2 torque]
    - [AXIS2 velocity, AXIS2 torque, AXIS0 torque, AXIS1 torque]
  sessions:
    orthogonal: {alpha: [-1.5707963268, 3.1415926536], trajectory: table_i}
    arbitrary: {alpha: [-2.0943951024, 3.6651914292], trajectory: table_i}
    # a Cartesian task: the robot runs the joint motion this architecture's path following gives
    # (alpha1 near the paper's pick-and-place optimum; the orthogonal arm meets a singularity on it)
    cartesian: {alpha: [-1.428, 2.126], trajectory: pick_and_place}

signal:
  # The signal stages (ingest -> resample -> segment -> synchronise -> energy).
  resample_hz: 200.0               # uniform grid of the resampled signals
  interpolation: cubic             # linear | pchip | cubic: the least energy error in `pipeline bench signal`
  max_gap_ms: 100.0                # longer gaps between logged samples are flagged (NaN), not bridged
  min_quality: 0.8                 # least correlation of a cycle with the planned cycle
  max_lag_s: 0.5                   # largest clock offset between two runs that synchronise looks for
  max_log_records: 200000          # a log with more records is refused (about 100 min at 33 records/s)

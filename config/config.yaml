# r3energy configuration: one documented file (validated by workflow/schemas/config.schema.yaml).
# SI units throughout: m, kg, rad, s.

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
  # nearest IK solution moves a joint by more than max_step between samples (a branch jump), or
  # the Jacobian's Hadamard ratio |det J| / prod |J_i| falls below min_hadamard (a singularity).
  max_step: 0.25                   # [rad]
  min_hadamard: 1.0e-3

sweep:
  # The alpha domain searched for the least energy (Sec. 7, 8.3) and the landscape grid.
  alpha1: [-3.1415926536, 3.1415926536]
  alpha2: [-3.1415926536, 3.1415926536]
  grid: [100, 100]
  objective: absolute              # absolute | signed | motoring

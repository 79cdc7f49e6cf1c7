"""Measured sessions of a robot running a *given* joint program, made without the project's rig
(no servo loop, no plant, none of :mod:`pipeline.rig`): to check that a designed identification
program identifies the drive-train losses of a robot our own simulator did not make.

It extends tests/other_generator.py (one fixed motion on the default robot) to any robot and any
program, with the same sensors and logger:

* The robot (:func:`random_robot`): a geometry, point masses and torsion angles of its own, drives
  sized for it (gear, torque constant, continuous current) and true joint-side losses that carry a
  few to some twenty per cent of the rigid-body torque, as real servo drives do.
* The motion: one cycle of a program, a ``t, q1, q2, q3`` CSV (interpolated by a quintic spline at
  rest at both ends) or a callable (:func:`task_like_motion`: a lab's own out-and-back task),
  repeated five times a run, each cycle's joints a few ms late or early, the friction drifting from
  cycle to cycle.
* The drive: tau = k (tau_rb + N^2 Jm theta'') + f (N Tc tanh(theta' / v) + N^2 B theta'),
  k = 1/eta motoring, eta generating (:func:`drive_torque`), on the exact motion, tau_rb of the
  project's rigid-body model (the model being identified), f the cycle's friction scale.
* The sensors: the controller answers a poll with what it latched at its last 2 ms servo tick:
  the torque reading of that tick (plus 0.1 % of the continuous current of noise) and the velocity
  as the 8000-count encoder's count difference over that tick's servo period, which lags the
  torque by half a period (1.0 ms, the session's ``velocity_delay_ms``).
* The logger: ACR-View, 4 channels a run (other_generator's six signal sets), polled every
  16-42 ms, six runs of five cycles.
"""

from __future__ import annotations

from collections.abc import Callable
from pathlib import Path

import numpy as np
import other_generator as og
import pandas as pd

from pipeline.io.acrview import Channel, format_log
from pipeline.io.session import write_session
from pipeline.model import Robot, inverse_dynamics

Motion = Callable[[np.ndarray], tuple[np.ndarray, np.ndarray, np.ndarray]]

CYCLE = 9.0  # [s], the task's cycle
COUNTS = og.COUNTS  # encoder counts per motor revolution
SERVO_PERIOD = 0.002  # [s]
#: the velocity reading's lag behind the torque reading of the same poll [ms]: a count difference
#: over one servo period is the mean velocity of that period, half a period old
VELOCITY_DELAY_MS = 0.5 * SERVO_PERIOD * 1000.0
NOISE_PCT = 0.1  # current-reading noise, per cent of the continuous current (one sigma)
MASS_NAMES = ("mE1", "m1", "mE2", "m2", "mE3", "mC")
LOSSES = ("rotor_inertia", "coulomb", "viscous", "efficiency", "coulomb_speed")
FRICTION_LOSSES = ("coulomb", "viscous")  # the ones the friction drift scales
MOTOR_SPEED = 2 * np.pi * 3000 / 60  # [rad/s] the motors' top speed (3000 rpm)
TYPICAL_ACCELERATION = 3.0  # [rad/s^2] a task's peak joint acceleration, for sizing the drives


def random_robot(seed: int) -> dict:
    """A plausible 3R robot other than the project's default, drawn from ``default_rng(seed)``.

    Geometry: DH lengths a and offsets d within +-0.4 m (|a| at least 8 cm, so that every link has
    a lever), link and origin masses of 0.1-3 kg, torsion angles alpha1, alpha2 anywhere in
    [-pi, pi]. Drives sized for that robot (:func:`_demand`): per axis a gear ratio of 8-40 and a
    continuous rating Icont Kt N of 1.5-3 times the torque the axis needs, so that the 0.1 %
    current noise is of a real drive's size. True joint-side losses in proportion to the same
    demand, as a servo drive's are to the arm it was chosen for: N^2 Jm 10-30 % of the arm's
    inertia about the axis (the sizing rule's load-to-rotor inertia ratio of 3:1 to 10:1), N Tc
    2-5 % of the needed torque, N^2 B 0.2-0.8 s/rad of N Tc, eta 0.8-0.95, the tanh speed of the
    Coulomb friction 0.02-0.08 rad/s. On a task of :func:`task_like_motion` the friction carries
    some 3-30 % of the rigid-body torque (rms), the rotor as much on the base axis but about 1 %
    on an axis that mostly holds against gravity, the gear's 1/eta another 5-25 %.

    Returns ``{"seed", "robot": the session.yaml robot overrides {a, d, masses}, "alpha": [a1, a2],
    "axes": {gear_ratio, torque_constant, continuous_current (3,), encoder_counts_per_rev},
    "losses": {rotor_inertia, coulomb, viscous, efficiency, coulomb_speed (3,)}}``."""
    rng = np.random.default_rng(seed)
    a = rng.choice([-1.0, 1.0], 3) * rng.uniform(0.08, 0.4, 3)
    d = rng.uniform(-0.4, 0.4, 3)
    masses = dict(zip(MASS_NAMES, rng.uniform(0.1, 3.0, len(MASS_NAMES)).tolist(), strict=True))
    alpha = rng.uniform(-np.pi, np.pi, 2)
    geometry = {"a": a.tolist(), "d": d.tolist(), "masses": masses}
    inertia, torque = _demand({**geometry, "alpha": [*alpha, 0.0]}, rng)
    gear = rng.uniform(8.0, 40.0, 3)
    kt = rng.uniform(0.05, 0.3, 3)
    rating = rng.uniform(1.5, 3.0, 3) * torque  # Icont Kt N, joint side [N m]
    coulomb = rng.uniform(0.02, 0.05, 3) * torque
    losses = {
        "rotor_inertia": rng.uniform(0.1, 0.3, 3) * inertia,
        "coulomb": coulomb,
        "viscous": rng.uniform(0.2, 0.8, 3) * coulomb,
        "efficiency": rng.uniform(0.80, 0.95, 3),
        "coulomb_speed": rng.uniform(0.02, 0.08, 3),
    }
    return {
        "seed": int(seed),
        "robot": geometry,
        "alpha": alpha.tolist(),
        "axes": {
            "gear_ratio": gear,
            "torque_constant": kt,
            "continuous_current": rating / (kt * gear),
            "encoder_counts_per_rev": COUNTS,
        },
        "losses": losses,
    }


def _demand(robot: dict, rng: np.random.Generator, poses: int = 256) -> tuple[np.ndarray, np.ndarray]:
    """Per axis (3,) the arm's inertia about the axis [kg m^2] (the median over random poses of
    the mass matrix's diagonal) and the torque the axis needs [N m] (the 90th percentile of its
    gravity torque plus that inertia at :data:`TYPICAL_ACCELERATION`): what a drive is sized by."""
    from pipeline.model import gravity, mass_matrix

    model = Robot.from_config(robot)
    q = rng.uniform(-np.pi, np.pi, (poses, 3))
    inertia = np.median(np.diagonal(mass_matrix(model, q), axis1=-2, axis2=-1), axis=0)
    held = np.percentile(np.abs(gravity(model, q)), 90, axis=0)
    return inertia, held + TYPICAL_ACCELERATION * inertia


def robot_config(config_robot: dict, robot_case: dict) -> dict:
    """The config's robot section with the case's a, d, masses and alpha1, alpha2 (alpha3 kept):
    the robot whose rigid-body torque the drives deliver."""
    return {
        **config_robot,
        "a": list(robot_case["robot"]["a"]),
        "d": list(robot_case["robot"]["d"]),
        "masses": {**config_robot["masses"], **robot_case["robot"]["masses"]},
        "alpha": [*map(float, robot_case["alpha"]), float(config_robot["alpha"][2])],
    }


def task_like_motion(seed: int, robot_case: dict, cycle: float = CYCLE) -> Motion:
    """A lab's own task over one ``cycle``, drawn from ``default_rng([seed, robot_case seed])``:
    every joint from its home (the elbow bent: |q3| 0.8-2.2 rad, the others within +-1 rad) out
    by its own distance (0.7-1.8 rad) and back, each move a
    cosine-blended velocity (zero at both ends) of its own start and duration (1.6-2.8 s, the move
    back 0.85-1.15 times as long), a dwell of 0.3-1.2 s at the far end, at rest at both ends of the
    cycle (moves start after 0.3 s and end by 0.6 s before its end). Every move keeps below half
    the motor's top speed (a longer move where the case's gear would need more). A typical task, not designed for
    identification: moves that excite the losses only as much as the task happens to.

    Returns ``motion(t) -> (q, q', q'')``, each (n, 3) for cycle times t (n,)."""
    rng = np.random.default_rng([seed, robot_case["seed"]])
    home = np.array([rng.uniform(-1.0, 1.0), rng.uniform(-1.0, 1.0), rng.choice([-1, 1]) * rng.uniform(0.8, 2.2)])
    scale = cycle / CYCLE
    distance = rng.choice([-1.0, 1.0], 3) * rng.uniform(0.7, 1.8, 3)
    out = rng.uniform(0.3, 1.2, 3) * scale
    duration = rng.uniform(1.6, 2.8, 3) * scale
    duration = np.stack([duration, duration * rng.uniform(0.85, 1.15, 3)])  # (move, joint)
    # the cosine blend's peak speed is 2 |distance| / duration: slow a move that would be too fast
    top = 0.5 * MOTOR_SPEED / np.asarray(robot_case["axes"]["gear_ratio"], float)
    duration = np.maximum(duration, 2 * np.abs(distance) / top)
    back = out + duration[0] + rng.uniform(0.3, 1.2, 3) * scale
    starts = np.stack([out, back])  # (move, joint)
    signed = np.stack([distance, -distance])
    if np.any(starts[1] + duration[1] > cycle - 0.6 * scale):
        raise ValueError("the task's moves do not fit its cycle")

    def motion(t: np.ndarray) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
        t = np.asarray(t, float)[:, None, None]  # (n, move, joint)
        u = np.clip((t - starts) / duration, 0.0, 1.0)
        inside = (u > 0.0) & (u < 1.0)
        w = 2 * np.pi * u
        # s(u) = u - sin(2 pi u) / (2 pi): velocity 1 - cos(2 pi u), zero at both ends
        q = home + (signed * (u - np.sin(w) / (2 * np.pi))).sum(axis=1)
        qd = np.where(inside, signed / duration * (1 - np.cos(w)), 0.0).sum(axis=1)
        qdd = np.where(inside, signed / duration**2 * 2 * np.pi * np.sin(w), 0.0).sum(axis=1)
        return q, qd, qdd

    return motion


def program_motion(program: str | Path | Motion, cycle: float) -> Motion:
    """The motion the robot runs for ``program``: a callable as it is; a ``t, q1, q2, q3`` CSV of
    one cycle (t from 0 to ``cycle``) interpolated through every row by a quintic spline with zero
    velocity and acceleration at both ends (a cycle program rests where it starts and ends; the
    project's own reading smooths the file, this one does not, so that the robot runs the file's
    waypoints exactly). ValueError if the file does not span the cycle or does not end where it
    starts."""
    if callable(program):
        return program
    from scipy.interpolate import make_interp_spline

    frame = pd.read_csv(program)
    t, q = frame["t"].to_numpy(float), frame[["q1", "q2", "q3"]].to_numpy(float)
    if abs(t[0]) > 1e-9 or abs(t[-1] - cycle) > 1e-6:
        raise ValueError(f"{program}: t spans {t[0]:g} to {t[-1]:g} s, not the cycle 0 to {cycle:g} s")
    if np.max(np.abs(q[-1] - q[0])) > 1e-6:
        raise ValueError(f"{program}: the cycle ends elsewhere than it starts ({q[-1] - q[0]} rad)")
    rest = [(1, np.zeros(3)), (2, np.zeros(3))]
    spline = make_interp_spline(t, q, k=5, bc_type=(rest, rest), axis=0)
    derivatives = (spline, spline.derivative(1), spline.derivative(2))

    def motion(tc: np.ndarray) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
        tc = np.clip(np.asarray(tc, float), 0.0, cycle)
        return tuple(s(tc) for s in derivatives)

    return motion


def write_program_file(path: Path, motion: Motion, cycle: float, alpha, rate_hz: float = 100.0) -> dict:
    """``motion`` sampled at ``rate_hz`` over one cycle as a ``t, q1, q2, q3`` CSV at ``path``;
    returns its ``kind: joint_file`` trajectory spec (``reference_alpha`` the architecture it
    was written for)."""
    t = np.linspace(0.0, cycle, int(round(cycle * rate_hz)) + 1)
    q = motion(t)[0]
    pd.DataFrame({"t": t, "q1": q[:, 0], "q2": q[:, 1], "q3": q[:, 2]}).to_csv(path, index=False)
    return {
        "kind": "joint_file",
        "file": str(path),
        "cycle": float(cycle),
        "samples": 300,
        "reference_alpha": [float(x) for x in alpha],
    }


def drive_torque(losses: dict, tau_rb, qd, qdd, friction=1.0) -> np.ndarray:
    """The joint-side motor torque (n, 3) of the loss form, the friction terms scaled by
    ``friction`` (scalar or (n,)): k (tau_rb + N^2 Jm theta'') + f (N Tc tanh(theta'/v) + N^2 B
    theta'), k = 1/eta where the load's power is motoring (load theta' >= 0), else eta."""
    load = tau_rb + losses["rotor_inertia"] * qdd
    k = np.where(load * qd >= 0.0, 1.0 / losses["efficiency"], losses["efficiency"])
    tanh = np.tanh(qd / losses["coulomb_speed"])
    f = np.reshape(friction, (-1, 1)) if np.ndim(friction) else friction
    return k * load + f * (losses["coulomb"] * tanh + losses["viscous"] * qd)


def logged_axes(sets: list[list[str]] = og.SETS) -> list[list[int]]:
    """Per axis the runs (0-based) that log both its velocity and its torque: the cycles whose
    friction the identified Coulomb and viscous losses average."""
    channels = [{Channel.parse(s) for s in labels} for labels in sets]
    return [
        [r for r, chs in enumerate(channels) if {Channel(i, "velocity"), Channel(i, "torque")} <= chs] for i in range(3)
    ]


def write_program_session(
    folder: Path,
    config: dict,
    robot_case: dict,
    program: str | Path | Motion,
    cycle: float,
    seed: int,
    trajectory: str = "lab_program",
    cycles: int = 5,
    sets: list[list[str]] = og.SETS,
    jitter_s: float = 0.004,
    drift: float = 0.03,
) -> dict:
    """A session of ``robot_case`` running ``program`` (:func:`program_motion`) into ``folder``:
    session.yaml (``trajectory``, the case's alpha, geometry and drives, the velocity reading's
    lag) and one ACR-View log ``runNN.csv`` per signal set of ``sets``, drawn from
    ``default_rng(seed)``.

    Each run rests 1-2.5 s at the program's start pose, runs ``cycles`` cycles back to back (each
    cycle's joints ``jitter_s`` (one sigma) late or early, each its own, and the friction scale a
    random walk of ``drift`` per cycle from 1), and rests 1-2.5 s at its end. The controller is
    polled every 16-42 ms; each poll logs what it latched at its last servo tick (module docstring).

    Returns the truth: ``losses`` (the case's joint-side values, (3,) each), ``friction`` (run,
    cycle) scales, ``level`` (3,) each axis' mean scale over the cycles of the runs logging its
    velocity and torque, and ``truth``: the losses with Coulomb and viscous at that level."""
    rng = np.random.default_rng(seed)
    motion = program_motion(program, cycle)
    robot = Robot.from_config(robot_config(config["robot"], robot_case))
    axes = robot_case["axes"]
    gear, kt, icont = (np.asarray(axes[k], float) for k in ("gear_ratio", "torque_constant", "continuous_current"))
    losses = {k: np.asarray(robot_case["losses"][k], float) for k in LOSSES}
    folder.mkdir(parents=True)
    session_axes = [
        {
            "gear_ratio": float(gear[i]),
            "encoder_counts_per_rev": int(axes["encoder_counts_per_rev"]),
            "torque_constant": float(kt[i]),
            "continuous_current": float(icont[i]),
            "velocity_delay_ms": VELOCITY_DELAY_MS,
        }
        for i in range(3)
    ]
    overrides = {"a": list(robot_case["robot"]["a"]), "d": list(robot_case["robot"]["d"])}
    overrides["masses"] = dict(robot_case["robot"]["masses"])
    alpha = [float(x) for x in robot_case["alpha"]]
    write_session(folder, {"trajectory": trajectory, "alpha": alpha, "robot": overrides, "axes": session_axes})
    counts_per_rad = gear * int(axes["encoder_counts_per_rev"]) / (2 * np.pi)
    rating = icont * kt * gear  # joint-side torque of 100 %
    scales = []
    for run, labels in enumerate(sets, start=1):
        lead, span = rng.uniform(1.0, 2.5), cycles * cycle + rng.uniform(1.0, 2.5)
        shifts = rng.normal(0.0, jitter_s, (cycles, 3))
        friction = 1.0 + np.cumsum(rng.normal(0.0, drift, cycles))
        scales.append(friction)
        offset = rng.uniform(0.0, 1.0, 3)  # where the encoders' counts roll over, in counts
        polls = np.cumsum(rng.integers(16, 43, size=int((lead + span) * 1000 / 16) + 2))
        polls = polls[polls < (lead + span) * 1000.0]  # [ms] since the log's start
        latched = np.floor(polls / (SERVO_PERIOD * 1000.0)) * SERVO_PERIOD - lead  # run time of the tick
        k = np.clip(np.floor(latched / cycle).astype(int), 0, cycles - 1)
        q, qd, qdd = _run_motion(motion, latched, k, cycle, shifts)
        q_before = _run_motion(motion, latched - SERVO_PERIOD, k, cycle, shifts)[0]
        tau = drive_torque(losses, inverse_dynamics(robot, q, qd, qdd), qd, qdd, friction[k])
        counts = np.floor(q * counts_per_rad + offset) - np.floor(q_before * counts_per_rad + offset)
        rpm = counts / SERVO_PERIOD * 60.0 / int(axes["encoder_counts_per_rev"])  # motor side
        pct = 100.0 * tau / rating + NOISE_PCT * rng.standard_normal(tau.shape)
        channels = [Channel.parse(s) for s in labels]
        values = np.stack([(rpm if ch.quantity == "velocity" else pct)[:, ch.axis] for ch in channels], axis=1)
        header = {"controller": "program generator", "session": folder.name, "run": str(run), "started": "lab"}
        (folder / f"run{run:02d}.csv").write_text(format_log(50000 + polls, channels, values, header))
    friction = np.array(scales)
    level = np.array([friction[runs].mean() for runs in logged_axes(sets)])
    truth = {k: v * level if k in FRICTION_LOSSES else v for k, v in losses.items()}
    return {"losses": losses, "friction": friction, "level": level, "truth": truth}


def _run_motion(
    motion: Motion, t: np.ndarray, k: np.ndarray, cycle: float, shifts: np.ndarray
) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """q, q', q'' (n, 3) at run times ``t`` (n,) (0: the first cycle's start), sample i in cycle
    ``k[i]`` whose joint j runs ``shifts[k[i], j]`` s late: joint j of the program at cycle time
    t - k cycle - shift, held at its start before the first cycle and at its end after the last
    (at rest there: no velocity, no acceleration)."""
    local = t[:, None] - k[:, None] * cycle - shifts[k]  # (n, joint)
    moving = (local > 0.0) & (local < cycle)
    local = np.clip(local, 0.0, cycle)
    evaluated = [motion(local[:, j]) for j in range(3)]  # each joint at its own time
    q, qd, qdd = (np.stack([e[n][:, j] for j, e in enumerate(evaluated)], axis=1) for n in range(3))
    return q, np.where(moving, qd, 0.0), np.where(moving, qdd, 0.0)

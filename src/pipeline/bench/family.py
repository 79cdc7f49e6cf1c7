"""A seeded family of random test sessions for simulation-based calibration of the drive-train
identification, made without the project's rig, motion planner, signal stages or identifier.

Case ``index`` of ``seed`` (``default_rng(SeedSequence(seed, spawn_key=(index,)))``): a motion family
(round-robin), alpha1, alpha2 in [-pi, pi] with the motion away from singularities (3 / (|J|_F |J^-1|_F)
>= 0.03), joint-side losses of a class, gear ratios 5..100, a sensor set. The torque on the exact motion
is the declared drive form k (tau_rb + J q'') + s (Tc tanh(q'/v) + B q' [+ (Ts - Tc) exp(-(q'/vs)^2)
tanh(q'/v)]), k = 1/eta motoring, eta generating; s a per-axis random walk of the friction from cycle
to cycle. The velocity is the count difference over one servo period T ending at the poll (it stands
for T/2 earlier: ``velocity_delay_ms`` = T/2), the torque the exact value at the poll plus noise.
"""

from __future__ import annotations

import functools
from dataclasses import dataclass
from pathlib import Path

import numpy as np
import pandas as pd

from pipeline.io.acrview import Channel, format_log
from pipeline.io.session import write_session
from pipeline.model import Robot, forward_kinematics, inverse_dynamics, inverse_kinematics

FAMILIES: tuple[str, ...] = ("joint_scurve", "cartesian_scurve", "cosine", "trapezoid", "fourier",
                             "long_slow", "short_fast", "dwell", "still_joint")  # fmt: skip
#: encoder counts per motor revolution, servo period [ms] of the count difference, torque noise [% cont.]
SENSORS: dict[str, dict] = {"lab": {"counts": 8000, "servo_ms": 2.0, "noise_percent": 0.1},
                            "fine": {"counts": 2**17, "servo_ms": 1.0, "noise_percent": 0.02},
                            "coarse": {"counts": 4000, "servo_ms": 2.0, "noise_percent": 0.3}}  # fmt: skip
LOSS_CLASSES: tuple[str, ...] = ("balanced", "friction_dominant", "inertia_dominant", "lossless_axis")
KEYS = ("rotor_inertia", "coulomb", "viscous", "efficiency", "coulomb_speed")
#: log-uniform ranges of the joint-side losses (the balanced class)
RANGES = dict(zip(KEYS, ((1e-4, 1e-2), (5e-3, 0.5), (1e-3, 0.1), (0.6, 0.99), (5e-3, 0.2))))
CLASS_RANGES = {  # J small and friction at the top, or the other way round
    "friction_dominant": dict(zip(KEYS, ((1e-4, 1e-3), (0.1, 0.5), (0.02, 0.1)))),
    "inertia_dominant": dict(zip(KEYS, ((2e-3, 1e-2), (5e-3, 0.03), (1e-3, 5e-3)))),
}
#: the six runs' signal sets (tests/other_generator.py): an axis' velocity and torque, then the
#: other axes' velocities (runs 1-3) or torques (runs 4-6)
SETS = tuple((f"AXIS{i} velocity", f"AXIS{i} torque", *(f"AXIS{o} {what}" for o in range(3) if o != i))
             for what in ("velocity", "torque") for i in range(3))  # fmt: skip
RUNS_OF_AXIS = ((0, 3), (1, 4), (2, 5))  # the runs that log an axis' velocity and torque together
VMIN, VMAX, AMIN, AMAX = 0.2, 3.0, 0.3, 15.0  # peak joint speed [rad/s], acceleration [rad/s^2]
MIN_CONDITION = 0.03
#: per move-based family: moves per joint, move duration [s] (long_slow: fraction of the active
#: time), least dwell between moves [s], peak speed cap [rad/s]
SCHEDULES = dict.fromkeys(("joint_scurve", "cosine", "trapezoid"), ((2, 4), (0.8, 2.5), 0.1, VMAX)) | {
    "long_slow": ((2, 2), (0.38, 0.46), 0.0, 0.8), "short_fast": ((4, 6), (0.25, 0.6), 0.05, VMAX),
    "dwell": ((2, 4), (0.5, 1.2), 1.0, VMAX),
}  # fmt: skip


@dataclass(frozen=True, eq=False)
class Case:
    """One drawn test session: its motion program, architecture, losses (before drift), sensors."""

    index: int
    seed: int
    motion: str
    sensor: str
    losses: str
    stribeck: bool
    alpha: tuple[float, float]
    cycle: float
    gear: np.ndarray  # (3,)
    base: str  # the family the motion is drawn as (still_joint: another one)
    program: dict  # kind joint (home, 3 joint programs: moves or fourier) | cartesian (path, branch)
    truth: dict  # KEYS -> (3,) joint side, friction at factor 1
    stribeck_ratio: np.ndarray  # Ts / Tc (3,)
    stribeck_speed: np.ndarray  # vs [rad/s] (3,)
    drift: float  # standard deviation of the friction factor's step from cycle to cycle
    jitter: float  # standard deviation of a cycle's moves' start [s]
    peak_fraction: np.ndarray  # the logs' peak |tau| / continuous torque (3,)
    current: np.ndarray  # continuous current drawn [A] (3,)
    logs: np.ndarray  # per run (6, 4): cycles, rest logged before and after them [s], host clock at start [ms]
    noise_seed: int

    @property
    def name(self) -> str:
        """The session folder's name."""
        return f"case{self.index:03d}"


@functools.lru_cache(maxsize=1)
def _default_robot() -> Robot:
    from pipeline.io.config import load_config

    return Robot.from_config(load_config()["robot"])


def _rise(shape: str, x: np.ndarray, phi: np.ndarray):
    """Integral R, value r and slope r' of a normalised velocity rise 0 -> 1 over x in [0, 1]."""
    if shape == "trapezoid":
        return x * x / 2, x, np.ones_like(x)
    if shape == "cosine":
        return x / 2 - np.sin(np.pi * x) / (2 * np.pi), (1 - np.cos(np.pi * x)) / 2, np.pi / 2 * np.sin(np.pi * x)
    # jerk-limited: r' a trapezoid of ramps phi, as truncated powers (x - 1 adds nothing inside [0, 1])
    p = np.maximum(np.stack([x, x - phi, x - 1 + phi]), 0.0)
    sign, c = np.array([1.0, -1.0, -1.0])[:, None, None], 1.0 / (phi * (1 - phi))
    return c * (sign * p**3).sum(0) / 6, c * (sign * p**2).sum(0) / 2, c * (sign * p).sum(0)


def _moves(tau: np.ndarray, moves: np.ndarray, shape: str):
    """Per move (n, K): offset, speed, acceleration at times tau (n,) of moves (K, 5: start,
    duration, distance, accelerating fraction f of its half, jerk fraction phi); ta = f d / 2."""
    start, dur, dist, f, phi = moves.T
    ta = f * dur / 2
    v = dist / (dur - ta)
    x = np.clip(tau[:, None] - start, 0.0, dur)
    up, dn = _rise(shape, np.clip(x / ta, 0, 1), phi), _rise(shape, np.clip((dur - x) / ta, 0, 1), phi)
    acc, dec = x < ta, x > dur - ta
    pos = np.where(acc, v * ta * up[0], np.where(dec, dist - v * ta * dn[0], v * (x - ta / 2)))
    vel = np.where(acc, v * up[1], np.where(dec, v * dn[1], v))
    inside = (tau[:, None] > start) & (tau[:, None] < start + dur)  # the trapezoid's r'(0) = 1: none at rest
    return pos, vel, np.where(acc, v / ta * up[2], np.where(dec, -v / ta * dn[2], 0.0)) * inside


def _fourier(tau: np.ndarray, j: dict):
    """A Fourier series windowed by sin^2 over [m0, m0 + L]: at rest (q' = q'' = 0) at both ends."""
    u = np.clip((tau - j["m0"]) / j["L"], 0.0, 1.0)[:, None]
    w = 2 * np.pi * np.arange(1, j["a"].size + 1)
    a, b, c, s = j["a"], j["b"], np.cos(w * u), np.sin(w * u)
    f, f1, f2 = (a * (1 - c) + b * s).sum(1), (w * (a * s + b * c)).sum(1), (w**2 * (a * c - b * s)).sum(1)
    e, k, L = 2 * np.pi * u[:, 0], j["scale"], j["L"]
    w0, w1, w2 = (1 - np.cos(e)) / 2, np.pi * np.sin(e), 2 * np.pi**2 * np.cos(e)  # sin^2(pi u), d/du, d2/du2
    k1 = k * ((e > 0) & (e < 2 * np.pi))
    return k * w0 * f, k1 * (w1 * f + w0 * f1) / L, k1 * (w2 * f + 2 * w1 * f1 + w0 * f2) / L**2


def _joint(tau: np.ndarray, j: dict):
    if j["kind"] == "fourier":
        return _fourier(tau, j)
    return tuple(x.sum(1) * j["scale"] for x in _moves(tau, j["moves"], j["shape"]))


def _fk_derivatives(robot: Robot, q: np.ndarray, qd: np.ndarray):
    """Jacobian (n, 3, 3) by central differences of the kinematics; end-point acceleration at q'' = 0."""
    h, e = 1e-6, np.eye(3)
    fk = forward_kinematics(robot, np.concatenate([q[:, None] + h * e, q[:, None] - h * e], axis=1))
    jac = np.swapaxes((fk[:, :3] - fk[:, 3:]) / (2 * h), 1, 2)
    speed = np.linalg.norm(qd, axis=1, keepdims=True)
    u, h2 = np.divide(qd, speed, out=np.zeros_like(qd), where=speed > 0), 1e-4
    p = forward_kinematics(robot, np.stack([q + h2 * u, q, q - h2 * u], axis=1))
    return jac, (p[:, 0] - 2 * p[:, 1] + p[:, 2]) / h2**2 * speed**2


def _path(prog: dict, tau: np.ndarray):
    """End point, its speed and acceleration (n, 3) along the closed polygon of straight S-curves."""
    steps = np.diff(prog["points"], axis=0)
    pos, vel, acc = _moves(tau, prog["segments"], "scurve")
    return prog["points"][0] + pos @ steps, vel @ steps, acc @ steps


def _cartesian(robot: Robot, prog: dict, tau: np.ndarray):
    """Joints on the tracked IK branch (nearest to the tracked grid), q' = J^-1 p', q'' = J^-1 (p'' - J' q')."""
    p, pd_, pdd = _path(prog, tau)
    Q = inverse_kinematics(robot, p)
    ref = np.stack([np.interp(tau, prog["grid_t"], prog["grid_q"][:, i]) for i in range(3)], axis=1)
    qb = Q[np.arange(tau.size), np.nan_to_num(_wrap(Q - ref[:, None]).max(-1), nan=np.inf).argmin(1)]
    q = qb + 2 * np.pi * np.round((ref - qb) / (2 * np.pi))
    jac, _ = _fk_derivatives(robot, q, np.zeros_like(q))
    qd = np.linalg.solve(jac, pd_[..., None])[..., 0]
    return q, qd, np.linalg.solve(jac, (pdd - _fk_derivatives(robot, q, qd)[1])[..., None])[..., 0]


def _motion(prog: dict, robot: Robot, tau: np.ndarray):
    """q, q', q'' (n, 3) of a case's program at per-joint program times tau (n, 3)."""
    if prog["kind"] == "cartesian":
        return _cartesian(robot, prog, tau[:, 0])
    parts = [_joint(tau[:, i], prog["joints"][i]) for i in range(3)]
    return tuple(np.stack([x[k] for x in parts], axis=1) + (prog["home"] if k == 0 else 0.0) for k in range(3))


def _schedule(rng, k: int, T: float, durations, gap: float) -> np.ndarray:
    """Starts and durations (k, 2) of k moves with dwells >= gap inside [m0, T - m1], margins 0.3-0.8 s."""
    m0, m1 = rng.uniform(0.3, 0.8, 2)
    L = T - m0 - m1
    dur = np.asarray(durations, float)
    dur = dur * min(1.0, (0.9 * L - gap * (k - 1)) / dur.sum())
    part = rng.dirichlet(np.ones(k + 1)) * (L - dur.sum() - gap * (k - 1))
    start = m0 + part[0] + np.concatenate([[0.0], np.cumsum(dur[:-1] + gap + part[1:k])])
    return np.stack([start, dur], axis=1)


def _draw_joint(rng, family: str, T: float, amp: float, still: bool) -> dict:
    """One joint's program, scaled to amplitude amp, then into the speed and acceleration bounds."""
    if family == "fourier":
        k, (m0, m1), cap = rng.integers(2, 5), rng.uniform(0.3, 0.8, 2), VMAX
        a, b = rng.normal(size=(2, k)) / np.arange(1, k + 1)
        j = {"kind": "fourier", "m0": m0, "L": T - m0 - m1, "a": a, "b": b, "scale": 1.0}
    else:
        (lo, hi), drange, gap, cap = SCHEDULES[family]
        k = int(rng.integers(lo, hi + 1))
        dur = rng.uniform(*drange, k) * ((T - 1.1) if family == "long_slow" else 1.0)
        for _ in range(20):  # intermediate poses with no negligible move between them
            x = np.concatenate([[0.0], rng.uniform(-1, 1, k - 1), [0.0]])
            if np.ptp(x) > 0 and np.abs(np.diff(x)).min() >= 0.25 * np.ptp(x):
                break
        dist = np.diff(x) / np.ptp(x)
        dist[-1] = -dist[:-1].sum()
        moves = np.column_stack(
            [_schedule(rng, k, T, dur, gap), dist, rng.uniform(0.3, 1, k), rng.uniform(0.15, 0.5, k)]
        )
        shape = str(rng.choice(["scurve", "cosine", "trapezoid"]))  # the blend of the mixed families
        shape = {"joint_scurve": "scurve", "cosine": "cosine", "trapezoid": "trapezoid"}.get(family, shape)
        j = {"kind": "moves", "moves": moves, "shape": shape, "scale": 1.0}
    q, qd, qdd = _joint(np.linspace(0, T, int(T * 500) + 1), j)
    s = amp / np.ptp(q)
    v, a = np.abs(qd).max() * s, np.abs(qdd).max() * s
    lower = 1.0 if still else max(1.0, VMIN / v, AMIN / a)
    j["scale"] = s * min(lower, cap / v, AMAX / a)
    return j


def _draw_cartesian(rng, T: float, robot: Robot, home: np.ndarray) -> dict | None:
    """Straight S-curve moves through joint-drawn waypoints and back (a closed polygon), followed on
    the IK branch continuous from home; a new target while unreachable, singular or too fast."""
    for attempt in range(30):
        w = int(rng.integers(1, 4))
        targets = home + rng.uniform(-1, 1, (w, 3)) * rng.uniform(0.4, 1.2) * 0.9**attempt
        points = forward_kinematics(robot, np.vstack([home, targets, home]))
        timing = _schedule(rng, w + 1, T, rng.uniform(0.6, 2.0, w + 1), rng.uniform(0.2, 1.0))
        shape = rng.uniform(0.4, 1.0, w + 1), rng.uniform(0.15, 0.5, w + 1)
        prog = {"kind": "cartesian", "home": home, "points": points}
        prog["segments"] = np.column_stack([timing, np.ones(w + 1), *shape])  # the path parameter's moves
        t = np.arange(0.0, T + 1e-9, 0.002)
        Q = inverse_kinematics(robot, _path(prog, t)[0])
        step = np.nan_to_num(_wrap(Q[1:, None] - Q[:-1, :, None]).max(-1), nan=np.inf)  # (n-1, from, to)
        maps = np.column_stack([np.where(step.min(2) < 0.05, step.argmin(2), 4), np.full(t.size - 1, 4)])  # 4: lost
        for k in 2 ** np.arange(t.size.bit_length()):  # prefix composition of the branch maps, by doubling
            maps[k:] = np.take_along_axis(maps[k:], maps[:-k], axis=1)
        miss = np.nan_to_num(_wrap(Q[0] - home).max(-1), nan=np.inf)
        branch = np.concatenate([[miss.argmin()], maps[:, miss.argmin()]])
        if miss.min() > 1e-6 or (branch == 4).any():
            continue
        q = np.unwrap(Q[np.arange(t.size), branch], axis=0)
        q += 2 * np.pi * np.round((home - q[0]) / (2 * np.pi))
        if np.abs(q[-1] - home).max() > 1e-6:
            continue
        prog |= {"grid_t": t, "grid_q": q}
        _, qd, qdd = _cartesian(robot, prog, t)
        if np.abs(qd).max() <= VMAX and np.abs(qdd).max() <= AMAX and _condition(robot, q).min() >= MIN_CONDITION:
            return prog
    return None


def _wrap(x: np.ndarray) -> np.ndarray:
    return np.abs(np.angle(np.exp(1j * x)))


def _condition(robot: Robot, q: np.ndarray) -> np.ndarray:
    s = np.linalg.svd(_fk_derivatives(robot, q, np.zeros_like(q))[0], compute_uv=False)
    with np.errstate(divide="ignore"):
        return 3.0 / np.sqrt((s**2).sum(-1) * (s**-2.0).sum(-1))


def _loguniform(rng, lo_hi, size=3):
    return np.exp(rng.uniform(np.log(lo_hi[0]), np.log(lo_hi[1]), size))


def draw_case(seed: int, index: int) -> Case:
    """Case ``index`` of the family ``seed`` (deterministic)."""
    rng = np.random.default_rng(np.random.SeedSequence(seed, spawn_key=(index,)))
    motion = FAMILIES[index % len(FAMILIES)]
    sensor, losses = str(rng.choice(list(SENSORS))), LOSS_CLASSES[rng.integers(len(LOSS_CLASSES))]
    stribeck = bool(rng.random() < 0.15)
    cycle = 9.0 if rng.random() < 0.7 else round(float(rng.uniform(6.0, 12.0)), 1)
    gear = _loguniform(rng, (5.0, 100.0))
    truth = {key: _loguniform(rng, CLASS_RANGES.get(losses, {}).get(key, RANGES[key])) for key in KEYS}
    if losses == "lossless_axis":
        axis = rng.integers(3)
        for key, value in (("rotor_inertia", 0.0), ("coulomb", 0.0), ("viscous", 0.0), ("efficiency", 1.0)):
            truth[key][axis] = value
    base = str(rng.choice([f for f in FAMILIES if f not in ("cartesian_scurve", "still_joint")]))
    base = base if motion == "still_joint" else motion
    still = int(rng.integers(3)) if motion == "still_joint" else -1
    for _ in range(100):  # an architecture and a program away from singularities
        alpha = rng.uniform(-np.pi, np.pi, 2)
        robot = _default_robot().with_alpha(*alpha)
        home = rng.uniform(-np.pi, np.pi, 3)
        if base == "cartesian_scurve":  # its path's condition is checked where it is followed
            if program := _draw_cartesian(rng, cycle, robot, home):
                break
            continue
        amp = np.where(np.arange(3) == still, rng.uniform(0.01, 0.05, 3), rng.uniform(0.3, 2.5, 3))
        joints = tuple(_draw_joint(rng, base, cycle, amp[i], i == still) for i in range(3))
        program = {"kind": "joint", "home": home, "joints": joints}
        t = np.linspace(0.0, cycle, int(cycle * 100) + 1)[:, None].repeat(3, 1)
        if _condition(robot, _motion(program, robot, t)[0]).min() >= MIN_CONDITION:
            break
    else:
        raise RuntimeError(f"case {index} of seed {seed}: no non-singular program found")
    return Case(
        index=index, seed=seed, motion=motion, sensor=sensor, losses=losses, stribeck=stribeck,
        alpha=(float(alpha[0]), float(alpha[1])), cycle=cycle, gear=gear, base=base, program=program,
        truth=truth, stribeck_ratio=rng.uniform(1.2, 2.0, 3), stribeck_speed=rng.uniform(0.05, 0.3, 3),
        drift=float(rng.uniform(0.0, 0.03)), jitter=float(rng.uniform(0.001, 0.004)),
        peak_fraction=rng.uniform(0.25, 1.45, 3), current=rng.uniform(1.0, 10.0, 3),
        logs=np.column_stack([rng.integers(4, 7, 6), rng.uniform(0.5, 3.0, (6, 2)), rng.integers(10**4, 9 * 10**5, 6)]),
        noise_seed=int(rng.integers(2**63)),
    )  # fmt: skip


def _torque(case: Case, robot: Robot, q, qd, qdd, factor) -> np.ndarray:
    """The declared drive form on the exact motion, friction scaled per sample by factor (n, 3)."""
    J, Tc, B, eta, v = (case.truth[k] for k in KEYS)
    load = inverse_dynamics(robot, q, qd, qdd) + J * qdd
    friction = Tc * np.tanh(qd / v) + B * qd
    if case.stribeck:
        friction += (case.stribeck_ratio - 1) * Tc * np.exp(-((qd / case.stribeck_speed) ** 2)) * np.tanh(qd / v)
    return np.where(load * qd >= 0.0, 1.0 / eta, eta) * load + factor * friction


def write_case(case: Case, root: Path, config: dict) -> dict:
    """``root/program.csv`` and ``root/raw/<name>/`` (session.yaml, run01..06.csv); the trajectory
    spec, the truth (Tc, B at the mean friction factor of each axis' identifying cycles) and peaks."""
    root, drawn = Path(root), _default_robot()
    if not np.allclose(np.r_[config["robot"]["a"], config["robot"]["d"]], np.r_[drawn.a, drawn.d]):
        raise ValueError("the family is drawn for the default config's robot geometry (a, d)")
    robot, prog = Robot.from_config(config["robot"]).with_alpha(*case.alpha), case.program
    sensor, T, N = SENSORS[case.sensor], case.cycle, case.gear
    t = np.linspace(0.0, T, int(round(T * 100)) + 1)
    q = _motion(prog, robot, t[:, None].repeat(3, 1))[0]
    root.mkdir(parents=True, exist_ok=True)
    pd.DataFrame({"t": t, "q1": q[:, 0], "q2": q[:, 1], "q3": q[:, 2]}).to_csv(root / "program.csv", index=False)
    peaks = [np.abs(x).max(0) for x in _motion(prog, robot, np.arange(0.0, T, 0.002)[:, None].repeat(3, 1))[1:]]
    rng, servo, runs = np.random.default_rng(case.noise_seed), sensor["servo_ms"] / 1000.0, []
    scale = N * sensor["counts"] / (2 * np.pi)  # counts per joint radian
    for run in range(len(SETS)):
        n, lead = int(case.logs[run, 0]), case.logs[run, 1]
        span = 1000.0 * (lead + n * T + case.logs[run, 2])
        polls = np.concatenate([[0], np.cumsum(rng.integers(16, 43, int(span / 16) + 2))])
        polls = polls[polls <= span]
        t = polls / 1000.0 - lead
        factor = 1.0 + np.cumsum(rng.normal(0.0, case.drift, (n, 3)), axis=0)
        shift = np.clip(rng.normal(0.0, case.jitter, (n, 3)), -3 * case.jitter, 3 * case.jitter)
        shift = shift[:, :1].repeat(3, 1) if prog["kind"] == "cartesian" else shift  # one path: one timing
        k = np.clip(np.floor(t / T).astype(int), 0, n - 1)
        tau = (t - k * T)[:, None] - shift[k]
        q, qd, qdd = _motion(prog, robot, tau)
        counts = np.floor(q * scale) - np.floor(_motion(prog, robot, tau - servo)[0] * scale)
        torque = _torque(case, robot, q, qd, qdd, factor[k])
        runs.append((polls, counts / servo * 60.0 / sensor["counts"], torque, factor))
    # the continuous torque (joint side) that puts each axis' logged peak at its drawn fraction of it
    cont = np.maximum(np.max([np.abs(r[2]).max(0) for r in runs], axis=0), 1e-3) / case.peak_fraction
    kt = np.clip(cont / (N * case.current), 1e-3, 10.0)
    axes = [
        {"gear_ratio": float(N[i]), "encoder_counts_per_rev": sensor["counts"], "torque_constant": float(kt[i])}
        | {"continuous_current": float(cont[i] / (N[i] * kt[i])), "velocity_delay_ms": sensor["servo_ms"] / 2}
        for i in range(3)
    ]
    folder = root / "raw" / case.name
    folder.mkdir(parents=True, exist_ok=True)
    session = {"trajectory": "program", "alpha": list(case.alpha), "robot_id": case.name, "robot": {}, "axes": axes}
    write_session(folder, session)
    for run, (labels, (polls, rpm, torque, _)) in enumerate(zip(SETS, runs), start=1):
        channels = [Channel.parse(s) for s in labels]
        pct = 100.0 * torque / cont + sensor["noise_percent"] * rng.standard_normal(torque.shape)
        values = np.column_stack([(pct if c.quantity == "torque" else rpm)[:, c.axis] for c in channels])
        header = {"controller": "bench family", "session": case.name, "run": str(run), "started": "simulated"}
        text = format_log(case.logs[run - 1, 3] + polls, channels, values, header)
        (folder / f"run{run:02d}.csv").write_text(text)
    level = np.array([np.concatenate([runs[r][3][:, i] for r in RUNS_OF_AXIS[i]]).mean() for i in range(3)])
    spec = {"kind": "joint_file", "file": str(root / "program.csv"), "cycle": T, "samples": 300}
    spec["reference_alpha"] = list(case.alpha)  # the schema's joint_file requires it
    truth = {k: case.truth[k] * (level if k in ("coulomb", "viscous") else 1.0) for k in KEYS}
    return {"trajectory": spec, "truth": truth, "peak_speed": peaks[0], "peak_acceleration": peaks[1]}

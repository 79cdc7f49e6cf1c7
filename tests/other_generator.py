"""Sessions made by another generator than the project's rig (no servo loop, no plant, none of the
rig's code): a lab's own motion program handed over as a ``kind: joint_file`` trajectory, drives
whose torque is the declared loss form on the true motion, and the sensors labs have.

* The motion: every joint out and back by its own distance with a cosine-blended velocity (not the
  plan's S-curve), its own start times; each cycle's moves start a few ms late or early, the
  friction drifts from cycle to cycle. The program file samples the mean motion at 100 Hz.
* The drive: tau = k (tau_rb + N^2 Jm theta'') + N Tc tanh(theta' / v) + N^2 B theta', k = 1/eta
  motoring, eta generating, on the exact motion (tau_rb of the project's rigid-body model).
* The sensors: an 8000-count encoder behind each gear read as a count difference over one 2 ms
  servo period (the logged velocity), a current reading with 0.1 % of the continuous current noise.
* The logger: 4 channels a run, polled every 16-42 ms (about 33 records/s), six runs of five cycles.
"""

from __future__ import annotations

from pathlib import Path

import numpy as np
import pandas as pd

from pipeline.io.acrview import Channel, format_log
from pipeline.io.session import write_session
from pipeline.model import Robot, inverse_dynamics

CYCLE = 9.0
#: per joint: distance [rad], start of the move out, its duration, start of the move back [s]
MOVES = np.array([[1.6, 0.6, 2.2, 4.9], [-1.9, 0.9, 2.6, 5.3], [1.1, 1.4, 1.8, 5.8]])
HOME = np.array([0.2, -0.7, 2.3])
#: joint-side truth per axis: N^2 Jm, N Tc, N^2 B, eta, v (tanh speed), gear ratio
TRUTH = {
    "rotor_inertia": np.array([0.0030, 0.0026, 0.0004]),
    "coulomb": np.array([0.12, 0.10, 0.025]),
    "viscous": np.array([0.012, 0.010, 0.0025]),
    "efficiency": np.array([0.86, 0.90, 0.88]),
    "coulomb_speed": np.array([0.03, 0.03, 0.06]),
}
GEAR = np.array([20.0, 20.0, 10.0])
COUNTS = 8000
KT, ICONT = np.array([0.123, 0.123, 0.094]), np.array([4.0, 4.0, 3.0])
SETS = [
    ["AXIS0 velocity", "AXIS0 torque", "AXIS1 velocity", "AXIS2 velocity"],
    ["AXIS1 velocity", "AXIS1 torque", "AXIS0 velocity", "AXIS2 velocity"],
    ["AXIS2 velocity", "AXIS2 torque", "AXIS0 velocity", "AXIS1 velocity"],
    ["AXIS0 velocity", "AXIS0 torque", "AXIS1 torque", "AXIS2 torque"],
    ["AXIS1 velocity", "AXIS1 torque", "AXIS0 torque", "AXIS2 torque"],
    ["AXIS2 velocity", "AXIS2 torque", "AXIS0 torque", "AXIS1 torque"],
]


def motion(t: np.ndarray, shifts: np.ndarray) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """q, q', q'' (n, 3) of one cycle's program at cycle times ``t``, each joint's moves ``shifts``
    (3,) s late: a cosine-blended velocity, out by the distance and back."""
    q, qd, qdd = (np.tile(HOME, (t.size, 1)).astype(float), np.zeros((t.size, 3)), np.zeros((t.size, 3)))
    for j, (dist, out, dur, back) in enumerate(MOVES):
        for start, sign in ((out, 1.0), (back, -1.0)):
            u = np.clip((t - start - shifts[j]) / dur, 0.0, 1.0)
            inside = (u > 0) & (u < 1)
            # s(u) = u - sin(2 pi u) / (2 pi): velocity 1 - cos(2 pi u), zero at both ends
            q[:, j] += sign * dist * (u - np.sin(2 * np.pi * u) / (2 * np.pi))
            qd[:, j] += np.where(inside, sign * dist / dur * (1 - np.cos(2 * np.pi * u)), 0.0)
            qdd[:, j] += np.where(inside, sign * dist / dur**2 * 2 * np.pi * np.sin(2 * np.pi * u), 0.0)
    return q, qd, qdd


def write_program(path: Path) -> dict:
    """The program file (the mean motion at 100 Hz) and its trajectory spec."""
    t = np.linspace(0.0, CYCLE, int(CYCLE * 100) + 1)
    q = motion(t, np.zeros(3))[0]
    pd.DataFrame({"t": t, "q1": q[:, 0], "q2": q[:, 1], "q3": q[:, 2]}).to_csv(path, index=False)
    return {"kind": "joint_file", "file": str(path), "cycle": CYCLE, "samples": 300}


def write_session_folder(folder: Path, config: dict, alpha: list[float], trajectory: str, seed: int) -> dict:
    """Six runs of five cycles into ``folder`` (session.yaml and run01..06.csv); returns the truth
    with the mean friction scale of every axis' cycles."""
    rng = np.random.default_rng(seed)
    robot = Robot.from_config(config["robot"]).with_alpha(*alpha)
    folder.mkdir(parents=True)
    axes = [
        {
            "gear_ratio": float(GEAR[i]),
            "encoder_counts_per_rev": COUNTS,
            "torque_constant": float(KT[i]),
            "continuous_current": float(ICONT[i]),
            "velocity_delay_ms": 1.5,  # the count difference over the 2 ms before the torque's poll
        }
        for i in range(3)
    ]
    write_session(folder, {"trajectory": trajectory, "alpha": [float(a) for a in alpha], "robot": {}, "axes": axes})
    dt, cycles = 0.001, 5
    scales = []
    for run, labels in enumerate(SETS, start=1):
        lead = rng.uniform(1.0, 2.5)
        t = np.arange(-lead, cycles * CYCLE + rng.uniform(1.0, 2.5), dt)
        k = np.clip(np.floor(t / CYCLE).astype(int), 0, cycles - 1)
        shifts = rng.normal(0.0, 0.004, (cycles, 3))
        friction = 1.0 + np.cumsum(rng.normal(0.0, 0.03, cycles))
        scales.append(friction)
        q, qd, qdd = motion_of_cycles(t - k * CYCLE, shifts[k])  # at rest at home before the first
        tau = joint_torque(robot, q, qd, qdd, friction[k])
        counts = np.floor(q * GEAR * COUNTS / (2 * np.pi))
        vel = np.zeros_like(counts)
        vel[2:] = (counts[2:] - counts[:-2]) / 0.002  # counts/s over the last servo period of 2 ms
        rpm = vel * 60.0 / COUNTS
        pct = 100.0 * tau / (ICONT * KT * GEAR)
        polls = np.cumsum(rng.integers(16, 43, size=int(t.size * dt * 1000 / 16) + 2))
        polls = polls[polls < (t[-1] - t[0]) * 1000.0]
        tick = (polls / 1000.0 / dt).astype(int)
        channels = [Channel.parse(s) for s in labels]
        values = np.empty((tick.size, len(channels)))
        for c, ch in enumerate(channels):
            if ch.quantity == "velocity":
                values[:, c] = rpm[tick, ch.axis]
            else:
                values[:, c] = pct[tick, ch.axis] + 0.1 * rng.standard_normal(tick.size)
        host = 50000 + polls
        header = {"controller": "other generator", "session": folder.name, "run": str(run), "started": "lab"}
        (folder / f"run{run:02d}.csv").write_text(format_log(host, channels, values, header))
    return {"friction": np.array(scales)}  # (run, cycle) scale of the friction


def motion_of_cycles(t: np.ndarray, shifts: np.ndarray) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """:func:`motion` of every sample at its own cycle time ``t`` (n,) and moves' delays (n, 3)."""
    out = [np.empty((t.size, 3)) for _ in range(3)]
    for row in np.unique(shifts, axis=0):
        at = np.all(shifts == row, axis=1)
        for x, part in zip(out, motion(t[at], row), strict=True):
            x[at] = part
    return tuple(out)


def joint_torque(robot: Robot, q, qd, qdd, friction: np.ndarray) -> np.ndarray:
    """The declared loss form on the exact motion, each sample's friction scaled by ``friction`` (n,)."""
    rb = inverse_dynamics(robot, q, qd, qdd)
    load = rb + TRUTH["rotor_inertia"] * qdd
    k = np.where(load * qd >= 0.0, 1.0 / TRUTH["efficiency"], TRUTH["efficiency"])
    tanh = np.tanh(qd / TRUTH["coulomb_speed"])
    return k * load + friction[:, None] * (TRUTH["coulomb"] * tanh + TRUTH["viscous"] * qd)

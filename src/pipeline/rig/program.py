"""The program the simulated robot runs in one run: its reference joint motion over every cycle,
as the plan has it or departing from it (config ``rig.program``, off by default), and the window
of each cycle's actual motion (the truth the signal stages are judged against).

Departures, each on its own or combined: the moves' limits scaled (``limits_scale``), another blend
(``blend``: :mod:`pipeline.motion.blends`), every move started ``start_delay`` s late, a cycle period
``period_scale`` times the plan's. A ``joint_scurve`` trajectory runs as its moves (each move's start
jittered on its own); any other kind as its planned joint motion for the session's architecture
(:func:`pipeline.motion.planned.planned_motion`: the path followed, or the joint file), repeated
every period, each cycle shifted by its jitter.
"""

from __future__ import annotations

from collections.abc import Mapping
from dataclasses import dataclass

import numpy as np

from ..model import Robot
from ..motion.blends import moves
from ..motion.planned import planned_motion
from ..motion.scurve import Limits
from ..signals.motion_events import REST_FRACTION, onset_time

#: ``rig.program`` when the config says nothing: the robot runs the plan
PLAN = {
    "limits_scale": 1.0,
    "blend": "scurve",
    "start_delay": 0.0,
    "period_scale": 1.0,
    "clock_drift_ppm": 0.0,
    "gaps": 0,
    "cut_mid_cycle": False,
}


def settings(rig: Mapping) -> dict:
    """The run's program settings: :data:`PLAN` updated by the config's ``rig.program``."""
    return {**PLAN, **dict(rig.get("program", {}))}


@dataclass(frozen=True)
class Reference:
    """Reference q, q', q'' at the servo ticks (ticks, 3); per cycle and joint the rig-time [start,
    end] of its reference motion (cycles, 3, 2; NaN: the joint does not move); the period [s]."""

    q: np.ndarray
    qd: np.ndarray
    qdd: np.ndarray
    joints: np.ndarray
    period: float
    clock: np.ndarray  # (cycles,) where each cycle's motion as a whole stands: the plan's zero moved
    # by the start delay and the mean of its moves' jitter

    @property
    def motion(self) -> np.ndarray:
        """Per cycle the rig-time [start, end] of the motion of any joint (cycles, 2)."""
        return np.stack([np.nanmin(self.joints[..., 0], axis=1), np.nanmax(self.joints[..., 1], axis=1)], 1)


def scaled_limits(spec: Mapping, scale: float) -> dict:
    """The trajectory's limits with velocity, acceleration, deceleration and jerk times ``scale``."""
    return {k: float(v) * scale for k, v in spec["limits"].items()}


def _moving(qd: np.ndarray) -> np.ndarray:
    return np.any(np.abs(qd) > 1e-9, axis=-1)


def joint_moves(spec: Mapping, prog: Mapping, t: np.ndarray, jitter: np.ndarray) -> Reference:
    """The out-and-back moves of a ``joint_scurve`` trajectory over ``len(jitter)`` cycles."""
    cycles = jitter.shape[0]
    period = float(spec["cycle"]) * float(prog["period_scale"])
    base = np.arange(cycles) * period + float(prog["start_delay"])
    starts = np.stack([base + jitter[:, 0], base + float(spec["return_at"]) + jitter[:, 1]], 1).ravel()
    target = np.asarray(spec["target"], float)
    distances = target[:, None] * np.tile([1.0, -1.0], cycles)[None, :]
    limits = Limits.from_config(scaled_limits(spec, float(prog["limits_scale"])))
    program = moves(prog["blend"], np.asarray(spec["home"], float), np.tile(starts, (3, 1)), distances, limits)
    q, qd, qdd = program.evaluate(t)
    begin = np.tile(starts, (3, 1))
    end = begin + program.move_durations
    real = distances != 0.0
    begin = np.where(real, begin, np.inf).reshape(3, cycles, 2).min(axis=2).T  # (cycles, joints)
    end = np.where(real, end, -np.inf).reshape(3, cycles, 2).max(axis=2).T
    joints = np.stack([begin, end], -1)
    joints[~np.isfinite(joints)] = np.nan
    clock = np.arange(cycles) * period + float(prog["start_delay"]) + jitter.mean(axis=1)
    return Reference(q, qd, qdd, joints, period, clock)


def repeated_cycle(
    name: str, spec: Mapping, robot: Robot, path: Mapping, prog: Mapping, t: np.ndarray, jitter: np.ndarray
) -> Reference:
    """One planned cycle of the session's architecture (limits scaled), repeated every period."""
    cycles = jitter.shape[0]
    dt = float(t[1] - t[0])
    run_spec = {**spec, "limits": scaled_limits(spec, float(prog["limits_scale"]))} if "limits" in spec else spec
    phase, qc, qdc, qddc = planned_motion(name, run_spec, dt, robot, path)
    period = float(spec["cycle"]) * float(prog["period_scale"])
    begins = np.arange(cycles) * period + float(prog["start_delay"]) + jitter[:, 0]
    k = np.clip(np.searchsorted(begins, t, side="right") - 1, 0, cycles - 1)
    tau = np.clip(t - begins[k], 0.0, phase[-1])
    q, qd, qdd = (np.stack([np.interp(tau, phase, x[:, j]) for j in range(3)], -1) for x in (qc, qdc, qddc))
    if not _moving(qdc).any():
        raise ValueError(f"trajectory {name!r}: the planned cycle does not move")
    window = np.full((3, 2), np.nan)
    for j in range(3):
        moving = np.flatnonzero(np.abs(qdc[:, j]) > 1e-9)
        if moving.size:
            window[j] = phase[[moving[0], moving[-1]]]
    return Reference(q, qd, qdd, begins[:, None, None] + window[None], period, begins)


def reference(config: Mapping, session: Mapping, prog: Mapping, t: np.ndarray, jitter: np.ndarray) -> Reference:
    """The run's reference motion for the session (``rig.sessions.<name>``) at rig times ``t``."""
    name = session["trajectory"]
    spec = config["trajectories"][name]
    if spec["kind"] == "joint_scurve":
        return joint_moves(spec, prog, t, jitter)
    robot = Robot.from_config(config["robot"]).with_alpha(*session["alpha"])
    return repeated_cycle(name, spec, robot, config["path"], prog, t, jitter)


def cycle_edges(motion: np.ndarray, period: float) -> np.ndarray:
    """Edges (cycles + 1,) of the cycles' energy windows, at rest: halfway between one cycle's end
    of motion and the next one's start, and as far before the first and after the last."""
    rest = motion[1:, 0] - motion[:-1, 1]
    half = 0.5 * (rest.min() if rest.size else period - (motion[0, 1] - motion[0, 0]))
    return np.concatenate([[motion[0, 0] - half], 0.5 * (motion[:-1, 1] + motion[1:, 0]), [motion[-1, 1] + half]])


def joint_starts(t: np.ndarray, qd: np.ndarray, windows: np.ndarray) -> np.ndarray:
    """Each joint's physical start of motion in each cycle (cycles, 3) [rig s], NaN for a joint
    that does not move: its true velocity at the servo rate, its start placed as the signal stages
    place one (:func:`pipeline.signals.motion_events.onset_time`). A joint held by friction
    starts later than its reference (tens of ms for the shoulder and the elbow on Table I);
    ``windows`` (cycles, 2) bound the search."""
    speed = np.abs(qd)
    peak = np.percentile(speed, 99.9, axis=0)
    out = np.full((windows.shape[0], 3), np.nan)
    for c, (lo, hi) in enumerate(windows):
        inside = np.flatnonzero((t >= lo - 0.05) & (t <= hi))
        for j in range(3):
            if peak[j] <= 0:
                continue
            rel = speed[inside, j] / peak[j]
            moving = np.flatnonzero(rel > REST_FRACTION)
            if moving.size == 0:
                continue
            out[c, j] = onset_time(1000.0 * t[inside], rel, int(moving[0]), +1) / 1000.0
    return out

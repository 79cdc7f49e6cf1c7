"""Task trajectories: an end-point path p(t) with its velocity v(t) and acceleration a(t).

Two kinds, both one repeated cycle (config ``trajectories``):

* ``joint_scurve`` - the Table I motion: jerk-limited moves of every joint of the *reference*
  architecture from ``home`` by ``target`` and back, turned into p(t) by forward kinematics
  (Eq. 7), v = J theta' (Eq. 9) and a = J theta'' + J' theta' (Eq. 10). Every other architecture
  must track the same p(t).
* ``cartesian_scurve`` - a pick-and-place path defined in Cartesian space: straight lines
  between waypoints, each a jerk-limited move along the line, with a dwell after each move.
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import TYPE_CHECKING

import numpy as np

from .scurve import Limits, MoveProgram, move_segments

if TYPE_CHECKING:  # the model (and its compiled kernels) loads only where a path is built
    from ..model import Robot


@dataclass(frozen=True)
class TaskTrajectory:
    """Samples of one cycle: t (T,), p, v, a (T, 3); q_ref (T, 3) for a joint-space task."""

    name: str
    t: np.ndarray
    p: np.ndarray
    v: np.ndarray
    a: np.ndarray
    q_ref: np.ndarray | None = None
    qd_ref: np.ndarray | None = None
    qdd_ref: np.ndarray | None = None


def cycle_times(cycle: float, samples: int) -> np.ndarray:
    """``samples`` uniform times over one closed cycle, both ends included (for the trapezoid rule)."""
    if samples < 2:
        raise ValueError("a trajectory needs at least 2 samples")
    return np.linspace(0.0, float(cycle), int(samples))


def joint_program(spec: dict) -> MoveProgram:
    """The out-and-back joint moves of a ``joint_scurve`` trajectory (Table I)."""
    home = np.asarray(spec["home"], float)
    target = np.asarray(spec["target"], float)
    starts = np.tile([0.0, float(spec["return_at"])], (3, 1))
    distances = np.stack([target, -target], axis=1)
    return MoveProgram(home=home, starts=starts, distances=distances, limits=Limits.from_config(spec["limits"]))


def joint_motion(spec: dict):
    """The joint program of a trajectory whose kind is one of :data:`pipeline.motion.JOINT_PROGRAMS`:
    an object with ``evaluate(t)`` -> q, q', q''."""
    if spec["kind"] == "joint_file":
        from .joint_file import JointFileProgram

        return JointFileProgram.from_spec(spec)
    return joint_program(spec)


def joint_scurve(name: str, spec: dict, robot: Robot, t: np.ndarray) -> TaskTrajectory:
    """Table I (or a joint program file): joint motion of the reference architecture mapped to the
    Cartesian path."""
    from ..model import forward_kinematics, jacobian, jacobian_dot

    ref = robot.with_alpha(*spec["reference_alpha"])
    q, qd, qdd = joint_motion(spec).evaluate(t)
    p = forward_kinematics(ref, q)
    J = jacobian(ref, q)
    Jd = jacobian_dot(ref, q, qd)
    v = np.einsum("tij,tj->ti", J, qd)
    a = np.einsum("tij,tj->ti", J, qdd) + np.einsum("tij,tj->ti", Jd, qd)
    return TaskTrajectory(name, t, p, v, a, q, qd, qdd)


def cartesian_scurve(name: str, spec: dict, t: np.ndarray) -> TaskTrajectory:
    """Pick and place: jerk-limited straight moves through ``waypoints`` (closed loop), dwelling
    ``dwell`` seconds after each move; the path returns to the first waypoint."""
    pts = np.asarray(spec["waypoints"], float)
    if not np.allclose(pts[0], pts[-1]):
        pts = np.vstack([pts, pts[:1]])
    legs = np.diff(pts, axis=0)
    lengths = np.linalg.norm(legs, axis=1)
    if np.any(lengths == 0):
        raise ValueError(f"trajectory {name!r}: two consecutive waypoints coincide")
    limits = Limits.from_config(spec["limits"])
    # one "axis" = the arc length; moves back to back, each followed by the dwell
    durations = np.array([move_segments(L, limits)[0].sum() for L in lengths])
    starts = np.concatenate([[0.0], np.cumsum(durations + float(spec["dwell"]))[:-1]])
    if starts[-1] + durations[-1] > t[-1] + 1e-9:
        raise ValueError(
            f"trajectory {name!r}: the moves take {starts[-1] + durations[-1]:.3f} s, longer than the "
            f"{t[-1]:.3f} s cycle"
        )
    program = MoveProgram(home=np.zeros(1), starts=starts[None], distances=lengths[None], limits=limits)
    s, sd, sdd = (x[:, 0] for x in program.evaluate(t))
    # leg index of every sample from the cumulative arc length
    cum = np.concatenate([[0.0], np.cumsum(lengths)])
    leg = np.clip(np.searchsorted(cum, s, side="right") - 1, 0, len(legs) - 1)
    unit = legs / lengths[:, None]
    p = pts[leg] + (s - cum[leg])[:, None] * unit[leg]
    v = sd[:, None] * unit[leg]
    a = sdd[:, None] * unit[leg]
    return TaskTrajectory(name, t, p, v, a)


def plan_problem(name: str, spec: dict) -> str | None:
    """Why the moves of trajectory ``name`` cannot be planned inside its cycle (waypoints that
    coincide, moves that overlap or outlast the cycle, a joint program file that does not read as
    one cycle), or None: the workflow checks it before any job (no robot, no path following), so
    that no sweep job fails on it."""
    cycle = float(spec["cycle"])
    try:
        if spec["kind"] == "joint_file":  # read whole (bounded: 16 MiB, 100,000 rows) and checked
            from ..errors import LogFormatError
            from .joint_file import read_joint_file

            try:
                _, q = read_joint_file(spec["file"], cycle)
            except LogFormatError as exc:
                return str(exc)
            if not np.ptp(q, axis=0).any():
                return f"{spec['file']}: q1, q2, q3 never change: the cycle does not move"
        elif spec["kind"] == "cartesian_scurve":
            cartesian_scurve(name, spec, cycle_times(cycle, 2))
        elif spec["kind"] == "joint_scurve":
            if not np.any(np.asarray(spec["target"], float)):
                return "every target distance is 0: the cycle does not move"
            program = joint_program(spec)
            ends = program.starts[:, -1] + program.move_durations[:, -1]
            if ends.max() > cycle + 1e-9:
                axis = int(np.argmax(ends))
                return (
                    f"the return move of joint {axis + 1} ends at {ends[axis]:.3f} s, after the {cycle:g} s cycle: "
                    "raise the limits or lengthen the cycle"
                )
    except ValueError as exc:
        return str(exc).removeprefix(f"trajectory {name!r}: ")
    return None


def check_plans(config: dict) -> dict:
    """Every trajectory of a validated config whose moves can be planned (:func:`plan_problem`);
    :class:`~pipeline.errors.ConfigError`, one line naming it, if one cannot: the workflow's
    check before any job, beside :func:`pipeline.io.config.check_config`."""
    from ..errors import ConfigError, bounded

    for name, spec in config.get("trajectories", {}).items():
        if problem := plan_problem(name, spec):
            field = f"trajectories.{name}.file" if spec["kind"] == "joint_file" else f"trajectories.{name}"
            raise ConfigError(bounded(f"config: field {field}: {problem}"))
    return config


def build_trajectory(name: str, spec: dict, robot: Robot, samples: int | None = None) -> TaskTrajectory:
    """Sample the trajectory ``name`` of the config over one cycle."""
    t = cycle_times(spec["cycle"], samples if samples is not None else spec["samples"])
    kind = spec["kind"]
    if kind in ("joint_scurve", "joint_file"):
        return joint_scurve(name, spec, robot, t)
    if kind == "cartesian_scurve":
        return cartesian_scurve(name, spec, t)
    raise ValueError(f"trajectory {name!r}: unknown kind {kind!r}")

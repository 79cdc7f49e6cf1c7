"""The planned joint motion of one cycle of a session's trajectory (the segmentation template).

For a joint-space trajectory (Table I) the program itself; for a Cartesian one, the joint path
the session's architecture follows (first feasible IK branch). Only the plan is used, never the
start time of a log.
"""

from __future__ import annotations

import numpy as np

from ..model import Robot
from ..model.path import follow_path
from ..trajectory import build_trajectory, joint_program


def planned_joint_motion(config: dict, robot_config: dict, trajectory: str, step_s: float) -> tuple[np.ndarray, np.ndarray, float]:
    """(t, qd (n, 3), period) of one planned cycle sampled every ``step_s``."""
    spec = config["trajectories"][trajectory]
    period = float(spec["cycle"])
    t = np.arange(int(round(period / step_s))) * step_s
    if spec["kind"] == "joint_scurve":
        _, qd, _ = joint_program(spec).evaluate(t)
        return t, qd, period
    robot = Robot.from_config(robot_config)
    traj = build_trajectory(trajectory, spec, robot, samples=t.size + 1)
    res = follow_path(robot, traj.p, traj.v, traj.a, max_step=config["path"]["max_step"], min_condition=config["path"]["min_condition"])
    ok = np.flatnonzero(res.feasible)
    if ok.size == 0:
        raise ValueError(f"trajectory {trajectory!r} is infeasible for the session's architecture: no template")
    qd = res.qd[ok[0]][:-1]
    return np.interp(t, traj.t[:-1], traj.t[:-1]), qd, period

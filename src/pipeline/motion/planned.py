"""The planned motion of one cycle of a trajectory: what the rig runs, what segmentation looks
for (the template) and what the model stage evaluates.

A ``joint_scurve`` trajectory (Table I) is its joint program itself; any other trajectory is
followed by the architecture along its Cartesian path (Algorithms 1, 2: :func:`follow_path`),
the first feasible IK branch taken. Only the plan is used, never the start time of a log.
"""

from __future__ import annotations

from collections.abc import Mapping
from typing import TYPE_CHECKING

import numpy as np

from ..errors import InfeasibleError
from . import JOINT_PROGRAMS
from .trajectory import build_trajectory, joint_motion

if TYPE_CHECKING:  # the model (and its compiled kernels) loads only for a path to follow
    from ..model import Robot


def needs_robot(spec: Mapping) -> bool:
    """Whether the planned joint motion of a trajectory depends on the robot (and the ``path``
    settings): true for every kind but a joint program (:data:`pipeline.motion.JOINT_PROGRAMS`)."""
    return spec["kind"] not in JOINT_PROGRAMS


def planned_motion(name: str, spec: Mapping, step: float, robot: Robot | None = None, path: Mapping | None = None):
    """(phase, q, qd, qdd) of one planned cycle every ``step`` seconds, both ends included.

    ``robot`` and ``path`` (``max_step``, ``min_condition``) are needed when
    :func:`needs_robot`; InfeasibleError if the architecture cannot follow the path."""
    n = int(round(spec["cycle"] / step)) + 1
    phase = np.linspace(0.0, spec["cycle"], n)
    if not needs_robot(spec):
        q, qd, qdd = joint_motion(spec).evaluate(phase)
        return phase, q, qd, qdd
    from ..model.path import Status, follow_path

    traj = build_trajectory(name, spec, robot, samples=n)
    res = follow_path(
        robot, traj.p, traj.v, traj.a, max_step=path["max_step"], min_condition=path["min_condition"], t=traj.t
    )
    feasible = np.flatnonzero(res.feasible)
    if feasible.size == 0:
        why = sorted({Status(int(s)).name.lower().replace("_", " ") for s in np.ravel(res.status)})
        alpha = ", ".join(f"{a:.4g}" for a in np.ravel(robot.alpha)[:2])
        raise InfeasibleError(
            f"trajectory {name!r} cannot be followed at alpha = ({alpha}): no IK branch runs the whole path "
            f"({', '.join(why)}; path.max_step, path.min_condition)"
        )
    b = feasible[0]
    return phase, res.q[b], res.qd[b], res.qdd[b]


def velocity_template(
    name: str, spec: Mapping, step: float, robot: Robot | None = None, path: Mapping | None = None
) -> tuple[dict[int, np.ndarray], float]:
    """The segmentation template: ({joint: planned theta' every ``step`` s}, period), the cycle's
    closing sample dropped so that the template tiles the cycle."""
    _, _, qd, _ = planned_motion(name, spec, step, robot, path)
    return {j + 1: qd[:-1, j] for j in range(3)}, float(spec["cycle"])


def session_template(session, config: Mapping, step: float) -> tuple[dict[int, np.ndarray], float]:
    """:func:`velocity_template` of a session's trajectory and architecture; reads the config's
    ``trajectories.{trajectory}`` and, when :func:`needs_robot`, ``robot`` and ``path``."""
    spec = session.check_trajectory(config)
    robot = path = None
    if needs_robot(spec):
        from ..model import Robot

        robot, path = Robot.from_config(session.robot_config(config["robot"])), config["path"]
    return velocity_template(session.trajectory, spec, step, robot, path)

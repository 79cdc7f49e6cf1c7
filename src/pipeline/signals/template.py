"""The planned joint motion of one cycle of a session's trajectory (the segmentation template).

Only the plan is used, never the start time of a log: :func:`pipeline.analytic.planned_motion`
(the joint program for a joint-space trajectory, the followed joint path otherwise), with the
cycle's closing sample dropped so that the template tiles the cycle.
"""

from __future__ import annotations

import numpy as np

from ..analytic import planned_motion
from ..model import Robot


def planned_joint_motion(config: dict, robot_config: dict, trajectory: str, step_s: float) -> tuple[np.ndarray, np.ndarray, float]:
    """(t, qd (n, 3), period) of one planned cycle sampled every ``step_s``, end excluded."""
    period = float(config["trajectories"][trajectory]["cycle"])
    phase, _, qd, _ = planned_motion(config, Robot.from_config(robot_config), trajectory, step_s)
    return phase[:-1], qd[:-1], period

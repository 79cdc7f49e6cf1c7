"""Path following (Algorithms 1 and 2): a continuous joint trajectory along a Cartesian path.

At every sample the closed-form IK gives up to four solutions; starting from a chosen branch, the
next sample takes the solution nearest to the joint vector predicted from the previous sample,
q + theta' h + theta'' h^2 / 2 over the time step h (Algorithm 1; without sample times, the
previous joint vector itself). Then
theta' = J^-1 v (Eq. 9) and theta'' = J^-1 (a - J' theta') (Eq. 10 with the sign corrected).

An architecture is *infeasible* for the path, reported per architecture and start branch and never
raised, when a sample has no solution near the tracked branch (``UNREACHABLE``), the nearest
solution is further than ``max_step`` from the prediction (``BRANCH_JUMP``: a jump of branch is
O(1) rad whatever the sampling, while a predicted motion is off by O(jerk h^3)), or the Jacobian's
inverse condition number
``3 / (|J|_F |J^-1|_F)`` drops below ``min_condition`` (``SINGULAR``).
"""

from __future__ import annotations

from dataclasses import dataclass
from enum import IntEnum

import numpy as np
from numba import njit

from . import kernels as K
from ._batching import flatten, kernel_argument
from .robot import Robot

DEFAULT_MAX_STEP = 0.25  # rad a joint may deviate from its predicted position at the next sample
DEFAULT_MIN_CONDITION = 1e-3


class Status(IntEnum):
    """Outcome of following a path with one architecture and start branch."""

    OK = K.STATUS_OK
    UNREACHABLE = K.STATUS_UNREACHABLE
    BRANCH_JUMP = K.STATUS_BRANCH_JUMP
    SINGULAR = K.STATUS_SINGULAR
    NOT_FOLLOWED = K.STATUS_NOT_FOLLOWED


@dataclass(frozen=True)
class PathResult:
    """Joint trajectories and torques (..., [branch,] T, 3) and the status (..., [branch]) of each."""

    q: np.ndarray
    qd: np.ndarray
    qdd: np.ndarray
    tau: np.ndarray
    status: np.ndarray

    @property
    def feasible(self) -> np.ndarray:
        return self.status == Status.OK


@njit(cache=True)
def _follow_loop(P, t, p, v, a, branches, max_step, min_condition, q, qd, qdd, tau, status):
    # serial: its callers follow one or a few architectures (the model stage, the report), the
    # sweep's many go through the sweep kernel; numba's parallel=True here only adds compile time
    n_arch = P.shape[0]
    n_t = p.shape[1]
    CALL = np.empty((n_t, 4, 6))
    T = np.empty(8)
    solved = np.zeros(1, dtype=np.int64)
    for i in range(n_arch):
        solved[0] = 0  # a new architecture: no sample's IK solved yet
        for b in range(branches.shape[0]):
            status[i, b] = K.follow_path(
                P[i],
                CALL,
                solved,
                p[i],
                T,
                t,
                v[i],
                a[i],
                branches[b],
                max_step,
                min_condition,
                q[i, b],
                qd[i, b],
                qdd[i, b],
                tau[i, b],
            )


def follow_path(
    robot: Robot,
    p,
    v,
    a,
    branch: int | None = None,
    max_step: float = DEFAULT_MAX_STEP,
    min_condition: float = DEFAULT_MIN_CONDITION,
    t=None,
) -> PathResult:
    """Follow the path p, v, a (..., T, 3) sampled at times ``t`` (T,) with every architecture
    of ``robot``. Without ``t`` the branch is tracked to the nearest solution of the previous
    sample, which tells a branch jump from fast motion only when the samples are dense.

    ``branch`` picks the IK solution (0-3) at the first sample; ``None`` follows all four and
    puts a branch axis before the time axis. The robot's batch axes align with the leading axes
    of p (use shape ``(1, ..., 1, T, 3)`` for one path shared by all architectures).
    """
    P, (pf, vf, af), batch, _ = flatten(robot, [p, v, a], [2, 2, 2])
    if len(batch) > len(robot.shape):
        # extra batch axes of the path beyond the robot's: fold them into the architecture axis
        raise ValueError("follow_path takes paths with no batch axes beyond the robot's")
    pf, vf, af = (x[:, 0] for x in (pf, vf, af))
    branches = np.arange(4) if branch is None else np.array([int(branch)])
    if np.any((branches < 0) | (branches > 3)):
        raise ValueError("branch must be 0, 1, 2 or 3")
    n_p, n_t = pf.shape[:2]
    t = kernel_argument(np.zeros(n_t) if t is None else np.asarray(t, dtype=float).reshape(-1))
    if t.shape != (n_t,):
        raise ValueError(f"t has {t.size} sample times, the path {n_t} samples")
    q, qd, qdd, tau = (np.empty((n_p, len(branches), n_t, 3)) for _ in range(4))
    status = np.empty((n_p, len(branches)), dtype=np.int64)
    _follow_loop(P, t, pf, vf, af, branches, float(max_step), float(min_condition), q, qd, qdd, tau, status)
    squeeze = branch is not None
    shape = tuple(batch)

    def out(x, core):
        x = x.reshape(shape + x.shape[1:])
        return x[..., 0, *([slice(None)] * core)] if squeeze else x

    return PathResult(out(q, 2), out(qd, 2), out(qdd, 2), out(tau, 2), out(status, 0))

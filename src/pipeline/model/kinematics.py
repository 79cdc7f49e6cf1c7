"""Kinematics of the 3R robot: forward (Eq. 7), Jacobian and its derivative (Eq. 8), inverse.

All functions take a :class:`~pipeline.model.robot.Robot` (one architecture or a batch) and
arrays whose leading axes broadcast against the robot's batch axes (see the robot module).
"""

from __future__ import annotations

import numpy as np
from numba import njit

from . import kernels as K
from ._batching import flatten, unflatten
from .robot import Robot


@njit(cache=True)
def _fk_loop(P, q, p):
    for i in range(q.shape[0]):
        for n in range(q.shape[1]):
            X, Z, O = K.frames(P[i], q[i, n])
            for k in range(3):
                p[i, n, k] = O[3][k]


@njit(cache=True)
def _jac_loop(P, q, qd, J, Jd, with_dot):
    for i in range(q.shape[0]):
        for n in range(q.shape[1]):
            X, Z, O = K.frames(P[i], q[i, n])
            cols = K.jacobian(Z, O)
            for c in range(3):
                for r in range(3):
                    J[i, n, r, c] = cols[c][r]
            if with_dot:
                W, WD, VO, AO = K.motion(Z, O, qd[i, n], K.ZERO3, 0.0)
                dcols = K.jacobian_dot(Z, O, W, VO)
                for c in range(3):
                    for r in range(3):
                        Jd[i, n, r, c] = dcols[c][r]


@njit(cache=True)
def _ik_loop(P, p, Q):
    T = np.empty(8)
    C = np.empty((4, 6))
    for i in range(p.shape[0]):
        for n in range(p.shape[1]):
            K.inverse_kinematics_cs(P[i], p[i, n, 0], p[i, n, 1], p[i, n, 2], C, T)
            K.angles_from_cs(C, Q[i, n])


def forward_kinematics(robot: Robot, q) -> np.ndarray:
    """End-point position p = f(theta) (Eq. 7): q (..., 3) -> p (..., 3)."""
    P, (qf,), batch, _ = flatten(robot, [q], [1])
    p = np.empty(qf.shape)
    _fk_loop(P, qf, p)
    return unflatten(p, batch)


def jacobian(robot: Robot, q) -> np.ndarray:
    """Position Jacobian J_p = d p / d theta (Eq. 8): q (..., 3) -> (..., 3, 3)."""
    P, (qf,), batch, _ = flatten(robot, [q], [1])
    J = np.empty(qf.shape + (3,))
    _jac_loop(P, qf, qf, J, J, False)
    return unflatten(J, batch)


def jacobian_dot(robot: Robot, q, qd) -> np.ndarray:
    """Time derivative of the Jacobian along the motion (q, qd): (..., 3) each -> (..., 3, 3)."""
    P, (qf, qdf), batch, _ = flatten(robot, [q, qd], [1, 1])
    J = np.empty(qf.shape + (3,))
    Jd = np.empty(qf.shape + (3,))
    _jac_loop(P, qf, qdf, J, Jd, True)
    return unflatten(Jd, batch)


#: how far a branch's end point may miss the target, relative to the robot's size (sum |a| + |d|)
IK_TOLERANCE = 1e-7


def inverse_kinematics(robot: Robot, p) -> np.ndarray:
    """Every real solution of the position problem: p (..., 3) -> q (..., 4, 3).

    Pieper's reduction gives a quartic in tan(theta3/2) (solved in closed form by Ferrari's
    method and polished by Newton steps); theta2 follows from a 2x2 linear system and theta1
    from atan2. Rows are NaN where a branch has no real solution. Angles are in (-pi, pi].
    """
    P, (pf,), batch, _ = flatten(robot, [p], [1])
    Q = np.empty(pf.shape[:2] + (4, 3))
    _ik_loop(P, pf, Q)
    # a branch that does not reach the target is no solution (where two roots of the quartic nearly
    # merge, the 2x2 system for theta2 can be ill-conditioned): NaN, like a branch with no real root
    reached = np.empty((Q.shape[0], Q.shape[1] * 4, 3))
    _fk_loop(P, np.nan_to_num(Q).reshape(Q.shape[0], -1, 3), reached)
    miss = np.linalg.norm(reached.reshape(Q.shape) - pf[:, :, None, :], axis=-1)
    scale = np.abs(P[:, :6]).sum(axis=-1)[:, None, None]  # packed a, d: the robot's sum |a| + |d|
    Q[miss > IK_TOLERANCE * np.maximum(scale, 1e-12)] = np.nan
    return unflatten(Q, batch)

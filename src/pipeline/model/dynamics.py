"""Inverse dynamics of the point-mass model: tau = M(q) q'' + V(q, q') + G(q) (Eq. 11-13).

Exact rigid-body dynamics of the mass model of docs/method.md (the Appendix A slips of the paper are
not reproduced), by Newton-Euler recursion over point masses, which equals the Lagrange form.
Friction is not modelled (as in the paper).
"""

from __future__ import annotations

import numpy as np
from numba import njit

from . import kernels as K
from ._batching import flatten, unflatten
from .robot import Robot


@njit(cache=True)
def _rnea_loop(P, q, qd, qdd, with_gravity, tau):
    for i in range(q.shape[0]):
        for n in range(q.shape[1]):
            t = K.rnea(P[i], q[i, n], qd[i, n], qdd[i, n], with_gravity)
            for k in range(3):
                tau[i, n, k] = t[k]


@njit(cache=True)
def _mass_matrix_loop(P, q, M):
    zero = np.zeros(3)
    unit = np.zeros(3)
    for i in range(q.shape[0]):
        for n in range(q.shape[1]):
            for j in range(3):
                unit[:] = 0.0
                unit[j] = 1.0
                col = K.rnea(P[i], q[i, n], zero, unit, False)
                for k in range(3):
                    M[i, n, k, j] = col[k]


def _rnea(robot, q, qd, qdd, with_gravity):
    P, (qf, qdf, qddf), batch, _ = flatten(robot, [q, qd, qdd], [1, 1, 1])
    tau = np.empty(np.broadcast_shapes(qf.shape, qdf.shape, qddf.shape))
    _rnea_loop(P, qf, qdf, qddf, with_gravity, tau)
    return unflatten(tau, batch)


def inverse_dynamics(robot: Robot, q, qd, qdd) -> np.ndarray:
    """Joint torques tau (..., 3) [N m] for joint positions, velocities, accelerations (Eq. 13)."""
    return _rnea(robot, q, qd, qdd, True)


def mass_matrix(robot: Robot, q) -> np.ndarray:
    """Inertia matrix M(q) (..., 3, 3) of Eq. 13 (symmetric, positive definite off singular masses)."""
    P, (qf,), batch, _ = flatten(robot, [q], [1])
    M = np.empty(qf.shape + (3,))
    _mass_matrix_loop(P, qf, M)
    return unflatten(M, batch)


def coriolis_centrifugal(robot: Robot, q, qd) -> np.ndarray:
    """Velocity-product torques V(q, q') (..., 3) of Eq. 13 (Coriolis and centrifugal)."""
    q = np.asarray(q, float)
    return _rnea(robot, q, qd, np.zeros(q.shape[-1:]), False)


def gravity(robot: Robot, q) -> np.ndarray:
    """Gravity torques G(q) (..., 3) of Eq. 13."""
    q = np.asarray(q, float)
    zero = np.zeros(q.shape[-1:])
    return _rnea(robot, q, zero, zero, True)

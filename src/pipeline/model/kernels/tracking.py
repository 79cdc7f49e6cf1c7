"""Path following along one IK branch (Algorithms 1 and 2, Eq. 9, 10, 13).

Kernels work on *one* architecture and *one* sample (conventions: :mod:`pipeline.model.kernels`).
"""

from __future__ import annotations

import math

import numpy as np
from numba import njit

from .frames import frames_cs, inverse_condition, jacobian, solve3
from .ik import inverse_kinematics_cs
from .rnea import motion, rnea_from
from .vector import NAN, ZERO3

STATUS_OK = 0
STATUS_UNREACHABLE = 1
STATUS_BRANCH_JUMP = 2
STATUS_SINGULAR = 3
STATUS_NOT_FOLLOWED = 4  # a feasibility check stopped at an earlier branch that follows the path


@njit(cache=True)
def track_branch(CALL, k, pred, max_chord):
    """Algorithm 1: the solution at sample k nearest to the predicted joint vector (cosines and
    sines ``pred`` (6,); the largest joint difference, compared as chords
    |e^(i theta) - e^(i theta_pred)| = 2 |sin(dtheta/2)|, which orders like the wrapped angle),
    with a status: unreachable if there is none, branch jump if it is further than ``max_chord``."""
    best = -1
    bestd = np.inf
    for i in range(4):
        if math.isnan(CALL[k, i, 0]):
            continue
        dist = 0.0
        for j in range(3):
            dc = CALL[k, i, 2 * j] - pred[2 * j]
            ds = CALL[k, i, 2 * j + 1] - pred[2 * j + 1]
            dist = max(dist, dc * dc + ds * ds)
        if dist < bestd:
            bestd = dist
            best = i
    if best < 0:
        return best, STATUS_UNREACHABLE
    if bestd > max_chord * max_chord:
        return best, STATUS_BRANCH_JUMP
    return best, STATUS_OK


@njit(cache=True)
def follow_path(P, CALL, solved, p, work, t, v, acc, branch, max_step, min_condition, q, qd, qdd, tau, dynamics=True):
    """Algorithms 1 and 2: track one IK branch along the path; theta', theta'' and the torques.

    CALL (T, 4, 6) are the IK solutions (cosines and sines) of the samples p (T, 3), solved as the
    tracking reaches them (``solved`` (1,): how many rows hold them; ``work`` (8,) the IK's scratch): the
    branches of one architecture share them, and no sample after the last any branch reaches is
    solved (half of an alpha grid's IK: the infeasible architectures stop early). t (T,) are the
    sample times, v and acc (T, 3) the Cartesian velocity and acceleration. Starting from solution
    ``branch`` at sample 0, each next sample takes the solution nearest to the joint vector
    predicted from the previous sample, q + theta' h + theta'' h^2 / 2 (h the time step; a t of
    zeros predicts the previous joint vector itself), so that a branch jump is told from fast
    motion whatever the sampling; the angles are unwrapped about the prediction so q is
    continuous; theta' = J^-1 v (Eq. 9), theta'' = J^-1 (a - J' theta') (Eq. 10, sign corrected)
    and tau by Eq. 13 on the same frames (``dynamics`` False: the path followed only, tau left as
    it is: the same status, without the second motion pass and the RNEA). Returns a status; q, qd,
    qdd and tau from the failing sample on are NaN.
    """
    n = CALL.shape[0]
    max_chord = 2.0 * math.sin(min(max_step, math.pi) / 2.0)
    best = branch
    pred = np.empty(6)
    qhat = np.empty(3)
    for k in range(n):
        if k >= solved[0]:
            inverse_kinematics_cs(P, p[k, 0], p[k, 1], p[k, 2], CALL[k], work)
            solved[0] = k + 1
        if k == 0:
            status = STATUS_UNREACHABLE if math.isnan(CALL[0, branch, 0]) else STATUS_OK
        else:
            h = t[k] - t[k - 1]
            for j in range(3):
                qhat[j] = q[k - 1, j] + h * (qd[k - 1, j] + 0.5 * h * qdd[k - 1, j])
                pred[2 * j] = math.cos(qhat[j])
                pred[2 * j + 1] = math.sin(qhat[j])
            best, status = track_branch(CALL, k, pred, max_chord)
        cs = CALL[k, max(best, 0)]
        if status == STATUS_OK:
            if k == 0:
                for j in range(3):
                    q[k, j] = math.atan2(cs[2 * j + 1], cs[2 * j])
            else:
                for j in range(3):
                    c, s = cs[2 * j], cs[2 * j + 1]
                    pc, ps = pred[2 * j], pred[2 * j + 1]
                    q[k, j] = qhat[j] + math.atan2(s * pc - c * ps, c * pc + s * ps)
        X, Z, O = frames_cs(P, cs[0], cs[1], cs[2], cs[3], cs[4], cs[5])
        J = jacobian(Z, O)
        w, det = solve3(J, (v[k, 0], v[k, 1], v[k, 2]))
        if status == STATUS_OK and inverse_condition(J, det) < min_condition:
            status = STATUS_SINGULAR
        if status != STATUS_OK:
            q[k:, :] = NAN
            qd[k:, :] = NAN
            qdd[k:, :] = NAN
            tau[k:, :] = NAN
            return status
        W, WD, VO, AO = motion(Z, O, w, ZERO3, 0.0)
        wd, _ = solve3(J, (acc[k, 0] - AO[3][0], acc[k, 1] - AO[3][1], acc[k, 2] - AO[3][2]))
        for j in range(3):
            qd[k, j] = w[j]
            qdd[k, j] = wd[j]
        if dynamics:
            W, WD, VO, AO = motion(Z, O, w, wd, P[19])
            tq = rnea_from(P, X, Z, O, W, WD, AO, wd[0])
            for j in range(3):
                tau[k, j] = tq[j]
    return STATUS_OK

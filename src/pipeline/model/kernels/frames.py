"""DH frames (Eq. 1, 3), the end-point Jacobian (Eq. 8), 3x3 solve and the inverse condition number.

Kernels work on *one* architecture and *one* sample (conventions: :mod:`pipeline.model.kernels`).
"""

from __future__ import annotations

import math

from numba import njit

from .vector import NAN, ZERO3, add, cross, dot, scale, sub


@njit(cache=True)
def _dh_step(P, j, c, s, x, y, z, o):
    """Frame j+1 from frame j: Rz(theta) Tz(d) Tx(a) Rx(alpha) of Eq. 1 (c, s of theta)."""
    lam = P[6 + j]
    mu = P[9 + j]
    xn = add(scale(c, x), scale(s, y))
    yn = add(add(scale(-s * lam, x), scale(c * lam, y)), scale(mu, z))
    zn = add(add(scale(s * mu, x), scale(-c * mu, y)), scale(lam, z))
    on = add(add(o, scale(P[3 + j], z)), scale(P[j], xn))
    return xn, yn, zn, on


@njit(cache=True)
def frames_cs(P, c1, s1, c2, s2, c3, s3):
    """Frame set (X, Z, O) of DH frames 0..3 from the cosines and sines of the joint angles."""
    x0 = (1.0, 0.0, 0.0)
    y0 = (0.0, 1.0, 0.0)
    z0 = (0.0, 0.0, 1.0)
    x1, y1, z1, o1 = _dh_step(P, 0, c1, s1, x0, y0, z0, ZERO3)
    x2, y2, z2, o2 = _dh_step(P, 1, c2, s2, x1, y1, z1, o1)
    x3, y3, z3, o3 = _dh_step(P, 2, c3, s3, x2, y2, z2, o2)
    return (x0, x1, x2, x3), (z0, z1, z2, z3), (ZERO3, o1, o2, o3)


@njit(cache=True)
def frames(P, q):
    """Frame set (X, Z, O) of DH frames 0..3 at joint angles q (the product of Eq. 3)."""
    return frames_cs(P, math.cos(q[0]), math.sin(q[0]), math.cos(q[1]), math.sin(q[1]), math.cos(q[2]), math.sin(q[2]))


@njit(cache=True)
def jacobian(Z, O):
    """Columns of the end-point Jacobian (Eq. 8): J_i = z_{i-1} x (p - o_{i-1})."""
    p = O[3]
    return cross(Z[0], sub(p, O[0])), cross(Z[1], sub(p, O[1])), cross(Z[2], sub(p, O[2]))


@njit(cache=True)
def solve3(J, b):
    """(x, det) with J x = b, J given by columns (Cramer's rule); x is NaN when det = 0."""
    j12 = cross(J[1], J[2])
    det = dot(J[0], j12)
    if det == 0.0:
        return (NAN, NAN, NAN), det
    inv = 1.0 / det
    return (dot(b, j12) * inv, dot(J[0], cross(b, J[2])) * inv, dot(J[0], cross(J[1], b)) * inv), det


@njit(cache=True)
def inverse_condition(J, det):
    """3 |det J| / (|J|_F |adj J|_F) = 3 / (|J|_F |J^-1|_F): the Frobenius inverse condition
    number, scaled to 1 for an orthogonal J and 0 at a singularity (scale-free; also small when
    one joint barely moves the end point)."""
    nj = dot(J[0], J[0]) + dot(J[1], J[1]) + dot(J[2], J[2])
    a0 = cross(J[1], J[2])
    a1 = cross(J[2], J[0])
    a2 = cross(J[0], J[1])
    na = dot(a0, a0) + dot(a1, a1) + dot(a2, a2)
    if nj == 0.0 or na == 0.0:
        return 0.0
    return 3.0 * abs(det) / math.sqrt(nj * na)

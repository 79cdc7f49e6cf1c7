"""Velocity/acceleration recursion, J' (Eq. 8 differentiated) and Newton-Euler torques (Eq. 11-13).

Kernels work on *one* architecture and *one* sample (conventions: :mod:`pipeline.model.kernels`).
"""

from __future__ import annotations

from numba import njit

from .frames import frames
from .vector import ZERO3, add, cross, dot, scale, sub


@njit(cache=True)
def _motion_step(w, wd, vo, ao, z, o, on, qd, qdd):
    """Frame j+1's motion from frame j's, joint j+1 turning about z_j."""
    wn = add(w, scale(qd, z))
    wdn = add(add(wd, scale(qdd, z)), scale(qd, cross(w, z)))
    r = sub(on, o)
    wr = cross(wn, r)
    von = add(vo, wr)
    aon = add(add(ao, cross(wdn, r)), cross(wn, wr))
    return wn, wdn, von, aon


@njit(cache=True)
def motion(Z, O, qd, qdd, base_acc_z):
    """Forward recursion (W, WD, VO, AO) over frames 0..3, the base accelerating by
    ``base_acc_z`` along z0 (``= g`` puts gravity into every acceleration, the RNEA device).
    With qdd = 0 and no base acceleration, ``AO[3]`` is the velocity product J'(q) q'."""
    a0 = (0.0, 0.0, base_acc_z)
    w1, wd1, v1, a1 = _motion_step(ZERO3, ZERO3, ZERO3, a0, Z[0], O[0], O[1], qd[0], qdd[0])
    w2, wd2, v2, a2 = _motion_step(w1, wd1, v1, a1, Z[1], O[1], O[2], qd[1], qdd[1])
    w3, wd3, v3, a3 = _motion_step(w2, wd2, v2, a2, Z[2], O[2], O[3], qd[2], qdd[2])
    return (ZERO3, w1, w2, w3), (ZERO3, wd1, wd2, wd3), (ZERO3, v1, v2, v3), (a0, a1, a2, a3)


@njit(cache=True)
def jacobian_dot(Z, O, W, VO):
    """Columns of dJ/dt (Eq. 8 differentiated): (w_i x z_i) x (p - o_i) + z_i x (p' - o_i')."""
    p = O[3]
    pd = VO[3]
    c0 = add(cross(cross(W[0], Z[0]), sub(p, O[0])), cross(Z[0], sub(pd, VO[0])))
    c1 = add(cross(cross(W[1], Z[1]), sub(p, O[1])), cross(Z[1], sub(pd, VO[1])))
    c2 = add(cross(cross(W[2], Z[2]), sub(p, O[2])), cross(Z[2], sub(pd, VO[2])))
    return c0, c1, c2


@njit(cache=True)
def _body_wrench(P, j, x, o, w, wd, ao):
    """Force F and moment N about the base origin that the point masses of body j need:
    the link mass at o - a_j/2 x and the origin mass at o, each f = m (x'' + g z0)."""
    c = scale(-0.5 * P[j], x)
    ac = add(add(ao, cross(wd, c)), cross(w, cross(w, c)))
    f_o = scale(P[15 + j], ao)
    f_c = scale(P[12 + j], ac)
    return add(f_o, f_c), add(cross(o, f_o), cross(add(o, c), f_c))


@njit(cache=True)
def rnea_from(P, X, Z, O, W, WD, AO, qdd0):
    """Joint torques (Eq. 13) from a frame set and a motion set that includes gravity.

    Exact Newton-Euler for the point-mass model (the Lagrange form of Eq. 11 without the
    Appendix A slips): tau_i = z_{i-1} . sum over outboard masses of (x - o_{i-1}) x f.
    """
    F3, N3 = _body_wrench(P, 2, X[3], O[3], W[3], WD[3], AO[3])
    F2, N2 = _body_wrench(P, 1, X[2], O[2], W[2], WD[2], AO[2])
    F1, N1 = _body_wrench(P, 0, X[1], O[1], W[1], WD[1], AO[1])
    F23 = add(F3, F2)
    N23 = add(N3, N2)
    F123 = add(F23, F1)
    N123 = add(N23, N1)
    tau3 = dot(Z[2], sub(N3, cross(O[2], F3)))
    tau2 = dot(Z[1], sub(N23, cross(O[1], F23)))
    tau1 = dot(Z[0], sub(N123, cross(O[0], F123))) + P[18] * qdd0
    return tau1, tau2, tau3


@njit(cache=True)
def rnea(P, q, qd, qdd, with_gravity):
    """Joint torques (tau1, tau2, tau3) for q, qd, qdd; gravity optional (for the Eq. 13 split)."""
    X, Z, O = frames(P, q)
    W, WD, VO, AO = motion(Z, O, qd, qdd, P[19] if with_gravity else 0.0)
    return rnea_from(P, X, Z, O, W, WD, AO, qdd[0])

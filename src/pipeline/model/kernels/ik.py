"""Closed-form inverse kinematics of the position (Pieper's reduction, docs/method.md): Ferrari's quartic.

Kernels work on *one* architecture and *one* sample (conventions: :mod:`pipeline.model.kernels`).
"""

from __future__ import annotations

import math

import numpy as np
from numba import njit

from .vector import NAN


@njit(cache=True)
def _cbrt(x):
    return np.cbrt(x)


@njit(cache=True)
def _cubic_largest_root(A, B, C):
    """Largest real root of m^3 + A m^2 + B m + C (Cardano / trigonometric form), Newton-polished."""
    P3 = B - A * A / 3.0
    Q3 = 2.0 * A * A * A / 27.0 - A * B / 3.0 + C
    disc = Q3 * Q3 / 4.0 + P3 * P3 * P3 / 27.0
    if disc >= 0.0:
        sd = math.sqrt(disc)
        w = _cbrt(-Q3 / 2.0 + sd) + _cbrt(-Q3 / 2.0 - sd)
    else:  # three real roots, P3 < 0
        rad = math.sqrt(-P3 / 3.0)
        arg = max(-1.0, min(1.0, -Q3 / (2.0 * rad * rad * rad)))
        w = 2.0 * rad * math.cos(math.acos(arg) / 3.0)
    m = w - A / 3.0
    f = ((m + A) * m + B) * m + C
    df = (3.0 * m + 2.0 * A) * m + B
    if df != 0.0:
        m -= f / df
    return m


@njit(cache=True)
def _quadratic_real(b, c, tol, roots, n):
    """Append the real roots of y^2 + b y + c to roots[n:], a slightly negative discriminant
    (within tol) counting as a double root; returns the new count."""
    disc = b * b - 4.0 * c
    if disc < 0.0:
        if disc < -tol:
            return n
        disc = 0.0
    sq = math.sqrt(disc)
    qq = -0.5 * (b + (sq if b >= 0.0 else -sq))  # the numerically stable pair
    if qq == 0.0:
        roots[n] = 0.0
        roots[n + 1] = 0.0
    else:
        roots[n] = qq
        roots[n + 1] = c / qq
    return n + 2


@njit(cache=True)
def quartic_real_roots(c4, c3, c2, c1, c0, roots):
    """Real roots of c4 t^4 + c3 t^3 + c2 t^2 + c1 t + c0 (c4 != 0) by Ferrari's method in real
    arithmetic (the resolvent cubic has a positive root whenever q != 0), each Newton-polished on
    the quartic. Returns how many roots (0, 2, 4) went to ``roots[:4]``; ``roots`` has length 8,
    its second half being scratch."""
    b = c3 / c4
    c = c2 / c4
    d = c1 / c4
    e = c0 / c4
    b2 = b * b
    p = c - 3.0 * b2 / 8.0
    q = d - b * c / 2.0 + b2 * b / 8.0
    r = e - b * d / 4.0 + b2 * c / 16.0 - 3.0 * b2 * b2 / 256.0
    shift = -b / 4.0
    size = abs(p) + math.sqrt(abs(r)) + 1e-300
    tol = 1e-12 * size * size
    n = 0
    y = roots[4:8]
    if abs(q) <= 1e-13 * size**1.5:
        z = roots[0:2]  # biquadratic in y^2
        nz = _quadratic_real(p, r, tol, z, 0)
        for k in range(nz):
            zk = z[k]
            if zk < 0.0:
                if zk < -1e-12 * size:
                    continue
                zk = 0.0
            sz = math.sqrt(zk)
            y[n] = sz
            y[n + 1] = -sz
            n += 2
    else:
        m = _cubic_largest_root(p, p * p / 4.0 - r, -q * q / 8.0)
        if m <= 0.0:
            m = 1e-300
        s = math.sqrt(2.0 * m)
        n = _quadratic_real(-s, p / 2.0 + m + q / (2.0 * s), tol, y, n)
        n = _quadratic_real(s, p / 2.0 + m - q / (2.0 * s), tol, y, n)
    for k in range(n):
        x = y[k] + shift
        f = (((x + b) * x + c) * x + d) * x + e
        df = ((4.0 * x + 3.0 * b) * x + 2.0 * c) * x + d
        if df != 0.0:
            x -= f / df
        roots[k] = x
    return n


@njit(cache=True)
def _ik_forms(P, px, py, pz):
    """The theta1-free equations of docs/method.md as forms in (1, c3, s3):

    D = rho - a1^2 - |u|^2 = D0 + Dc c + Ds s      (distance equation, = 2 a1 w_x)
    H = pz - d1 - lambda1 u_z = H0 + Hs s          (height equation,   = mu1 w_y)
    R = u_x^2 + u_y^2 = R0 + Rc c + Rs s + Rss s^2
    """
    a1, a2, a3 = P[0], P[1], P[2]
    d1, d2, d3 = P[3], P[4], P[5]
    l1, l2 = P[6], P[7]
    m2 = P[10]
    rho = px * px + py * py + (pz - d1) ** 2
    K0 = a2 * a2 + a3 * a3 + d2 * d2 + d3 * d3 + 2.0 * l2 * d2 * d3
    e = d2 + l2 * d3
    f = m2 * a3
    D = (rho - a1 * a1 - K0, -2.0 * a2 * a3, -2.0 * d2 * m2 * a3)
    H = (pz - d1 - l1 * e, -l1 * f)
    R = (K0 - e * e, 2.0 * a2 * a3, 2.0 * d2 * m2 * a3 - 2.0 * e * f, -f * f)
    return D, H, R


@njit(cache=True)
def _unit(x, y):
    """(cos, sin) of atan2(y, x); (1, 0) when both vanish (the angle is then arbitrary)."""
    n = math.sqrt(x * x + y * y)
    if n == 0.0:
        return 1.0, 0.0
    return x / n, y / n


@njit(cache=True)
def _arm_angles(P, px, py, c3, s3, wx, wy, C, row):
    """theta2 from [ux -uy; uy ux][c2 s2] = [wx wy], theta1 in the xy-plane (Eq. 7); writes the
    cosines and sines (c1, s1, c2, s2, c3, s3) of the solution to C[row]."""
    a1, a2, a3 = P[0], P[1], P[2]
    d2, d3 = P[4], P[5]
    l1, l2 = P[6], P[7]
    mu1, m2 = P[9], P[10]
    ux = a2 + a3 * c3
    uy = l2 * a3 * s3 - m2 * d3
    uz = d2 + m2 * a3 * s3 + l2 * d3
    if ux == 0.0 and uy == 0.0:
        return
    bx = a1 + wx  # the end point in the frame turned by theta1
    by = l1 * wy - mu1 * uz
    c1, s1 = _unit(px * bx + py * by, py * bx - px * by)
    c2, s2 = _unit(ux * wx + uy * wy, ux * wy - uy * wx)
    C[row, 0] = c1
    C[row, 1] = s1
    C[row, 2] = c2
    C[row, 3] = s2
    C[row, 4] = c3
    C[row, 5] = s3


@njit(cache=True)
def _linear_form_roots(k0, kc, ks):
    """The two theta with k0 + kc cos(theta) + ks sin(theta) = 0 (NaN if none)."""
    n = math.sqrt(kc * kc + ks * ks)
    if n == 0.0 or abs(k0) > n:
        return NAN, NAN
    phi = math.atan2(ks, kc)
    delta = math.acos(-k0 / n)
    return phi + delta, phi - delta


@njit(cache=True)
def _ik_degenerate(P, px, py, D, H, R, deg_mu, C):
    """mu1 = 0 (axes 1, 2 parallel) or a1 = 0 (axes 1, 2 intersect): the cleared quartic is the
    square of one linear form; theta3 from that form, the other w component from the circle."""
    a1 = P[0]
    mu1 = P[9]
    if deg_mu:
        roots = _linear_form_roots(H[0], 0.0, H[1])
    else:
        roots = _linear_form_roots(D[0], D[1], D[2])
    for i in range(2):
        th = roots[i]
        if math.isnan(th):
            continue
        c3 = math.cos(th)
        s3 = math.sin(th)
        r2 = R[0] + R[1] * c3 + R[2] * s3 + R[3] * s3 * s3
        if deg_mu:
            known = (D[0] + D[1] * c3 + D[2] * s3) / (2.0 * a1)
        else:
            known = (H[0] + H[1] * s3) / mu1
        rest = r2 - known * known
        if rest < 0.0:
            if rest < -1e-12 * (abs(r2) + 1e-300):
                continue
            rest = 0.0
        other = math.sqrt(rest)
        for sign in range(2):
            o = other if sign == 0 else -other
            if deg_mu:
                _arm_angles(P, px, py, c3, s3, known, o, C, 2 * i + sign)
            else:
                _arm_angles(P, px, py, c3, s3, o, known, C, 2 * i + sign)


@njit(cache=True)
def _g(G, c, s):
    return G[0] + G[1] * c + G[2] * s + G[3] * c * c + G[4] * c * s + G[5] * s * s


@njit(cache=True)
def _dg(G, c, s):
    return -s * (G[1] + 2.0 * G[3] * c + G[4] * s) + c * (G[2] + G[4] * c + 2.0 * G[5] * s)


# shifts beta of theta3 = beta + phi tried for the half-angle substitution t = tan(phi/2)
_SHIFT_COS = (1.0, -0.5, -0.5)
_SHIFT_SIN = (0.0, math.sqrt(3.0) / 2.0, -math.sqrt(3.0) / 2.0)


@njit(cache=True)
def inverse_kinematics_cs(P, px, py, pz, C, T):
    """Every real solution of the position problem (Pieper's quartic in tan(theta3/2)).

    C (4, 6) receives (c1, s1, c2, s2, c3, s3) of each solution, NaN rows where a branch has no
    real solution; T (8) is scratch. The cleared equation g = mu1^2 D^2 + 4 a1^2 H^2 - 4 a1^2 mu1^2 R = 0 has no
    denominators; mu1 -> 0 and a1 -> 0 are solved from the linear form that remains.
    """
    C[:, :] = NAN
    D, H, R = _ik_forms(P, px, py, pz)
    a1 = P[0]
    mu1 = P[9]
    size = abs(P[0]) + abs(P[1]) + abs(P[2]) + abs(P[3]) + abs(P[4]) + abs(P[5])
    deg_mu = abs(mu1) < 1e-7
    deg_a = abs(a1) < 1e-9 * size
    if deg_mu and deg_a:
        return  # axes 1 and 2 coincide: a continuum of solutions, none reported
    if deg_mu or deg_a:
        _ik_degenerate(P, px, py, D, H, R, deg_mu, C)
        return
    # g as a quadratic form G0 + G1 c + G2 s + G3 c^2 + G4 c s + G5 s^2
    A = mu1 * mu1
    B = 4.0 * a1 * a1
    AB = A * B
    G = (
        A * D[0] * D[0] + B * H[0] * H[0] - AB * R[0],
        2.0 * A * D[0] * D[1] - AB * R[1],
        2.0 * A * D[0] * D[2] + 2.0 * B * H[0] * H[1] - AB * R[2],
        A * D[1] * D[1],
        2.0 * A * D[1] * D[2],
        A * D[2] * D[2] + B * H[1] * H[1] - AB * R[3],
    )
    # the t^4 coefficient is g(beta + pi): take the shift that makes it largest
    k_best = 0
    lead = -1.0
    for k in range(3):
        gk = abs(_g(G, -_SHIFT_COS[k], -_SHIFT_SIN[k]))
        if gk > lead:
            lead = gk
            k_best = k
    if lead == 0.0:
        return
    cb = _SHIFT_COS[k_best]
    sb = _SHIFT_SIN[k_best]
    # rotate the form to phi: c = cb cphi - sb sphi, s = sb cphi + cb sphi
    lc = G[1] * cb + G[2] * sb
    ls = -G[1] * sb + G[2] * cb
    M00, M01, M11 = G[3], 0.5 * G[4], G[5]
    mcc = cb * (M00 * cb + M01 * sb) + sb * (M01 * cb + M11 * sb)
    mss = sb * (M00 * sb - M01 * cb) + cb * (M11 * cb - M01 * sb)
    mcs2 = 2.0 * (cb * (M01 * cb - M00 * sb) + sb * (M11 * cb - M01 * sb))
    g0 = G[0]
    # (1 + t^2)^2 g with c_phi = (1 - t^2)/(1 + t^2), s_phi = 2 t/(1 + t^2)
    n_roots = quartic_real_roots(
        g0 - lc + mcc, 2.0 * ls - 2.0 * mcs2, 2.0 * g0 - 2.0 * mcc + 4.0 * mss, 2.0 * ls + 2.0 * mcs2, g0 + lc + mcc, T
    )
    for i in range(n_roots):
        t = T[i]
        den = 1.0 + t * t
        cp = (1.0 - t * t) / den
        sp = 2.0 * t / den
        c3 = cb * cp - sb * sp
        s3 = sb * cp + cb * sp
        # Newton on g(theta) itself, turning (c3, s3) by the step
        for _ in range(2):
            dgv = _dg(G, c3, s3)
            if dgv == 0.0:
                break
            step = _g(G, c3, s3) / dgv
            if abs(step) > 0.1:
                break
            if abs(step) < 1e-5:
                cs = 1.0 - 0.5 * step * step
                sn = step - step * step * step / 6.0
            else:
                cs = math.cos(step)
                sn = math.sin(step)
            c3, s3 = c3 * cs + s3 * sn, s3 * cs - c3 * sn
            if abs(step) < 1e-14:
                break
        wx = (D[0] + D[1] * c3 + D[2] * s3) / (2.0 * a1)
        wy = (H[0] + H[1] * s3) / mu1
        _arm_angles(P, px, py, c3, s3, wx, wy, C, i)


@njit(cache=True)
def angles_from_cs(C, Q):
    """Joint angles in [-pi, pi] (rows of Q) from the cosines and sines (rows of C)."""
    for i in range(C.shape[0]):
        for j in range(3):
            Q[i, j] = math.atan2(C[i, 2 * j + 1], C[i, 2 * j])

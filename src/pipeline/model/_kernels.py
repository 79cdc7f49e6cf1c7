"""Compiled per-sample kernels of the 3R model (numba, compiled once and cached to disk).

Every function here works on *one* architecture and *one* sample; the public modules loop them
over batches of architectures and samples. ``P`` is the packed parameter vector of
:meth:`pipeline.model.robot.Robot.packed`:

    a = P[0:3], d = P[3:6], lambda = P[6:9], mu = P[9:12], mE = P[12:15], m_origin = P[15:18],
    base inertia = P[18], g = P[19]

3-vectors are tuples; a frame set is ``(X, Z, O)``, each a 4-tuple of vectors: the x axis,
z axis and origin of DH frames 0..3 (Eq. 1) in base coordinates. Motion sets ``(W, WD, VO, AO)``
hold angular velocity, angular acceleration, origin velocity and origin acceleration per frame.
"""

from __future__ import annotations

import math

import numpy as np
from numba import njit

NAN = np.nan
ZERO3 = (0.0, 0.0, 0.0)

# ----------------------------------------------------------------------------- vector algebra


@njit(cache=True, inline="always")
def add(u, v):
    return (u[0] + v[0], u[1] + v[1], u[2] + v[2])


@njit(cache=True, inline="always")
def sub(u, v):
    return (u[0] - v[0], u[1] - v[1], u[2] - v[2])


@njit(cache=True, inline="always")
def scale(k, u):
    return (k * u[0], k * u[1], k * u[2])


@njit(cache=True, inline="always")
def cross(u, v):
    return (u[1] * v[2] - u[2] * v[1], u[2] * v[0] - u[0] * v[2], u[0] * v[1] - u[1] * v[0])


@njit(cache=True, inline="always")
def dot(u, v):
    return u[0] * v[0] + u[1] * v[1] + u[2] * v[2]


@njit(cache=True, inline="always")
def norm(u):
    return math.sqrt(dot(u, u))


# ---------------------------------------------------------------------------------------- frames


@njit(cache=True, inline="always")
def _dh_step(P, j, c, s, x, y, z, o):
    """Frame j+1 from frame j: Rz(theta) Tz(d) Tx(a) Rx(alpha) of Eq. 1 (c, s of theta)."""
    lam = P[6 + j]
    mu = P[9 + j]
    xn = add(scale(c, x), scale(s, y))
    yn = add(add(scale(-s * lam, x), scale(c * lam, y)), scale(mu, z))
    zn = add(add(scale(s * mu, x), scale(-c * mu, y)), scale(lam, z))
    on = add(add(o, scale(P[3 + j], z)), scale(P[j], xn))
    return xn, yn, zn, on


@njit(cache=True, inline="always")
def frames_cs(P, c1, s1, c2, s2, c3, s3):
    """Frame set (X, Z, O) of DH frames 0..3 from the cosines and sines of the joint angles."""
    x0 = (1.0, 0.0, 0.0)
    y0 = (0.0, 1.0, 0.0)
    z0 = (0.0, 0.0, 1.0)
    x1, y1, z1, o1 = _dh_step(P, 0, c1, s1, x0, y0, z0, ZERO3)
    x2, y2, z2, o2 = _dh_step(P, 1, c2, s2, x1, y1, z1, o1)
    x3, y3, z3, o3 = _dh_step(P, 2, c3, s3, x2, y2, z2, o2)
    return (x0, x1, x2, x3), (z0, z1, z2, z3), (ZERO3, o1, o2, o3)


@njit(cache=True, inline="always")
def frames(P, q):
    """Frame set (X, Z, O) of DH frames 0..3 at joint angles q (the product of Eq. 3)."""
    return frames_cs(
        P, math.cos(q[0]), math.sin(q[0]), math.cos(q[1]), math.sin(q[1]), math.cos(q[2]), math.sin(q[2])
    )


@njit(cache=True, inline="always")
def jacobian(Z, O):
    """Columns of the end-point Jacobian (Eq. 8): J_i = z_{i-1} x (p - o_{i-1})."""
    p = O[3]
    return cross(Z[0], sub(p, O[0])), cross(Z[1], sub(p, O[1])), cross(Z[2], sub(p, O[2]))


@njit(cache=True, inline="always")
def solve3(J, b):
    """(x, det) with J x = b, J given by columns (Cramer's rule); x is NaN when det = 0."""
    j12 = cross(J[1], J[2])
    det = dot(J[0], j12)
    if det == 0.0:
        return (NAN, NAN, NAN), det
    inv = 1.0 / det
    return (dot(b, j12) * inv, dot(J[0], cross(b, J[2])) * inv, dot(J[0], cross(J[1], b)) * inv), det


@njit(cache=True, inline="always")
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


# --------------------------------------------------------------------------------------- motion


@njit(cache=True, inline="always")
def _motion_step(w, wd, vo, ao, z, o, on, qd, qdd):
    """Frame j+1's motion from frame j's, joint j+1 turning about z_j."""
    wn = add(w, scale(qd, z))
    wdn = add(add(wd, scale(qdd, z)), scale(qd, cross(w, z)))
    r = sub(on, o)
    wr = cross(wn, r)
    von = add(vo, wr)
    aon = add(add(ao, cross(wdn, r)), cross(wn, wr))
    return wn, wdn, von, aon


@njit(cache=True, inline="always")
def motion(Z, O, qd, qdd, base_acc_z):
    """Forward recursion (W, WD, VO, AO) over frames 0..3, the base accelerating by
    ``base_acc_z`` along z0 (``= g`` puts gravity into every acceleration, the RNEA device).
    With qdd = 0 and no base acceleration, ``AO[3]`` is the velocity product J'(q) q'."""
    a0 = (0.0, 0.0, base_acc_z)
    w1, wd1, v1, a1 = _motion_step(ZERO3, ZERO3, ZERO3, a0, Z[0], O[0], O[1], qd[0], qdd[0])
    w2, wd2, v2, a2 = _motion_step(w1, wd1, v1, a1, Z[1], O[1], O[2], qd[1], qdd[1])
    w3, wd3, v3, a3 = _motion_step(w2, wd2, v2, a2, Z[2], O[2], O[3], qd[2], qdd[2])
    return (ZERO3, w1, w2, w3), (ZERO3, wd1, wd2, wd3), (ZERO3, v1, v2, v3), (a0, a1, a2, a3)


@njit(cache=True, inline="always")
def jacobian_dot(Z, O, W, VO):
    """Columns of dJ/dt (Eq. 8 differentiated): (w_i x z_i) x (p - o_i) + z_i x (p' - o_i')."""
    p = O[3]
    pd = VO[3]
    c0 = add(cross(cross(W[0], Z[0]), sub(p, O[0])), cross(Z[0], sub(pd, VO[0])))
    c1 = add(cross(cross(W[1], Z[1]), sub(p, O[1])), cross(Z[1], sub(pd, VO[1])))
    c2 = add(cross(cross(W[2], Z[2]), sub(p, O[2])), cross(Z[2], sub(pd, VO[2])))
    return c0, c1, c2


# ------------------------------------------------------------------------------------- dynamics


@njit(cache=True, inline="always")
def _body_wrench(P, j, x, o, w, wd, ao):
    """Force F and moment N about the base origin that the point masses of body j need:
    the link mass at o - a_j/2 x and the origin mass at o, each f = m (x'' + g z0)."""
    c = scale(-0.5 * P[j], x)
    ac = add(add(ao, cross(wd, c)), cross(w, cross(w, c)))
    f_o = scale(P[15 + j], ao)
    f_c = scale(P[12 + j], ac)
    return add(f_o, f_c), add(cross(o, f_o), cross(add(o, c), f_c))


@njit(cache=True, inline="always")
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


# ------------------------------------------------------------------------------ inverse kinematics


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
    """The theta1-free equations of DESIGN.md as forms in (1, c3, s3):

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


@njit(cache=True, inline="always")
def _g(G, c, s):
    return G[0] + G[1] * c + G[2] * s + G[3] * c * c + G[4] * c * s + G[5] * s * s


@njit(cache=True, inline="always")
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


# ------------------------------------------------------------------------------- path following

STATUS_OK = 0
STATUS_UNREACHABLE = 1
STATUS_BRANCH_JUMP = 2
STATUS_SINGULAR = 3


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
def follow_path(P, CALL, t, v, acc, branch, max_step, min_condition, q, qd, qdd, tau):
    """Algorithms 1 and 2: track one IK branch along the path; theta', theta'' and the torques.

    CALL (T, 4, 6) are the IK solutions (cosines and sines) at every sample, t (T,) the sample
    times, v and acc (T, 3) the Cartesian velocity and acceleration. Starting from solution
    ``branch`` at sample 0, each next sample takes the solution nearest to the joint vector
    predicted from the previous sample, q + theta' h + theta'' h^2 / 2 (h the time step; a t of
    zeros predicts the previous joint vector itself), so that a branch jump is told from fast
    motion whatever the sampling; the angles are unwrapped about the prediction so q is
    continuous; theta' = J^-1 v (Eq. 9), theta'' = J^-1 (a - J' theta') (Eq. 10, sign corrected)
    and tau by Eq. 13 on the same frames. Returns a status; q, qd, qdd and tau from the failing
    sample on are NaN.
    """
    n = CALL.shape[0]
    max_chord = 2.0 * math.sin(min(max_step, math.pi) / 2.0)
    best = branch
    pred = np.empty(6)
    qhat = np.empty(3)
    for k in range(n):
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
        W, WD, VO, AO = motion(Z, O, w, wd, P[19])
        tq = rnea_from(P, X, Z, O, W, WD, AO, wd[0])
        for j in range(3):
            qd[k, j] = w[j]
            qdd[k, j] = wd[j]
            tau[k, j] = tq[j]
    return STATUS_OK

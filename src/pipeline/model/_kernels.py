"""Compiled per-sample kernels of the 3R model (numba, cached to disk).

Every function here works on *one* architecture and *one* sample; the public modules turn them
into NumPy generalised ufuncs that broadcast over architectures and samples. ``P`` is the packed
parameter vector of :meth:`pipeline.model.robot.Robot.packed`:

    a = P[0:3], d = P[3:6], lambda = P[6:9], mu = P[9:12], mE = P[12:15], m_origin = P[15:18],
    base inertia = P[18], g = P[19]

Frames are distal DH (Eq. 1). Arrays ``X, Y, Z, O`` of shape (4, 3) hold the x, y, z axes and the
origin of frames 0..3 in base coordinates.
"""

from __future__ import annotations

import math

import numpy as np
from numba import njit

NAN = np.nan

# ---------------------------------------------------------------------------------------- frames


@njit(cache=True)
def frames(P, q, ws):
    """Axes X, Y, Z and origins O of DH frames 0..3 at joint angles q (Eq. 1 products, Eq. 3)."""
    X, Y, Z, O = ws[0], ws[1], ws[2], ws[3]
    for k in range(3):
        X[0, k] = 0.0
        Y[0, k] = 0.0
        Z[0, k] = 0.0
        O[0, k] = 0.0
    X[0, 0] = 1.0
    Y[0, 1] = 1.0
    Z[0, 2] = 1.0
    for j in range(3):
        c = math.cos(q[j])
        s = math.sin(q[j])
        lam = P[6 + j]
        mu = P[9 + j]
        a = P[j]
        d = P[3 + j]
        for k in range(3):
            xp = X[j, k]
            yp = Y[j, k]
            zp = Z[j, k]
            xn = c * xp + s * yp
            X[j + 1, k] = xn
            Y[j + 1, k] = -s * lam * xp + c * lam * yp + mu * zp
            Z[j + 1, k] = s * mu * xp - c * mu * yp + lam * zp
            O[j + 1, k] = O[j, k] + d * zp + a * xn


@njit(cache=True)
def _cross_into(u, v, out):
    out[0] = u[1] * v[2] - u[2] * v[1]
    out[1] = u[2] * v[0] - u[0] * v[2]
    out[2] = u[0] * v[1] - u[1] * v[0]


@njit(cache=True)
def jacobian(ws):
    """Position Jacobian of the end point (Eq. 8) into ``ws`` J: column i = z_{i-1} x (p - o_{i-1})."""
    Z, O, J = ws[2], ws[3], ws[8]
    for i in range(3):
        rx = O[3, 0] - O[i, 0]
        ry = O[3, 1] - O[i, 1]
        rz = O[3, 2] - O[i, 2]
        J[0, i] = Z[i, 1] * rz - Z[i, 2] * ry
        J[1, i] = Z[i, 2] * rx - Z[i, 0] * rz
        J[2, i] = Z[i, 0] * ry - Z[i, 1] * rx


@njit(cache=True)
def forward_motion(qd, qdd, base_acc_z, ws):
    """Forward recursion over frames 1..3 (frames of ``ws`` already set by :func:`frames`).

    Fills angular velocity W, angular acceleration WD, origin velocity VO and origin
    acceleration AO (rows = frames 0..3), the base accelerating by ``base_acc_z`` along z0.
    ``base_acc_z = g`` puts gravity into every acceleration (the usual RNEA device); with
    ``qdd = 0`` and no base acceleration, ``AO[3]`` is the velocity-product term J'(q) q'.
    """
    X, Y, Z, O, W, WD, VO, AO, J, S = ws
    r = S[0]
    t1 = S[1]
    t2 = S[2]
    for k in range(3):
        W[0, k] = 0.0
        WD[0, k] = 0.0
        VO[0, k] = 0.0
        AO[0, k] = 0.0
    AO[0, 2] = base_acc_z
    for j in range(3):
        # joint j+1 turns about z_j
        _cross_into(W[j], Z[j], t1)
        for k in range(3):
            W[j + 1, k] = W[j, k] + qd[j] * Z[j, k]
            WD[j + 1, k] = WD[j, k] + qdd[j] * Z[j, k] + qd[j] * t1[k]
            r[k] = O[j + 1, k] - O[j, k]
        _cross_into(W[j + 1], r, t1)  # w x r
        for k in range(3):
            VO[j + 1, k] = VO[j, k] + t1[k]
        _cross_into(W[j + 1], t1, t2)  # w x (w x r)
        _cross_into(WD[j + 1], r, t1)  # wd x r
        for k in range(3):
            AO[j + 1, k] = AO[j, k] + t1[k] + t2[k]


@njit(cache=True)
def rnea(P, q, qd, qdd, with_gravity, tau, ws):
    """Exact inverse dynamics of the point-mass model (Eq. 11-13 without the Appendix A slips).

    Newton-Euler for point masses: each mass m at point x needs the force m (x'' + g z0); the
    torque of joint i is z_{i-1} . sum over masses outboard of joint i of (x - o_{i-1}) x f.
    """
    X, Y, Z, O, W, WD, VO, AO, J, S = ws
    frames(P, q, ws)
    forward_motion(qd, qdd, P[19] if with_gravity else 0.0, ws)
    fsum = S[3]
    nsum = S[4]
    c = S[5]
    t1 = S[0]
    t2 = S[1]
    acc_c = S[2]
    pos_c = S[6]
    f_o = S[7]
    f_c = S[8]
    for k in range(3):
        fsum[k] = 0.0
        nsum[k] = 0.0
    for jj in range(3):
        j = 2 - jj  # body of frame j+1, outermost first
        half = -0.5 * P[j]
        mE = P[12 + j]
        mO = P[15 + j]
        for k in range(3):
            c[k] = half * X[j + 1, k]
        _cross_into(WD[j + 1], c, t1)
        _cross_into(W[j + 1], c, t2)
        _cross_into(W[j + 1], t2, acc_c)
        for k in range(3):
            acc_c[k] += AO[j + 1, k] + t1[k]
            pos_c[k] = O[j + 1, k] + c[k]
            f_o[k] = mO * AO[j + 1, k]
            f_c[k] = mE * acc_c[k]
            fsum[k] += f_o[k] + f_c[k]
        _cross_into(O[j + 1], f_o, t1)
        _cross_into(pos_c, f_c, t2)
        for k in range(3):
            nsum[k] += t1[k] + t2[k]
        # torque of joint j+1 about z_j through o_j: z_j . (N - o_j x F)
        _cross_into(O[j], fsum, t1)
        tau[j] = Z[j, 0] * (nsum[0] - t1[0]) + Z[j, 1] * (nsum[1] - t1[1]) + Z[j, 2] * (nsum[2] - t1[2])
    tau[0] += P[18] * qdd[0]


@njit(cache=True)
def solve3(J, b, x):
    """x = J^-1 b by Cramer's rule; returns det(J)."""
    c00 = J[1, 1] * J[2, 2] - J[1, 2] * J[2, 1]
    c01 = J[1, 2] * J[2, 0] - J[1, 0] * J[2, 2]
    c02 = J[1, 0] * J[2, 1] - J[1, 1] * J[2, 0]
    det = J[0, 0] * c00 + J[0, 1] * c01 + J[0, 2] * c02
    if det == 0.0:
        x[0] = NAN
        x[1] = NAN
        x[2] = NAN
        return det
    c10 = J[0, 2] * J[2, 1] - J[0, 1] * J[2, 2]
    c11 = J[0, 0] * J[2, 2] - J[0, 2] * J[2, 0]
    c12 = J[0, 1] * J[2, 0] - J[0, 0] * J[2, 1]
    c20 = J[0, 1] * J[1, 2] - J[0, 2] * J[1, 1]
    c21 = J[0, 2] * J[1, 0] - J[0, 0] * J[1, 2]
    c22 = J[0, 0] * J[1, 1] - J[0, 1] * J[1, 0]
    inv = 1.0 / det
    x[0] = (c00 * b[0] + c10 * b[1] + c20 * b[2]) * inv
    x[1] = (c01 * b[0] + c11 * b[1] + c21 * b[2]) * inv
    x[2] = (c02 * b[0] + c12 * b[1] + c22 * b[2]) * inv
    return det


@njit(cache=True)
def hadamard_ratio(J, det):
    """|det J| / product of column norms, in [0, 1]; 0 at a singularity (scale-free)."""
    prod = 1.0
    for i in range(3):
        prod *= math.sqrt(J[0, i] ** 2 + J[1, i] ** 2 + J[2, i] ** 2)
    if prod == 0.0:
        return 0.0
    return abs(det) / prod


# ------------------------------------------------------------------------------ inverse kinematics


@njit(cache=True)
def _quartic_roots(c4, c3, c2, c1, c0, roots):
    """All four complex roots of c4 t^4 + ... + c0 (c4 != 0) by Ferrari's method, Newton-polished."""
    b = c3 / c4
    c = c2 / c4
    d = c1 / c4
    e = c0 / c4
    b2 = b * b
    p = c - 3.0 * b2 / 8.0
    q = d - b * c / 2.0 + b2 * b / 8.0
    r = e - b * d / 4.0 + b2 * c / 16.0 - 3.0 * b2 * b2 / 256.0
    shift = -b / 4.0
    scale = 1.0 + abs(p) + math.sqrt(abs(r)) + abs(q) ** (2.0 / 3.0)
    if abs(q) <= 1e-14 * scale * math.sqrt(scale):
        # biquadratic y^4 + p y^2 + r
        disc = complex(p * p - 4.0 * r) ** 0.5
        z1 = (-p + disc) / 2.0
        z2 = (-p - disc) / 2.0
        s1 = z1**0.5
        s2 = z2**0.5
        roots[0] = s1 + shift
        roots[1] = -s1 + shift
        roots[2] = s2 + shift
        roots[3] = -s2 + shift
    else:
        # resolvent cubic 8 m^3 + 8 p m^2 + (2 p^2 - 8 r) m - q^2 = 0, monic: m^3 + A m^2 + B m + C
        A = p
        B = p * p / 4.0 - r
        C = -q * q / 8.0
        P3 = B - A * A / 3.0
        Q3 = 2.0 * A * A * A / 27.0 - A * B / 3.0 + C
        delta = complex(Q3 * Q3 / 4.0 + P3 * P3 * P3 / 27.0) ** 0.5
        u = (-Q3 / 2.0 + delta) ** (1.0 / 3.0)
        if abs(u) < 1e-300:
            u = (-Q3 / 2.0 - delta) ** (1.0 / 3.0)
        omega = complex(-0.5, math.sqrt(3.0) / 2.0)
        best = complex(0.0, 0.0)
        for k in range(3):
            uk = u * omega**k
            mk = uk - P3 / (3.0 * uk) - A / 3.0 if abs(uk) > 0 else -A / 3.0 + 0j
            if abs(mk) > abs(best):
                best = mk
        m = best
        s = (2.0 * m) ** 0.5
        t_plus = (-(2.0 * p + 2.0 * m + 2.0 * q / s)) ** 0.5
        t_minus = (-(2.0 * p + 2.0 * m - 2.0 * q / s)) ** 0.5
        roots[0] = (s + t_plus) / 2.0 + shift
        roots[1] = (s - t_plus) / 2.0 + shift
        roots[2] = (-s + t_minus) / 2.0 + shift
        roots[3] = (-s - t_minus) / 2.0 + shift
    for k in range(4):
        z = roots[k]
        for _ in range(2):
            f = (((z + b) * z + c) * z + d) * z + e
            df = ((4.0 * z + 3.0 * b) * z + 2.0 * c) * z + d
            if df == 0:
                break
            z = z - f / df
        roots[k] = z


@njit(cache=True)
def _ik_forms(P, px, py, pz, F):
    """Coefficients of the theta1-free equations of DESIGN.md in (1, c3, s3).

    F[0:3]  D  = rho - a1^2 - |u|^2          (distance equation, = 2 a1 w_x)
    F[3:6]  H  = pz - d1 - lambda1 u_z        (height equation,   = mu1 w_y)
    F[6:10] R  = u_x^2 + u_y^2 = R0 + Rc c + Rs s + Rss s^2
    F[10:13] u_z = e + f s as (e, 0, f)
    """
    a1, a2, a3 = P[0], P[1], P[2]
    d1, d2, d3 = P[3], P[4], P[5]
    l1, l2 = P[6], P[7]
    m2 = P[10]
    rho = px * px + py * py + (pz - d1) ** 2
    K0 = a2 * a2 + a3 * a3 + d2 * d2 + d3 * d3 + 2.0 * l2 * d2 * d3
    e = d2 + l2 * d3
    f = m2 * a3
    F[0] = rho - a1 * a1 - K0
    F[1] = -2.0 * a2 * a3
    F[2] = -2.0 * d2 * m2 * a3
    F[3] = pz - d1 - l1 * e
    F[4] = 0.0
    F[5] = -l1 * f
    F[6] = K0 - e * e
    F[7] = 2.0 * a2 * a3
    F[8] = 2.0 * d2 * m2 * a3 - 2.0 * e * f
    F[9] = -f * f
    F[10] = e
    F[11] = 0.0
    F[12] = f


@njit(cache=True)
def _linear_form_roots(k0, kc, ks, out):
    """The two theta with k0 + kc cos(theta) + ks sin(theta) = 0 (NaN if none)."""
    n = math.sqrt(kc * kc + ks * ks)
    if n == 0.0 or abs(k0) > n:
        out[0] = NAN
        out[1] = NAN
        return
    phi = math.atan2(ks, kc)
    delta = math.acos(-k0 / n)
    out[0] = phi + delta
    out[1] = phi - delta


@njit(cache=True)
def _arm_angles(P, px, py, pz, F, th3, wx, wy, Q, row):
    """theta2 from the 2x2 system [ux -uy; uy ux][c2 s2] = [wx wy], theta1 from atan2 (Eq. 7)."""
    a1, a2, a3 = P[0], P[1], P[2]
    d2, d3 = P[4], P[5]
    l1, l2 = P[6], P[7]
    mu1, m2 = P[9], P[10]
    c3 = math.cos(th3)
    s3 = math.sin(th3)
    ux = a2 + a3 * c3
    uy = l2 * a3 * s3 - m2 * d3
    uz = d2 + m2 * a3 * s3 + l2 * d3
    if ux == 0.0 and uy == 0.0:
        for k in range(3):
            Q[row, k] = NAN
        return
    th2 = math.atan2(ux * wy - uy * wx, ux * wx + uy * wy)
    th1 = math.atan2(py, px) - math.atan2(l1 * wy - mu1 * uz, a1 + wx)
    Q[row, 0] = math.atan2(math.sin(th1), math.cos(th1))
    Q[row, 1] = th2
    Q[row, 2] = math.atan2(s3, c3)


@njit(cache=True)
def _g_value(G, c, s):
    return G[0] + G[1] * c + G[2] * s + G[3] * c * c + G[4] * c * s + G[5] * s * s


@njit(cache=True)
def inverse_kinematics(P, px, py, pz, Q, F, G, T):
    """Every real solution of the position problem (Pieper's quartic in tan(theta3/2)).

    Q (4, 3) receives the solutions, NaN rows where a branch has no real solution. F (13), G (6)
    and T (4, complex) are scratch. The cleared equation
        mu1^2 D^2 + 4 a1^2 H^2 - 4 a1^2 mu1^2 R = 0
    has no denominators; mu1 -> 0 and a1 -> 0 are solved from the linear form that remains.
    """
    for i in range(4):
        for k in range(3):
            Q[i, k] = NAN
    _ik_forms(P, px, py, pz, F)
    a1 = P[0]
    mu1 = P[9]
    scale = abs(P[0]) + abs(P[1]) + abs(P[2]) + abs(P[3]) + abs(P[4]) + abs(P[5])
    deg_mu = abs(mu1) < 1e-7
    deg_a = abs(a1) < 1e-9 * scale
    if deg_mu and deg_a:
        return  # axes 1 and 2 coincide: a continuum of solutions, none reported
    if deg_mu or deg_a:
        th = np.empty(2)
        if deg_mu:
            _linear_form_roots(F[3], F[4], F[5], th)
        else:
            _linear_form_roots(F[0], F[1], F[2], th)
        for i in range(2):
            if math.isnan(th[i]):
                continue
            c3 = math.cos(th[i])
            s3 = math.sin(th[i])
            R = F[6] + F[7] * c3 + F[8] * s3 + F[9] * s3 * s3
            if deg_mu:
                known = (F[0] + F[1] * c3 + F[2] * s3) / (2.0 * a1)
            else:
                known = (F[3] + F[4] * c3 + F[5] * s3) / mu1
            rest = R - known * known
            if rest < 0.0:
                if rest > -1e-12 * (R + 1e-300):
                    rest = 0.0
                else:
                    continue
            other = math.sqrt(rest)
            for sign in range(2):
                o = other if sign == 0 else -other
                if deg_mu:
                    _arm_angles(P, px, py, pz, F, th[i], known, o, Q, 2 * i + sign)
                else:
                    _arm_angles(P, px, py, pz, F, th[i], o, known, Q, 2 * i + sign)
        return
    # quadratic form g(c, s) = G0 + G1 c + G2 s + G3 c^2 + G4 c s + G5 s^2
    A = mu1 * mu1
    B = 4.0 * a1 * a1
    Cc = B * A
    D0, Dc, Ds = F[0], F[1], F[2]
    H0, Hs = F[3], F[5]
    G[0] = A * D0 * D0 + B * H0 * H0 - Cc * F[6]
    G[1] = A * 2.0 * D0 * Dc - Cc * F[7]
    G[2] = A * 2.0 * D0 * Ds + B * 2.0 * H0 * Hs - Cc * F[8]
    G[3] = A * Dc * Dc
    G[4] = A * 2.0 * Dc * Ds
    G[5] = A * Ds * Ds + B * Hs * Hs - Cc * F[9]
    # theta3 = beta + phi, t = tan(phi/2); pick the shift whose t^4 coefficient g(beta + pi) is largest
    beta = 0.0
    lead = 0.0
    for k in range(3):
        bk = 2.0 * math.pi * k / 3.0
        gk = abs(_g_value(G, -math.cos(bk), -math.sin(bk)))
        if gk > lead:
            lead = gk
            beta = bk
    gmax = 0.0
    for k in range(6):
        gmax = max(gmax, abs(G[k]))
    if gmax == 0.0 or lead <= 1e-300:
        return
    cb = math.cos(beta)
    sb = math.sin(beta)
    # rotate the forms to phi: c = cb cphi - sb sphi, s = sb cphi + cb sphi
    lc = G[1] * cb + G[2] * sb
    ls = -G[1] * sb + G[2] * cb
    M00, M01, M11 = G[3], 0.5 * G[4], G[5]
    mcc = cb * (M00 * cb + M01 * sb) + sb * (M01 * cb + M11 * sb)
    mss = sb * (M00 * sb - M01 * cb) - cb * (M01 * sb - M11 * cb)
    mcs2 = 2.0 * (cb * (-M00 * sb + M01 * cb) + sb * (-M01 * sb + M11 * cb))
    g0 = G[0]
    c4 = g0 - lc + mcc
    c3 = 2.0 * ls - 2.0 * mcs2
    c2 = 2.0 * g0 - 2.0 * mcc + 4.0 * mss
    c1 = 2.0 * ls + 2.0 * mcs2
    c0 = g0 + lc + mcc
    _quartic_roots(c4, c3, c2, c1, c0, T)
    for i in range(4):
        t = T[i]
        if abs(t.imag) > 1e-6 * (1.0 + abs(t.real)):
            continue
        th = beta + 2.0 * math.atan(t.real)
        # polish theta3 on g(theta) itself
        for _ in range(3):
            c = math.cos(th)
            s = math.sin(th)
            gv = _g_value(G, c, s)
            dg = -s * (G[1] + 2.0 * G[3] * c + G[4] * s) + c * (G[2] + G[4] * c + 2.0 * G[5] * s)
            if dg == 0.0:
                break
            step = gv / dg
            if abs(step) > 0.1:
                break
            th -= step
        c = math.cos(th)
        s = math.sin(th)
        wx = (F[0] + F[1] * c + F[2] * s) / (2.0 * a1)
        wy = (F[3] + F[5] * s) / mu1
        _arm_angles(P, px, py, pz, F, th, wx, wy, Q, i)


# ------------------------------------------------------------------------------- path following

STATUS_OK = 0
STATUS_UNREACHABLE = 1
STATUS_BRANCH_JUMP = 2
STATUS_SINGULAR = 3


@njit(cache=True)
def _wrap(x):
    return x - 2.0 * math.pi * math.floor((x + math.pi) / (2.0 * math.pi))


@njit(cache=True)
def follow_path(P, QALL, v, acc, branch, max_step, min_hadamard, q, qd, qdd, ws):
    """Algorithms 1 and 2: track one IK branch along the path and compute theta', theta''.

    QALL (T, 4, 3) are the IK solutions at every sample, v and acc (T, 3) the Cartesian velocity
    and acceleration. Starting from solution ``branch`` at sample 0, each next sample takes the
    solution nearest to the previous joint vector (angles unwrapped, so q is continuous); then
    theta' = J^-1 v (Eq. 9) and theta'' = J^-1 (a - J' theta') (Eq. 10, sign corrected).
    Returns a status code; samples after a failure are NaN.
    """
    J, AO, S = ws[8], ws[7], ws[9]
    n = QALL.shape[0]
    b = S[9]
    zero = S[8]
    for j in range(3):
        zero[j] = 0.0
    status = STATUS_OK
    for k in range(n):
        if k == 0:
            best = branch
            if math.isnan(QALL[0, branch, 0]):
                status = STATUS_UNREACHABLE
        else:
            best = -1
            bestd = np.inf
            for i in range(4):
                if math.isnan(QALL[k, i, 0]):
                    continue
                dist = 0.0
                for j in range(3):
                    dist = max(dist, abs(_wrap(QALL[k, i, j] - q[k - 1, j])))
                if dist < bestd:
                    bestd = dist
                    best = i
            if best < 0:
                status = STATUS_UNREACHABLE
            elif bestd > max_step:
                status = STATUS_BRANCH_JUMP
        if status != STATUS_OK:
            for kk in range(k, n):
                for j in range(3):
                    q[kk, j] = NAN
                    qd[kk, j] = NAN
                    qdd[kk, j] = NAN
            return status
        for j in range(3):
            if k == 0:
                q[k, j] = QALL[k, best, j]
            else:
                q[k, j] = q[k - 1, j] + _wrap(QALL[k, best, j] - q[k - 1, j])
        frames(P, q[k], ws)
        jacobian(ws)
        det = solve3(J, v[k], qd[k])
        if hadamard_ratio(J, det) < min_hadamard:
            status = STATUS_SINGULAR
            for kk in range(k, n):
                for j in range(3):
                    q[kk, j] = NAN
                    qd[kk, j] = NAN
                    qdd[kk, j] = NAN
            return status
        forward_motion(qd[k], zero, 0.0, ws)
        for j in range(3):
            b[j] = acc[k, j] - AO[3, j]
        solve3(J, b, qdd[k])
    return status


@njit(cache=True)
def workspace():
    """Scratch arrays: X, Y, Z, O, W, WD, VO, AO (4, 3), J (3, 3) and vectors S (10, 3)."""
    return (
        np.empty((4, 3)),
        np.empty((4, 3)),
        np.empty((4, 3)),
        np.empty((4, 3)),
        np.empty((4, 3)),
        np.empty((4, 3)),
        np.empty((4, 3)),
        np.empty((4, 3)),
        np.empty((3, 3)),
        np.empty((10, 3)),
    )


@njit(cache=True)
def jacobian_dot(ws, Jd):
    """Time derivative of the Jacobian (Eq. 8) after :func:`forward_motion` with the actual qd:
    column i = (w_i x z_i) x (p - o_i) + z_i x (p' - o_i'), frames i = 0..2."""
    Z, O, W, VO, S = ws[2], ws[3], ws[4], ws[6], ws[9]
    zd = S[3]
    r = S[4]
    rd = S[5]
    t1 = S[6]
    t2 = S[7]
    for i in range(3):
        _cross_into(W[i], Z[i], zd)
        for k in range(3):
            r[k] = O[3, k] - O[i, k]
            rd[k] = VO[3, k] - VO[i, k]
        _cross_into(zd, r, t1)
        _cross_into(Z[i], rd, t2)
        for k in range(3):
            Jd[k, i] = t1[k] + t2[k]

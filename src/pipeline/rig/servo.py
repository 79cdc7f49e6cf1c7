"""Closed-loop servo simulation: PID + feed-forward per joint at the servo rate, RK4 plant.

Each servo tick the controller reads the encoders (quantised counts), estimates the velocity
from an encoder difference over a window (the drive's "actual velocity"), computes the motor
torque (held for the tick, clipped at the torque limit), and the plant's forward dynamics
(:mod:`pipeline.rig.plant`) are integrated over the tick with classical Runge-Kutta.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np
from numba import njit

from ..model._batching import kernel_argument
from .plant import joint_acceleration


@dataclass(frozen=True)
class ServoResult:
    """Per servo tick k (time t0 + k dt): the state at the tick, the torque held over it."""

    q: np.ndarray  # (n, 3) joint angles [rad]
    qd: np.ndarray  # (n, 3)
    qdd: np.ndarray  # (n, 3) plant acceleration at the tick (for the held torque)
    tau_motor: np.ndarray  # (n, 3) electromagnetic motor torque [N m]
    counts: np.ndarray  # (n, 3) encoder counts (quantised) or exact motor angle in counts
    velocity_counts: np.ndarray  # (n, 3) windowed encoder speed [counts/s]
    work: np.ndarray  # (n, 3) motor work over the tick, N tau (q[k+1] - q[k]) [J]


@njit(cache=True)
def _servo_loop(
    P,
    drive,
    cpr,
    q_ref,
    qd_ref,
    qdd_ref,
    gains,
    ff_inertia,
    tau_limit,
    friction_scale,
    dt,
    window,
    filt,
    tfilt,
    quantize,
    q0,
):
    n = q_ref.shape[0]
    q = np.empty((n, 3))
    qd = np.empty((n, 3))
    qdd = np.empty((n, 3))
    tau = np.empty((n, 3))
    counts = np.empty((n, 3))
    vel = np.empty((n, 3))
    work = np.empty((n, 3))
    M = np.empty((3, 3))
    h = np.empty(3)
    dr = drive.copy()
    x = q0.copy()
    v = np.zeros(3)
    integ = np.zeros(3)
    vfilt = np.zeros(3)
    tm = np.zeros(3)
    for k in range(n):
        for i in range(3):
            dr[2, i] = drive[2, i] * friction_scale[k]
            dr[3, i] = drive[3, i] * friction_scale[k]
        for i in range(3):
            c = x[i] * drive[0, i] * cpr[i] / (2.0 * math.pi)
            counts[k, i] = math.floor(c) if quantize else c
        for i in range(3):
            back = max(k - window, 0)
            span = (k - back) if k > 0 else 1
            vel[k, i] = (counts[k, i] - counts[back, i]) / (span * dt) if k > 0 else 0.0
            if not quantize:
                vel[k, i] = v[i] * drive[0, i] * cpr[i] / (2.0 * math.pi)
            meas_v = vel[k, i] * 2.0 * math.pi / (drive[0, i] * cpr[i])
            vfilt[i] += filt * (meas_v - vfilt[i])
            meas_q = counts[k, i] * 2.0 * math.pi / (drive[0, i] * cpr[i])
            e = q_ref[k, i] - meas_q
            integ[i] += e * dt
            tj = (
                gains[0, i] * e
                + gains[1, i] * integ[i]
                + gains[2, i] * (qd_ref[k, i] - vfilt[i])
                + ff_inertia[i] * qdd_ref[k, i]
            )
            t_m = min(max(tj / drive[0, i], -tau_limit[i]), tau_limit[i])
            tm[i] += tfilt * (t_m - tm[i])  # the drive's current loop follows with a low-pass
        # RK4 over the tick with the torque held
        k1v = np.array(joint_acceleration(P, dr, x, v, tm, M, h))
        k1x = v.copy()
        x2 = x + 0.5 * dt * k1x
        v2 = v + 0.5 * dt * k1v
        k2v = np.array(joint_acceleration(P, dr, x2, v2, tm, M, h))
        x3 = x + 0.5 * dt * v2
        v3 = v + 0.5 * dt * k2v
        k3v = np.array(joint_acceleration(P, dr, x3, v3, tm, M, h))
        x4 = x + dt * v3
        v4 = v + dt * k3v
        k4v = np.array(joint_acceleration(P, dr, x4, v4, tm, M, h))
        xn = x + dt / 6.0 * (k1x + 2.0 * v2 + 2.0 * v3 + v4)
        vn = v + dt / 6.0 * (k1v + 2.0 * k2v + 2.0 * k3v + k4v)
        for i in range(3):
            q[k, i] = x[i]
            qd[k, i] = v[i]
            qdd[k, i] = k1v[i]
            tau[k, i] = tm[i]
            work[k, i] = drive[0, i] * tm[i] * (xn[i] - x[i])
        x = xn
        v = vn
    return q, qd, qdd, tau, counts, vel, work


def simulate_servo(
    P: np.ndarray,
    drive: np.ndarray,
    cpr: np.ndarray,
    reference: tuple[np.ndarray, np.ndarray, np.ndarray],
    gains: np.ndarray,
    ff_inertia: np.ndarray,
    tau_limit: np.ndarray,
    friction_scale: np.ndarray,
    dt: float,
    controller: dict,
    quantize: bool,
) -> ServoResult:
    """Track the reference (q, q', q'' at n ticks, starting at rest on q[0]) with the config's
    ``rig.controller`` filters and velocity window; see :class:`ServoResult`."""
    q_ref, qd_ref, qdd_ref = reference
    window, filter_hz = controller["velocity_window"], controller["velocity_filter_hz"]
    torque_filter_hz = controller["torque_filter_hz"]
    filt = 1.0 - math.exp(-2.0 * math.pi * filter_hz * dt)
    tfilt = 1.0 - math.exp(-2.0 * math.pi * torque_filter_hz * dt)
    out = _servo_loop(
        P=kernel_argument(P),  # read-only, as the model passes it: the DH helpers they share compile once
        drive=drive,
        cpr=cpr.astype(float),
        q_ref=q_ref,
        qd_ref=qd_ref,
        qdd_ref=qdd_ref,
        gains=gains,
        ff_inertia=ff_inertia,
        tau_limit=tau_limit,
        friction_scale=friction_scale,
        dt=float(dt),
        window=int(window),
        filt=filt,
        tfilt=tfilt,
        quantize=bool(quantize),
        q0=q_ref[0].copy(),
    )
    return ServoResult(*out)

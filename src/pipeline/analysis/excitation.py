"""An identification program: the joint motion whose logs identify a robot's drive-train losses.

A task motion is rarely a good experiment for the drive train: a base axis moved slowly against no
gravity cannot tell rotor inertia from efficiency, an axis at one speed cannot tell Coulomb from
viscous friction. This module designs one cycle of a joint program for a session's robot (its
geometry, masses, axes and sensors) that makes the losses :mod:`pipeline.analysis.identify` fits
identifiable, in the spirit of periodic finite-Fourier excitation (Swevers et al. 1997) and
regularised D-optimality (FloBaRoID):

* **Shape** (:class:`FourierProgram`): per joint q(t) = q0 + w(t) sum_k c_k g_k(x) over the moving
  part of the cycle, x = pi (t - dwell) / (cycle - 2 dwell), g_k the constant and the first
  ``harmonics`` sine and cosine pairs of 2 x, and w a window that rises from 0 to 1 over ``ramp``
  seconds at either end (the septic smoothstep: position, velocity, acceleration and jerk
  continuous). The program starts and ends at rest at q0, with a dwell at rest on either side for
  the segmentation to find the cycle's edges, and every joint has moved by at least ``onset`` once
  the window is open (:func:`design`): a log of one joint alone shows where its motion starts.
* **Criterion** (:func:`information`, :func:`criterion`): per axis, the information matrix of the
  four joint-side parameters (N^2 Jm, N Tc, N^2 B, eta) on the regressors identify uses
  (:func:`pipeline.analysis.iv_fit.regressors`, the fast samples, the power's direction), with the
  velocity as the session's encoders read it (counts per revolution at the motor, differenced per
  servo period), the torque reading's noise, the noise the regressors carry of that velocity
  reading (theta'' differentiated from it, times the robot's inertia: :func:`regressor_variance`),
  a timing misfit and a friction level common to a cycle's samples (:data:`TIMING_S`,
  :data:`DRIFT`); plus the Coulomb smoothing speed's information on
  the slow samples whose speed the reading resolves. The criterion is the regularised
  D-optimality sum over axes of -log det(S F S + I) (S: the prior values, so that S F S is the
  relative precision and I a prior of 100 %).

The limits and the optimiser are :mod:`pipeline.analysis.excitation_design`'s.
"""

from __future__ import annotations

import functools
from collections.abc import Mapping, Sequence
from dataclasses import dataclass

import numpy as np

from ..model import Robot
from ..model.drive import COULOMB_SPEED, PARAMETERS, DriveTrain, smooth_sign
from ..model.dynamics import inverse_dynamics, mass_matrix
from ..signals.resample import interpolate
from .iv_fit import MIN_SPEED_SHARE, coefficients, regressors
from .measured_motion import derivative

#: the torque model's parameters and the Coulomb smoothing speed, in the order of the printout
ASSESSED = (*PARAMETERS, "coulomb_speed")
#: the prior losses at the motor when no drive is given (a servo of the SM23 class), and the
#: efficiency: joint side they are N^2 Jm, N Tc, N^2 B
MOTOR_PRIOR = {"rotor_inertia": 5e-6, "coulomb": 5e-3, "viscous": 2.5e-5, "efficiency": 0.9}
#: the t quantile of a 95 % interval
Z95 = 1.959964
#: what the criterion counts besides the torque reading's noise (:func:`information`): a torque
#: placed this far off its motion [s] (a misfit that grows with how fast the torque changes: the
#: readings' lags, a servo's tracking), and a friction level that drifts by this share from cycle
#: to cycle (common to a cycle's samples: no number of them averages it away)
TIMING_S = 0.5e-3
DRIFT = 0.05
#: the resampled grid's step [s] and the interpolation identify's theta'' is modelled on when the
#: config gives none (its ``signal.resample_hz``, ``signal.interpolation``)
GRID_STEP_S = 0.005
INTERPOLATION = "cubic"


@functools.lru_cache(maxsize=32)
def acceleration_gain(log_interval: float, grid_step: float = GRID_STEP_S, interpolation: str = INTERPOLATION) -> float:
    """The standard deviation of identify's theta'' [1/s] per unit standard deviation of
    independent velocity readings every ``log_interval``: the readings interpolated onto the
    resampled grid (:func:`pipeline.signals.resample.interpolate`) and differentiated as identify
    does (:func:`pipeline.analysis.measured_motion.derivative`); the root mean square of that
    linear map's rows, away from its ends."""
    n = int(round(6.0 / log_interval)) + 1
    t = np.arange(n) * log_interval
    grid = np.arange(0.0, t[-1], grid_step)
    impulses = np.column_stack([interpolate(t, e, grid, interpolation) for e in np.eye(n)])
    rows = derivative(impulses, grid_step)[grid.size // 4 : 3 * grid.size // 4]
    return float(np.sqrt(np.mean(np.sum(rows**2, axis=1))))


@dataclass(frozen=True)
class FourierProgram:
    """One cycle of a windowed finite Fourier joint program (see the module's docstring)."""

    cycle: float
    dwell: float
    rest: np.ndarray  # (3,) the pose at rest [rad]
    coefficients: np.ndarray  # (3, 1 + 2 harmonics)
    ramp: float = 0.5  # [s] the window's rise and fall

    @property
    def harmonics(self) -> int:
        return (self.coefficients.shape[1] - 1) // 2

    def evaluate(self, t) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
        """q, q', q'' (n, 3) at times ``t`` (n,)."""
        phi = fourier_basis(np.asarray(t, float), self.cycle, self.dwell, self.harmonics, self.ramp)
        q, qd, qdd = (b @ self.coefficients.T for b in phi)
        return q + self.rest, qd, qdd

    def table(self, step: float = 0.01):
        """The program in the ``joint_file`` format: t, q1, q2, q3, t from 0 to the cycle, both ends."""
        import pandas as pd

        t = np.linspace(0.0, self.cycle, int(round(self.cycle / step)) + 1)
        q = self.evaluate(t)[0]
        return pd.DataFrame({"t": t, **{f"q{j + 1}": q[:, j] for j in range(3)}})


def _smoothstep(u: np.ndarray) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """The septic smoothstep S(u) on [0, 1] (0 to 1, its first three derivatives zero at both
    ends) and S', S''; 1 beyond u = 1."""
    u = np.clip(u, 0.0, 1.0)
    s = u**4 * (35 - 84 * u + 70 * u**2 - 20 * u**3)
    ds = 140 * u**3 * (1 - u) ** 3
    dds = 420 * u**2 * (1 - u) ** 2 * (1 - 2 * u)
    return s, ds, dds


def fourier_basis(t: np.ndarray, cycle: float, dwell: float, harmonics: int, ramp: float = 0.5):
    """The basis (phi, phi', phi'') (n, 1 + 2 harmonics) of the windowed series at ``t``: w g_k,
    g = 1, sin 2x, cos 2x, ..., sin 2Lx, cos 2Lx, w the window opening and closing over ``ramp``;
    zero in the dwells."""
    moving = cycle - 2.0 * dwell
    if moving < 2.0 * ramp or ramp <= 0:
        raise ValueError(f"the cycle ({cycle} s) must hold its two dwells ({dwell} s) and two ramps ({ramp} s)")
    rate = np.pi / moving  # dx/dt
    tau = t - dwell
    inside = (tau > 0) & (tau < moving)
    a, da, dda = _smoothstep(tau / ramp)  # the opening
    b, db, ddb = _smoothstep((moving - tau) / ramp)  # the closing
    w = (a * b)[:, None]
    dw = ((da * b - a * db) / ramp)[:, None]
    ddw = ((dda * b - 2 * da * db + a * ddb) / ramp**2)[:, None]
    x = np.clip(tau * rate, 0.0, np.pi)[:, None]
    k = np.arange(1, harmonics + 1)[None, :]
    g = np.concatenate([np.ones_like(x), np.sin(2 * k * x), np.cos(2 * k * x)], axis=1)
    dg = np.concatenate([np.zeros_like(x), 2 * k * np.cos(2 * k * x), -2 * k * np.sin(2 * k * x)], axis=1) * rate
    ddg = (
        np.concatenate([np.zeros_like(x), -4 * k**2 * np.sin(2 * k * x), -4 * k**2 * np.cos(2 * k * x)], axis=1)
        * rate**2
    )
    phi, dphi, ddphi = w * g, dw * g + w * dg, ddw * g + 2 * dw * dg + w * ddg
    return tuple(np.where(inside[:, None], f, 0.0) for f in (phi, dphi, ddphi))


@dataclass(frozen=True)
class Reading:
    """How the session's sensors read an axis (3,): the velocity's step (one encoder count per
    servo period, joint side) [rad/s], the torque reading's standard deviation [N m], the servo
    period and the logger's interval [s], and the gain [1/s] from the velocity reading's noise to
    identify's theta''s (:func:`acceleration_gain`)."""

    velocity_step: np.ndarray
    torque_sd: np.ndarray
    servo_period: float
    log_interval: float
    acceleration_gain: float

    @property
    def velocity_sd(self) -> np.ndarray:
        """The velocity reading's standard deviation [rad/s]: a difference of two positions, each
        floored to whole counts (a uniform error of one count), over one servo period."""
        return self.velocity_step / np.sqrt(6.0)

    @property
    def acceleration_sd(self) -> np.ndarray:
        """The standard deviation of identify's theta'' from the velocity reading [rad/s^2]."""
        return self.acceleration_gain * self.velocity_step / np.sqrt(6.0)  # gain x velocity_sd

    @classmethod
    def of_axes(
        cls,
        axes: Sequence,
        servo_period: float,
        log_interval: float,
        current_noise: float,
        grid_step: float = GRID_STEP_S,
        interpolation: str = INTERPOLATION,
    ) -> Reading:
        """From a session's axes (gear ratio, encoder counts, torque constant, continuous current):
        ``current_noise`` the current reading's standard deviation in shares of the continuous
        current; ``grid_step`` [s] and ``interpolation`` the resampling's (:func:`acceleration_gain`)."""
        n = np.array([a.gear_ratio for a in axes], float)
        counts = np.array([a.encoder_counts_per_rev for a in axes], float)
        return cls(
            2 * np.pi / (n * counts * servo_period),
            current_noise * continuous_torque(axes),
            float(servo_period),
            float(log_interval),
            acceleration_gain(float(log_interval), float(grid_step), str(interpolation)),
        )

    def joint_counts(self) -> np.ndarray:
        """Encoder counts per joint revolution."""
        return 2 * np.pi / (self.velocity_step * self.servo_period)


def continuous_torque(axes: Sequence) -> np.ndarray:
    """Each axis' continuous torque, joint side: N Kt I_cont [N m]."""
    return np.array([a.gear_ratio * a.torque_constant * a.continuous_current for a in axes], float)


def prior_drive(axes: Sequence, values: Mapping | None = None, speed: float = COULOMB_SPEED) -> DriveTrain:
    """The losses the design is made around: ``values`` ({parameter: (3,) joint side}, e.g. an
    identified drive.parquet's) where given, else :data:`MOTOR_PRIOR` seen through each gear."""
    n = np.array([a.gear_ratio for a in axes], float)
    scale = {"rotor_inertia": n**2, "coulomb": n, "viscous": n**2, "efficiency": np.ones(3)}
    given = dict(values or {})
    out = {}
    for k in PARAMETERS:
        default = MOTOR_PRIOR[k] * scale[k]
        v = np.asarray(given.get(k, default), float)
        ok = np.isfinite(v) & (v > 0)
        out[k] = np.where(ok, v, default)
    return DriveTrain(**out, coulomb_speed=speed)


@dataclass(frozen=True)
class Motion:
    """A joint motion sampled every servo period: t (n,), q, q', q'' (n, 3)."""

    t: np.ndarray
    q: np.ndarray
    qd: np.ndarray
    qdd: np.ndarray


def servo_motion(evaluate, cycle: float, servo_period: float) -> Motion:
    """``evaluate(t)`` -> (q, q', q'') every servo period over one cycle, both ends included."""
    t = np.linspace(0.0, cycle, int(round(cycle / servo_period)) + 1)
    return Motion(t, *evaluate(t))


def read_velocity(motion: Motion, reading: Reading) -> np.ndarray:
    """The velocity as the encoders read it: the position floored to whole counts, differenced
    over one servo period (the first sample's difference taken at rest)."""
    counts = reading.joint_counts()
    steps = np.floor(motion.q * counts / (2 * np.pi))
    diff = np.diff(steps, axis=0, prepend=steps[:1])
    return diff * (2 * np.pi / counts) / reading.servo_period


def _logged(motion: Motion, reading: Reading) -> np.ndarray:
    """The servo ticks the logger records: one per log interval."""
    every = max(1, int(round(reading.log_interval / reading.servo_period)))
    return np.arange(0, motion.t.size, every)


def logged_motion(evaluate, cycle: float, reading: Reading) -> Motion:
    """``evaluate(t)`` -> (q, q', q'') at the logger's times over one cycle (the true velocity)."""
    t = np.arange(0.0, cycle, reading.log_interval)
    return Motion(t, *evaluate(t))


def _soft_step(x: np.ndarray, width: float) -> np.ndarray:
    return 0.5 * (1.0 + np.tanh(x / width))


def _derivatives(drive: DriveTrain) -> np.ndarray:
    """d coefficients / d p of each axis (3, 6, 4) (:func:`pipeline.analysis.iv_fit.coefficients`)."""
    return np.stack([coefficients(np.array([getattr(drive, n)[j] for n in PARAMETERS]))[1] for j in range(3)])


def information(
    robot: Robot,
    motion: Motion,
    drive: DriveTrain,
    reading: Reading,
    smooth: bool = False,
    timing: float = 0.0,
    drift: float = 0.0,
) -> tuple[np.ndarray, np.ndarray]:
    """Per axis the information of one cycle: of the four parameters (..., 3, 4, 4) on the fast
    samples and of the Coulomb smoothing speed (..., 3) on the slow ones the reading resolves,
    each sample weighted by 1 / the torque's variance: the reading's noise (torque_sd) and what
    the regressors carry of the velocity reading's (:func:`regressor_variance`). The regressors are identify's
    (:func:`pipeline.analysis.iv_fit.regressors`: tau_rb and theta'' split by the power's
    direction, the Coulomb sign, theta'), on the velocity as read (:func:`read_velocity`,
    ``motion`` every servo period). ``smooth``: the true velocity and smooth masks instead, for the
    optimiser (``motion`` (..., n, 3) at the logger's times: :func:`logged_motion`).

    ``timing``: each sample's variance also holds (timing x d tau/dt)^2, the misfit of a torque
    placed that far off its motion; ``drift``: the friction torque N Tc s + N^2 B theta' of a
    cycle scales by a common factor of that standard deviation, the information of the generalised
    least squares under that covariance (by Woodbury's identity: F - d^2 (J'Wf)(f'WJ) / (1 + d^2 f'Wf))."""
    if smooth:
        q, qd, qdd = motion.q, motion.qd, motion.qdd
        qd_true = qd
    else:
        idx = _logged(motion, reading)
        q, qd_true, qdd = motion.q[idx], motion.qd[idx], motion.qdd[idx]
        qd = read_velocity(motion, reading)[idx]
    tau_rb = inverse_dynamics(robot, q, qd_true, qdd)  # (..., n, 3)
    speed = np.broadcast_to(np.asarray(drive.coulomb_speed, float), (3,))
    peak = np.maximum(np.abs(qd).max(axis=-2, keepdims=True), 1e-12)
    load = tau_rb + drive.rotor_inertia * qdd
    power = load * qd
    if smooth:
        fast = _soft_step(np.abs(qd) / peak - MIN_SPEED_SHARE, 0.02)
        motoring = _soft_step(power / np.maximum(np.abs(power).max(axis=-2, keepdims=True), 1e-12), 0.02)
        resolved = _soft_step(np.abs(qd) - reading.velocity_step, 0.2 * reading.velocity_step)
    else:
        fast = (np.abs(qd) >= MIN_SPEED_SHARE * peak).astype(float)
        motoring = (power >= 0.0).astype(float)
        resolved = (np.abs(qd) >= reading.velocity_step).astype(float)
    sign = smooth_sign(qd, speed)
    X = regressors(tau_rb, qd, qdd, sign, motoring)  # identify's six columns (..., n, 3, 6)
    jac = (X[..., None, :] @ _derivatives(drive))[..., 0, :]  # d tau / d p (..., n, 3, 4)
    variance = reading.torque_sd**2 + regressor_variance(robot, q, drive, reading, motoring)
    if timing > 0:
        c = np.stack([coefficients(np.array([getattr(drive, n)[j] for n in PARAMETERS]))[0] for j in range(3)])
        tau = np.sum(X * c, axis=-1)  # the motor torque the prior predicts (..., n, 3)
        t = motion.t if smooth else motion.t[_logged(motion, reading)]
        variance = variance + (timing * np.gradient(tau, t, axis=-2)) ** 2
    w = fast / variance
    weighted = np.moveaxis(jac * w[..., None], -3, -2)  # (..., 3, n, 4)
    F = np.swapaxes(weighted, -1, -2) @ np.moveaxis(jac, -3, -2)
    if drift > 0:
        friction = drive.coulomb * sign + drive.viscous * qd  # (..., n, 3)
        jwf = np.sum(jac * (w * friction)[..., None], axis=-3)  # (..., 3, 4)
        fwf = np.sum(w * friction**2, axis=-2)  # (..., 3)
        F = F - (drift**2 / (1.0 + drift**2 * fwf))[..., None, None] * jwf[..., :, None] * jwf[..., None, :]
    u = qd / speed
    dcs = -drive.coulomb * u / speed * (1.0 - np.tanh(u) ** 2)  # d tau / d speed of N Tc tanh(theta'/speed)
    Fcs = np.sum((1.0 - fast) * resolved * dcs**2 / variance, axis=-2)
    return F, Fcs


def regressor_variance(robot: Robot, q: np.ndarray, drive: DriveTrain, reading: Reading, motoring) -> np.ndarray:
    """The variance (..., n, 3) of each axis' motor torque as identify's regressors carry the
    velocity reading's noise into it: tau_rb and N^2 Jm theta'' of theta'' differentiated from
    the reading (Eq. 13's M(q), every joint's theta'' off by ``reading.acceleration_sd``), times
    the power's ratio k (1/eta motoring, eta generating), and N^2 B theta' of the reading itself.
    The velocity products' share (C(q, q') q' of the read q') is left out: a tenth of the
    inertia's or less at the lab sensors' reading."""
    eta = np.asarray(drive.efficiency, float)
    ratio = motoring / eta + (1.0 - motoring) * eta
    sensitivity = mass_matrix(robot, q) + np.diag(np.broadcast_to(np.asarray(drive.rotor_inertia, float), (3,)))
    inertia = np.sum((sensitivity * reading.acceleration_sd) ** 2, axis=-1)  # (..., n, 3)
    return ratio**2 * inertia + (drive.viscous * reading.velocity_sd) ** 2


def _scales(drive: DriveTrain) -> tuple[np.ndarray, np.ndarray]:
    p = np.stack([getattr(drive, name) for name in PARAMETERS], 1)  # (3, 4)
    return p, np.broadcast_to(np.asarray(drive.coulomb_speed, float), (3,))


def criterion(F: np.ndarray, Fcs: np.ndarray, drive: DriveTrain, cycles: float = 1.0):
    """The regularised D-optimality -sum_axes log det(S F S + I), the Coulomb speed's term with
    it, of ``cycles`` cycles' information (lower is better; one per leading index of F)."""
    p, speed = _scales(drive)
    scaled = cycles * F * p[:, :, None] * p[:, None, :] + np.eye(4)
    logdet = np.linalg.slogdet(scaled)[1]  # (..., 3)
    value = -np.sum(logdet, axis=-1) - np.sum(np.log1p(cycles * Fcs * speed**2), axis=-1)
    return float(value) if np.ndim(value) == 0 else value


def half_widths(F: np.ndarray, Fcs: np.ndarray, cycles: float) -> np.ndarray:
    """The predicted 95 % half-widths (3, 5) of the parameters of :data:`ASSESSED` after ``cycles``
    cycles, from the inverse of the information (inf where the motion does not excite one)."""
    out = np.full((3, len(ASSESSED)), np.inf)
    for j in range(3):
        norms = np.sqrt(np.clip(np.diag(F[j]), 0, None))
        ok = norms > 1e-12 * max(norms.max(), 1e-300)
        if ok.any():
            sub = F[j][np.ix_(ok, ok)] / np.outer(norms[ok], norms[ok])
            if np.linalg.cond(sub) < 1e12:
                cov = np.linalg.inv(sub) / np.outer(norms[ok], norms[ok]) / cycles
                out[j, :4][ok] = Z95 * np.sqrt(np.clip(np.diag(cov), 0, None))
        if Fcs[j] > 0:
            out[j, 4] = Z95 / np.sqrt(cycles * Fcs[j])
    return out


def assess(robot: Robot, motion: Motion, drive: DriveTrain, reading: Reading, seconds: float, cycle: float):
    """(criterion, predicted half-widths (3, 5)) of ``seconds`` of logs of the motion's cycles."""
    F, Fcs = information(robot, motion, drive, reading, False, TIMING_S, DRIFT)
    cycles = seconds / cycle
    return criterion(F, Fcs, drive, cycles), half_widths(F, Fcs, cycles)

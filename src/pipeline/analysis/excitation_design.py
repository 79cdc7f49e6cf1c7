"""The identification program's limits and optimiser (the criterion: :mod:`pipeline.analysis.excitation`).

* **Limits** (:class:`Limits`): joint positions, speeds and accelerations of the config's
  ``excitation`` section, and each axis' motor torque (with the prior losses) at most
  ``rms_share`` of its continuous torque N Kt I_cont in rms over the cycle and ``peak_ratio`` times
  it at peak; every joint ``onset`` rad from rest once the window is open.
* **Optimiser** (:func:`design`): :func:`scipy.optimize.minimize` (SLSQP) from seeded random
  starts, the criterion and the limits' soft minima differenced forward in one batched call, the
  best start that keeps every limit (checked every servo period) kept. An end point that breaks a
  limit (SLSQP out of iterations) is scaled back toward rest; where that breaks the onsets, it is
  repaired: the program nearest to it that keeps every limit and onset (SLSQP on the distance).
"""

from __future__ import annotations

from dataclasses import dataclass, replace

import numpy as np
from scipy.optimize import minimize

from ..model import Robot
from ..model.drive import DriveTrain, motor_torque
from ..model.dynamics import inverse_dynamics
from .excitation import (
    DRIFT,
    TIMING_S,
    FourierProgram,
    Motion,
    Reading,
    criterion,
    fourier_basis,
    information,
    servo_motion,
)


@dataclass(frozen=True)
class Limits:
    """What the program may ask of each joint (3,): positions (3, 2) [rad], speeds [rad/s],
    accelerations [rad/s^2], and the motor torque, joint side: ``rms_share`` of the continuous
    torque N Kt I_cont [N m] in rms over the cycle, ``peak_ratio`` times it at peak."""

    position: np.ndarray
    velocity: np.ndarray
    acceleration: np.ndarray
    continuous_torque: np.ndarray
    rms_share: float = 1.0
    peak_ratio: float = 3.0


def _limit_margins(robot: Robot, motion: Motion, drive: DriveTrain, limits: Limits) -> np.ndarray:
    """Every limit as a relative margin per sample (..., n, 3, 5): >= 0 where it holds (position
    below and above, speed, acceleration, motor torque at peak), and the torque's rms margin (..., 3)."""
    lo, hi = limits.position[:, 0], limits.position[:, 1]
    span = hi - lo
    tau = motor_torque(drive, inverse_dynamics(robot, motion.q, motion.qd, motion.qdd), motion.qd, motion.qdd)
    peak = limits.peak_ratio * limits.continuous_torque
    rms = np.sqrt(np.mean(tau**2, axis=-2))
    each = np.stack(
        [
            (motion.q - lo) / span,
            (hi - motion.q) / span,
            1.0 - (motion.qd / limits.velocity) ** 2,
            1.0 - (motion.qdd / limits.acceleration) ** 2,
            1.0 - (tau / peak) ** 2,
        ],
        axis=-1,
    )
    return each, 1.0 - (rms / (limits.rms_share * limits.continuous_torque)) ** 2


def limit_margin(robot: Robot, motion: Motion, drive: DriveTrain, limits: Limits) -> float:
    """The smallest relative margin of any limit over the motion (>= 0: every limit holds)."""
    each, rms = _limit_margins(robot, motion, drive, limits)
    return float(min(each.min(), rms.min()))


def _soft_margins(robot: Robot, motion: Motion, drive: DriveTrain, limits: Limits, width: float = 0.01):
    """Per joint and limit the soft minimum over the samples (-width log sum exp(-m / width)):
    18 smooth constraints for the optimiser instead of one per sample."""
    each, rms = _limit_margins(robot, motion, drive, limits)
    low = each.min(axis=-3)
    soft = low - width * np.log(np.sum(np.exp(-(each - low[..., None, :, :]) / width), axis=-3))
    return np.concatenate([soft.reshape(*soft.shape[:-2], -1), rms], axis=-1)


@dataclass(frozen=True)
class Design:
    """A designed program, its criterion (one cycle's information, as read) and whether every
    limit holds."""

    program: FourierProgram
    criterion: float
    feasible: bool
    starts: int


class _Problem:
    """The design as SLSQP sees it: a vector z = (rest pose (3,), coefficients (3 x k)), its
    criterion and limit margins, each over a batch of z at once (the forward differences)."""

    def __init__(self, robot, limits, reading, drive, cycle, dwell, harmonics, ramp, onset):
        self.robot, self.limits, self.reading, self.drive = robot, limits, reading, drive
        self.cycle, self.dwell, self.ramp, self.onset = cycle, dwell, ramp, onset
        self.k = 1 + 2 * harmonics
        # the optimiser's limits 1 % inside the given ones: a peak between two 10 ms samples keeps them
        self.inner = replace(
            limits,
            velocity=0.99 * limits.velocity,
            acceleration=0.99 * limits.acceleration,
            continuous_torque=0.99 * limits.continuous_torque,
        )
        self.grids = {
            "log": np.arange(0.0, cycle, reading.log_interval),
            "check": np.linspace(0.0, cycle, int(round(cycle / 0.01)) + 1),  # the limits every 10 ms
            "open": np.array([dwell + ramp, cycle - dwell - ramp]),  # the window just open, about to close
        }
        self.bases = {n: fourier_basis(t, cycle, dwell, harmonics, ramp) for n, t in self.grids.items()}

    def program(self, z) -> FourierProgram:
        return FourierProgram(self.cycle, self.dwell, z[:3], z[3:].reshape(3, self.k), self.ramp)

    def motion(self, z, grid: str) -> Motion:
        """The programs z (..., 3 + 3k) on a grid, its basis computed once."""
        ct = np.swapaxes(z[..., 3:].reshape(*z.shape[:-1], 3, self.k), -1, -2)
        phi, dphi, ddphi = self.bases[grid]
        return Motion(self.grids[grid], phi @ ct + z[..., None, :3], dphi @ ct, ddphi @ ct)

    def objective(self, z):
        F, Fcs = information(self.robot, self.motion(z, "log"), self.drive, self.reading, True, TIMING_S, DRIFT)
        return criterion(F, Fcs, self.drive)

    def onset_margins(self, z):
        """(displacement / onset)^2 - 1 of each joint when the window has opened and before it closes (..., 6)."""
        if self.onset <= 0:
            return np.zeros((*z.shape[:-1], 0))
        moved = self.motion(z, "open").q - z[..., None, :3]
        return ((moved / self.onset) ** 2 - 1.0).reshape(*z.shape[:-1], 6)

    def margins(self, z):
        soft = _soft_margins(self.robot, self.motion(z, "check"), self.drive, self.inner)
        return np.concatenate([soft, self.onset_margins(z)], -1)

    @staticmethod
    def forward(f):
        """``f``'s forward differences in every variable, evaluated in one batched call."""

        def jac(z):
            h = 1e-6 * np.maximum(1.0, np.abs(z))
            values = f(np.vstack([z, z + np.diag(h)]))
            return ((values[1:] - values[0]) / (h if values.ndim == 1 else h[:, None])).T

        return jac

    def holds(self, z) -> tuple[bool, Motion]:
        """Whether the program z keeps every limit every servo period, and the onsets; its motion."""
        motion = servo_motion(self.program(z).evaluate, self.cycle, self.reading.servo_period)
        shape = self.onset_margins(z)
        ok = limit_margin(self.robot, motion, self.drive, self.limits) >= 0 and (
            shape.size == 0 or shape.min() >= -1e-6
        )
        return ok, motion

    def constraint(self) -> dict:
        """Every limit's and onset's soft margin >= 0, as SLSQP takes it."""
        return {"type": "ineq", "fun": self.margins, "jac": self.forward(self.margins)}

    def scaled_back(self, z) -> tuple[bool, np.ndarray, Motion]:
        """The program z with its motion scaled toward rest by the least of 1, 0.99, ..., 0.8 that
        keeps every limit and onset (:meth:`holds`), and whether one does (else z at 0.8)."""
        for scale in np.linspace(1.0, 0.8, 21):
            scaled = np.concatenate([z[:3], scale * z[3:]])
            ok, motion = self.holds(scaled)
            if ok:
                break
        return ok, scaled, motion

    def repaired(self, z, maxiter: int) -> np.ndarray:
        """The program nearest to z (in each variable's own scale) that keeps the soft margins
        of every limit and onset: SLSQP on the squared distance, at least 50 iterations."""
        size = np.maximum(1e-3, np.abs(z))
        res = minimize(
            lambda x: float(np.sum(((x - z) / size) ** 2)),
            z,
            jac=lambda x: 2.0 * (x - z) / size**2,
            method="SLSQP",
            constraints=[self.constraint()],
            options={"maxiter": max(50, maxiter), "ftol": 1e-9},
        )
        return res.x

    def start(self, rng: np.random.Generator) -> np.ndarray:
        """A random start, its motion shrunk until it keeps the limits (the onsets are SLSQP's)."""
        centre = self.limits.position.mean(axis=1)
        half_span = 0.5 * np.diff(self.limits.position, axis=1)[:, 0]
        z = np.concatenate(
            [
                centre + 0.3 * half_span * rng.uniform(-1, 1, 3),
                rng.normal(0.0, 0.2, 3 * self.k) * half_span.repeat(self.k),
            ]
        )
        for _ in range(40):
            if limit_margin(self.robot, self.motion(z, "check"), self.drive, self.limits) >= 0:
                break
            z[3:] *= 0.7
        return z


def design(
    robot: Robot,
    limits: Limits,
    reading: Reading,
    drive: DriveTrain,
    cycle: float,
    dwell: float,
    harmonics: int,
    seed: int,
    starts: int = 4,
    maxiter: int = 150,
    ramp: float = 0.5,
    onset: float = 0.1,
) -> Design:
    """The program of lowest criterion (:func:`pipeline.analysis.excitation.criterion`) within
    ``limits``, each joint at least ``onset`` [rad] from rest once the window has opened and until
    it closes: SLSQP from ``starts`` seeded random starts (the rest pose and the coefficients
    free), the best that keeps every limit. An optimum just past a limit is scaled back toward
    rest until it keeps them."""
    problem = _Problem(robot, limits, reading, drive, cycle, dwell, harmonics, ramp, onset)
    rng = np.random.default_rng(seed)
    best = None
    for _ in range(starts):
        res = minimize(
            problem.objective,
            problem.start(rng),
            jac=_Problem.forward(problem.objective),
            method="SLSQP",
            constraints=[problem.constraint()],
            options={"maxiter": maxiter, "ftol": 1e-6},
        )
        ok, z, motion = problem.scaled_back(res.x)
        if not ok:  # no scale keeps both the limits and the onsets: the nearest program that does
            ok, z, motion = problem.scaled_back(problem.repaired(res.x, maxiter))
        value = criterion(*information(robot, motion, drive, reading, False, TIMING_S, DRIFT), drive)
        if best is None or (ok, -value) > (best.feasible, -best.criterion):
            best = Design(problem.program(z), value, ok, starts)
    return best

"""The motion a session's logs measured, as the drive identification sees it (docs/method.md).

* :func:`measured_motion`: the session's mean cycle (theta', its Savitzky-Golay derivative theta'',
  and the positions: the mean velocities integrated and placed where the planned motion rests, since
  ACR-View logs no position in the paper's signal sets); a joint no run logs moves as planned.
* :func:`axis_samples`: the regression data of one axis, every complete cycle that logs theta' and
  tau of it, with the rigid-body torque (Eq. 13) of that cycle's motion and its instruments, the
  same regressors of the mean of the *other* cycles (errors in variables: a coarse velocity reading
  makes theta'' as noisy as the signal; the others' mean follows this cycle's motion with a
  reading noise independent of its own).
* :func:`velocity_resolution`: the step of the velocity reading in the raw logs.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
import pandas as pd

from ..model import Robot, inverse_dynamics
from ..model.quadrature import cumulative_trapezoid

#: the Savitzky-Golay window of theta'' [s] and its polynomial order
DERIVATIVE_WINDOW_S = 0.1
DERIVATIVE_ORDER = 3
#: how far from any planned motion a sample counts as the servo holding the joint [s]
REST_MARGIN_S = 0.2
#: the sample step [s] of :class:`AxisSamples` given without their cycle times (the config's 100 Hz)
DEFAULT_STEP = 0.01


@dataclass(frozen=True)
class Motion:
    """The session's mean cycle as measured: phase (T,) and q, q', q'' (T, 3)."""

    phase: np.ndarray
    q: np.ndarray
    qd: np.ndarray
    qdd: np.ndarray


def derivative(values: np.ndarray, step: float) -> np.ndarray:
    """d/dt of a periodic signal on a uniform grid, along its first axis: the Savitzky-Golay
    derivative (a local cubic's slope, least squares over :data:`DERIVATIVE_WINDOW_S`), the
    window wrapped at the cycle's ends. The same numbers as ``scipy.signal.savgol_filter(...,
    deriv=1, mode="wrap")`` (tested), in numpy: importing scipy.signal (it imports scipy.stats)
    costs a session's job about 1.5 s, more than the whole derivative."""
    window = max(DERIVATIVE_ORDER + 2, int(round(DERIVATIVE_WINDOW_S / step)) | 1)
    half = window // 2
    offsets = np.arange(-half, half + 1, dtype=float)
    weights = np.linalg.pinv(np.vander(offsets, DERIVATIVE_ORDER + 1, increasing=True))[1] / step
    values = np.asarray(values, float)
    wrapped = np.concatenate([values[-half:], values, values[:half]]) if half else values
    windows = np.lib.stride_tricks.sliding_window_view(wrapped, window, axis=0)  # (T, ..., window)
    return windows @ weights


def signal_rows(frame: pd.DataFrame, signal: str) -> pd.DataFrame:
    """The rows of one signal (``velocity_j``, ``torque_j``) of a synchronised table."""
    return frame[frame.signal == signal]


def resting(phase: np.ndarray, model: pd.DataFrame, margin: float = REST_MARGIN_S) -> np.ndarray:
    """Where on ``phase`` the planned motion rests (every joint), ``margin`` s away from any motion."""
    qd = np.stack([np.interp(phase, model.phase, model[f"qd_{j}"]) for j in (1, 2, 3)], 1)
    speed = np.abs(qd)
    moving = np.any(speed > 1e-3 * np.maximum(speed.max(axis=0), 1e-12), axis=1)
    step = float(np.median(np.diff(phase)))
    reach = int(np.ceil(margin / step))
    near = np.convolve(moving.astype(float), np.ones(2 * reach + 1), mode="same") > 0
    return ~near


def measured_motion(synced: pd.DataFrame, model: pd.DataFrame) -> Motion:
    """The mean cycle's q, q', q'' per joint; a joint no run logs moves as planned (``model``)."""
    mean = synced[synced.cycle == 0]
    phase = np.sort(mean.phase.unique())
    step = float(np.median(np.diff(phase)))
    planned = {
        n: np.stack([np.interp(phase, model.phase, model[f"{n}_{j}"]) for j in (1, 2, 3)], 1)
        for n in ("q", "qd", "qdd")
    }
    q, qd, qdd = (planned[n].copy() for n in ("q", "qd", "qdd"))
    rest = resting(phase, model, margin=0.0)
    for j in (1, 2, 3):
        v = signal_rows(mean, f"velocity_{j}").sort_values("phase")
        if len(v) != phase.size or not np.isfinite(v.value).all():
            continue
        vel = v.value.to_numpy(float)
        qd[:, j - 1] = vel
        qdd[:, j - 1] = derivative(vel, step)
        # a cycle returns home: integrate the velocity without its mean, place it where the plan rests
        pos = cumulative_trapezoid(vel - vel.mean(), phase, initial=0.0)
        at = rest if rest.any() else np.ones(phase.size, bool)
        q[:, j - 1] = pos + np.mean(planned["q"][at, j - 1] - pos[at])
    return Motion(phase, q, qd, qdd)


def measured_curves(synced: pd.DataFrame, model: pd.DataFrame, robot: Robot) -> pd.DataFrame:
    """The model stage's curves (:func:`pipeline.analysis.curves.model_curves`) of the measured
    mean cycle (:func:`measured_motion`) instead of the plan."""
    from .curves import model_curves

    m = measured_motion(synced, model)
    return model_curves(robot, m.phase, m.q, m.qd, m.qdd)


@dataclass(frozen=True)
class AxisSamples:
    """The regression data of one axis: measured torque, rigid-body torque, theta', theta'' and the
    cycle (cluster) and cycle time (phase) of every sample, as measured; and the same three regressors measured apart
    from this sample's reading (``z_*``, the instruments, :func:`axis_samples`; by default the
    measured ones: ordinary least squares)."""

    tau: np.ndarray
    tau_rb: np.ndarray
    qd: np.ndarray
    qdd: np.ndarray
    cluster: np.ndarray
    z_tau_rb: np.ndarray | None = None
    z_qd: np.ndarray | None = None
    z_qdd: np.ndarray | None = None
    phase: np.ndarray | None = None

    def __post_init__(self) -> None:
        for name in ("tau_rb", "qd", "qdd"):
            if getattr(self, f"z_{name}") is None:
                object.__setattr__(self, f"z_{name}", getattr(self, name))
        if self.phase is None:  # each cycle's samples in order, DEFAULT_STEP apart
            first = np.r_[True, self.cluster[1:] != self.cluster[:-1]]
            start = np.maximum.accumulate(np.where(first, np.arange(self.cluster.size), 0))
            object.__setattr__(self, "phase", (np.arange(self.cluster.size) - start) * DEFAULT_STEP)

    def subset(self, keep: np.ndarray) -> AxisSamples:
        """The samples where ``keep``."""
        return AxisSamples(*(x[keep] for x in vars(self).values()))


#: the largest timing shift of one joint in one cycle that :func:`cycle_shifts` estimates [s]
MAX_SHIFT_S = 0.05


def shifted(values: np.ndarray, shift: float, step: float) -> np.ndarray:
    """A periodic signal on a uniform grid, delayed by ``shift`` s (linear interpolation between
    its samples, wrapped at the cycle's ends), along its first axis."""
    whole, part = divmod(shift / step, 1.0)
    late = np.roll(values, int(whole), axis=0)
    return (1.0 - part) * late + part * np.roll(late, 1, axis=0)


def timing_shift(trace: np.ndarray, mean: np.ndarray, step: float, slope: np.ndarray | None = None) -> float:
    """How late one cycle's ``trace`` runs against the cycles' ``mean`` of that signal [s]: the
    least-squares fit ``trace ~ a mean(t - shift) + b`` (a gain and an offset, so that a torque's
    drifting friction does not read as time), two Gauss-Newton steps from 0, bounded by
    :data:`MAX_SHIFT_S`; 0 where the signal does not move. ``slope``: the mean's
    :func:`derivative`, computed here if not given (a delay commutes with it)."""
    if np.ptp(mean) <= 1e-9 * np.abs(mean).max():
        return 0.0
    slope = derivative(mean, step) if slope is None else slope
    shift = 0.0
    for _ in range(2):
        design = np.stack([shifted(mean, shift, step), np.ones_like(mean), -shifted(slope, shift, step)], 1)
        coef = np.linalg.solve(design.T @ design, design.T @ trace)
        gain = coef[0] if abs(coef[0]) > 1e-9 else 1.0
        shift = float(np.clip(shift + coef[2] / gain, -MAX_SHIFT_S, MAX_SHIFT_S))
    return shift


def cycle_traces(cyc: pd.DataFrame, signal: str, size: int) -> dict[tuple[int, int], np.ndarray]:
    """Each complete (run, cycle)'s trace of one signal, in phase order."""
    out = {}
    for (run, cycle), rows in signal_rows(cyc, signal).groupby(["run", "cycle"]):
        v = rows.sort_values("phase").value.to_numpy(float)
        if v.size == size and np.isfinite(v).all():
            out[(run, cycle)] = v
    return out


def cycle_shifts(synced: pd.DataFrame, size: int, step: float) -> dict[tuple[int, int, int], float]:
    """Per (run, cycle, joint): how late that joint moves in that cycle against the cycles' mean
    [s] (:func:`timing_shift`), read from the cycle's velocity of the joint where the run logs
    it, else from its torque. Segmentation gives each cycle one clock; a controller may start each
    axis' move a few milliseconds apart from cycle to cycle, and a joint's own reading says by how
    much, so that its motion can stand where it was in that cycle even when the run logs only its
    torque."""
    cyc = synced[synced.cycle > 0]
    shifts: dict[tuple[int, int, int], float] = {}
    for j in (1, 2, 3):
        for signal in (f"velocity_{j}", f"torque_{j}"):
            traces = cycle_traces(cyc, signal, size)
            if len(traces) < 2:
                continue
            mean = np.mean(list(traces.values()), axis=0)
            slope = derivative(mean, step)
            for (run, cycle), v in traces.items():
                if (run, cycle, j) not in shifts:
                    shifts[(run, cycle, j)] = timing_shift(v, mean, step, slope)
    return shifts


def axis_samples(
    synced: pd.DataFrame, robot: Robot, motion: Motion, axis: int, shifts: dict | None = None
) -> AxisSamples | None:
    """Every complete cycle that logs theta' and tau of ``axis``, with tau_rb of its motion, and
    its instruments: the same regressors of the mean of the *other* cycles (each joint's velocity
    averaged over every cycle that logs it but this one). The cycles repeat one program, so the
    others' mean follows this cycle's motion (the servo's tracking, a joint held by friction
    included) while its reading's noise is independent of this cycle's. Each joint's motion and
    instruments stand where that joint was in this cycle (:func:`cycle_shifts`): a joint the run
    does not log moves as the mean, delayed by its shift (``shifts``: :func:`cycle_shifts` of
    ``synced``, computed here if not given)."""
    cyc = synced[synced.cycle > 0]
    tau_rows = signal_rows(cyc, f"torque_{axis}")
    size = motion.phase.size
    step = float(np.median(np.diff(motion.phase)))
    cycle_rows = {(*k, j): v for j in (1, 2, 3) for k, v in cycle_traces(cyc, f"velocity_{j}", size).items()}
    shifts = cycle_shifts(synced, size, step) if shifts is None else shifts
    total = {j: sum((v for k, v in cycle_rows.items() if k[2] == j), np.zeros(size)) for j in (1, 2, 3)}
    count = {j: sum(1 for k in cycle_rows if k[2] == j) for j in (1, 2, 3)}
    parts = []
    for (run, cycle), tr in tau_rows.groupby(["run", "cycle"]):
        vel = cycle_rows.get((run, cycle, axis))
        tau = tr.sort_values("phase").value.to_numpy(float)
        if vel is None or tau.size != size or not np.isfinite(tau).all() or count[axis] < 2:
            continue
        q, qd, qdd = motion.q.copy(), motion.qd.copy(), motion.qdd.copy()
        zd, zdd = motion.qd.copy(), motion.qdd.copy()
        for j in (1, 2, 3):
            dt = shifts.get((run, cycle, j), 0.0)
            q[:, j - 1] = shifted(motion.q[:, j - 1], dt, step)
            own = cycle_rows.get((run, cycle, j))
            mean = motion.qd[:, j - 1] if own is None or count[j] < 2 else (total[j] - own) / (count[j] - 1)
            zd[:, j - 1] = shifted(mean, dt, step)
            zdd[:, j - 1] = derivative(zd[:, j - 1], step)
            qd[:, j - 1] = zd[:, j - 1] if own is None else own
            qdd[:, j - 1] = zdd[:, j - 1] if own is None else derivative(own, step)
        tau_rb = inverse_dynamics(robot, q, qd, qdd)[:, axis - 1]
        z_tau_rb = inverse_dynamics(robot, q, zd, zdd)[:, axis - 1]
        a = axis - 1
        cluster = np.full(tau.size, len(parts))
        parts.append((tau, tau_rb, vel, qdd[:, a], cluster, z_tau_rb, zd[:, a], zdd[:, a], motion.phase))
    if not parts:
        return None
    return AxisSamples(*(np.concatenate(x) for x in zip(*parts, strict=True)))


def velocity_resolution(parsed: list[pd.DataFrame], axis: int) -> float:
    """The step of the axis' velocity reading in the runs' raw samples [rad/s] (the coarsest over
    the runs that log it; 0: not quantised, :func:`pipeline.signals.motion_events.reading_resolution`)."""
    from ..signals.motion_events import reading_resolution

    col = f"velocity_{axis}"
    return max((reading_resolution(f[col].to_numpy(float)) for f in parsed if col in f), default=0.0)

"""Drive-train identification from a session's logs (docs/formats.md, drive.parquet).

Per axis j, the measured joint torque against the drive model of :mod:`pipeline.model.drive`
applied to the rigid-body torque (Eq. 13) of the synchronised motion:

    tau_j = k (tau_rb,j + N^2 Jm theta''_j) + N Tc s(theta'_j) + N^2 B theta'_j,   k = 1/eta or eta,

for the four joint-side parameters N^2 Jm, N Tc, N^2 B, eta, within their physical range
(:data:`LOWER`, :data:`UPPER`; :func:`scipy.optimize.least_squares` with bounds; an estimate on a
bound is flagged ``at_bound`` with its reason).

* The samples: every complete cycle of every run that logs theta'_j and tau_j, on the cycle clock.
  theta''_j is the Savitzky-Golay derivative of that cycle's theta'_j (:func:`scipy.signal.savgol_filter`);
  the other joints move as in that cycle where the run logs their velocity, else as the session's
  mean cycle; the positions are the mean velocities integrated, placed where the planned motion
  rests (ACR-View logs no position in the paper's sets).
* Errors in variables: a coarse velocity reading (8000 counts differenced per 2 ms: 0.02-0.04
  rad/s steps at the joint) makes theta'' as noisy as the signal, which biases least squares. The
  fit is two-stage least squares (instrumental variables, :class:`Moments`): each cycle's
  instruments are the same regressors of the mean of the *other* cycles (:func:`axis_samples`),
  which follow this cycle's motion (the program repeats) with a reading noise independent of its
  own. The plan as the instrument was tried and dropped: where the servo tracks it loosely (the
  Cartesian elbow) it biased the fit; a total least squares would need the noise's covariance,
  which a quantised reading does not give.
* The 95 % intervals: a bootstrap over cycles (:func:`bootstrap`, seeded), t quantile with
  cycles - 1 degrees of freedom: each cycle carries its own reading noise and friction level.
* The speed over which the Coulomb friction's sign turns (``coulomb_speed``, the tanh's speed):
  with the four held, a one-parameter least squares (in its logarithm) of the torque left for the
  Coulomb term on every sample faster than :data:`NOISE_FLOOR` times the reading's dither at rest
  (:func:`coulomb_smoothing`); not identifiable where the velocity reading's step does not
  resolve the transition (:data:`RESOLVED_STEPS`).
* The servo's dither while it holds a joint at rest (``dither_speed``): the logged |tau theta'|
  over the plan's rests divided by |tau| (:func:`holding_dither`), what the drive model adds to
  the absolute energy (:func:`pipeline.model.drive.logged_abs_power`).
* A parameter whose regressor the others explain (variance inflation factor above ``max_vif`` on
  the column-scaled Jacobian of the two-stage fit) or that has no excitation is *not
  identifiable*: it is reported so, with its reason, held at its loss-free value, and the others
  are fitted again.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
import pandas as pd
from scipy.optimize import least_squares
from scipy.special import stdtrit  # Student t quantile (scipy.stats costs a second to import)

from ..model import Robot, inverse_dynamics
from ..model.drive import ALL_PARAMETERS, COULOMB_SPEED, DITHER, NEUTRAL, PARAMETERS, SMOOTHING, UNITS, smooth_sign
from ..model.quadrature import cumulative_trapezoid
from ..signals.energy import mean_half_width

#: the Savitzky-Golay window of theta'' [s] and its polynomial order
DERIVATIVE_WINDOW_S = 0.1
DERIVATIVE_ORDER = 3
#: fewest complete cycles an axis needs for an interval (clusters of the covariance)
MIN_CYCLES = 3
#: samples slower than this share of the axis' peak speed are left out of the four parameters' fit:
#: how friction rises from rest (breakaway, Stribeck, the smoothing of s) is no part of it; the
#: smoothing's speed is fitted apart on the slow samples (:func:`coulomb_smoothing`)
MIN_SPEED_SHARE = 0.15
#: the Coulomb smoothing is fitted on samples faster than this many times the reading's dither at
#: rest (slower ones are the reading's noise, not the motion); a transition within this many
#: smoothing speeds of rest must be crossed by at least MIN_CYCLES cycles
NOISE_FLOOR = 10.0
TRANSITION = 3.0
#: the least steps of the velocity reading the transition must span to be resolved
RESOLVED_STEPS = 10.0
#: how far from any planned motion a sample counts as the servo holding the joint [s]
REST_MARGIN_S = 0.2
#: a variance inflation factor above this: the parameter is not separable from the others
MAX_VIF = 200.0
COLUMNS = [
    "axis",
    "parameter",
    "value",
    "ci_low",
    "ci_high",
    "unit",
    "identifiable",
    "at_bound",
    "reason",
    "condition",
    "cycles",
]


@dataclass(frozen=True)
class Motion:
    """The session's mean cycle as measured: phase (T,) and q, q', q'' (T, 3)."""

    phase: np.ndarray
    q: np.ndarray
    qd: np.ndarray
    qdd: np.ndarray


def derivative(values: np.ndarray, step: float) -> np.ndarray:
    """d/dt of a periodic signal on a uniform grid (Savitzky-Golay, wrapped at the cycle's ends)."""
    from scipy.signal import savgol_filter  # 0.4 s to import: the sweep, which reads only the pooled losses, skips it

    window = max(DERIVATIVE_ORDER + 2, int(round(DERIVATIVE_WINDOW_S / step)) | 1)
    return savgol_filter(values, window, DERIVATIVE_ORDER, deriv=1, delta=step, mode="wrap", axis=0)


def _signal(frame: pd.DataFrame, signal: str) -> pd.DataFrame:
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
        v = _signal(mean, f"velocity_{j}").sort_values("phase")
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
    cycle (cluster) of every sample, as measured; and the same three regressors measured apart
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

    def __post_init__(self) -> None:
        for name in ("tau_rb", "qd", "qdd"):
            if getattr(self, f"z_{name}") is None:
                object.__setattr__(self, f"z_{name}", getattr(self, name))

    def subset(self, keep: np.ndarray) -> AxisSamples:
        """The samples where ``keep``."""
        return AxisSamples(*(x[keep] for x in vars(self).values()))


def axis_samples(synced: pd.DataFrame, robot: Robot, motion: Motion, axis: int) -> AxisSamples | None:
    """Every complete cycle that logs theta' and tau of ``axis``, with tau_rb of its motion, and
    its instruments: the same regressors of the mean of the *other* cycles (each joint's velocity
    averaged over every cycle that logs it but this one). The cycles repeat one program, so the
    others' mean follows this cycle's motion (the servo's tracking, a joint held by friction
    included) while its reading's noise is independent of this cycle's."""
    cyc = synced[synced.cycle > 0]
    tau_rows = _signal(cyc, f"torque_{axis}")
    step = float(np.median(np.diff(motion.phase)))
    cycle_rows = {}
    for j in (1, 2, 3):
        for (run, cycle), vr in _signal(cyc, f"velocity_{j}").groupby(["run", "cycle"]):
            v = vr.sort_values("phase").value.to_numpy(float)
            if v.size == motion.phase.size and np.isfinite(v).all():
                cycle_rows[(run, cycle, j)] = v
    total = {j: sum((v for k, v in cycle_rows.items() if k[2] == j), np.zeros(motion.phase.size)) for j in (1, 2, 3)}
    count = {j: sum(1 for k in cycle_rows if k[2] == j) for j in (1, 2, 3)}
    parts = []
    for (run, cycle), tr in tau_rows.groupby(["run", "cycle"]):
        vel = cycle_rows.get((run, cycle, axis))
        tau = tr.sort_values("phase").value.to_numpy(float)
        if vel is None or tau.size != motion.phase.size or not np.isfinite(tau).all() or count[axis] < 2:
            continue
        qd, qdd = motion.qd.copy(), motion.qdd.copy()
        zd, zdd = motion.qd.copy(), motion.qdd.copy()
        for j in (1, 2, 3):
            own = cycle_rows.get((run, cycle, j))
            if own is not None:  # a joint the run logs moves as in this cycle (its jitter)
                qd[:, j - 1], qdd[:, j - 1] = own, derivative(own, step)
                others = (total[j] - own) / (count[j] - 1) if count[j] > 1 else motion.qd[:, j - 1]
                zd[:, j - 1], zdd[:, j - 1] = others, derivative(others, step)
        tau_rb = inverse_dynamics(robot, motion.q, qd, qdd)[:, axis - 1]
        z_tau_rb = inverse_dynamics(robot, motion.q, zd, zdd)[:, axis - 1]
        a = axis - 1
        parts.append((tau, tau_rb, vel, qdd[:, a], np.full(tau.size, len(parts)), z_tau_rb, zd[:, a], zdd[:, a]))
    if not parts:
        return None
    return AxisSamples(*(np.concatenate(x) for x in zip(*parts, strict=True)))


#: the physical range of (N^2 Jm, N Tc, N^2 B, eta): no loss below zero, an efficiency in (0, 1]
LOWER = np.array([0.0, 0.0, 0.0, 0.01])
UPPER = np.array([np.inf, np.inf, np.inf, 1.0])
#: bootstrap draws over cycles behind every interval, and their seed (same data, same bytes)
BOOTSTRAP = 400
BOOTSTRAP_SEED = 20240614


def regressors(tau_rb, qd, qdd, sign, motoring) -> np.ndarray:
    """The model's six columns (n, 6): tau_rb and theta'' split by the power's direction (the ratio
    k is 1/eta motoring, eta generating), the Coulomb sign and theta'; the torque is
    ``regressors @ coefficients(p)``."""
    m = motoring.astype(float)
    g = 1.0 - m
    return np.stack([tau_rb * m, qdd * m, tau_rb * g, qdd * g, sign, qd], 1)


def coefficients(p: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """The six columns' coefficients of (N^2 Jm, N Tc, N^2 B, eta) and their Jacobian (6, 4):
    1/eta, N^2 Jm/eta, eta, N^2 Jm eta, N Tc, N^2 B."""
    J, tc, b, eta = p
    c = np.array([1.0 / eta, J / eta, eta, J * eta, tc, b])
    dc = np.zeros((6, 4))
    dc[0, 3] = -1.0 / eta**2
    dc[1, 0], dc[1, 3] = 1.0 / eta, -J / eta**2
    dc[2, 3] = 1.0
    dc[3, 0], dc[3, 3] = eta, J
    dc[4, 1] = 1.0
    dc[5, 2] = 1.0
    return c, dc


@dataclass(frozen=True)
class Moments:
    """Per cycle g the instrumental-variable moments Z_g' X_g (G, 6, 6), Z_g' tau_g (G, 6) and
    Z_g' Z_g (G, 6, 6): the two-stage least squares of any weighting of the cycles is a sum of
    them (the bootstrap's draws reweight the cycles)."""

    zx: np.ndarray
    zy: np.ndarray
    zz: np.ndarray

    @classmethod
    def of(cls, s: AxisSamples, speed: float, rotor_inertia: float) -> Moments:
        """The moments of the samples, the power's direction taken at ``rotor_inertia``."""
        sign = smooth_sign(s.qd, speed)
        X = regressors(s.tau_rb, s.qd, s.qdd, sign, (s.tau_rb + rotor_inertia * s.qdd) * s.qd >= 0.0)
        Z = regressors(
            s.z_tau_rb,
            s.z_qd,
            s.z_qdd,
            smooth_sign(s.z_qd, speed),
            (s.z_tau_rb + rotor_inertia * s.z_qdd) * s.z_qd >= 0.0,
        )
        used = np.linalg.norm(Z, axis=0) > 1e-12 * max(float(np.linalg.norm(Z)), 1e-300)
        Z = Z[:, used]  # a column the other cycles never fill (no generating phase): no instrument
        groups, index = np.unique(s.cluster, return_inverse=True)
        zx = np.zeros((groups.size, Z.shape[1], 6))
        zy = np.zeros((groups.size, Z.shape[1]))
        zz = np.zeros((groups.size, Z.shape[1], Z.shape[1]))
        np.add.at(zx, index, Z[:, :, None] * X[:, None, :])
        np.add.at(zy, index, Z * s.tau[:, None])
        np.add.at(zz, index, Z[:, :, None] * Z[:, None, :])
        return cls(zx, zy, zz)

    def system(self, weights: np.ndarray | None = None) -> tuple[np.ndarray, np.ndarray]:
        """(A, b) of the two-stage least squares ||A c(p) - b||^2 with the cycles weighted by
        ``weights`` (None: each once): A = R^-1 Z'X, b = R^-1 Z'tau, R R' = Z'Z (Cholesky)."""
        w = np.ones(self.zy.shape[0]) if weights is None else weights
        zx, zy, zz = (np.tensordot(w, m, axes=1) for m in (self.zx, self.zy, self.zz))
        scale = np.sqrt(np.clip(np.diag(zz), 1e-300, None))
        zz = zz / np.outer(scale, scale) + 1e-12 * np.eye(zz.shape[0])  # instruments of any unit
        R = np.linalg.cholesky(zz)
        return np.linalg.solve(R, zx / scale[:, None]), np.linalg.solve(R, zy / scale)


def _fit(moments: Moments, free: np.ndarray, weights: np.ndarray | None = None, start=None) -> np.ndarray:
    """The parameters (4,) within :data:`LOWER`, :data:`UPPER` minimising the two-stage least
    squares (the ``free`` ones; the others at their neutral values)."""
    p0 = np.array([NEUTRAL[n] for n in PARAMETERS])
    A, b = moments.system(weights)

    def full(x):
        p = p0.copy()
        p[free] = x
        return p

    def residual(x):
        return A @ coefficients(full(x))[0] - b

    def jacobian(x):
        return (A @ coefficients(full(x))[1])[:, free]

    lo, hi = LOWER[free], UPPER[free]
    x0 = np.array([1e-3, 1e-2, 1e-3, 0.9])[free] if start is None else start[free]
    x0 = np.clip(x0, lo + 1e-9 * np.maximum(1.0, np.abs(lo)), np.where(np.isfinite(hi), hi - 1e-9, np.inf))
    sol = least_squares(residual, x0, jac=jacobian, bounds=(lo, hi), method="trf", x_scale="jac")
    return full(sol.x)


def _jacobian(moments: Moments, p: np.ndarray) -> np.ndarray:
    """The two-stage least squares' Jacobian (k, 4) at ``p``: what separates the parameters."""
    A, _ = moments.system()
    return A @ coefficients(p)[1]


def _vif(jac: np.ndarray) -> tuple[np.ndarray, float]:
    """Variance inflation factor 1 / (1 - R^2) of every column of a Jacobian, R^2 of its least
    squares on the other columns, and the condition number of the column-scaled Jacobian (a column
    without excitation: infinite factor)."""
    norms = np.linalg.norm(jac, axis=0)
    vif = np.full(jac.shape[1], np.inf)
    ok = np.flatnonzero(norms > 1e-12 * max(float(norms.max()), 1e-300))
    if not ok.size:
        return vif, np.inf
    scaled = jac[:, ok] / norms[ok]
    for k, j in enumerate(ok):
        others = np.delete(scaled, k, axis=1)
        if not others.shape[1]:
            vif[j] = 1.0
            continue
        coef = np.linalg.lstsq(others, scaled[:, k], rcond=None)[0]
        unexplained = float(np.sum((scaled[:, k] - others @ coef) ** 2))  # 1 - R^2 (unit norm)
        vif[j] = 1.0 / max(unexplained, 1e-300)
    return vif, float(np.linalg.cond(scaled))


def _intervals(jac: np.ndarray, residual: np.ndarray, cluster: np.ndarray) -> np.ndarray:
    """95 % half-widths of the parameters from the cluster-robust (sandwich) covariance."""
    bread = np.linalg.inv(jac.T @ jac)
    groups = np.unique(cluster)
    meat = np.zeros((jac.shape[1], jac.shape[1]))
    for g in groups:
        w = cluster == g
        score = jac[w].T @ residual[w]
        meat += np.outer(score, score)
    G = groups.size
    cov = bread @ meat @ bread * G / (G - 1)
    return stdtrit(G - 1, 0.975) * np.sqrt(np.clip(np.diag(cov), 0.0, None))


def bootstrap(moments: Moments, free: np.ndarray, p: np.ndarray, axis: int, draws: int = BOOTSTRAP) -> np.ndarray:
    """The parameters refitted on ``draws`` resamplings of the cycles with replacement (draws, 4):
    each cycle's regressors carry their own reading's noise, so their scatter is in the draws."""
    rng = np.random.default_rng(np.random.SeedSequence(BOOTSTRAP_SEED, spawn_key=(axis,)))
    G = moments.zy.shape[0]
    counts = rng.multinomial(G, np.full(G, 1.0 / G), size=draws).astype(float)
    return np.array([_fit(moments, free, w, start=p) for w in counts])


def identify_axis(
    s: AxisSamples | None, axis: int, speed: float = COULOMB_SPEED, max_vif: float = MAX_VIF
) -> list[dict]:
    """drive.parquet rows of one axis (:data:`COLUMNS`): the four parameters by two-stage least
    squares (the instruments: the other cycles' regressors, :func:`axis_samples`) within their physical range, the 95 %
    intervals from a bootstrap over cycles."""

    def rows(values, low, high, ident, reasons, bound, cond, cycles):
        return [
            {
                "axis": axis,
                "parameter": name,
                "value": float(values[i]) if ident[i] else np.nan,
                "ci_low": float(low[i]) if ident[i] else np.nan,
                "ci_high": float(high[i]) if ident[i] else np.nan,
                "unit": UNITS[name],
                "identifiable": bool(ident[i]),
                "at_bound": bool(bound[i]),
                "reason": reasons[i],
                "condition": cond,
                "cycles": cycles,
            }
            for i, name in enumerate(PARAMETERS)
        ]

    n = len(PARAMETERS)
    nan = np.full(n, np.nan)
    cycles = 0 if s is None else int(np.unique(s.cluster).size)
    if cycles < MIN_CYCLES:
        why = f"fewer than {MIN_CYCLES} complete cycles log theta' and tau of axis {axis} ({cycles})"
        return rows(nan, nan, nan, np.zeros(n, bool), [why] * n, np.zeros(n, bool), np.nan, cycles)
    # the fast samples by the other cycles' mean speed: which samples count is not this reading's noise's to say
    s = s.subset(np.abs(s.z_qd) >= MIN_SPEED_SHARE * np.abs(s.z_qd).max())
    free = np.ones(n, bool)
    reasons = [""] * n
    p = np.array([NEUTRAL[k] for k in PARAMETERS])
    moments = Moments.of(s, speed, 0.0)
    for _ in range(n):
        p = _fit(moments, free)
        moments = Moments.of(s, speed, p[0])  # the power's direction with the rotor's inertia
        p = _fit(moments, free, start=p)
        vif, cond = _vif(_jacobian(moments, p)[:, free])
        worst = int(np.argmax(vif))
        if vif[worst] <= max_vif:
            break
        index = np.flatnonzero(free)[worst]
        reasons[index] = (
            f"axis {axis} {PARAMETERS[index]}: not separable from the other parameters on this motion "
            f"(variance inflation {vif[worst]:.3g} > {max_vif:g})"
            if np.isfinite(vif[worst])
            else f"axis {axis} {PARAMETERS[index]}: the motion does not excite it"
        )
        free[index] = False
        moments = Moments.of(s, speed, 0.0)
        if not free.any():
            break
    low, high = nan.copy(), nan.copy()
    bound = np.zeros(n, bool)
    if free.any():
        _, cond = _vif(_jacobian(moments, p)[:, free])
        draws = bootstrap(moments, free, p, axis)
        G = moments.zy.shape[0]
        half = stdtrit(G - 1, 0.975) * draws.std(axis=0, ddof=1) * np.sqrt(G / (G - 1))
        low, high = np.maximum(p - half, LOWER), np.minimum(p + half, UPPER)
        span = np.maximum(np.abs(p), 1e-12)
        bound = free & ((np.abs(p - LOWER) <= 1e-6 * span) | (np.abs(p - UPPER) <= 1e-6 * span))
        for i in np.flatnonzero(bound):
            limit = LOWER[i] if abs(p[i] - LOWER[i]) <= abs(p[i] - UPPER[i]) else UPPER[i]
            reasons[i] = (
                f"axis {axis} {PARAMETERS[i]}: on its physical bound {limit:g} (the fit would go beyond it; "
                "the interval is the bootstrap's from the bound)"
            )
    return rows(p, low, high, free, reasons, bound, cond, cycles)


def holding_dither(synced: pd.DataFrame, model: pd.DataFrame, axis: int) -> dict:
    """The ``dither_speed`` row of one axis: per cycle that logs theta' and tau of the axis, the
    mean |tau theta'| over the rests divided by the mean |tau| (the mean speed of the velocity
    reading while the servo holds the joint); its mean over the cycles with a t-interval."""
    cyc = synced[synced.cycle > 0]
    tau_rows, vel_rows = _signal(cyc, f"torque_{axis}"), _signal(cyc, f"velocity_{axis}")
    speeds = []
    grid = np.sort(cyc.phase.unique())  # every cycle's phase grid
    rest = resting(grid, model) if grid.size > 1 else np.zeros(grid.size, bool)
    for (run, cycle), tr in tau_rows.groupby(["run", "cycle"]):
        vr = vel_rows[(vel_rows.run == run) & (vel_rows.cycle == cycle)].sort_values("phase")
        tr = tr.sort_values("phase")
        if len(vr) != len(tr) or len(tr) != grid.size:
            continue
        tau, vel = tr.value.to_numpy(float)[rest], vr.value.to_numpy(float)[rest]
        ok = np.isfinite(tau) & np.isfinite(vel)
        if ok.sum() >= 10 and np.mean(np.abs(tau[ok])) > 0:
            speeds.append(np.mean(np.abs(tau[ok] * vel[ok])) / np.mean(np.abs(tau[ok])))
    n = len(speeds)
    row = {
        "axis": axis,
        "parameter": DITHER,
        "unit": UNITS[DITHER],
        "at_bound": False,
        "condition": np.nan,
        "cycles": n,
    }
    if n < MIN_CYCLES:
        why = f"axis {axis} {DITHER}: fewer than {MIN_CYCLES} cycles log theta' and tau of the axis at rest ({n})"
        return {**row, "value": np.nan, "ci_low": np.nan, "ci_high": np.nan, "identifiable": False, "reason": why}
    mean = float(np.mean(speeds))
    half = mean_half_width(np.asarray(speeds))
    return {**row, "value": mean, "ci_low": mean - half, "ci_high": mean + half, "identifiable": True, "reason": ""}


def coulomb_smoothing(
    s: AxisSamples | None, rows: list[dict], dither: dict, axis: int, speed: float, resolution: float = 0.0
) -> dict:
    """The ``coulomb_speed`` row of one axis: the speed v over which N Tc tanh(theta' / v) rises,
    by least squares in log v of the torque the other parameters (``rows``, held) leave on every
    sample faster than :data:`NOISE_FLOOR` times the ``dither`` at rest; ``speed`` the first guess.
    A 95 % interval from the cluster-robust variance (one cluster per cycle), in log v. Not
    identifiable without a Coulomb friction above zero, a dither to set the floor, cycles that
    cross the transition above the floor, when the transition reaches the fast samples (where
    the four parameters took the sign as a full step), or when the velocity reading's step
    ``resolution`` [rad/s] does not resolve it (the transition |theta'| < :data:`TRANSITION` v
    spans fewer than :data:`RESOLVED_STEPS` steps: a coarse reading smears the sign's turn over
    its steps and would put v where the steps are)."""
    cycles = 0 if s is None else int(np.unique(s.cluster).size)
    row = {
        "axis": axis,
        "parameter": SMOOTHING,
        "unit": UNITS[SMOOTHING],
        "at_bound": False,
        "condition": np.nan,
        "cycles": cycles,
    }

    def refused(why: str) -> dict:
        nan = np.nan
        return {**row, "value": nan, "ci_low": nan, "ci_high": nan, "identifiable": False, "reason": why}

    fitted = {r["parameter"]: r for r in rows}
    if not (fitted["coulomb"]["identifiable"] and fitted["coulomb"]["ci_low"] > 0.0):
        return refused(f"axis {axis} {SMOOTHING}: no Coulomb friction above zero to shape")
    if not dither["identifiable"]:
        return refused(f"axis {axis} {SMOOTHING}: no dither at rest measured to set the velocity reading's noise floor")
    p = np.array([fitted[n]["value"] if fitted[n]["identifiable"] else NEUTRAL[n] for n in PARAMETERS])
    kept = s.subset(np.abs(s.qd) >= max(NOISE_FLOOR * dither["value"], resolution))
    if np.unique(kept.cluster).size < MIN_CYCLES:
        return refused(f"axis {axis} {SMOOTHING}: fewer than {MIN_CYCLES} cycles move faster than the noise floor")
    load = kept.tau_rb + p[0] * kept.qdd
    no_sign = np.zeros(kept.qd.size)
    rest = regressors(kept.tau_rb, kept.qd, kept.qdd, no_sign, load * kept.qd >= 0.0) @ coefficients(p)[0]
    left = kept.tau - rest  # the torque the Coulomb term must explain

    def residual(u):
        return p[1] * np.tanh(kept.qd / np.exp(u[0])) - left

    def jacobian(u):
        x = kept.qd / np.exp(u[0])
        return (-p[1] * x * (1.0 - np.tanh(x) ** 2))[:, None]  # 1 / cosh^2, without its overflow

    sol = least_squares(residual, [np.log(speed)], jac=jacobian, method="lm")
    v = float(np.exp(sol.x[0]))
    fast = MIN_SPEED_SHARE * float(np.abs(s.qd).max())
    if not v < fast:
        return refused(
            f"axis {axis} {SMOOTHING}: the slow samples put the friction's transition at {v:.3g} rad/s, "
            f"into the samples the Coulomb friction was fitted on as a full step (above {fast:.3g} rad/s)"
        )
    if resolution > 0.0 and TRANSITION * v < RESOLVED_STEPS * resolution:
        return refused(
            f"axis {axis} {SMOOTHING}: velocity resolution {resolution:.3g} rad/s: the reading does not resolve "
            f"a friction transition of about {v:.2g} rad/s (|theta'| < {TRANSITION * v:.2g} rad/s spans "
            f"{TRANSITION * v / resolution:.1f} of its steps, fewer than {RESOLVED_STEPS:g})"
        )
    crossing = np.unique(kept.cluster[np.abs(kept.qd) < TRANSITION * v]).size
    if crossing < MIN_CYCLES:
        return refused(
            f"axis {axis} {SMOOTHING}: {crossing} cycles cross the friction's transition (|theta'| < "
            f"{TRANSITION * v:.3g} rad/s) above the noise floor, fewer than {MIN_CYCLES}"
        )
    half = float(_intervals(jacobian(sol.x), residual(sol.x), kept.cluster)[0])
    return {
        **row,
        "value": v,
        "ci_low": v * np.exp(-half),
        "ci_high": v * np.exp(half),
        "identifiable": True,
        "reason": "",
    }


def velocity_resolution(parsed: list[pd.DataFrame], axis: int) -> float:
    """The step of the axis' velocity reading in the runs' raw samples [rad/s] (the coarsest over
    the runs that log it; 0: not quantised, :func:`pipeline.signals.motion_events.reading_resolution`)."""
    from ..signals.motion_events import reading_resolution

    col = f"velocity_{axis}"
    return max((reading_resolution(f[col].to_numpy(float)) for f in parsed if col in f), default=0.0)


def identify(
    synced: pd.DataFrame,
    model: pd.DataFrame,
    robot: Robot,
    speed: float = COULOMB_SPEED,
    max_vif: float = MAX_VIF,
    parsed: list[pd.DataFrame] | None = None,
) -> pd.DataFrame:
    """The drive.parquet table of a session: per axis the four torque-model parameters with 95 %
    intervals (:func:`identify_axis`, on the fast samples), the Coulomb smoothing speed the slow
    samples give with those four held (:func:`coulomb_smoothing`; ``parsed``, the runs' raw
    samples, give the velocity reading's step), and the servo's dither at rest
    (:func:`holding_dither`)."""
    motion = measured_motion(synced, model)
    rows = []
    for axis in (1, 2, 3):
        samples = axis_samples(synced, robot, motion, axis)
        dither = holding_dither(synced, model, axis)
        torque = identify_axis(samples, axis, speed, max_vif)
        step = velocity_resolution(parsed or [], axis)
        rows += [*torque, coulomb_smoothing(samples, torque, dither, axis, speed, step), dither]
    return pd.DataFrame(rows, columns=COLUMNS).sort_values(["axis"], kind="stable").reset_index(drop=True)


def random_effects(values: np.ndarray, se: np.ndarray) -> tuple[float, float, float]:
    """DerSimonian-Laird pooling of per-session estimates ``values`` with standard errors ``se``:
    the between-session variance tau^2 from Cochran's Q (zero when the sessions agree within their
    errors), the weights 1 / (se^2 + tau^2). Returns (mean, its standard error, tau); tau is NaN
    for a single session (no spread can be told from one)."""
    v = se**2
    w = 1.0 / v
    k = values.size
    tau2 = 0.0
    if k > 1:
        fixed = np.sum(w * values) / w.sum()
        q = float(np.sum(w * (values - fixed) ** 2))
        tau2 = max(0.0, (q - (k - 1)) / (w.sum() - np.sum(w**2) / w.sum()))
    w = 1.0 / (v + tau2)
    return float(np.sum(w * values) / w.sum()), float(1.0 / np.sqrt(w.sum())), float(np.sqrt(tau2)) if k > 1 else np.nan


def pooled(tables: list[pd.DataFrame]) -> pd.DataFrame:
    """The identified parameters pooled over sessions (:func:`random_effects`): per axis and
    parameter the mean of the sessions that identified it (half-width / 1.96 as each one's standard
    error), its 95 % interval, the between-session standard deviation ``spread`` (the rig's friction,
    a drive's temperature: what one session's value cannot tell of another's) and the number of
    sessions; no session identified it: NaN, 0 sessions."""
    rows = []
    tables = [t for t in tables if len(t)]  # a refused session's table has no rows
    both = pd.concat(tables, ignore_index=True) if tables else pd.DataFrame(columns=COLUMNS)
    for axis in (1, 2, 3):
        for name in ALL_PARAMETERS:
            d = both[(both.axis == axis) & (both.parameter == name) & both.identifiable.astype(bool)]
            se = (d.ci_high - d.ci_low).to_numpy(float) / (2 * 1.96)
            ok = np.isfinite(se) & (se > 0)
            value, half, spread = np.nan, np.nan, np.nan
            if ok.any():
                value, error, spread = random_effects(d.value.to_numpy(float)[ok], se[ok])
                half = 1.96 * error
            rows.append(
                {
                    "axis": axis,
                    "parameter": name,
                    "value": value,
                    "ci_low": value - half,
                    "ci_high": value + half,
                    "spread": spread,
                    "sessions": int(ok.sum()),
                }
            )
    return pd.DataFrame(rows)


def drive_values(table: pd.DataFrame, overrides: dict | None = None) -> dict[str, np.ndarray]:
    """Per parameter the (3,) values of a drive or pooled table (NaN where not identified),
    replaced by the config's ``drive.parameters`` where it gives them."""
    out = {}
    for name in ALL_PARAMETERS:
        d = table[table.parameter == name].set_index("axis")
        out[name] = np.array([float(d.value.get(axis, np.nan)) for axis in (1, 2, 3)])
        if overrides and name in overrides:
            out[name] = np.asarray(overrides[name], float)
    return out


def drive_draws(table: pd.DataFrame, n: int, rng: np.random.Generator) -> list[dict[str, np.ndarray]]:
    """``n`` draws of the parameter values of a drive or pooled table, each parameter normal about
    its value with the standard deviation sqrt(se^2 + spread^2): se the standard error of its 95 %
    interval (half-width / 1.96), spread the pooled table's between-session standard deviation (0
    for one session's table): the value another session of the same drive may have, what the losses'
    uncertainty does to an energy. Parameters without an interval stay at their value."""
    base = drive_values(table)
    sd = {}
    for name in PARAMETERS:
        out = np.zeros(3)
        for a in (1, 2, 3):
            d = table[(table.parameter == name) & (table.axis == a)]
            if len(d):
                se = float((d.ci_high - d.ci_low).iloc[0]) / (2 * 1.96)
                spread = float(d["spread"].iloc[0]) if "spread" in d else 0.0
                out[a - 1] = np.sqrt(np.nan_to_num(se) ** 2 + np.nan_to_num(spread) ** 2)
        sd[name] = out
    return [{name: base[name] + sd[name] * rng.standard_normal(3) for name in PARAMETERS} for _ in range(n)]


def drive_train_draws(
    table: pd.DataFrame,
    n: int,
    rng: np.random.Generator,
    overrides: dict | None = None,
    copper=None,
    speed: float | np.ndarray = COULOMB_SPEED,
) -> list:
    """``n`` drive trains (:class:`pipeline.model.drive.DriveTrain`) of :func:`drive_draws`: the
    drawn four parameters, the table's smoothing and dither, the config's ``overrides`` held."""
    from ..model.drive import DriveTrain

    values = drive_values(table, overrides)
    held = {k: np.asarray(v, float) for k, v in (overrides or {}).items()}
    return [
        DriveTrain.from_values({**values, **draw, **held}, copper=copper, speed=speed)
        for draw in drive_draws(table, n, rng)
    ]

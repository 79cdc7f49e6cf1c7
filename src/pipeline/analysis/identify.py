"""Drive-train identification from a session's logs (DESIGN.md, drive.parquet).

Per axis j, least squares of the measured joint torque against the drive model of
:mod:`pipeline.model.drive` applied to the rigid-body torque (Eq. 13) of the synchronised motion:

    tau_j = k (tau_rb,j + N^2 Jm theta''_j) + N Tc s(theta'_j) + N^2 B theta'_j,   k = 1/eta or eta,

for the four joint-side parameters N^2 Jm, N Tc, N^2 B, eta (:func:`scipy.optimize.least_squares`;
linear in all but eta, whose two power directions are told apart by the sign of the load's power).

* The samples: every complete cycle of every run that logs theta'_j and tau_j, on the cycle clock.
  theta''_j is the Savitzky-Golay derivative of that cycle's theta'_j (:func:`scipy.signal.savgol_filter`);
  the other joints move as in that cycle where the run logs their velocity, else as the session's
  mean cycle; the positions are the mean velocities
  integrated, placed where the planned motion rests (ACR-View logs no position in the paper's sets).
* The 95 % intervals are cluster-robust (sandwich covariance, one cluster per cycle, Student t with
  clusters - 1 degrees of freedom): the friction drifts from cycle to cycle and the residuals of one
  cycle are correlated, so the per-sample scatter would give intervals far too narrow.
* The speed over which the Coulomb friction's sign turns (``coulomb_speed``, the tanh's speed):
  with the four held, a one-parameter least squares (in its logarithm) of the torque left for the
  Coulomb term on every sample faster than :data:`NOISE_FLOOR` times the reading's dither at rest
  (:func:`coulomb_smoothing`). The four are not fitted again with it: on the fast samples the sign
  is +-1 to within a few per cent either way, and a refit moved the elbow's viscous friction away
  from the rig's (``pipeline bench drive``, three rig cases: 118 of 125 intervals held the truth
  without, 116 with).
* The servo's dither while it holds a joint at rest (``dither_speed``): the logged |tau theta'|
  over the plan's rests divided by |tau| (:func:`holding_dither`), what the drive model adds to
  the absolute energy (:func:`pipeline.model.drive.logged_abs_power`).
* A parameter whose regressor the others explain (variance inflation factor above ``max_vif`` on
  the column-scaled Jacobian) or that has no excitation is *not identifiable*: it is reported so,
  with its reason, held at its loss-free value, and the others are fitted again.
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
#: how far from any planned motion a sample counts as the servo holding the joint [s]
REST_MARGIN_S = 0.2
#: a variance inflation factor above this: the parameter is not separable from the others
MAX_VIF = 200.0
COLUMNS = ["axis", "parameter", "value", "ci_low", "ci_high", "unit", "identifiable", "reason", "condition", "cycles"]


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
    """The regression data of one axis: measured torque, rigid-body torque, theta', theta'' and
    the cycle (cluster) of every sample."""

    tau: np.ndarray
    tau_rb: np.ndarray
    qd: np.ndarray
    qdd: np.ndarray
    cluster: np.ndarray


def axis_samples(synced: pd.DataFrame, robot: Robot, motion: Motion, axis: int) -> AxisSamples | None:
    """Every complete cycle that logs theta' and tau of ``axis``, with tau_rb of its motion."""
    cyc = synced[synced.cycle > 0]
    tau_rows = _signal(cyc, f"torque_{axis}")
    vel_rows = _signal(cyc, f"velocity_{axis}")
    step = float(np.median(np.diff(motion.phase)))
    cycle_rows = {}
    for j in (1, 2, 3):
        for (run, cycle), vr in _signal(cyc, f"velocity_{j}").groupby(["run", "cycle"]):
            v = vr.sort_values("phase").value.to_numpy(float)
            if v.size == motion.phase.size and np.isfinite(v).all():
                cycle_rows[(run, cycle, j)] = v
    parts = []
    for (run, cycle), tr in tau_rows.groupby(["run", "cycle"]):
        vr = vel_rows[(vel_rows.run == run) & (vel_rows.cycle == cycle)]
        if len(vr) != motion.phase.size or len(tr) != motion.phase.size:
            continue
        tau = tr.sort_values("phase").value.to_numpy(float)
        vel = vr.sort_values("phase").value.to_numpy(float)
        if not (np.isfinite(tau).all() and np.isfinite(vel).all()):
            continue
        qd, qdd = motion.qd.copy(), motion.qdd.copy()
        qd[:, axis - 1], qdd[:, axis - 1] = vel, derivative(vel, step)
        for other in {1, 2, 3} - {axis}:  # a joint the run logs moves as in this cycle (its jitter)
            o = cycle_rows.get((run, cycle, other))
            if o is not None:
                qd[:, other - 1], qdd[:, other - 1] = o, derivative(o, step)
        tau_rb = inverse_dynamics(robot, motion.q, qd, qdd)[:, axis - 1]
        parts.append((tau, tau_rb, vel, qdd[:, axis - 1], np.full(tau.size, len(parts))))
    if not parts:
        return None
    return AxisSamples(*(np.concatenate(x) for x in zip(*parts, strict=True)))


def _model(p: np.ndarray, s: AxisSamples, sign: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """The drive model's torque and its Jacobian (n, 4) in (N^2 Jm, N Tc, N^2 B, eta)."""
    load = s.tau_rb + p[0] * s.qdd
    motoring = load * s.qd >= 0.0
    k = np.where(motoring, 1.0 / p[3], p[3])
    dk = np.where(motoring, -1.0 / p[3] ** 2, 1.0)
    f = k * load + p[1] * sign + p[2] * s.qd
    return f, np.stack([k * s.qdd, sign, s.qd, dk * load], 1)


def _fit(s: AxisSamples, sign: np.ndarray, free: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """Least squares over the ``free`` parameters (the others at their neutral values): (p, J)."""
    p0 = np.array([NEUTRAL[n] for n in PARAMETERS])

    def full(x):
        p = p0.copy()
        p[free] = x
        return p

    def residual(x):
        return _model(full(x), s, sign)[0] - s.tau

    def jacobian(x):
        return _model(full(x), s, sign)[1][:, free]

    sol = least_squares(residual, p0[free], jac=jacobian, method="lm", x_scale="jac")
    p = full(sol.x)
    return p, _model(p, s, sign)[1]


def _vif(jac: np.ndarray) -> tuple[np.ndarray, float]:
    """Variance inflation factor 1 / (1 - R^2) of every column of a Jacobian, R^2 of its least
    squares on the other columns, and the condition number of the column-scaled Jacobian (a column
    without excitation: infinite factor)."""
    norms = np.linalg.norm(jac, axis=0)
    vif = np.full(jac.shape[1], np.inf)
    ok = np.flatnonzero(norms > 0)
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


def identify_axis(
    s: AxisSamples | None, axis: int, speed: float = COULOMB_SPEED, max_vif: float = MAX_VIF
) -> list[dict]:
    """drive.parquet rows of one axis (:data:`COLUMNS`)."""

    def rows(values, half, ident, reasons, cond, cycles):
        return [
            {
                "axis": axis,
                "parameter": name,
                "value": float(values[i]) if ident[i] else np.nan,
                "ci_low": float(values[i] - half[i]) if ident[i] else np.nan,
                "ci_high": float(values[i] + half[i]) if ident[i] else np.nan,
                "unit": UNITS[name],
                "identifiable": bool(ident[i]),
                "reason": reasons[i],
                "condition": cond,
                "cycles": cycles,
            }
            for i, name in enumerate(PARAMETERS)
        ]

    n = len(PARAMETERS)
    cycles = 0 if s is None else int(np.unique(s.cluster).size)
    if cycles < MIN_CYCLES:
        why = f"fewer than {MIN_CYCLES} complete cycles log theta' and tau of axis {axis} ({cycles})"
        return rows(np.full(n, np.nan), np.full(n, np.nan), np.zeros(n, bool), [why] * n, np.nan, cycles)
    fast = np.abs(s.qd) >= MIN_SPEED_SHARE * np.abs(s.qd).max()
    s = AxisSamples(*(x[fast] for x in (s.tau, s.tau_rb, s.qd, s.qdd, s.cluster)))
    sign = smooth_sign(s.qd, speed)
    free = np.ones(n, bool)
    reasons = [""] * n
    for _ in range(n):
        p, jac = _fit(s, sign, free)
        vif, cond = _vif(jac[:, free])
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
        if not free.any():
            break
    half = np.full(n, np.nan)
    if free.any():
        p, jac = _fit(s, sign, free)
        _, cond = _vif(jac[:, free])
        half[free] = _intervals(jac[:, free], _model(p, s, sign)[0] - s.tau, s.cluster)
    return rows(p, half, free, reasons, cond, cycles)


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
    row = {"axis": axis, "parameter": DITHER, "unit": UNITS[DITHER], "condition": np.nan, "cycles": n}
    if n < MIN_CYCLES:
        why = f"axis {axis} {DITHER}: fewer than {MIN_CYCLES} cycles log theta' and tau of the axis at rest ({n})"
        return {**row, "value": np.nan, "ci_low": np.nan, "ci_high": np.nan, "identifiable": False, "reason": why}
    mean = float(np.mean(speeds))
    half = mean_half_width(np.asarray(speeds))
    return {**row, "value": mean, "ci_low": mean - half, "ci_high": mean + half, "identifiable": True, "reason": ""}


def coulomb_smoothing(s: AxisSamples | None, rows: list[dict], dither: dict, axis: int, speed: float) -> dict:
    """The ``coulomb_speed`` row of one axis: the speed v over which N Tc tanh(theta' / v) rises,
    by least squares in log v of the torque the other parameters (``rows``, held) leave on every
    sample faster than :data:`NOISE_FLOOR` times the ``dither`` at rest; ``speed`` the first guess.
    A 95 % interval from the cluster-robust variance (one cluster per cycle), in log v. Not
    identifiable without a Coulomb friction above zero, a dither to set the floor, cycles that
    cross the transition above the floor, or when the transition reaches the fast samples (where
    the four parameters took the sign as a full step)."""
    cycles = 0 if s is None else int(np.unique(s.cluster).size)
    row = {"axis": axis, "parameter": SMOOTHING, "unit": UNITS[SMOOTHING], "condition": np.nan, "cycles": cycles}

    def refused(why: str) -> dict:
        nan = np.nan
        return {**row, "value": nan, "ci_low": nan, "ci_high": nan, "identifiable": False, "reason": why}

    fitted = {r["parameter"]: r for r in rows}
    if not (fitted["coulomb"]["identifiable"] and fitted["coulomb"]["ci_low"] > 0.0):
        return refused(f"axis {axis} {SMOOTHING}: no Coulomb friction above zero to shape")
    if not dither["identifiable"]:
        return refused(f"axis {axis} {SMOOTHING}: no dither at rest measured to set the velocity reading's noise floor")
    p = np.array([fitted[n]["value"] if fitted[n]["identifiable"] else NEUTRAL[n] for n in PARAMETERS])
    kept = AxisSamples(*(x[np.abs(s.qd) >= NOISE_FLOOR * dither["value"]] for x in vars(s).values()))
    if np.unique(kept.cluster).size < MIN_CYCLES:
        return refused(f"axis {axis} {SMOOTHING}: fewer than {MIN_CYCLES} cycles move faster than the noise floor")
    left = kept.tau - _model(p, kept, np.zeros(kept.qd.size))[0]  # the torque the Coulomb term must explain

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


def identify(
    synced: pd.DataFrame, model: pd.DataFrame, robot: Robot, speed: float = COULOMB_SPEED, max_vif: float = MAX_VIF
) -> pd.DataFrame:
    """The drive.parquet table of a session: per axis the four torque-model parameters with 95 %
    intervals (:func:`identify_axis`, on the fast samples), the Coulomb smoothing speed the slow
    samples give with those four held (:func:`coulomb_smoothing`), and the servo's dither at rest
    (:func:`holding_dither`)."""
    motion = measured_motion(synced, model)
    rows = []
    for axis in (1, 2, 3):
        samples = axis_samples(synced, robot, motion, axis)
        dither = holding_dither(synced, model, axis)
        torque = identify_axis(samples, axis, speed, max_vif)
        rows += [*torque, coulomb_smoothing(samples, torque, dither, axis, speed), dither]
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

"""One session's drive-train identification: the drive.parquet table (docs/formats.md, docs/method.md).

Per axis j, the measured joint torque against the drive model of :mod:`pipeline.model.drive`
applied to the rigid-body torque (Eq. 13) of the measured motion
(:mod:`pipeline.analysis.measured_motion`):

    tau_j = k (tau_rb,j + N^2 Jm theta''_j) + N Tc s(theta'_j) + N^2 B theta'_j,   k = 1/eta or eta.

* The four parameters N^2 Jm, N Tc, N^2 B, eta (:func:`identify_axis`): two-stage least squares on
  the fast samples (:mod:`pipeline.analysis.iv_fit`), each reported with a 95 % interval of the
  unconstrained estimator held in the physical range (one-sided at a bound, ``at_bound``).
* Identifiability, measured on the session's own cycles, per parameter: the torque its regressor
  carries at its estimate against the residual's (``signal``: below :data:`MIN_SIGNAL`, the data
  cannot tell it from the misfit), and how collinear it is with the others (variance inflation
  over ``max_vif``: not separable; the reason names the partner and the combination of the two
  the data do fix). A parameter that is not identifiable keeps its value and its (wide) interval,
  so that predictions carry it; only one the motion does not excite at all has none.
* The speed over which the Coulomb friction's sign turns (``coulomb_speed``, :func:`coulomb_smoothing`)
  and the servo's dither while it holds a joint at rest (``dither_speed``, :func:`holding_dither`).
"""

from __future__ import annotations

import numpy as np
import pandas as pd
from scipy.optimize import least_squares
from scipy.special import stdtrit  # Student t quantile (scipy.stats costs a second to import)

from ..model import Robot
from ..model.drive import COULOMB_SPEED, DITHER, NEUTRAL, PARAMETERS, SMOOTHING, UNITS, smooth_sign
from ..signals.energy import mean_half_width
from .iv_fit import (
    BLOCK_S,
    LOWER,
    UPPER,
    Moments,
    block_spread,
    bootstrap,
    cluster_intervals,
    coefficients,
    fit,
    intervals,
    jacobian,
    regressors,
    variance_inflation,
)
from .measured_motion import AxisSamples, axis_samples, measured_motion, resting, signal_rows, velocity_resolution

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
#: the second start of :func:`joint_speed` [rad/s] (a wide transition), and its most turns
WIDE_SPEED = 0.1
ALTERNATIONS = 6
#: a variance inflation factor above this: the parameter is not separable from the others
MAX_VIF = 200.0
#: a parameter whose torque (its estimate's departure from loss-free times its regressor, rms) is
#: below this share of the misfit the cycles share (:func:`shared_misfit`) is not identifiable: the
#: misfit could carry it
MIN_SIGNAL = 0.1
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
    "estimate",
    "sd",
]


def _rms(x: np.ndarray) -> float:
    return float(np.sqrt(np.mean(np.square(x)))) if np.size(x) else 0.0


def shared_misfit(residual: np.ndarray, phase: np.ndarray) -> float:
    """The rms of the residual the cycles share [N m]: per cycle time the residual's mean over the
    cycles, its rms over the cycle less what the cycles' own scatter puts in a mean (var / count),
    so that a reading's noise, which averages away over the samples, does not count as misfit;
    zero where the means stand within half again of that noise's share."""
    _, index, count = np.unique(phase, return_inverse=True, return_counts=True)
    total = np.bincount(index, residual)
    square = np.bincount(index, residual**2)
    mean = total / count
    many = count > 1
    scatter = np.where(many, (square - count * mean**2) / np.maximum(count - 1, 1), 0.0)
    if not many.any():
        return _rms(mean)
    level, noise = float(np.mean(mean[many] ** 2)), float(np.mean(scatter[many] / count[many]))
    # a mean within half again of what the scatter alone leaves in it: no misfit told from the noise
    return float(np.sqrt(level - noise)) if level > 1.5 * noise else 0.0


def fixed_combination(draws: np.ndarray, i: int, j: int, t: float) -> tuple[float, float, float]:
    """What the data fix of two collinear parameters: p_i - beta p_j = gamma +- half, beta the
    slope of p_i on p_j over the bootstrap ``draws`` (the ridge they scatter along)."""
    x, y = draws[:, j], draws[:, i]
    var = float(np.var(x))
    beta = float(np.cov(y, x)[0, 1] / var) if var > 0 else 0.0
    combo = y - beta * x
    return beta, float(np.mean(combo)), t * float(np.std(combo, ddof=1))


def identify_axis(
    s: AxisSamples | None, axis: int, speed: float = COULOMB_SPEED, max_vif: float = MAX_VIF
) -> list[dict]:
    """drive.parquet rows of one axis (:data:`COLUMNS`): the four parameters by two-stage least
    squares (the instruments: the other cycles' regressors, :func:`axis_samples`), each with the
    95 % interval of the unconstrained estimator (t quantile times the larger of the bootstrap's
    and the block sandwich's standard deviation) held in the physical range, and its
    identifiability measured on these samples."""
    n = len(PARAMETERS)
    nan = np.full(n, np.nan)
    neutral = np.array([NEUTRAL[k] for k in PARAMETERS])

    def rows(values, low, high, ident, reasons, bound, cond, cycles, unconstrained=nan, sd=nan):
        return [
            {
                "axis": axis,
                "parameter": name,
                "value": float(values[i]),
                "ci_low": float(low[i]),
                "ci_high": float(high[i]),
                "unit": UNITS[name],
                "identifiable": bool(ident[i]),
                "at_bound": bool(bound[i]),
                "reason": reasons[i],
                "condition": cond,
                "cycles": cycles,
                "estimate": float(unconstrained[i]),
                "sd": float(sd[i]),
            }
            for i, name in enumerate(PARAMETERS)
        ]

    cycles = 0 if s is None else int(np.unique(s.cluster).size)
    none = np.zeros(n, bool)
    if cycles < MIN_CYCLES:
        why = f"fewer than {MIN_CYCLES} complete cycles log theta' and tau of axis {axis} ({cycles})"
        return rows(nan, nan, nan, none, [why] * n, none, np.nan, cycles)
    s = fast_samples(s)
    free = np.ones(n, bool)
    reasons = [""] * n
    for _ in range(n):
        moments = Moments.of(s, speed, 0.0)
        p = fit(moments, free)
        moments = Moments.of(s, speed, p[0])  # the power's direction with the rotor's inertia
        p = fit(moments, free, start=p)
        norms = np.linalg.norm(jacobian(moments, p), axis=0)
        dead = free & (norms <= 1e-9 * max(float(norms.max()), 1e-300))
        if not dead.any():
            break
        for i in np.flatnonzero(dead):  # no data about it at all: no value, no interval
            reasons[i] = f"axis {axis} {PARAMETERS[i]}: the motion does not excite it"
        free &= ~dead
        if not free.any():
            return rows(nan, nan, nan, none, reasons, none, np.inf, cycles)
    jac = jacobian(moments, p)
    vif_free, cond = variance_inflation(jac[:, free])
    vif = np.full(n, np.inf)
    vif[free] = vif_free
    G = moments.cycles
    draws = bootstrap(moments, free, p, axis)
    sd_cycles = draws.std(axis=0, ddof=1) * np.sqrt(G / (G - 1))
    sd_blocks, B = block_spread(moments, p, free, s.phase)
    t = np.where(sd_cycles >= sd_blocks, stdtrit(G - 1, 0.975), stdtrit(max(B - 1, 1), 0.975))
    # the value: the fit within the physical range (the others refitted where one is held at its bound)
    inside = np.all((p >= LOWER) & (p <= UPPER))
    held = p if inside else fit(moments, free, start=np.clip(p, LOWER, UPPER), bounds=(LOWER, UPPER))
    est = intervals(p, np.maximum(sd_cycles, sd_blocks), t, held)
    # what each parameter's term carries of the torque, against what the model misses every cycle alike
    residual = shared_misfit(moments.tau - moments.X @ coefficients(p)[0], s.phase)
    _, dc = coefficients(est.value)
    carried = np.array([_rms((est.value[i] - neutral[i]) * (moments.X @ dc[:, i])) for i in range(n)])
    signal = carried / residual if residual > 0 else np.full(n, np.inf)
    ident = free & (vif <= max_vif) & (signal >= MIN_SIGNAL)
    corr = np.corrcoef(draws[:, free].T) if free.sum() > 1 else np.ones((1, 1))
    index = np.flatnonzero(free)
    for k, i in enumerate(index):
        name = PARAMETERS[i]
        if vif[i] > max_vif:
            others = [m for m in range(index.size) if m != k]
            m = max(others, key=lambda m: abs(corr[k, m])) if others else k
            j = index[m]
            beta, gamma, half = fixed_combination(draws, i, j, float(t[i]))
            reasons[i] = (
                f"axis {axis} {name}: not separable from {PARAMETERS[j]} on this motion (variance inflation "
                f"{vif[i]:.3g} > {max_vif:g}, correlation of the estimates {corr[k, m]:+.2f}); the data fix "
                f"{name} {-beta:+.4g} x {PARAMETERS[j]} = {gamma:.4g} +- {half:.2g}"
            )
        elif signal[i] < MIN_SIGNAL:
            reasons[i] = (
                f"axis {axis} {name}: its term carries {carried[i]:.2g} N m rms of the torque against a misfit every "
                f"cycle shares of {residual:.2g} N m rms ({signal[i]:.2g} < {MIN_SIGNAL:g}): the data cannot tell it "
                "from the misfit"
            )
        if est.at_bound[i]:
            bound = 0.0 if est.unconstrained[i] < 0.0 else 1.0
            reasons[i] = "; ".join(
                r
                for r in (
                    reasons[i],
                    f"axis {axis} {name}: on its physical bound {bound:g} (the unconstrained estimate is "
                    f"{est.unconstrained[i]:.3g}; the interval is one-sided from the bound)",
                )
                if r
            )
    value = np.where(free, est.value, np.nan)
    low, high = np.where(free, est.low, np.nan), np.where(free, est.high, np.nan)
    sd = np.where(free, est.sd, np.nan)
    unconstrained = np.where(free, p, np.nan)
    return rows(value, low, high, ident, reasons, est.at_bound & free, cond, cycles, unconstrained, sd)


def holding_dither(synced: pd.DataFrame, model: pd.DataFrame, axis: int) -> dict:
    """The ``dither_speed`` row of one axis: per cycle that logs theta' and tau of the axis, the
    mean |tau theta'| over the rests divided by the mean |tau| (the mean speed of the velocity
    reading while the servo holds the joint); its mean over the cycles with a t-interval."""
    cyc = synced[synced.cycle > 0]
    tau_rows, vel_rows = signal_rows(cyc, f"torque_{axis}"), signal_rows(cyc, f"velocity_{axis}")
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


def transition_fit(s: AxisSamples, p: np.ndarray, dither: float, speed: float, resolution: float = 0.0):
    """The least squares in log v of the torque the four parameters ``p`` (held) leave for the
    Coulomb term N Tc tanh(theta' / v) on every sample faster than :data:`NOISE_FLOOR` times the
    ``dither`` at rest and than the reading's step ``resolution``, from ``speed``: (v, the samples
    kept, the residual and Jacobian functions of log v, the solution); None with fewer than
    :data:`MIN_CYCLES` cycles above that floor."""
    kept = s.subset(np.abs(s.qd) >= max(NOISE_FLOOR * dither, resolution))
    if np.unique(kept.cluster).size < MIN_CYCLES:
        return None
    load = kept.tau_rb + p[0] * kept.qdd
    no_sign = np.zeros(kept.qd.size)
    rest = regressors(kept.tau_rb, kept.qd, kept.qdd, no_sign, load * kept.qd >= 0.0) @ coefficients(p)[0]
    left = kept.tau - rest  # the torque the Coulomb term must explain

    def residual(u):
        return p[1] * np.tanh(kept.qd / np.exp(u[0])) - left

    def jacobian(u):
        x = kept.qd / np.exp(u[0])
        return (-p[1] * x * (1.0 - np.tanh(x) ** 2))[:, None]  # 1 / cosh^2, without its overflow

    # within 1e-5 rad/s and ten times the fastest sample: a transition wider than the motion shapes nothing
    bounds = (np.log(1e-5), np.log(10.0 * max(float(np.abs(kept.qd).max()), speed)))
    start = np.clip(np.log(speed), bounds[0] + 1e-9, bounds[1] - 1e-9)
    sol = least_squares(residual, [start], jac=jacobian, bounds=bounds, method="trf")
    return float(np.exp(sol.x[0])), kept, residual, jacobian, sol


def fast_samples(s: AxisSamples) -> AxisSamples:
    """The samples the four parameters are fitted on: the other cycles' mean speed at least
    :data:`MIN_SPEED_SHARE` of its peak (which samples count is not this reading's noise's to say)."""
    return s.subset(np.abs(s.z_qd) >= MIN_SPEED_SHARE * np.abs(s.z_qd).max())


def point_fit(s: AxisSamples, speed: float) -> np.ndarray:
    """The four parameters within their physical range on the fast samples, the Coulomb sign
    smoothed over ``speed``, without intervals (:func:`identify_axis`'s fit)."""
    free = np.ones(len(PARAMETERS), bool)
    fast = fast_samples(s)
    p = fit(Moments.of(fast, speed, 0.0), free)
    moments = Moments.of(fast, speed, p[0])
    p = fit(moments, free, start=p)
    inside = np.all((p >= LOWER) & (p <= UPPER))
    return p if inside else fit(moments, free, start=np.clip(p, LOWER, UPPER), bounds=(LOWER, UPPER))


def joint_speed(s: AxisSamples | None, dither: dict, speed: float, resolution: float = 0.0) -> float:
    """The Coulomb smoothing speed the four parameters are fitted at: from ``speed`` and from
    :data:`WIDE_SPEED`, the four (:func:`point_fit`) and the transition (:func:`transition_fit`)
    fitted in turn until the speed settles (at most :data:`ALTERNATIONS` times); of the two, the
    one whose model leaves the least torque on the samples above the noise floor. A wide transition
    reaches the fast samples, where a sign taken as a full step trades Coulomb for viscous friction.
    ``speed`` where no Coulomb friction or no dither at rest is found."""
    if s is None or np.unique(s.cluster).size < MIN_CYCLES or not dither["identifiable"]:
        return speed
    best = None
    for start in (speed, WIDE_SPEED):
        v = start
        for _ in range(ALTERNATIONS):
            p = point_fit(s, v)
            found = transition_fit(s, p, dither["value"], v, resolution) if p[1] > 0.0 else None
            if found is None:
                break
            settled = abs(np.log(found[0] / v)) < 0.01
            v = found[0]
            if settled:
                break
        p = point_fit(s, v)
        found = transition_fit(s, p, dither["value"], v, resolution) if p[1] > 0.0 else None
        if found is None:
            continue
        kept = found[1]
        sign = smooth_sign(kept.qd, v)
        model = regressors(kept.tau_rb, kept.qd, kept.qdd, sign, (kept.tau_rb + p[0] * kept.qdd) * kept.qd >= 0.0)
        left = float(np.sum((kept.tau - model @ coefficients(p)[0]) ** 2))
        if best is None or left < best[0]:
            best = (left, v)
    return speed if best is None else best[1]


def coulomb_smoothing(
    s: AxisSamples | None,
    rows: list[dict],
    dither: dict,
    axis: int,
    speed: float,
    resolution: float = 0.0,
    fitted_at: float | None = None,
) -> dict:
    """The ``coulomb_speed`` row of one axis: the speed v over which N Tc tanh(theta' / v) rises,
    by least squares in log v of the torque the other parameters (``rows``, held) leave on every
    sample faster than :data:`NOISE_FLOOR` times the ``dither`` at rest; ``speed`` the first guess.
    A 95 % interval in log v: the larger of the cluster-robust ones by cycle and by block of cycle
    time, widened in quadrature by what each of the four moves v by one standard deviation off. Not
    identifiable without a Coulomb friction above zero, a dither to set the floor, cycles that
    cross the transition above the floor, when the transition reaches the fast samples far from
    the speed the four parameters were fitted at, or when the velocity reading's step
    ``resolution`` [rad/s] does not resolve it (the transition |theta'| < :data:`TRANSITION` v
    spans fewer than :data:`RESOLVED_STEPS` steps: a coarse reading smears the sign's turn over
    its steps and would put v where the steps are). ``fitted_at``: the smoothing the four were
    fitted with (default ``speed``); a transition in the fast samples far from it is refused."""
    fitted_at = speed if fitted_at is None else fitted_at
    cycles = 0 if s is None else int(np.unique(s.cluster).size)
    row = {
        "axis": axis,
        "parameter": SMOOTHING,
        "unit": UNITS[SMOOTHING],
        "at_bound": False,
        "condition": np.nan,
        "cycles": cycles,
    }

    def refused(why: str, below: float = np.nan) -> dict:
        """Not identifiable; ``below``: the speed the data bound it under (the interval (0, below])."""
        low = 0.0 if np.isfinite(below) else np.nan
        return {**row, "value": np.nan, "ci_low": low, "ci_high": below, "identifiable": False, "reason": why}

    fitted = {r["parameter"]: r for r in rows}
    if not (fitted["coulomb"]["identifiable"] and fitted["coulomb"]["ci_low"] > 0.0):
        return refused(f"axis {axis} {SMOOTHING}: no Coulomb friction above zero to shape")
    if not dither["identifiable"]:
        return refused(f"axis {axis} {SMOOTHING}: no dither at rest measured to set the velocity reading's noise floor")
    p = np.array([fitted[n]["value"] if fitted[n]["identifiable"] else NEUTRAL[n] for n in PARAMETERS])
    found = transition_fit(s, p, dither["value"], speed, resolution)
    if found is None:
        return refused(f"axis {axis} {SMOOTHING}: fewer than {MIN_CYCLES} cycles move faster than the noise floor")
    v, kept, residual, jacobian, sol = found
    fast = MIN_SPEED_SHARE * float(np.abs(s.qd).max())
    if not v < fast and abs(np.log(v / fitted_at)) > np.log(1.2):
        return refused(
            f"axis {axis} {SMOOTHING}: the slow samples put the friction's transition at {v:.3g} rad/s, "
            f"into the samples the Coulomb friction was fitted on at {fitted_at:.3g} rad/s (above {fast:.3g} rad/s)"
        )
    if resolution > 0.0 and TRANSITION * v < RESOLVED_STEPS * resolution:
        # a transition wide enough to span the steps would have been resolved: the data bound it below that
        below = RESOLVED_STEPS * resolution / TRANSITION
        return refused(
            f"axis {axis} {SMOOTHING}: velocity resolution {resolution:.3g} rad/s: the reading does not resolve "
            f"a friction transition of about {v:.2g} rad/s (|theta'| < {TRANSITION * v:.2g} rad/s spans "
            f"{TRANSITION * v / resolution:.1f} of its steps, fewer than {RESOLVED_STEPS:g}); it lies below "
            f"{below:.2g} rad/s, which would span them",
            below,
        )
    crossing = np.unique(kept.cluster[np.abs(kept.qd) < TRANSITION * v]).size
    if crossing < MIN_CYCLES:
        return refused(
            f"axis {axis} {SMOOTHING}: {crossing} cycles cross the friction's transition (|theta'| < "
            f"{TRANSITION * v:.3g} rad/s) above the noise floor, fewer than {MIN_CYCLES}"
        )
    # the larger of the cycles' scatter and of a misfit the cycles share (clusters of cycle time)
    blocks = np.floor(kept.phase / BLOCK_S).astype(int)
    half = max(
        float(cluster_intervals(jacobian(sol.x), residual(sol.x), cluster)[0]) for cluster in (kept.cluster, blocks)
    )
    # and what the four's own uncertainty moves it by (each one standard deviation off, refitted)
    t = stdtrit(max(int(np.unique(kept.cluster).size) - 1, 1), 0.975)
    for i, name in enumerate(PARAMETERS):
        sd = float(fitted[name].get("sd", np.nan))
        if fitted[name]["identifiable"] and np.isfinite(sd) and sd > 0:
            shifted = p.copy()
            shifted[i] = np.clip(p[i] + sd, LOWER[i], UPPER[i]) if i < 3 or p[i] + sd <= UPPER[i] else p[i] - sd
            moved = transition_fit(s, shifted, dither["value"], v, resolution)
            if moved is not None and shifted[1] > 0:
                half = float(np.hypot(half, t * np.log(moved[0] / v)))
    return {
        **row,
        "value": v,
        "ci_low": v * np.exp(-half),
        "ci_high": v * np.exp(half),
        "identifiable": True,
        "reason": "",
    }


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
    samples, give the velocity reading's step), the four fitted at the smoothing they and the
    transition settle on together (:func:`joint_speed`), and the servo's dither at rest
    (:func:`holding_dither`)."""
    motion = measured_motion(synced, model)
    rows = []
    for axis in (1, 2, 3):
        samples = axis_samples(synced, robot, motion, axis)
        dither = holding_dither(synced, model, axis)
        step = velocity_resolution(parsed or [], axis)
        v = joint_speed(samples, dither, speed, step)  # the four and the transition, fitted together
        torque = identify_axis(samples, axis, v, max_vif)
        rows += [*torque, coulomb_smoothing(samples, torque, dither, axis, v, step), dither]
    return pd.DataFrame(rows, columns=COLUMNS).sort_values(["axis"], kind="stable").reset_index(drop=True)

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
* The speed over which the Coulomb friction's sign turns (``coulomb_speed``,
  :mod:`pipeline.analysis.coulomb_transition`) and the servo's dither while it holds a joint at
  rest (``dither_speed``, :func:`holding_dither`).
"""

from __future__ import annotations

import numpy as np
import pandas as pd
from scipy.special import stdtrit  # Student t quantile (scipy.stats costs a second to import)

from ..model import Robot
from ..model.drive import COULOMB_SPEED, DITHER, NEUTRAL, PARAMETERS, UNITS
from ..signals.energy import mean_half_width
from .coulomb_transition import coulomb_smoothing, joint_speed
from .iv_fit import (
    LOWER,
    MIN_CYCLES,
    UPPER,
    Moments,
    block_spread,
    bootstrap,
    coefficients,
    fast_samples,
    fit,
    intervals,
    jacobian,
    point_fit,
    variance_inflation,
)
from .measured_motion import (
    AxisSamples,
    axis_samples,
    cycle_shifts,
    measured_motion,
    resting,
    signal_rows,
    velocity_resolution,
)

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
    var = float(np.var(x, ddof=1))  # the same ddof as np.cov: the slope of the ridge, not 1 - 1/n off it
    beta = float(np.cov(y, x)[0, 1] / var) if var > 0 else 0.0
    combo = y - beta * x
    return beta, float(np.mean(combo)), t * float(np.std(combo, ddof=1))


def _rows(
    axis: int,
    values: np.ndarray,
    low: np.ndarray,
    high: np.ndarray,
    ident: np.ndarray,
    reasons: list[str],
    bound: np.ndarray,
    cond: float,
    cycles: int,
    unconstrained: np.ndarray,
    sd: np.ndarray,
) -> list[dict]:
    """The drive.parquet rows (:data:`COLUMNS`) of the four parameters of one axis."""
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


def _unfitted(axis: int, reasons: list[str], cond: float, cycles: int) -> list[dict]:
    """The rows of an axis whose four parameters are not fitted (why: ``reasons``): no values, no
    intervals, none identifiable."""
    nan = np.full(len(PARAMETERS), np.nan)
    none = np.zeros(len(PARAMETERS), bool)
    return _rows(axis, nan, nan, nan, none, reasons, none, cond, cycles, nan, nan)


def _excited_fit(s: AxisSamples, speed: float, axis: int) -> tuple[Moments, np.ndarray, np.ndarray, list[str]]:
    """The two-stage least squares of the parameters the motion excites (the power's direction
    taken with the first fit's rotor inertia), each one the fit finds no data about dropped in
    turn: the moments, the unconstrained parameters, which are free (none: nothing excited) and
    the reason of each one dropped."""
    n = len(PARAMETERS)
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
            break
    return moments, p, free, reasons


def _spread(
    moments: Moments, free: np.ndarray, p: np.ndarray, axis: int, phase: np.ndarray, separable: bool
) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """The bootstrap's draws of the parameters, each one's standard deviation (the larger of the
    bootstrap's over the cycles and the block sandwich's) and the t quantile of its 95 % interval
    (on the degrees of freedom of the one taken)."""
    G = moments.cycles
    draws = bootstrap(moments, free, p, axis, separable=separable)
    sd_cycles = draws.std(axis=0, ddof=1) * np.sqrt(G / (G - 1))
    sd_blocks, B = block_spread(moments, p, free, phase)
    t = np.where(sd_cycles >= sd_blocks, stdtrit(G - 1, 0.975), stdtrit(max(B - 1, 1), 0.975))
    return draws, np.maximum(sd_cycles, sd_blocks), t


def _inseparable(
    axis: int, draws: np.ndarray, index: np.ndarray, k: int, corr: np.ndarray, vif: float, t: float, max_vif: float
) -> str:
    """Why the free parameter ``index[k]`` (variance inflation ``vif``) is not separable: the free
    one its estimates correlate with the most (``corr``: between the free ones' draws), and the
    combination of the two that the data fix."""
    i = index[k]
    others = [m for m in range(index.size) if m != k]
    m = max(others, key=lambda m: abs(corr[k, m])) if others else k
    j = index[m]
    beta, gamma, half = fixed_combination(draws, i, j, t)
    name = PARAMETERS[i]
    return (
        f"axis {axis} {name}: not separable from {PARAMETERS[j]} on this motion (variance inflation "
        f"{vif:.3g} > {max_vif:g}, correlation of the estimates {corr[k, m]:+.2f}); the data fix "
        f"{name} {-beta:+.4g} x {PARAMETERS[j]} = {gamma:.4g} +- {half:.2g}"
    )


def _weak(axis: int, name: str, carried: float, residual: float, signal: float) -> str:
    """Why a parameter whose term carries ``carried`` [N m rms] of the torque, a share ``signal`` of
    the misfit the cycles share (``residual`` [N m rms]) under :data:`MIN_SIGNAL`, is not identifiable."""
    return (
        f"axis {axis} {name}: its term carries {carried:.2g} N m rms of the torque against a misfit every "
        f"cycle shares of {residual:.2g} N m rms ({signal:.2g} < {MIN_SIGNAL:g}): the data cannot tell it "
        "from the misfit"
    )


def _on_bound(axis: int, name: str, unconstrained: float) -> str:
    """Why a parameter's interval is one-sided: its ``unconstrained`` estimate lies past its physical
    bound (0, or 1 for the efficiency)."""
    bound = 0.0 if unconstrained < 0.0 else 1.0
    return (
        f"axis {axis} {name}: on its physical bound {bound:g} (the unconstrained estimate is "
        f"{unconstrained:.3g}; the interval is one-sided from the bound)"
    )


def identify_axis(
    s: AxisSamples | None, axis: int, speed: float = COULOMB_SPEED, max_vif: float = MAX_VIF
) -> list[dict]:
    """drive.parquet rows of one axis (:data:`COLUMNS`): the four parameters by two-stage least
    squares (the instruments: the other cycles' regressors, :func:`axis_samples`), each with the
    95 % interval of the unconstrained estimator (t quantile times the larger of the bootstrap's
    and the block sandwich's standard deviation) held in the physical range, and its
    identifiability measured on these samples."""
    n = len(PARAMETERS)
    neutral = np.array([NEUTRAL[k] for k in PARAMETERS])
    cycles = 0 if s is None else int(np.unique(s.cluster).size)
    if cycles < MIN_CYCLES:
        why = f"fewer than {MIN_CYCLES} complete cycles log theta' and tau of axis {axis} ({cycles})"
        return _unfitted(axis, [why] * n, np.nan, cycles)
    s = fast_samples(s)
    moments, p, free, reasons = _excited_fit(s, speed, axis)
    if not free.any():
        return _unfitted(axis, reasons, np.inf, cycles)
    jac = jacobian(moments, p)
    vif_free, cond = variance_inflation(jac[:, free])
    vif = np.full(n, np.inf)
    vif[free] = vif_free
    draws, spread, t = _spread(moments, free, p, axis, s.phase, separable=bool(np.all(vif_free <= max_vif)))
    # the value: the fit within the physical range (the others refitted where one is held at its bound)
    inside = np.all((p >= LOWER) & (p <= UPPER))
    held = p if inside else fit(moments, free, start=np.clip(p, LOWER, UPPER), bounds=(LOWER, UPPER))
    est = intervals(p, spread, t, held)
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
            reasons[i] = _inseparable(axis, draws, index, k, corr, vif[i], float(t[i]), max_vif)
        elif signal[i] < MIN_SIGNAL:
            reasons[i] = _weak(axis, name, carried[i], residual, signal[i])
        if est.at_bound[i]:
            reasons[i] = "; ".join(r for r in (reasons[i], _on_bound(axis, name, est.unconstrained[i])) if r)
    value = np.where(free, est.value, np.nan)
    low, high = np.where(free, est.low, np.nan), np.where(free, est.high, np.nan)
    sd = np.where(free, est.sd, np.nan)
    unconstrained = np.where(free, p, np.nan)
    return _rows(axis, value, low, high, ident, reasons, est.at_bound & free, cond, cycles, unconstrained, sd)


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


def with_transition_spread(torque: list[dict], s: AxisSamples | None, speed: float, smoothing: dict) -> list[dict]:
    """The four's rows with what the Coulomb smoothing's own uncertainty moves them by: the four
    fitted again (:func:`pipeline.analysis.iv_fit.point_fit`) at the ends of the smoothing's interval
    (where it is not identified but bounded, (0, bound]: from a tenth of the speed fitted at to the
    bound), each side widened in quadrature by the largest shift to that side, the standard
    deviation in proportion. Unchanged where the smoothing has no interval at all."""
    low, high = smoothing["ci_low"], smoothing["ci_high"]
    if s is None or not (np.isfinite(high) and high > 0.0):
        return torque
    ends = [low, high] if smoothing["identifiable"] else [min(speed, high) / 10.0, high]
    values = np.array([r["value"] for r in torque])
    if not np.isfinite(values).all():
        return torque
    shifted = np.array([point_fit(s, v) for v in ends if v > 0.0]) - values
    out = []
    for i, r in enumerate(torque):
        down = np.hypot(r["value"] - r["ci_low"], max(0.0, -shifted[:, i].min()))
        up = np.hypot(r["ci_high"] - r["value"], max(0.0, shifted[:, i].max()))
        lo, hi = max(r["value"] - down, LOWER[i]), min(r["value"] + up, UPPER[i])
        width = r["ci_high"] - r["ci_low"]
        sd = r["sd"] * (hi - lo) / width if width > 0 else r["sd"]
        out.append({**r, "ci_low": float(lo), "ci_high": float(hi), "sd": float(sd)})
    return out


def identify(
    synced: pd.DataFrame,
    model: pd.DataFrame,
    robot: Robot,
    speed: float = COULOMB_SPEED,
    max_vif: float = MAX_VIF,
    parsed: list[pd.DataFrame] | None = None,
) -> pd.DataFrame:
    """The drive.parquet table of a session: per axis the four torque-model parameters with 95 %
    intervals (:func:`identify_axis`, on the fast samples, widened by the smoothing's uncertainty:
    :func:`with_transition_spread`), the Coulomb smoothing speed the slow
    samples give with those four held (:func:`coulomb_smoothing`; ``parsed``, the runs' raw
    samples, give the velocity reading's step), the four fitted at the smoothing they and the
    transition settle on together (:func:`joint_speed`), and the servo's dither at rest
    (:func:`holding_dither`)."""
    motion = measured_motion(synced, model)
    shifts = cycle_shifts(synced, motion.phase.size, float(np.median(np.diff(motion.phase))))
    rows = []
    for axis in (1, 2, 3):
        samples = axis_samples(synced, robot, motion, axis, shifts)
        dither = holding_dither(synced, model, axis)
        step = velocity_resolution(parsed or [], axis)
        v = joint_speed(samples, dither, speed, step)  # the four and the transition, fitted together
        torque = identify_axis(samples, axis, v, max_vif)
        smoothing = coulomb_smoothing(samples, torque, dither, axis, v, step)
        rows += [*with_transition_spread(torque, samples, v, smoothing), smoothing, dither]
    return pd.DataFrame(rows, columns=COLUMNS).sort_values(["axis"], kind="stable").reset_index(drop=True)

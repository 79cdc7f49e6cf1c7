"""The Coulomb friction's transition: the speed v over which N Tc tanh(theta' / v) turns (docs/method.md).

* :func:`transition_fit`: with the four parameters held, the least squares in log v of the torque
  they leave for the Coulomb term on the samples above the velocity reading's noise floor.
* :func:`joint_speed`: the smoothing the four are fitted at, found by fitting them and the
  transition in turn (a transition wide enough to reach the fast samples would otherwise trade
  Coulomb for viscous friction).
* :func:`coulomb_smoothing`: the drive.parquet row of ``coulomb_speed``, with its interval, or
  the reason the data do not identify it (and the bound they allow, where the reading is too
  coarse to resolve it).
"""

from __future__ import annotations

import numpy as np
from scipy.optimize import least_squares
from scipy.special import stdtrit  # Student t quantile (scipy.stats costs a second to import)

from ..model.drive import NEUTRAL, PARAMETERS, SMOOTHING, UNITS, smooth_sign
from .iv_fit import (
    BLOCK_S,
    LOWER,
    MIN_CYCLES,
    MIN_SPEED_SHARE,
    UPPER,
    cluster_intervals,
    coefficients,
    point_fit,
    regressors,
)
from .measured_motion import AxisSamples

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


def transition_fit(s: AxisSamples, p: np.ndarray, dither: float, speed: float, resolution: float = 0.0):
    """The least squares in log v of the torque the four parameters ``p`` (held) leave for the
    Coulomb term N Tc tanh(theta' / v) (theta' of the other cycles' mean) on every sample faster
    than :data:`NOISE_FLOOR` times the ``dither`` at rest and than the reading's step
    ``resolution``, from ``speed``: (v, the samples
    kept, the residual and Jacobian functions of log v, the solution); None with fewer than
    :data:`MIN_CYCLES` cycles above that floor."""
    kept = s.subset(np.abs(s.qd) >= max(NOISE_FLOOR * dither, resolution))
    if np.unique(kept.cluster).size < MIN_CYCLES:
        return None
    load = kept.tau_rb + p[0] * kept.qdd
    no_sign = np.zeros(kept.qd.size)
    rest = regressors(kept.tau_rb, kept.qd, kept.qdd, no_sign, load * kept.qd >= 0.0) @ coefficients(p)[0]
    left = kept.tau - rest  # the torque the Coulomb term must explain

    # the sign's argument: the other cycles' mean speed (the instrument), whose reading noise is averaged
    # down; this cycle's own noisy reading would smear the transition and put v too wide
    speed_of = kept.z_qd

    def residual(u):
        return p[1] * np.tanh(speed_of / np.exp(u[0])) - left

    def jacobian(u):
        x = speed_of / np.exp(u[0])
        return (-p[1] * x * (1.0 - np.tanh(x) ** 2))[:, None]  # 1 / cosh^2, without its overflow

    # within 1e-5 rad/s and ten times the fastest sample: a transition wider than the motion shapes nothing
    bounds = (np.log(1e-5), np.log(10.0 * max(float(np.abs(kept.qd).max()), speed)))
    start = np.clip(np.log(speed), bounds[0] + 1e-9, bounds[1] - 1e-9)
    sol = least_squares(residual, [start], jac=jacobian, bounds=bounds, method="trf")
    return float(np.exp(sol.x[0])), kept, residual, jacobian, sol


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

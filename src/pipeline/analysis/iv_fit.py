"""The instrumental-variable fit of one axis' drive model, and intervals valid at a bound.

The torque of the drive model (:mod:`pipeline.model.drive`) is linear in six columns
(:func:`regressors`) whose coefficients (:func:`coefficients`) are functions of the four
joint-side parameters p = (N^2 Jm, N Tc, N^2 B, eta). Two-stage least squares (:class:`Moments`)
with the other cycles' regressors as instruments (:func:`pipeline.analysis.measured_motion.axis_samples`)
gives p (:func:`fit`).

The intervals (:func:`intervals`) are those of the *unconstrained* estimator (losses below zero, an
efficiency above one allowed: the scatter of a loss-free axis), intersected with the physical range
afterwards, so an estimate on its bound gets a one-sided interval of the estimator's width, never the
zero width of draws that all sit on the bound. Two spreads, the larger counts:

* a bootstrap over cycles (:func:`bootstrap`): each cycle carries its own reading noise and
  friction level;
* a sandwich clustered by blocks of the cycle time (:func:`block_spread`): what every cycle shares,
  a model that misses the same way each cycle (positions placed off, a friction law of another
  shape, a lag), left in the residual curve, which the cycles' scatter cannot see.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
from scipy.optimize import least_squares
from scipy.special import stdtrit  # Student t quantile (scipy.stats costs a second to import)

from ..model.drive import NEUTRAL, PARAMETERS, smooth_sign
from .measured_motion import AxisSamples

#: the physical range of (N^2 Jm, N Tc, N^2 B, eta): no loss below zero, an efficiency in (0, 1]
LOWER = np.array([0.0, 0.0, 0.0, 0.01])
UPPER = np.array([np.inf, np.inf, np.inf, 1.0])
#: the range the unconstrained estimator searches: any loss, an efficiency that keeps 1/eta finite
FREE_LOWER = np.array([-np.inf, -np.inf, -np.inf, 0.05])
FREE_UPPER = np.array([np.inf, np.inf, np.inf, 20.0])
FREE_BOUNDS = (FREE_LOWER, FREE_UPPER)
#: bootstrap draws over cycles behind every interval, and their seed (same data, same bytes)
BOOTSTRAP = 400
BOOTSTRAP_SEED = 20240614
#: fewest complete cycles an axis needs for an interval (clusters of the covariance)
MIN_CYCLES = 3
#: samples slower than this share of the axis' peak speed are left out of the four parameters' fit:
#: how friction rises from rest (breakaway, Stribeck, the smoothing of s) is no part of it; the
#: smoothing's speed is fitted apart on the slow samples (:func:`coulomb_smoothing`)
MIN_SPEED_SHARE = 0.15
#: the blocks of cycle time [s] the shared misfit is clustered by (:func:`block_spread`)
BLOCK_S = 0.5


def regressors(tau_rb, qd, qdd, sign, motoring) -> np.ndarray:
    """The model's six columns (..., 6): tau_rb and theta'' split by the power's direction (the
    ratio k is 1/eta motoring, eta generating; ``motoring`` a boolean, or a weight in [0, 1]), the
    Coulomb sign and theta'; the torque is ``regressors @ coefficients(p)``."""
    m = np.asarray(motoring).astype(float)
    g = 1.0 - m
    return np.stack([tau_rb * m, qdd * m, tau_rb * g, qdd * g, sign, qd], -1)


def group_sums(index: np.ndarray, groups: int, values: np.ndarray) -> np.ndarray:
    """The sums (groups, ...) of the rows of ``values`` (n, ...) in each group (``index`` (n,), 0 to
    groups - 1; an empty group sums to 0): the rows put in group order (a stable sort, skipped when
    they are in it already, as a session's cycles are) and each run of one group summed by
    ``np.add.reduceat``, in O(n) (``np.add.at`` and a product with the membership matrix were each
    a large share of a session's job)."""
    flat = values.reshape(values.shape[0], int(np.prod(values.shape[1:])))
    sums = np.zeros((groups, flat.shape[1]), dtype=np.result_type(flat.dtype, float))
    if index.size:
        if np.any(index[1:] < index[:-1]):
            order = np.argsort(index, kind="stable")
            index, flat = index[order], flat[order]
        starts = np.flatnonzero(np.diff(index, prepend=index[0] - 1))  # where each group's run begins
        sums[index[starts]] = np.add.reduceat(flat, starts, axis=0)
    return sums.reshape((groups, *values.shape[1:]))


def coefficients(p: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """The six columns' coefficients of (N^2 Jm, N Tc, N^2 B, eta) and their Jacobian (6, 4):
    1/eta, N^2 Jm/eta, eta, N^2 Jm eta, N Tc, N^2 B; of every row of ``p`` (..., 4) at once:
    (..., 6) and (..., 6, 4)."""
    p = np.asarray(p, float)
    J, tc, b, eta = np.moveaxis(p, -1, 0)
    c = np.stack([1.0 / eta, J / eta, eta, J * eta, tc, b], -1)
    dc = np.zeros(p.shape[:-1] + (6, 4))
    dc[..., 0, 3] = -1.0 / eta**2
    dc[..., 1, 0], dc[..., 1, 3] = 1.0 / eta, -J / eta**2
    dc[..., 2, 3] = 1.0
    dc[..., 3, 0], dc[..., 3, 3] = eta, J
    dc[..., 4, 1] = 1.0
    dc[..., 5, 2] = 1.0
    return c, dc


@dataclass(frozen=True)
class Moments:
    """The samples' columns X (n, 6) and instruments Z (n, k), and per cycle g the moments
    Z_g' X_g (G, k, 6), Z_g' tau_g (G, k), Z_g' Z_g (G, k, k): the two-stage least squares of any
    weighting of the cycles is a sum of them (the bootstrap's draws reweight the cycles)."""

    X: np.ndarray
    Z: np.ndarray
    tau: np.ndarray
    zx: np.ndarray
    zy: np.ndarray
    zz: np.ndarray

    @classmethod
    def of(cls, s: AxisSamples, speed: float, rotor_inertia: float) -> Moments:
        """The moments of the samples, the power's direction taken at ``rotor_inertia``."""
        J = max(rotor_inertia, 0.0)
        X = regressors(s.tau_rb, s.qd, s.qdd, smooth_sign(s.qd, speed), (s.tau_rb + J * s.qdd) * s.qd >= 0.0)
        Z = regressors(
            s.z_tau_rb, s.z_qd, s.z_qdd, smooth_sign(s.z_qd, speed), (s.z_tau_rb + J * s.z_qdd) * s.z_qd >= 0.0
        )
        used = np.linalg.norm(Z, axis=0) > 1e-12 * max(float(np.linalg.norm(Z)), 1e-300)
        Z = Z[:, used]  # a column the other cycles never fill (no generating phase): no instrument
        groups, index = np.unique(s.cluster, return_inverse=True)
        zx = group_sums(index, groups.size, Z[:, :, None] * X[:, None, :])
        zy = group_sums(index, groups.size, Z * s.tau[:, None])
        zz = group_sums(index, groups.size, Z[:, :, None] * Z[:, None, :])
        return cls(X, Z, s.tau, zx, zy, zz)

    @property
    def cycles(self) -> int:
        return int(self.zy.shape[0])

    def weighting(self, weights: np.ndarray | None = None) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
        """(W, A, b) of the two-stage least squares ||A c(p) - b||^2 with the cycles weighted by
        ``weights`` (None: each once; (D, G): D weightings at once, each result with a leading
        axis D): A = W Z'X, b = W Z'tau, W = R^-1 S^-1 with R R' the column-scaled Z'Z
        (Cholesky) and S its scale."""
        w = np.ones(self.cycles) if weights is None else np.asarray(weights, float)
        zx, zy, zz = (np.tensordot(w, m, axes=1) for m in (self.zx, self.zy, self.zz))
        scale = np.sqrt(np.clip(np.diagonal(zz, axis1=-2, axis2=-1), 1e-300, None))
        zz = zz / (scale[..., :, None] * scale[..., None, :]) + 1e-12 * np.eye(zz.shape[-1])  # instruments of any unit
        W = np.linalg.solve(np.linalg.cholesky(zz), np.eye(zz.shape[-1]) / scale[..., None, :])
        return W, W @ zx, W @ zy if w.ndim == 1 else np.einsum("dij,dj->di", W, zy)


def fit(
    moments: Moments,
    free: np.ndarray,
    weights: np.ndarray | None = None,
    start: np.ndarray | None = None,
    bounds: tuple[np.ndarray, np.ndarray] | None = None,
    separable: bool = False,
) -> np.ndarray:
    """The parameters (4,) within ``bounds`` (by default unconstrained but for eta's range)
    minimising the two-stage least squares, the ``free`` ones fitted, the others at their
    loss-free values. ``separable``: the free parameters are known to be separable (no variance
    inflation over the limit), so that the unbounded Levenberg-Marquardt may be tried first (on a
    flat valley it would step along it without end)."""
    p0 = np.array([NEUTRAL[n] for n in PARAMETERS])
    _, A, b = moments.weighting(weights)

    def full(x):
        p = p0.copy()
        p[free] = x
        return p

    def residual(x):
        return A @ coefficients(full(x))[0] - b

    def jacobian(x):
        return (A @ coefficients(full(x))[1])[:, free]

    bounds = FREE_BOUNDS if bounds is None else bounds
    lo, hi = bounds[0][free], bounds[1][free]
    x0 = np.array([1e-3, 1e-2, 1e-3, 0.9])[free] if start is None else start[free]
    inner = np.where(np.isfinite(lo), lo + 1e-9 * np.maximum(1.0, np.abs(np.nan_to_num(lo))), -np.inf)
    x0 = np.clip(x0, inner, np.where(np.isfinite(hi), hi - 1e-9, np.inf))
    if separable and bounds is FREE_BOUNDS:
        # unconstrained but for eta's range, on a Jacobian of full rank: Levenberg-Marquardt
        # (MINPACK), several times faster than the bounded trust region on these few parameters (a
        # bootstrap fits hundreds); the bounded method where the optimum leaves eta's range
        sol = least_squares(residual, x0, jac=jacobian, method="lm", x_scale="jac")
        if sol.success and np.all((sol.x >= lo) & (sol.x <= hi)):
            return full(sol.x)
    return full(least_squares(residual, x0, jac=jacobian, bounds=(lo, hi), method="trf", x_scale="jac").x)


def jacobian(moments: Moments, p: np.ndarray) -> np.ndarray:
    """The two-stage least squares' Jacobian (k, 4) at ``p``: what separates the parameters."""
    _, A, _ = moments.weighting()
    return A @ coefficients(p)[1]


def variance_inflation(jac: np.ndarray) -> tuple[np.ndarray, float]:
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


def cluster_intervals(jac: np.ndarray, residual: np.ndarray, cluster: np.ndarray) -> np.ndarray:
    """95 % half-widths of a least squares' parameters from the cluster-robust (sandwich) covariance."""
    bread = np.linalg.inv(jac.T @ jac)
    groups, index = np.unique(cluster, return_inverse=True)
    scores = group_sums(index, groups.size, jac * residual[:, None])
    G = groups.size
    cov = bread @ (scores.T @ scores) @ bread * G / (G - 1)
    return stdtrit(G - 1, 0.975) * np.sqrt(np.clip(np.diag(cov), 0.0, None))


#: the batched Gauss-Newton's iterations, step halvings and its convergence: every step under
#: this share of its parameter's size (plus as much absolute)
GN_ITERATIONS = 60
GN_HALVINGS = 30
GN_XTOL = 1e-10


def fit_many(
    moments: Moments, free: np.ndarray, weights: np.ndarray, start: np.ndarray
) -> tuple[np.ndarray, np.ndarray]:
    """:func:`fit` with ``separable`` for every row of ``weights`` (D, G) at once, by Gauss-Newton
    from ``start`` with its step halved until the two-stage least squares' cost falls (every draw's
    4-parameter problem in one numpy array: a scipy call per draw was most of a session's job).
    Returns the parameters (D, 4) and whether each converged inside :data:`FREE_BOUNDS` with a
    Jacobian of full rank (elsewhere :func:`fit` decides)."""
    _, A, b = moments.weighting(weights)
    D = weights.shape[0]
    P = np.broadcast_to(np.asarray(start, float), (D, 4)).copy()
    P[:, ~free] = [NEUTRAL[n] for n, f in zip(PARAMETERS, free, strict=True) if not f]  # as fit holds them

    def cost(P):
        c, _ = coefficients(P)
        r = np.einsum("dij,dj->di", A, c) - b
        return np.einsum("di,di->d", r, r), r

    f, r = cost(P)
    done = np.zeros(D, bool)
    ok = np.ones(D, bool)
    for _ in range(GN_ITERATIONS):
        live = ~done & ok
        if not live.any():
            break
        _, dc = coefficients(P)
        jac = np.einsum("dij,djk->dik", A, dc)[:, :, free]  # (D, k, free)
        H = np.einsum("dki,dkj->dij", jac, jac)
        g = np.einsum("dki,dk->di", jac, r)
        full_rank = np.linalg.cond(H) < 1e14
        ok &= full_rank | done
        live &= full_rank
        step = np.zeros((D, int(free.sum())))
        step[live] = -np.linalg.solve(H[live], g[live][:, :, None])[:, :, 0]
        factor = np.ones(D)
        for _ in range(GN_HALVINGS):
            trial = P.copy()
            trial[:, free] += factor[:, None] * step
            inside = (trial[:, 3] > 0.0) if free[3] else np.ones(D, bool)
            f_trial = np.where(inside, cost(np.where(inside[:, None], trial, P))[0], np.inf)
            worse = live & ~(f_trial <= f)
            if not worse.any():
                break
            factor = np.where(worse, 0.5 * factor, factor)
        moved = live & (f_trial <= f)
        P[moved] = trial[moved]
        f, r = cost(P)
        small = np.all(np.abs(factor[:, None] * step) <= GN_XTOL * (np.abs(P[:, free]) + GN_XTOL), axis=1)
        done |= live & (small | ~moved)  # no halving lowers the cost: the minimum, to rounding
    inside = np.all((P >= FREE_LOWER) & (P <= FREE_UPPER), axis=1)
    return P, done & ok & inside


def bootstrap(
    moments: Moments, free: np.ndarray, p: np.ndarray, axis: int, draws: int = BOOTSTRAP, separable: bool = False
) -> np.ndarray:
    """The unconstrained parameters refitted on ``draws`` resamplings of the cycles with
    replacement (draws, 4): each cycle's regressors carry their own reading's noise. ``separable``
    (see :func:`fit`): every draw fitted at once (:func:`fit_many`), a draw it leaves unsettled by
    :func:`fit`; otherwise each by :func:`fit`'s bounded trust region."""
    rng = np.random.default_rng(np.random.SeedSequence(BOOTSTRAP_SEED, spawn_key=(axis,)))
    G = moments.cycles
    counts = rng.multinomial(G, np.full(G, 1.0 / G), size=draws).astype(float)
    if not separable:
        return np.array([fit(moments, free, w, start=p) for w in counts])
    fitted, settled = fit_many(moments, free, counts, p)
    for d in np.flatnonzero(~settled):
        fitted[d] = fit(moments, free, counts[d], start=p, separable=True)
    return fitted


def block_spread(moments: Moments, p: np.ndarray, free: np.ndarray, phase: np.ndarray) -> tuple[np.ndarray, int]:
    """Standard deviations (4,) of the parameters from the sandwich clustered by blocks of
    :data:`BLOCK_S` of cycle time, every cycle's samples of a block in one cluster: a misfit the
    cycles share (the same residual each cycle) adds up within its block instead of averaging
    away; and the number of blocks. The influence of a sample's residual e_i on p is
    (J'J)^-1 J' W Z_i e_i (the linearised two-stage least squares)."""
    W, A, _ = moments.weighting()
    jac = (A @ coefficients(p)[1])[:, free]
    residual = moments.tau - moments.X @ coefficients(p)[0]
    scores = (moments.Z @ W.T @ jac) * residual[:, None]  # (n, free)
    blocks, index = np.unique(np.floor(phase / BLOCK_S).astype(int), return_inverse=True)
    summed = group_sums(index, blocks.size, scores)
    bread = np.linalg.pinv(jac.T @ jac)
    B = blocks.size
    cov = bread @ (summed.T @ summed) @ bread * B / max(B - 1, 1)
    sd = np.zeros(p.size)
    sd[free] = np.sqrt(np.clip(np.diag(cov), 0.0, None))
    return sd, B


@dataclass(frozen=True)
class Intervals:
    """Per parameter (4,): the estimate held in the physical range, the 95 % interval, whether the
    unconstrained estimate lay beyond a bound, the unconstrained estimate and its standard deviation."""

    value: np.ndarray
    low: np.ndarray
    high: np.ndarray
    at_bound: np.ndarray
    unconstrained: np.ndarray
    sd: np.ndarray


def intervals(p: np.ndarray, sd: np.ndarray, t: float | np.ndarray, value: np.ndarray | None = None) -> Intervals:
    """The interval p +- t sd of the unconstrained estimator intersected with the physical range
    (:data:`LOWER`, :data:`UPPER`); where it lies wholly beyond a bound (the data lean past the
    physical range), the one-sided interval of the same width from that bound. The value is the
    fit within the physical range (``value``; None: p held in the range), inside the interval."""
    low, high = p - t * sd, p + t * sd
    value = np.clip(p, LOWER, UPPER) if value is None else value
    below, above = high <= LOWER, low >= UPPER
    lo = np.where(below, LOWER, np.where(above, UPPER - t * sd, np.maximum(low, LOWER)))
    hi = np.where(below, LOWER + t * sd, np.where(above, UPPER, np.minimum(high, UPPER)))
    return Intervals(value, np.minimum(lo, value), np.maximum(hi, value), (p < LOWER) | (p > UPPER), p, sd)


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

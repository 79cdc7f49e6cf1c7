"""The bootstrap's batched refits (pipeline.analysis.iv_fit.fit_many) against scipy's per draw (fit)."""

from __future__ import annotations

import numpy as np
import pytest

from pipeline.analysis.iv_fit import BOOTSTRAP_SEED, Moments, bootstrap, coefficients, fit, fit_many
from pipeline.analysis.measured_motion import AxisSamples
from pipeline.model.drive import smooth_sign


def _samples(rng: np.random.Generator, p, cycles: int = 8, n: int = 240, noise: float = 0.02) -> AxisSamples:
    """``cycles`` cycles of a random periodic motion whose torque is the drive model at ``p`` plus
    noise; the instruments the same motion read apart (a second noise draw)."""
    t = np.linspace(0.0, 2 * np.pi, n, endpoint=False)
    harmonics = rng.normal(0.0, 1.0, (3, 2))
    qd = sum(harmonics[k, 0] * np.sin((k + 1) * t) + harmonics[k, 1] * np.cos((k + 1) * t) for k in range(3))
    qdd = np.gradient(qd, t)
    tau_rb = 2.0 * np.sin(t + rng.uniform(0, 6)) + 0.3 * qdd
    qd, qdd, tau_rb = (np.tile(x, cycles) for x in (qd, qdd, tau_rb))
    cluster = np.repeat(np.arange(cycles), n)
    motoring = (tau_rb + p[0] * qdd) * qd >= 0.0
    X = np.stack(
        [tau_rb * motoring, qdd * motoring, tau_rb * ~motoring, qdd * ~motoring, smooth_sign(qd, 0.01), qd], -1
    )
    tau = X @ coefficients(np.asarray(p, float))[0]
    level = np.repeat(rng.normal(0.0, noise, cycles), n)  # each cycle its own friction level
    read = lambda x: x * (1.0 + rng.normal(0.0, noise, x.size))  # noqa: E731
    return AxisSamples(
        tau + level + rng.normal(0.0, noise, tau.size), read(tau_rb), read(qd), read(qdd), cluster,
        z_tau_rb=read(tau_rb), z_qd=read(qd), z_qdd=read(qdd),
    )  # fmt: skip


def _cost(moments: Moments, weights: np.ndarray, P: np.ndarray) -> np.ndarray:
    _, A, b = moments.weighting(weights)
    r = np.stack([A[d] @ coefficients(P[d])[0] - b[d] for d in range(len(P))])
    return np.einsum("di,di->d", r, r)


@pytest.mark.parametrize("case", range(6))
def test_the_batched_refits_are_scipys_minimum_to_its_tolerance(case):
    """On random motions and losses, every draw the batch settles is scipy's Levenberg-Marquardt
    result to its stopping tolerance and never costs more (to rounding); the batch's weighting is
    Moments.weighting's, draw by draw."""
    rng = np.random.default_rng(100 + case)
    p = np.array([rng.uniform(0.0, 0.01), rng.uniform(0.01, 0.2), rng.uniform(0.0, 0.05), rng.uniform(0.6, 0.98)])
    moments = Moments.of(_samples(rng, p), 0.01, p[0])
    free = np.ones(4, bool)
    start = fit(moments, free)
    G = moments.cycles
    weights = rng.multinomial(G, np.full(G, 1.0 / G), size=60).astype(float)
    _, A, b = moments.weighting(weights[:3])
    for d in range(3):
        _, A1, b1 = moments.weighting(weights[d])
        np.testing.assert_allclose(A[d], A1, rtol=1e-12, atol=1e-12 * np.abs(A1).max())
        np.testing.assert_allclose(b[d], b1, rtol=1e-12, atol=1e-12 * np.abs(b1).max())
    batched, settled = fit_many(moments, free, weights, start)
    assert settled.all()
    each = np.array([fit(moments, free, w, start=start, separable=True) for w in weights])
    np.testing.assert_allclose(batched, each, rtol=1e-5, atol=1e-9)
    assert np.all(_cost(moments, weights, batched) <= _cost(moments, weights, each) * (1 + 1e-9))


def test_a_parameter_held_out_stays_at_its_loss_free_value_and_an_inseparable_pair_goes_to_scipy():
    """With the rotor inertia not free, the batch fits the other three and holds it at zero (as fit
    does); where two columns are the same (the torque's acceleration part is the inertia's), the
    batch settles nothing and the bootstrap is fit's, draw by draw."""
    rng = np.random.default_rng(7)
    p = np.array([0.004, 0.1, 0.02, 0.9])
    s = _samples(rng, p)
    moments = Moments.of(s, 0.01, p[0])
    free = np.array([False, True, True, True])
    start = fit(moments, free)
    G = moments.cycles
    weights = rng.multinomial(G, np.full(G, 1.0 / G), size=20).astype(float)
    batched, settled = fit_many(moments, free, weights, start)
    assert settled.all() and np.all(batched[:, 0] == 0.0)
    each = np.array([fit(moments, free, w, start=start, separable=True) for w in weights])
    np.testing.assert_allclose(batched, each, rtol=1e-5, atol=1e-9)

    # the viscous column equal to the Coulomb one: no Jacobian of full rank
    flat = AxisSamples(
        s.tau, s.tau_rb, np.sign(s.qd), s.qdd, s.cluster, z_tau_rb=s.z_tau_rb, z_qd=np.sign(s.z_qd), z_qdd=s.z_qdd
    )
    moments = Moments.of(flat, 1e-9, p[0])
    free = np.ones(4, bool)
    start = fit(moments, free)
    _, settled = fit_many(moments, free, weights, start)
    assert not settled.any()
    rng_draws = np.random.default_rng(np.random.SeedSequence(BOOTSTRAP_SEED, spawn_key=(2,)))
    counts = rng_draws.multinomial(G, np.full(G, 1.0 / G), size=12).astype(float)
    expected = np.array([fit(moments, free, w, start=start, separable=True) for w in counts])
    np.testing.assert_array_equal(bootstrap(moments, free, start, 2, draws=12, separable=True), expected)

"""pipeline.signals.smoothing_spline is scipy's make_smoothing_spline for a given lam, bit for bit."""

from __future__ import annotations

import numpy as np
import pytest
from scipy.interpolate import make_smoothing_spline

from pipeline.signals.smoothing_spline import smoothing_spline


def test_the_same_spline_as_scipy_to_the_bit():
    """Random abscissas (uneven, 5 to 200 points), ordinates and lam over nine decades: the same
    knots, coefficients and values as SciPy's (the segment stage's alignment keeps its bytes)."""
    rng = np.random.default_rng(20261215)
    for _ in range(200):
        n = int(rng.integers(5, 200))
        x = np.cumsum(rng.uniform(0.01, 3.0, n)) - float(rng.uniform(-100, 100))
        y = rng.normal(size=n) * float(rng.uniform(1e-3, 1e3))
        lam = float(10 ** rng.uniform(-3, 6))
        ours, theirs = smoothing_spline(x, y, lam), make_smoothing_spline(x, y, lam=lam)
        grid = np.linspace(x[0], x[-1], 257)
        assert ours.k == theirs.k == 3
        assert ours.t.tobytes() == theirs.t.tobytes()
        assert ours.c.tobytes() == theirs.c.tobytes(), (n, lam)
        assert ours(grid).tobytes() == theirs(grid).tobytes()


def test_no_smoothing_interpolates_and_much_smoothing_is_the_least_squares_line():
    """lam = 0 passes through every point; a large lam leaves only the straight line (the penalty's
    null space), which is the least-squares line of the points (the banded solve loses digits
    beyond lam ~ 1e9 here, SciPy's alike)."""
    rng = np.random.default_rng(3)
    x = np.sort(rng.uniform(0, 10, 40))
    y = np.sin(x) + 0.1 * rng.normal(size=40)
    np.testing.assert_allclose(smoothing_spline(x, y, 0.0)(x), y, atol=1e-9)
    slope, intercept = np.polyfit(x, y, 1)
    np.testing.assert_allclose(smoothing_spline(x, y, 1e7)(x), slope * x + intercept, atol=1e-4)


@pytest.mark.parametrize(
    "x, y, lam",
    [
        (np.arange(4.0), np.zeros(4), 1.0),  # too few points
        (np.array([0.0, 1.0, 1.0, 2.0, 3.0]), np.zeros(5), 1.0),  # not strictly ascending
        (np.arange(6.0), np.zeros(5), 1.0),  # lengths differ
        (np.arange(6.0), np.zeros(6), -1.0),  # negative smoothing
        (np.arange(6.0), np.zeros(6), float("nan")),
    ],
)
def test_bad_input_is_refused(x, y, lam):
    with pytest.raises(ValueError):
        smoothing_spline(x, y, lam)

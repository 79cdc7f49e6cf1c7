"""The trapezoid rule of pipeline.model.quadrature gives scipy.integrate's bits."""

from __future__ import annotations

import numpy as np
import pytest
from scipy import integrate

from pipeline.model.quadrature import cumulative_trapezoid, trapezoid


@pytest.mark.parametrize("axis", [0, -1, -2])
def test_the_trapezoid_rule_is_scipys_bit_for_bit(rng, axis):
    y = rng.normal(size=(7, 301, 3))
    x = np.sort(rng.uniform(0.0, 9.0, y.shape[axis]))  # uneven steps, along the axis
    assert trapezoid(y, x, axis=axis).tobytes() == integrate.trapezoid(y, x, axis=axis).tobytes()
    for initial in (None, 0.0):
        ours = cumulative_trapezoid(y, x, axis=axis, initial=initial)
        assert ours.tobytes() == integrate.cumulative_trapezoid(y, x, axis=axis, initial=initial).tobytes()


def test_an_n_dimensional_x_and_a_known_integral(rng):
    x = np.sort(rng.uniform(0.0, 1.0, (4, 50)), axis=-1)
    y = 3.0 * x + 1.0  # exact for the trapezoid rule: 1.5 x^2 + x between the ends
    expected = 1.5 * (x[:, -1] ** 2 - x[:, 0] ** 2) + (x[:, -1] - x[:, 0])
    np.testing.assert_allclose(trapezoid(y, x, axis=-1), expected, rtol=1e-13)
    assert trapezoid(y, x).tobytes() == integrate.trapezoid(y, x).tobytes()
    running = cumulative_trapezoid(y, x, initial=0)
    assert running.shape == y.shape and np.all(running[:, 0] == 0.0)
    np.testing.assert_allclose(running[:, -1], expected, rtol=1e-13)
    with pytest.raises(ValueError, match="initial"):
        cumulative_trapezoid(y, x, initial=1.0)

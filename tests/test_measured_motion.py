"""The measured motion's derivative: Savitzky-Golay's, wrapped at the cycle's ends, without the
import of scipy.signal (which imports scipy.stats) in a session's job; and each cycle's timing
shift against the cycles' mean."""

from __future__ import annotations

import numpy as np
import pytest
from conftest import loaded_modules
from scipy.signal import savgol_filter

from pipeline.analysis.measured_motion import (
    DERIVATIVE_ORDER,
    DERIVATIVE_WINDOW_S,
    derivative,
    shifted,
    timing_shift,
)


@pytest.mark.parametrize("samples, step", [(900, 0.01), (1800, 0.005), (301, 1 / 30), (40, 0.05)])
def test_the_derivative_is_savitzky_golay_wrapped(samples, step):
    rng = np.random.default_rng(samples)
    values = rng.normal(size=(samples, 3)).cumsum(axis=0)
    window = max(DERIVATIVE_ORDER + 2, int(round(DERIVATIVE_WINDOW_S / step)) | 1)
    reference = savgol_filter(values, window, DERIVATIVE_ORDER, deriv=1, delta=step, mode="wrap", axis=0)
    tolerance = 1e-11 * np.abs(reference).max()
    np.testing.assert_allclose(derivative(values, step), reference, rtol=0, atol=tolerance)
    np.testing.assert_allclose(derivative(values[:, 1], step), reference[:, 1], rtol=0, atol=tolerance)


def test_a_cubic_on_a_periodic_sine_is_differentiated_exactly_enough():
    step = 0.01
    t = np.arange(0.0, 9.0, step)
    q = np.sin(2 * np.pi * t / 9.0)
    np.testing.assert_allclose(derivative(q, step), 2 * np.pi / 9.0 * np.cos(2 * np.pi * t / 9.0), atol=1e-6)


def test_the_session_analysis_imports_neither_scipy_signal_nor_scipy_stats():
    code = (
        "import numpy as np\n"
        "import pipeline.analysis.measured_motion as m, pipeline.analysis.identify, pipeline.analysis.validation\n"
        "import pipeline.stages.analyse_session, pipeline.signals.segment, pipeline.signals.resample\n"
        "m.derivative(np.zeros((100, 3)), 0.01)\n"
    )
    assert loaded_modules(code, ("scipy.signal", "scipy.stats")) == []


def test_a_periodic_signal_is_delayed_by_its_shift():
    step, n = 0.01, 900
    t = np.arange(n) * step
    period = n * step
    wave = np.sin(2 * np.pi * t / period) + 0.3 * np.cos(6 * np.pi * t / period)
    late = np.sin(2 * np.pi * (t - 0.037) / period) + 0.3 * np.cos(6 * np.pi * (t - 0.037) / period)
    np.testing.assert_allclose(shifted(wave, 0.037, step), late, atol=2e-4)


@pytest.mark.parametrize("delay", [-0.012, -0.003, 0.0, 0.004, 0.011])
def test_a_cycles_timing_shift_is_read_through_gain_offset_and_noise(delay):
    """A cycle that runs ``delay`` late, with another gain and offset (a torque's friction drift)
    and 0.1 % noise: the shift is read within 0.5 ms."""
    rng = np.random.default_rng(7)
    step, n = 0.01, 900
    t = np.arange(n) * step

    def motion(s):
        x = np.clip((t - s - 1.0) / 2.0, 0, 1)
        y = np.clip((t - s - 5.0) / 2.0, 0, 1)
        return (1 - np.cos(np.pi * x)) - (1 - np.cos(np.pi * y))  # out and back, at rest between

    mean = motion(0.0)
    trace = 1.07 * motion(delay) + 0.02 + 1e-3 * rng.standard_normal(n)
    assert abs(timing_shift(trace, mean, step) - delay) < 5e-4


def test_a_signal_at_rest_has_no_shift():
    step = 0.01
    flat = np.full(500, 0.3)
    assert timing_shift(flat + 1e-6, flat, step) == 0.0

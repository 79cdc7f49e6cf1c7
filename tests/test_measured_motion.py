"""The measured motion's derivative: Savitzky-Golay's, wrapped at the cycle's ends, without the
import of scipy.signal (which imports scipy.stats) in a session's job."""

from __future__ import annotations

import numpy as np
import pytest
from conftest import loaded_modules
from scipy.signal import savgol_filter

from pipeline.analysis.measured_motion import DERIVATIVE_ORDER, DERIVATIVE_WINDOW_S, derivative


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

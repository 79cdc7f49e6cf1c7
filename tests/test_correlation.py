"""The FFT correlation and the peak selection of segment and synchronise against scipy.signal."""

import numpy as np
import pytest
from scipy.signal import correlate, find_peaks

from pipeline.signals.correlation import correlate_valid, local_maxima, separated_peaks


@pytest.mark.parametrize(("n", "m"), [(1000, 1000), (5000, 301), (997, 13), (64, 1), (12345, 4500)])
def test_correlate_valid_is_scipy_signal_correlate_bit_for_bit(n, m):
    rng = np.random.default_rng(n + m)
    a, v = rng.normal(size=n), rng.normal(size=m)
    np.testing.assert_array_equal(correlate_valid(a, v), correlate(a, v, mode="valid", method="fft"))


def test_correlate_valid_is_the_sum_of_products():
    rng = np.random.default_rng(3)
    a, v = rng.normal(size=200), rng.normal(size=17)
    direct = np.array([a[k : k + v.size] @ v for k in range(a.size - v.size + 1)])
    np.testing.assert_allclose(correlate_valid(a, v), direct, rtol=0, atol=1e-12)


def test_local_maxima_flat_tops_and_ends_as_scipy():
    y = np.array([3.0, 1, 2, 2, 2, 1, 0, 5, 5, 0, 1, 1, 2, 4, 4])  # ends and a flat top at the end never count
    np.testing.assert_array_equal(local_maxima(y), find_peaks(y)[0])
    np.testing.assert_array_equal(local_maxima(y), [3, 7])


@pytest.mark.parametrize("seed", range(8))
@pytest.mark.parametrize("distance", [1, 7, 40, 333])
def test_separated_peaks_are_scipy_find_peaks(seed, distance):
    rng = np.random.default_rng(seed)
    # a periodic correlation with noise, some flat tops (rounded values), and a quiet stretch
    y = np.cos(np.linspace(0, 60 * np.pi, 4000)) + 0.3 * rng.normal(size=4000)
    y = np.round(y, 1 if seed % 2 else 6)
    y[1000:1400] = 0.0
    peaks, heights = separated_peaks(y, height=0.5, distance=distance)
    want, props = find_peaks(y, height=0.5, distance=distance)
    np.testing.assert_array_equal(peaks, want)
    np.testing.assert_array_equal(heights, props["peak_heights"])

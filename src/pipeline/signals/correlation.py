"""Cross-correlation by FFT and the separated peaks of a correlation (segment, synchronise).

The same arithmetic as :func:`scipy.signal.correlate` (``method="fft"``, ``mode="valid"``) and
:func:`scipy.signal.find_peaks` (``height``, ``distance``), on :mod:`scipy.fft` alone: importing
:mod:`scipy.signal` (it imports :mod:`scipy.stats`) would be most of a segment's time, and the
workflow segments every run. ``tests/test_correlation.py`` holds both to
scipy.signal's results, bit for bit.
"""

from __future__ import annotations

import numpy as np
from scipy import fft


def correlate_valid(a: np.ndarray, v: np.ndarray) -> np.ndarray:
    """c[k] = sum_j a[k + j] v[j] for k = 0 ... len(a) - len(v) (1-D, real, len(a) >= len(v)):
    the product of the two spectra, zero-padded to the next fast FFT length of the full length."""
    a = np.asarray(a, float)
    v = np.asarray(v, float)
    if v.size == 1:  # no transform needed (scipy.signal multiplies too)
        return a * v[0]
    full = a.size + v.size - 1
    n = fft.next_fast_len(full, True)
    c = fft.irfft(fft.rfft(a, n) * fft.rfft(v[::-1], n), n)
    return c[v.size - 1 : a.size].copy()


def local_maxima(y: np.ndarray) -> np.ndarray:
    """Indices of the local maxima of y: samples above both neighbours, a flat top counted once
    at its middle (rounded down), the two ends never."""
    y = np.asarray(y, float)
    if y.size < 3:
        return np.zeros(0, dtype=np.intp)
    d = np.diff(y)
    change = np.flatnonzero(d != 0)  # each run of equal values ends before change + 1
    if change.size < 2:
        return np.zeros(0, dtype=np.intp)
    rising = d[change[:-1]] > 0
    falling = d[change[1:]] < 0
    top = np.flatnonzero(rising & falling)
    first, last = change[top] + 1, change[top + 1]
    return ((first + last) // 2).astype(np.intp)


def separated_peaks(y: np.ndarray, height: float, distance: int) -> tuple[np.ndarray, np.ndarray]:
    """(indices, heights) of the local maxima of y at least ``height`` high, the highest kept first
    and every lower one closer than ``distance`` samples to a kept one dropped; ascending."""
    peaks = local_maxima(y)
    peaks = peaks[y[peaks] >= height]
    distance = int(np.ceil(distance))
    if peaks.size > 1 and distance > 1:
        keep = np.ones(peaks.size, bool)
        for i in np.argsort(y[peaks])[::-1]:
            if not keep[i]:
                continue
            near = np.abs(peaks - peaks[i]) < distance
            near[i] = False
            keep &= ~near
        peaks = peaks[keep]
    return peaks, np.asarray(y, float)[peaks]

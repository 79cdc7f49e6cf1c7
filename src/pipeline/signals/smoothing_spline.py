"""The cubic smoothing spline of a given smoothing ``lam``, without scipy's per-knot Python loop.

:func:`scipy.interpolate.make_smoothing_spline` minimises sum (y_i - f(x_i))^2 + lam int f''^2
(Woltring's natural-spline basis; SciPy's clean-room implementation). The segment stage fits it
some 300 times a run on 50-150 points (:func:`pipeline.signals.motion_events.align_events`), where
94 % of the time went to two Python loops inside it: the divided-difference coefficients of the
penalty, one knot at a time, and the design matrix's diagonals read out of a sparse matrix. This
is the same computation with both done at once on arrays: the same operations in the same order
on every element, so the same bits (tested against SciPy), and SciPy's own design matrix, banded
solver and B-spline. Unit weights and a given ``lam`` only; anything else is SciPy's to do.
"""

from __future__ import annotations

import numpy as np


def _divided_difference_coefficients(windows: np.ndarray) -> np.ndarray:
    """Per row of ``windows`` (m, k), the coefficients 1 / prod_{m != i} (x_i - x_m) of the divided
    difference over its k abscissas, the product taken in SciPy's order (m ascending)."""
    k = windows.shape[1]
    out = np.empty_like(windows)
    for i in range(k):
        pp = np.ones(windows.shape[0])
        for m in range(k):
            if m != i:
                pp *= windows[:, i] - windows[:, m]
        out[:, i] = 1.0 / pp
    return out


def smoothing_spline(x, y, lam: float):
    """The cubic smoothing spline of (x, y) (1-D, x strictly ascending, at least 5 points) with
    smoothing ``lam`` >= 0: :func:`scipy.interpolate.make_smoothing_spline` (x, y, lam=lam) as a
    :class:`scipy.interpolate.BSpline`."""
    from scipy.interpolate import BSpline
    from scipy.linalg import solve_banded

    x = np.ascontiguousarray(x, dtype=float)
    y = np.ascontiguousarray(y, dtype=float)
    n = x.shape[0]
    if x.ndim != 1 or y.shape != x.shape:
        raise ValueError(f"x and y must be 1-D of one length, not {x.shape} and {y.shape}")
    if n < 5:
        raise ValueError("x and y need at least 5 points")
    if np.any(x[1:] - x[:-1] <= 0):
        raise ValueError("x must be strictly ascending")
    if not lam >= 0.0:
        raise ValueError(f"lam must be >= 0, not {lam}")
    t = np.r_[[x[0]] * 3, x, [x[-1]] * 3]
    B = BSpline.design_matrix(x, t, 3).toarray()  # (n, n + 2), four non-zeros a row
    # the design matrix in the natural-spline basis, banded (5, n) (SciPy's eq. 2.1.7)
    X = np.zeros((5, n))
    d = np.arange(n - 4)
    for i in range(1, 4):
        X[i, 2:-2] = B[i + d, 3 + d]
    X[1, 1] = B[0, 0]
    X[2, :2] = ((x[2] + x[1] - 2 * x[0]) * B[0, 0], B[1, 1] + B[1, 2])
    X[3, :2] = ((x[2] - x[0]) * B[1, 1], B[2, 2])
    X[1, -2:] = (B[-3, -3], (x[-1] - x[-3]) * B[-2, -2])
    X[2, -2:] = (B[-2, -3] + B[-2, -2], (2 * x[-1] - x[-2] - x[-3]) * B[-1, -1])
    X[3, -2] = B[-1, -1]
    # the penalty matrix, banded: divided differences over five neighbours inside, fewer at the ends
    wE = np.zeros((5, n))
    wE[2:, 0] = _divided_difference_coefficients(x[None, :3])[0]
    wE[1:, 1] = _divided_difference_coefficients(x[None, :4])[0]
    windows = np.lib.stride_tricks.sliding_window_view(x, 5)
    wE[:, 2:-2] = ((x[4:] - x[:-4])[:, None] * _divided_difference_coefficients(windows)).T
    wE[:-1, -2] = -_divided_difference_coefficients(x[None, -4:])[0]
    wE[:-2, -1] = _divided_difference_coefficients(x[None, -3:])[0]
    wE *= 6
    c = solve_banded((2, 2), X + lam * wE, y)
    # back to the B-spline basis (SciPy's eq. 2.2.10)
    c0, c1, cm0, cm1 = c[0:1], c[1:2], c[-1:-2:-1], c[-2:-3:-1]
    coef = np.r_[
        c0 * (t[5] + t[4] - 2 * t[3]) + c1,
        c0 * (t[5] - t[3]) + c1,
        c[1:-1],
        cm0 * (t[-4] - t[-6]) + cm1,
        cm0 * (2 * t[-4] - t[-5] - t[-6]) + cm1,
    ]
    return BSpline.construct_fast(t, coef, 3)

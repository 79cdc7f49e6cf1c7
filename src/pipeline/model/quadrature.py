"""The trapezoid rule, total and running (Eq. 16/17's integrals of power over time).

The same arithmetic as :func:`scipy.integrate.trapezoid` and
:func:`scipy.integrate.cumulative_trapezoid` (``d * (y[1:] + y[:-1]) / 2`` summed, or its running
sum, ``initial=0`` prepended), bit for bit (tested against scipy), on numpy alone: importing
:mod:`scipy.integrate` takes about a second (it loads scipy's ODE, BVP and sparse solvers), which
every job that integrates a power curve would pay for two lines of arithmetic.
"""

from __future__ import annotations

import numpy as np


def _terms(y, x, axis: int) -> np.ndarray:
    """The trapezoids' areas along ``axis``: ``d * (y[1:] + y[:-1]) / 2``, ``d`` the steps of ``x``
    (1-D, along ``axis``; or broadcastable to ``y``)."""
    y = np.asarray(y)
    x = np.asarray(x)
    nd = y.ndim
    upper = [slice(None)] * nd
    lower = [slice(None)] * nd
    upper[axis] = slice(1, None)
    lower[axis] = slice(None, -1)
    if x.ndim == 1:
        shape = [1] * nd
        shape[axis] = -1
        d = np.diff(x).reshape(shape)
    else:
        x = np.broadcast_to(x, y.shape)
        d = x[tuple(upper)] - x[tuple(lower)]
    return d * (y[tuple(upper)] + y[tuple(lower)]) / 2.0


def trapezoid(y, x, axis: int = -1) -> np.ndarray:
    """The integral of ``y`` over ``x`` along ``axis`` by the trapezoid rule."""
    return _terms(y, x, axis).sum(axis=axis)


def cumulative_trapezoid(y, x, axis: int = -1, initial: float | None = None) -> np.ndarray:
    """The running integral of ``y`` over ``x`` along ``axis``; with ``initial=0`` it starts with
    0 (the same length as ``y``), else one shorter."""
    res = np.cumsum(_terms(y, x, axis), axis=axis)
    if initial is None:
        return res
    if initial != 0:
        raise ValueError("initial must be None or 0")
    shape = list(res.shape)
    shape[axis] = 1
    return np.concatenate((np.zeros(shape, dtype=res.dtype), res), axis=axis)

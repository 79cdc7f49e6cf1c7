"""Resample: uneven host-polled samples onto a uniform grid (the paper's Sec. 9 remedy).

Interpolation by :func:`numpy.interp` (``linear``), :class:`scipy.interpolate.PchipInterpolator`
(``pchip``, shape-preserving) or :class:`scipy.interpolate.CubicSpline` (``cubic``). The grid
runs on the host clock from the first to the last sample at ``rate`` Hz. Grid points inside a gap
between samples longer than ``max_gap_ms`` are not bridged: their values are NaN and ``gap`` is
True. A channel whose reading lags its stamp by d ms (``delays_ms``) is read at grid + d, so that
every channel of a grid point stands for the same instant; grid points whose shifted time falls
past the last sample are NaN and flagged as gaps.
"""

from __future__ import annotations

import numpy as np
import pandas as pd
from scipy.interpolate import CubicSpline, PchipInterpolator

METHODS = ("linear", "pchip", "cubic")


def interpolate(t: np.ndarray, y: np.ndarray, tq: np.ndarray, method: str) -> np.ndarray:
    """Values of the samples (t, y) at times tq by ``method``."""
    if method == "linear":
        return np.interp(tq, t, y)
    if method == "pchip":
        return PchipInterpolator(t, y, extrapolate=False)(tq)
    if method == "cubic":
        return CubicSpline(t, y, extrapolate=False)(tq)
    raise ValueError(f"unknown interpolation {method!r}; choose one of {', '.join(METHODS)}")


#: the fewest records a run is interpolated from (a cubic spline needs four)
MIN_SAMPLES = 4


def resample(
    parsed: pd.DataFrame, rate: float, method: str, max_gap_ms: float, delays_ms: dict[str, float] | None = None
) -> pd.DataFrame:
    """The parsed run on a uniform grid: ``time_ms`` (host), ``t`` [s], the channels, ``gap``.
    A run of fewer than :data:`MIN_SAMPLES` records (an aborted run) has an empty grid: it holds
    no cycle, and segmentation leaves it out."""
    t_ms = parsed["time_ms"].to_numpy(float)
    if t_ms.size < MIN_SAMPLES:
        columns = [c for c in parsed.columns if c not in ("time_ms", "t")]
        empty = {c: np.empty(0) for c in ("time_ms", "t", *columns)}
        return pd.DataFrame({**empty, "gap": np.empty(0, dtype=bool)})
    step = 1000.0 / float(rate)
    grid = t_ms[0] + step * np.arange(int(np.floor((t_ms[-1] - t_ms[0]) / step)) + 1)
    # a grid point lies in a gap if the raw interval around it is longer than the limit
    idx = np.clip(np.searchsorted(t_ms, grid, side="right") - 1, 0, t_ms.size - 2)
    gap = (t_ms[idx + 1] - t_ms[idx]) > max_gap_ms
    delays_ms = delays_ms or {}
    gap |= grid + max(delays_ms.values(), default=0.0) > t_ms[-1]
    out = {"time_ms": grid, "t": (grid - t_ms[0]) / 1000.0}
    for col in parsed.columns:
        if col in ("time_ms", "t"):
            continue
        at = np.minimum(grid + delays_ms.get(col, 0.0), t_ms[-1])
        y = interpolate(t_ms, parsed[col].to_numpy(float), at, method)
        y[gap] = np.nan
        out[col] = y
    out["gap"] = gap
    return pd.DataFrame(out)

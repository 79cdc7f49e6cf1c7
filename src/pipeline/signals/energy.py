"""Experimental energy per axis and cycle (Eq. 14, 15, 17; Table V's |POWER| and |ENERGY|).

For every run holding both theta'_i and tau_i of an axis and every complete cycle of it:

* ``eq17_raw``: the paper's Eq. 17 on the raw, uneven samples inside the cycle,
  E = sum_j tau_j theta'_j (t_j - t_{j-1}), and the same with |tau theta'|;
* ``resampled``: the trapezoid rule on the resampled uniform grid.

The power and cumulative energy curves (Eq. 14, 15) of the resampled signal, per cycle, go to a
second table.
"""

from __future__ import annotations

import numpy as np
import pandas as pd
from scipy.special import stdtrit  # Student t quantile (scipy.stats costs a second to import)

from ..model.quadrature import cumulative_trapezoid, trapezoid

METHODS = ("eq17_raw", "resampled")


def axes_with_power(frame: pd.DataFrame) -> list[int]:
    """The joints whose velocity and torque the table holds both (their power can be formed)."""
    return [j for j in (1, 2, 3) if f"velocity_{j}" in frame and f"torque_{j}" in frame]


def eq17(time_ms: np.ndarray, power: np.ndarray, start_ms: float, end_ms: float) -> tuple[float, float]:
    """Eq. 17 over the samples inside [start, end): sum of P_j (t_j - t_{j-1})."""
    idx = np.flatnonzero((time_ms >= start_ms) & (time_ms < end_ms))
    idx = idx[idx > 0]
    dt = (time_ms[idx] - time_ms[idx - 1]) / 1000.0
    return float(np.sum(power[idx] * dt)), float(np.sum(np.abs(power[idx]) * dt))


def run_energy(
    run: str, parsed: pd.DataFrame, resampled: pd.DataFrame, cycles: pd.DataFrame
) -> tuple[pd.DataFrame, pd.DataFrame]:
    """(energy rows, power-curve rows) of one run."""
    rows, curves = [], []
    t_raw = parsed["time_ms"].to_numpy(float)
    t_res = resampled["time_ms"].to_numpy(float)
    for axis in axes_with_power(parsed):
        p_raw = (parsed[f"velocity_{axis}"] * parsed[f"torque_{axis}"]).to_numpy(float)
        p_res = (resampled[f"velocity_{axis}"] * resampled[f"torque_{axis}"]).to_numpy(float)
        for c in cycles[cycles["complete"]].itertuples():
            e_raw, e_raw_abs = eq17(t_raw, p_raw, c.start_ms, c.end_ms)
            w = (t_res >= c.start_ms) & (t_res < c.end_ms)
            ts = (t_res[w] - c.clock_ms) / 1000.0  # the phase on the cycle clock
            ok = bool(w.sum() >= 2 and np.isfinite(p_res[w]).all())
            e_res = float(trapezoid(p_res[w], ts)) if ok else np.nan
            e_res_abs = float(trapezoid(np.abs(p_res[w]), ts)) if ok else np.nan
            for method, e, ea in (("eq17_raw", e_raw, e_raw_abs), ("resampled", e_res, e_res_abs)):
                rows.append(
                    {
                        "run": run,
                        "cycle": int(c.cycle),
                        "axis": axis,
                        "method": method,
                        "energy": e,
                        "energy_abs": ea,
                        "start_ms": c.start_ms,
                        "end_ms": c.end_ms,
                        "gap_free": ok,
                    }
                )
            if ok:
                curves.append(
                    pd.DataFrame(
                        {
                            "run": run,
                            "cycle": int(c.cycle),
                            "axis": axis,
                            "phase": ts,
                            "power": p_res[w],
                            "energy": cumulative_trapezoid(p_res[w], ts, initial=0.0),
                            "energy_abs": cumulative_trapezoid(np.abs(p_res[w]), ts, initial=0.0),
                        }
                    )
                )
    energy = pd.DataFrame(
        rows, columns=["run", "cycle", "axis", "method", "energy", "energy_abs", "start_ms", "end_ms", "gap_free"]
    )
    power = (
        pd.concat(curves, ignore_index=True)
        if curves
        else pd.DataFrame(columns=["run", "cycle", "axis", "phase", "power", "energy", "energy_abs"])
    )
    return energy, power


def mean_half_width(values: np.ndarray) -> float:
    """95 % half-width of the mean of ``values`` (Student t, n - 1 degrees of freedom; NaN below two)."""
    n = values.size
    return float(stdtrit(n - 1, 0.975) * values.std(ddof=1) / np.sqrt(n)) if n > 1 else np.nan


def energy_summary(energy: pd.DataFrame) -> pd.DataFrame:
    """energy_summary.parquet: per axis and method, over every counted cycle of every run, the
    number of cycles and the mean, standard deviation and 95 % interval of the mean of |E| [J]
    (Student t, cycles - 1 degrees of freedom; NaN below two cycles)."""
    rows = []
    for (axis, method), d in energy[energy.gap_free.astype(bool)].groupby(["axis", "method"]):
        x = d.energy_abs.to_numpy(float)
        x = x[np.isfinite(x)]
        n = x.size
        mean = float(x.mean()) if n else np.nan
        std = float(x.std(ddof=1)) if n > 1 else np.nan
        half = mean_half_width(x)
        rows.append(
            {
                "axis": int(axis),
                "method": method,
                "cycles": n,
                "mean": mean,
                "std": std,
                "ci_low": mean - half,
                "ci_high": mean + half,
            }
        )
    return pd.DataFrame(rows, columns=["axis", "method", "cycles", "mean", "std", "ci_low", "ci_high"])

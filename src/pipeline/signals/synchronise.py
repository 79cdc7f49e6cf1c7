"""Synchronise: the runs of a session on one cycle clock (Sec. 6's four-signal limit).

Segmentation puts every run on its own cycle clock. Here each run's mean cycle (the average of its
complete cycles on a common phase grid) is cross-correlated with every other run's on each signal
the two share (:mod:`pipeline.signals.correlation`, circular over the cycle, a parabola through
the peak for sub-sample lags); the per-run clock offsets then follow by least squares over all pairs
(:func:`numpy.linalg.lstsq`, the first run fixed at 0). Only the kinematic signals (velocity,
position) are aligned on when they connect every run: the torque's shape changes with the
friction's drift between runs, which biased the offsets by up to 2.3 ms on the simulated rig
(0.7 ms on velocities alone); torques are used when a run shares no kinematic signal. Shifting
each run's phase by its offset puts tau_i and theta'_i of every axis on the same time base.

Output (long): ``signal, run, cycle, phase, value`` on the phase grid for every complete cycle,
plus mean-cycle rows (``cycle = 0``) with ``spread`` = the standard deviation across cycles.
"""

from __future__ import annotations

from itertools import combinations

import numpy as np
import pandas as pd

from ..errors import SyncError
from .correlation import correlate_valid
from .segment import parabolic_peak

__all__ = ["SyncError", "circular_lag", "cycle_matrix", "signal_columns", "synchronise"]


SIGNAL_COLUMNS = ("position", "velocity", "torque")
KINEMATIC = ("position", "velocity")


def signal_columns(frame: pd.DataFrame) -> list[str]:
    """The signal columns of a table (``velocity_2``, ``torque_1``, ...)."""
    return [c for c in frame.columns if c.split("_")[0] in SIGNAL_COLUMNS and c.rsplit("_", 1)[-1].isdigit()]


def cycle_matrix(
    samples: pd.DataFrame, cycles: pd.DataFrame, column: str, phase: np.ndarray
) -> tuple[np.ndarray, np.ndarray]:
    """(complete cycle numbers, values (n_cycles, n_phase)) of one signal, interpolated on ``phase``."""
    rows, numbers = [], []
    t_ms = samples["time_ms"].to_numpy(float)
    y = samples[column].to_numpy(float)
    for c in cycles[cycles["complete"]].itertuples():
        rows.append(np.interp(c.clock_ms + 1000.0 * phase, t_ms, y))
        numbers.append(c.cycle)
    return np.array(numbers, dtype=np.int64), np.array(rows).reshape(len(rows), phase.size)


def circular_lag(a: np.ndarray, b: np.ndarray, step: float, max_lag: float) -> tuple[float, float]:
    """Lag [s] by which b trails a (b(t) ~ a(t - lag)) and the normalised peak correlation."""
    a = a - a.mean()
    b = b - b.mean()
    n = a.size
    c = correlate_valid(np.concatenate([b, b]), a)[:n]  # c[k] = sum a[j] b[j + k]
    lags = np.arange(n)
    lags = np.where(lags > n // 2, lags - n, lags)
    allowed = np.abs(lags) * step <= max_lag
    c_masked = np.where(allowed, c, -np.inf)
    k = int(np.argmax(c_masked))
    # parabola on the circular neighbourhood
    window = np.array([c[(k - 1) % n], c[k], c[(k + 1) % n]])
    frac = parabolic_peak(window, 1) - 1.0
    norm = np.sqrt((a @ a) * (b @ b))
    return (lags[k] + frac) * step, float(c[k] / norm) if norm > 0 else 0.0


#: ``aligned_on`` of a run left out of the synchronisation
NO_COMPLETE_CYCLE = "left out: no complete cycle"


def synchronise(
    runs: dict[str, tuple[pd.DataFrame, pd.DataFrame]],
    period: float,
    step: float,
    max_lag: float,
    source: str = "session",
    reasons: dict[str, str] | None = None,
) -> tuple[pd.DataFrame, pd.DataFrame]:
    """Runs ``{name: (samples, cycles)}`` -> (synced long table, per-run offsets table). A run
    without a complete cycle (a log shorter than a cycle and its rests, an aborted run) is left
    out: its offset is NaN, ``aligned_on`` says why; with no run left the session is refused,
    naming each run with its reason from ``reasons`` (segmentation's) where given."""
    names = sorted(name for name, (_, cycles) in runs.items() if cycles["complete"].any())
    left_out = sorted(set(runs) - set(names))
    if not names:
        by_reason: dict[str, list[str]] = {}  # runs of one reason named together
        for r in left_out:
            by_reason.setdefault((reasons or {}).get(r, ""), []).append(r)
        why = [", ".join(rs) + (f": {reason}" if reason else "") for reason, rs in by_reason.items()]
        raise SyncError(f"{source}: no run has a complete cycle to synchronise ({'; '.join(why)})")
    phase = np.arange(int(round(period / step))) * step
    means: dict[str, dict[str, np.ndarray]] = {}
    per_cycle: dict[str, dict[str, tuple[np.ndarray, np.ndarray]]] = {}
    for name in names:
        samples, cycles = runs[name]
        per_cycle[name] = {col: cycle_matrix(samples, cycles, col, phase) for col in signal_columns(samples)}
        means[name] = {col: np.nanmean(m, axis=0) for col, (_, m) in per_cycle[name].items()}
    # pairwise lags on shared signals -> least squares offsets; the motion's own signals first
    # (velocity and position: the same shape in every run), the torques only where those leave a
    # run unconnected (their shape drifts with the friction from run to run and biases the lag)
    eqs, rhs, weights = _pair_lags(names, means, KINEMATIC, step, max_lag)
    aligned_on = "kinematic"
    if _unconnected(eqs, names):
        eqs, rhs, weights = _pair_lags(names, means, SIGNAL_COLUMNS, step, max_lag)
        aligned_on = "all"
    missing = _unconnected(eqs, names)
    if missing:
        raise SyncError(f"{source}: {missing[0]} shares no signal with the other runs to align on")
    A = np.array(eqs).reshape(-1, len(names))
    offsets = np.zeros(len(names))
    if len(eqs):
        w = np.sqrt(np.array(weights))
        A_fix = np.vstack([A * w[:, None], np.eye(len(names))[:1]])
        b_fix = np.concatenate([np.array(rhs) * w, [0.0]])
        offsets = np.linalg.lstsq(A_fix, b_fix, rcond=None)[0]
    # resample every run's cycles on the common clock: a run that trails by o is read at phase + o
    frames = []
    for name, off in zip(names, offsets):
        samples, cycles = runs[name]
        shifted = cycles.copy()
        shifted["clock_ms"] = shifted["clock_ms"] + 1000.0 * off
        for col in signal_columns(samples):
            numbers, mat = cycle_matrix(samples, shifted, col, phase)
            for num, row in zip(numbers, mat):
                frames.append(
                    pd.DataFrame(
                        {"signal": col, "run": name, "cycle": num, "phase": phase, "value": row, "spread": np.nan}
                    )
                )
    synced = pd.concat(frames, ignore_index=True)
    mean = synced.groupby(["signal", "phase"], sort=True)["value"].agg(["mean", "std"]).reset_index()
    mean_rows = pd.DataFrame(
        {
            "signal": mean["signal"],
            "run": "mean",
            "cycle": 0,
            "phase": mean["phase"],
            "value": mean["mean"],
            "spread": mean["std"],
        }
    )
    synced = pd.concat([synced, mean_rows], ignore_index=True)
    offsets_table = pd.DataFrame(
        {
            "run": names + left_out,
            "offset_s": np.concatenate([offsets, np.full(len(left_out), np.nan)]),
            "aligned_on": [aligned_on] * len(names) + [NO_COMPLETE_CYCLE] * len(left_out),
        }
    )
    return synced, offsets_table


def _pair_lags(names: list[str], means: dict, kinds: tuple[str, ...], step: float, max_lag: float):
    """One equation offset[b] - offset[a] = lag per pair of runs and shared signal of ``kinds``
    whose mean cycles correlate (>= 0.5); (rows, lags, correlations)."""
    eqs, rhs, weights = [], [], []
    for a, b in combinations(range(len(names)), 2):
        shared = sorted(c for c in set(means[names[a]]) & set(means[names[b]]) if c.split("_")[0] in kinds)
        for col in shared:
            lag, corr = circular_lag(means[names[a]][col], means[names[b]][col], step, max_lag)
            if corr < 0.5:
                continue
            row = np.zeros(len(names))
            row[b], row[a] = 1.0, -1.0
            eqs.append(row)
            rhs.append(lag)
            weights.append(corr)
    return eqs, rhs, weights


def _unconnected(eqs: list[np.ndarray], names: list[str]) -> list[str]:
    """The runs that the equations do not connect to the first run."""
    graph = {0}
    changed = True
    while changed:
        changed = False
        for row in eqs:
            i, j = np.flatnonzero(row)
            if (i in graph) != (j in graph):
                graph |= {i, j}
                changed = True
    return [names[i] for i in range(len(names)) if i not in graph]

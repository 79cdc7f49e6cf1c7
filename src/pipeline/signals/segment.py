"""Segment: find the cycles of a run from its own signals (no knowledge of the true start).

The session's trajectory gives the *planned* joint velocities of one cycle (a template, not the
start time, nor the program the robot really ran). The run's velocity channels are
cross-correlated with that template (:mod:`pipeline.signals.correlation`); each complete cycle is
a peak of the normalised correlation, at least 0.8 of a cycle from a higher one. The template finds
the cycles; the data place their edges: in each cycle the measured start of motion (the first
rest-to-motion transition near where the template puts it, extrapolated back to zero speed) and
the end of its motion (the last motion-to-rest transition before the next cycle's start). A
cycle's edges lie at rest, halfway between one cycle's end of motion and the next one's start, so
that where exactly they fall moves no energy between cycles. A path with no rest keeps the
template's boundaries. A line through the starts of motion gives the period (host-clock drift
included). The cycle clock (``clock_ms``, the phase zero) is the template's alignment, shifted so
that the run's measured starts of motion stand, on the median, where the plan's does.

Per sample: ``cycle`` (0 outside any cycle) and ``phase`` [s] on the cycle clock. Per cycle: the
edges ``start_ms``, ``end_ms`` (host clock), ``clock_ms``, ``motion_start_ms``, ``motion_end_ms``,
``complete`` (the log holds the cycle's whole motion, and its rest before and after) and
``quality`` (the normalised correlation with the template, 1 = identical shape).
"""

from __future__ import annotations

import numpy as np
import pandas as pd

from ..errors import SegmentError
from .correlation import correlate_valid, separated_peaks
from .motion_events import (
    DEAD_BAND_STEPS,
    MIN_REST,
    REST_FRACTION,
    activity,
    align_events,
    motion_intervals,
    reading_resolution,
)

__all__ = ["SegmentError", "normalised_correlation", "parabolic_peak", "segment"]


def parabolic_peak(y: np.ndarray, i: int) -> float:
    """Sub-sample position of the maximum of y near index i (parabola through i-1, i, i+1)."""
    if i <= 0 or i >= y.size - 1:
        return float(i)
    a, b, c = y[i - 1], y[i], y[i + 1]
    den = a - 2.0 * b + c
    return float(i) if den == 0 else i + 0.5 * (a - c) / den


def normalised_correlation(signal: np.ndarray, template: np.ndarray) -> np.ndarray:
    """Pearson correlation of every full-length window of ``signal`` (n, k) with ``template``
    (m, k), summed over the k channels: (n - m + 1,) values in [-1, 1]."""
    m = template.shape[0]
    tz = template - template.mean(axis=0)
    num = np.zeros(signal.shape[0] - m + 1)
    den_s = np.zeros_like(num)
    den_t = 0.0
    ones = np.ones(m)
    for k in range(signal.shape[1]):
        s = signal[:, k]
        num += correlate_valid(s, tz[:, k])
        win_sum = correlate_valid(s, ones)
        win_sq = correlate_valid(s * s, ones)
        den_s += np.maximum(win_sq - win_sum**2 / m, 0.0)
        den_t += float(tz[:, k] @ tz[:, k])
    den = np.sqrt(den_s * den_t)
    return np.divide(num, den, out=np.zeros_like(num), where=den > 1e-12 * max(den.max(), 1e-300))


def _fitted_template(
    sig: np.ndarray, tmpl: np.ndarray, every: np.ndarray, min_quality: float
) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """The templates (of the run's channels ``tmpl``, of every joint ``every``) and the run's
    normalised correlation with the first: the plan as it is or, where nothing in the run
    correlates with it to ``min_quality`` (a program faster or slower than the plan), the plan run
    at the speed of :data:`STRETCHES` that correlates best."""
    corr = normalised_correlation(sig, tmpl)
    if corr.max() < min_quality:
        stretch = max(STRETCHES, key=lambda f: normalised_correlation(sig, stretched(tmpl, f)).max())
        tmpl, every = stretched(tmpl, stretch), stretched(every, stretch)
        corr = normalised_correlation(sig, tmpl)
    return tmpl, every, corr


def _no_cycle(source: str, raw: np.ndarray, corr: np.ndarray, min_quality: float) -> SegmentError:
    """The refusal of a run in which no window correlates with the template to ``min_quality``;
    where polling gaps take up more than a tenth of the log (``raw``: NaN in them), it says so."""
    gaps = float(np.mean(~np.isfinite(raw).all(axis=1)))
    hint = (
        f"; {100 * gaps:.0f} % of the log lies in polling gaps longer than signal.max_gap_ms: a slower logger "
        "needs a larger max_gap_ms"
        if gaps > 0.1
        else ""
    )
    return SegmentError(
        f"{source}: no cycle found (best correlation with the planned cycle {corr.max():.2f} < {min_quality}){hint}"
    )


def _candidate_cycles(
    t_ms: np.ndarray,
    act: np.ndarray,
    found: tuple[np.ndarray, np.ndarray, np.ndarray],
    clock: tuple[float, float],
    motion: tuple[float, float],
) -> pd.DataFrame:
    """The cycles to place, in order (``template_ms``, ``quality``, ``k``: the template's start [ms],
    its correlation, the cycle's number on the fitted ``clock``, (intercept, slope) [ms]): those the
    template ``found`` (starts, qualities, numbers), and the cycles the log holds part of (``act``:
    its activity) that it did not find. ``motion``: the plan's motion (start, end) in a cycle [ms]."""
    starts, quality, k = found
    intercept, slope = clock
    # an incomplete cycle before or after the found ones where the log holds part of its motion
    rows = []
    for kk in (k[0] - 1, k[-1] + 1):
        s0 = intercept + slope * kk
        lo, hi = max(s0 + motion[0], t_ms[0]), min(s0 + motion[1], t_ms[-1])
        inside = (t_ms >= lo) & (t_ms <= hi)
        if hi > lo and inside.any() and np.nanmax(act[inside], initial=0.0) > 5 * REST_FRACTION:
            rows.append({"template_ms": s0, "quality": np.nan, "k": kk})
    for s_, q, kk in zip(starts, quality, k):
        rows.append({"template_ms": s_, "quality": q, "k": kk})
    # a cycle between two found ones that the template missed (a polling gap in it, a move of its
    # own timing): where the fitted clock puts it, for the data to place or refuse
    for kk in sorted(set(np.arange(k[0] + 1, k[-1])) - set(k)):
        rows.append({"template_ms": intercept + slope * kk, "quality": np.nan, "k": kk})
    return pd.DataFrame(rows).sort_values("k").reset_index(drop=True)


def _mark_incomplete(cycles: pd.DataFrame, t_ms: np.ndarray, period_ms: float) -> None:
    """Clear (in place) ``complete`` of each placed cycle that the log (times ``t_ms``) does not
    hold whole, whose edges are not about a period apart or that shares samples with another."""
    # the log holds the cycle whole, its motion and the rests around it (a resting joint still
    # spends energy holding its position)
    cycles["complete"] &= (cycles["start_ms"] >= t_ms[0]) & (cycles["end_ms"] <= t_ms[-1])
    length = (cycles["end_ms"] - cycles["start_ms"]) / period_ms
    cycles["complete"] &= (length > 0.5) & (length < 1.5)  # a cycle's edges about a period apart
    # no two cycles share a sample: one whose window reaches into a neighbour's misplaced an edge
    # (a joint so slow that its motion reads as rest in parts, a single coarse channel)
    cycles["complete"] &= ~overlapping(cycles["start_ms"].to_numpy(float), cycles["end_ms"].to_numpy(float))
    if cycles["motion_start_ms"].isna().all():  # no rest: the template's own cycles only
        cycles["complete"] &= cycles["quality"].notna()


def _on_cycles(resampled: pd.DataFrame, t_ms: np.ndarray, cycles: pd.DataFrame) -> pd.DataFrame:
    """The resampled run (sample times ``t_ms``) with, per sample, its ``cycle`` (0 outside any)
    and ``phase`` [s] on the cycle clock."""
    cyc = np.zeros(t_ms.size, dtype=np.int64)
    phase = np.full(t_ms.size, np.nan)
    for row in cycles.itertuples():
        inside = (t_ms >= row.start_ms) & (t_ms < row.end_ms)
        cyc[inside] = row.cycle
        phase[inside] = (t_ms[inside] - row.clock_ms) / 1000.0
    samples = resampled.copy()
    samples["cycle"] = cyc
    samples["phase"] = phase
    return samples


def segment(
    resampled: pd.DataFrame,
    template: dict[int, np.ndarray],
    period: float,
    min_quality: float = 0.8,
    source: str = "run",
    parsed: pd.DataFrame | None = None,
    delays_ms: dict[str, float] | None = None,
) -> tuple[pd.DataFrame, pd.DataFrame]:
    """Cycles of one run. ``template`` maps joint (1-3) to the planned velocity over one cycle,
    sampled at the run's grid step; ``period`` is the planned cycle time [s]. ``parsed``: the
    run's raw samples (their velocity channels read ``delays_ms`` late), on which the starts and
    ends of motion are placed; without it, on the resampled grid."""
    cols = [f"velocity_{j}" for j in sorted(template) if f"velocity_{j}" in resampled]
    if not cols:
        raise SegmentError(f"{source}: no velocity channel to find the cycles on")
    t_ms = resampled["time_ms"].to_numpy(float)
    if t_ms.size < 2:
        records = "" if parsed is None else f" of {len(parsed)} record{'s' * (len(parsed) != 1)}"
        raise SegmentError(f"{source}: the log{records} is too short to hold a cycle ({period:g} s)")
    step_ms = float(np.median(np.diff(t_ms)))
    raw = resampled[cols].to_numpy(float)
    sig = np.nan_to_num(raw)
    tmpl = np.stack([template[int(c.rsplit("_", 1)[1])] for c in cols], axis=1)
    m = tmpl.shape[0]
    if sig.shape[0] < m:
        raise SegmentError(
            f"{source}: the log ({sig.shape[0] * step_ms / 1000:.1f} s) is shorter than one cycle ({period:g} s)"
        )
    every = np.stack([template[j] for j in sorted(template)], axis=1)
    tmpl, every, corr = _fitted_template(sig, tmpl, every, min_quality)
    peaks, quality = separated_peaks(corr, height=min_quality, distance=max(1, int(0.8 * m)))
    if peaks.size == 0:
        raise _no_cycle(source, raw, corr, min_quality)
    starts = np.array([t_ms[0] + parabolic_peak(corr, int(p)) * step_ms for p in peaks])
    k = np.rint((starts - starts[0]) / (period * 1000.0)) if starts.size >= 2 else np.zeros(1)
    slope, intercept = np.polyfit(k, starts, 1) if starts.size >= 2 else (period * 1000.0, starts[0])
    # the plan's motion inside its cycle, and the run's own motions
    move_lo, move_hi = plan_motion(tmpl, step_ms)
    # the plan's rest around a cycle's motion, of every joint (what the log may not show)
    all_lo, all_hi = plan_motion(every, step_ms)
    floor = dead_bands(parsed if parsed is not None else resampled, cols)
    act = activity(np.abs(sig), floor)
    act[~np.isfinite(raw).all(axis=1)] = np.nan  # polling gaps: neither rest nor motion
    motions = motion_intervals(t_ms, act, 1000.0 * MIN_REST)
    motions = placed_on_all_cycles(motions, joint_samples(resampled, parsed, cols, delays_ms, floor), intercept, slope)
    cycles = _candidate_cycles(t_ms, act, (starts, quality, k), (intercept, slope), (move_lo, move_hi))
    _place_by_motion(cycles, motions, (move_lo, move_hi), (all_lo, all_hi), slope)
    _mark_incomplete(cycles, t_ms, slope)
    slope = transition_period(motions, cycles["clock_ms"].to_numpy(), slope)
    cycles.insert(0, "cycle", np.arange(1, len(cycles) + 1))
    cycles["period_s"] = slope / 1000.0
    moving_joints = [c.rsplit("_", 1)[1] for c, peak in zip(cols, np.percentile(np.abs(sig), 99.5, axis=0)) if peak > 0]
    cycles["joints"] = ",".join(moving_joints)  # the joints whose motion placed the edges
    columns = "cycle start_ms end_ms clock_ms motion_start_ms motion_end_ms quality complete period_s joints"
    cycles = cycles[columns.split()]
    return _on_cycles(resampled, t_ms, cycles), cycles


def event_labels(times: np.ndarray, ref: float, period_ms: float) -> tuple[np.ndarray, np.ndarray]:
    """(cycle index, event label) of each of ``times`` [ms] (finite): the same event of its cycle
    is at the same phase from ``ref``, within 0.1 s, every ``period_ms``."""
    k = np.floor((times - ref) / period_ms + 0.02)
    ph = times - ref - k * period_ms
    order = np.argsort(ph)
    event = np.zeros(times.size, dtype=int)
    event[order] = np.concatenate([[0], np.cumsum(np.diff(ph[order]) > 100.0)]) if times.size else []
    return k, event


def placed_on_all_cycles(motions: np.ndarray, samples: list, ref: float, period_ms: float) -> np.ndarray:
    """``motions`` (m, 2) with every start and end that recurs in three cycles or more placed on
    the samples of all its occurrences (:func:`pipeline.signals.motion_events.align_events`, per
    joint; a start is the earliest joint's, an end the latest's). ``samples``: per logged joint
    (instants [ms], activity)."""
    out = motions.copy()
    if not samples:  # no joint's activity to place the events on (a joint that barely moves)
        return out
    for col, direction in ((0, +1), (1, -1)):
        idx = np.flatnonzero(np.isfinite(motions[:, col]))
        k, event = event_labels(motions[idx, col], ref, period_ms)
        for label in np.unique(event):
            sel = idx[event == label]
            if sel.size < 3 or np.unique(k[event == label]).size < sel.size:
                continue
            joints = np.array([align_events(t, a, motions[sel, col], direction) for t, a in samples])
            found = np.isfinite(joints).any(axis=0)
            pick = np.nanmin if direction > 0 else np.nanmax
            out[sel[found], col] = pick(joints[:, found], axis=0)
    return out


def overlapping(start: np.ndarray, end: np.ndarray) -> np.ndarray:
    """Per window [start, end) (in time order) whether it reaches into the one before or after it."""
    into_next = np.zeros(start.size, bool)
    into_next[:-1] = end[:-1] > start[1:] + 1e-6
    into_prev = np.zeros(start.size, bool)
    into_prev[1:] = start[1:] < end[:-1] - 1e-6
    return into_next | into_prev


def dead_bands(frame: pd.DataFrame, cols: list[str]) -> np.ndarray:
    """Per velocity channel the reading's dead band at rest: :data:`DEAD_BAND_STEPS` steps of its
    quantisation (:func:`pipeline.signals.motion_events.reading_resolution`, 0 if not quantised)."""
    return np.array([DEAD_BAND_STEPS * reading_resolution(frame[c].to_numpy(float)) for c in cols])


def joint_samples(
    resampled: pd.DataFrame,
    parsed: pd.DataFrame | None,
    cols: list[str],
    delays_ms: dict[str, float] | None,
    floor: np.ndarray | None = None,
) -> list[tuple[np.ndarray, np.ndarray]]:
    """Per velocity channel that moves: (instants [ms], its activity above the dead band ``floor``)
    of the raw samples (each channel's reading delay taken off its stamps), or of the resampled grid."""
    frame = parsed if parsed is not None else resampled
    delays = (delays_ms or {}) if parsed is not None else {}
    floor = np.zeros(len(cols)) if floor is None else floor
    out = []
    for c, f in zip(cols, floor, strict=True):
        v = np.abs(frame[c].to_numpy(float))
        keep = np.isfinite(v)
        if not keep.any():
            continue
        a = activity(v[keep][:, None], f)
        if a.shape[1]:
            out.append((frame["time_ms"].to_numpy(float)[keep] - delays.get(c, 0.0), a[:, 0]))
    return out


def transition_period(motions: np.ndarray, clocks: np.ndarray, period_ms: float) -> float:
    """The period [ms] through every start and end of motion the log holds: each is the same
    event of its cycle (:func:`event_labels`), repeated every period; least squares over one
    slope and one phase per event (move starts jitter on their own: all of them average)."""
    times = motions[np.isfinite(motions)]
    if times.size < 2 or not np.isfinite(clocks).any():
        return period_ms
    k, event = event_labels(times, float(clocks[np.isfinite(clocks)][0]), period_ms)
    counts = np.bincount(event)
    keep = counts[event] >= 2
    if keep.sum() < 2 or np.unique(k[keep]).size < 2:
        return period_ms
    ev = np.unique(event[keep], return_inverse=True)[1]
    design = np.column_stack([k[keep], np.eye(ev.max() + 1)[ev]])
    return float(np.linalg.lstsq(design, times[keep], rcond=None)[0][0])


#: how much slower (> 1) or faster the robot's program may run than the plan, when the plan's own
#: timing does not correlate with the log (its motion stretched in time, the cycle's length kept)
STRETCHES = (0.8, 0.85, 0.9, 0.95, 1.05, 1.1, 1.15, 1.2, 1.25)


def stretched(template: np.ndarray, factor: float) -> np.ndarray:
    """The planned cycle (m, k) with its motion ``factor`` times as long, from the cycle's start
    (speeds divided by ``factor``; beyond the motion the joints rest; m samples kept)."""
    m = template.shape[0]
    x = np.arange(m) / factor
    return (
        np.stack([np.interp(x, np.arange(m), template[:, c], right=0.0) for c in range(template.shape[1])], 1) / factor
    )


def plan_motion(template: np.ndarray, step_ms: float) -> tuple[float, float]:
    """[start, end] [ms] of the motion inside the planned cycle (found as in the data: zero speed
    extrapolated), 0 and the cycle's end where the plan moves at its edges."""
    t = step_ms * np.arange(template.shape[0])
    spans = motion_intervals(t, activity(np.abs(template)), 1000.0 * MIN_REST)
    if spans.size == 0:
        return 0.0, float(t[-1])
    lo, hi = spans[0, 0], spans[-1, 1]
    return (0.0 if np.isnan(lo) else max(float(lo), 0.0)), (float(t[-1]) if np.isnan(hi) else float(hi))


def _rest_before(motions: np.ndarray) -> np.ndarray:
    """The rest [ms] the log shows before each motion (the first: infinite, the log's start is no
    motion's end; NaN where a neighbour's edge is cut)."""
    return np.concatenate([[np.inf], motions[1:, 0] - motions[:-1, 1]]) if len(motions) else np.zeros(0)


def _first_motions(
    motions: np.ndarray, expected: np.ndarray, plan_length: float, period_ms: float, min_rest: float = 0.0
) -> tuple[np.ndarray, np.ndarray]:
    """Per cycle the index of its first motion and that motion's start (-1 and NaN: none): the
    motion that starts nearest ``expected`` within a tenth of a period, lasts at least 5 % of the
    plan's motion (a joint settling after a move is no start) and follows a rest of ``min_rest``
    [ms] at least (a dwell between two legs of a cycle is no rest between cycles); the first cycle
    of a log that starts inside motion and shows no such start takes the cut motion (begin NaN)."""
    n = expected.size
    begin = np.full(n, np.nan)
    first = np.full(n, -1)
    length = motions[:, 1] - motions[:, 0]
    usable = np.isfinite(motions[:, 0]) & ~(length < 0.05 * plan_length) & ~(_rest_before(motions) < min_rest)
    for i in range(n):
        near = np.where(usable, np.abs(np.nan_to_num(motions[:, 0], nan=np.inf) - expected[i]), np.inf)
        j = int(np.argmin(near)) if motions.size else -1
        if j >= 0 and near[j] <= 0.1 * period_ms:
            first[i], begin[i] = j, motions[j, 0]
        elif motions.size:  # the log starts inside this cycle's motion: its first motion ends there
            cut = np.flatnonzero(np.isnan(motions[:, 0]))
            if cut.size and i == 0:
                first[i] = cut[0]
    return first, begin


def _place_by_motion(cycles: pd.DataFrame, motions: np.ndarray, shown: tuple, plan: tuple, period_ms: float):
    """Edges, clock and motion of every cycle (in place): each cycle takes the run's motion that
    starts nearest to where the template puts the plan's start of motion (within a tenth of a
    period), up to the last motion that ends before the next cycle's; edges halfway in the rests.
    Without motions separated by rests (a path that never rests), the template's boundaries."""
    n = len(cycles)
    (move_lo, move_hi), (all_lo, all_hi) = shown, plan  # the plan's motion: of the logged joints, of all
    plan_rest = period_ms - (all_hi - all_lo)
    expected = cycles["template_ms"].to_numpy() + move_lo
    first, begin = _first_motions(motions, expected, move_hi - move_lo, period_ms)
    # matched again, so that a cycle the log begins inside cannot take a later leg of its own for
    # its start: a template of another program than the robot ran puts every start off by one bias
    # (the cross-correlation centres a longer or shorter motion), taken out; and a cycle's start
    # follows a rest like the others' starts do (half their median), not a dwell between legs
    bias = begin - expected
    rests = _rest_before(motions)[first[np.isfinite(begin)]]
    rests = rests[np.isfinite(rests)]
    if np.isfinite(bias).sum() >= 2:
        shifted = expected + float(np.nanmedian(bias))
        min_rest = 0.5 * float(np.median(rests)) if rests.size >= 2 else 0.0
        first, begin = _first_motions(motions, shifted, move_hi - move_lo, period_ms, min_rest)
    end = np.full(n, np.nan)
    for i in range(n):
        if first[i] < 0:
            continue
        stop = first[i + 1] if i + 1 < n and first[i + 1] >= 0 else len(motions)
        limit = (begin[i] if not np.isnan(begin[i]) else expected[i]) + period_ms * 1.05
        last = [j for j in range(first[i], stop) if np.nan_to_num(motions[j, 0], nan=-np.inf) < limit]
        end[i] = motions[last[-1], 1] if last else np.nan
    has_rest = bool(np.isfinite(begin).sum() >= 1 and np.isfinite(end).sum() >= 1)
    if not has_rest:
        cycles["start_ms"] = cycles["template_ms"]
        cycles["end_ms"] = cycles["template_ms"] + period_ms
        cycles["clock_ms"] = cycles["template_ms"]
        cycles["motion_start_ms"] = np.nan
        cycles["motion_end_ms"] = np.nan
        cycles["complete"] = True
        return
    shown_begin, shown_end = begin, end
    # the robot's motion: what the log shows, widened to the plan's motion of every joint around it
    # (a joint the run does not log may move before the logged ones start or after they stop)
    anchor = np.where(np.isfinite(begin), begin, end - (move_hi - move_lo))
    begin = np.where(np.isfinite(begin), np.minimum(begin, anchor - (move_lo - all_lo)), np.nan)
    end = np.where(np.isfinite(end), np.maximum(end, anchor + (all_hi - move_lo)), np.nan)
    # the first and the last edge: half the rest before (after) the motion, the plan's rest where
    # the robot seems to rest longer, the measured one where it rests less
    rests = begin[1:] - end[:-1]
    rests = rests[np.isfinite(rests)]
    half = 0.5 * min(plan_rest, rests.min() if rests.size else plan_rest)
    start = np.where(np.isfinite(begin), begin - half, np.nan)
    stop_ = np.where(np.isfinite(end), end + half, np.nan)
    for i in range(1, n):  # consecutive cycles share the edge in the rest between them
        if np.isfinite(end[i - 1]) and np.isfinite(begin[i]):
            start[i] = stop_[i - 1] = 0.5 * (end[i - 1] + begin[i])
    clock = np.where(np.isfinite(shown_begin), shown_begin - move_lo, shown_end - move_hi)
    clock = np.where(np.isfinite(clock), clock, cycles["template_ms"].to_numpy())
    cycles["start_ms"] = np.where(np.isfinite(start), start, clock + move_lo - half)
    cycles["end_ms"] = np.where(np.isfinite(stop_), stop_, clock + move_hi + half)
    # the phase zero: the template's alignment, which averages the whole cycle's shape (every
    # move's own jitter), moved as a whole so that the run's measured starts of motion stand where
    # the plan's does (the template of another program than the robot ran sits off by a bias)
    template = cycles["template_ms"].to_numpy()
    shift = shown_begin - move_lo - template
    cycles["clock_ms"] = template + (float(np.median(shift[np.isfinite(shift)])) if np.isfinite(shift).any() else 0.0)
    cycles["motion_start_ms"] = shown_begin
    cycles["motion_end_ms"] = shown_end
    cycles["complete"] = np.isfinite(begin) & np.isfinite(end)

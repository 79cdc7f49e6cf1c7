"""Where a run moves and rests: motions, their starts and ends, and a repeated event placed by
equivalent-time alignment over the cycles.

A joint rests while its speed is under :data:`REST_FRACTION` of its peak, and a motion starts (ends)
the instant its speed crosses that threshold (:func:`onset_time`). One cycle's samples are
~30 ms apart, too few near a start to see its shape; but every cycle repeats the same start at
another sampling phase, so the samples of all cycles around one event, each cycle shifted by its
own offset, trace the event's shape densely (equivalent-time sampling). :func:`align_events` finds
those offsets (each cycle against the others, least squares) and the crossing on the pooled
shape, so that each occurrence's time rests on all its samples, a polling gap at one of them
included.
"""

from __future__ import annotations

import numpy as np

#: a joint rests while its speed is below this fraction of its peak speed in the run
REST_FRACTION = 0.02
#: a reading is quantised when this share of its values are whole multiples of its least step
QUANTISED_SHARE = 0.99
#: steps of a quantised reading taken for the servo's flicker at rest (a dither of one count
#: either side, read as a difference over the servo period)
DEAD_BAND_STEPS = 2.0
#: the least rest [s] between two motions for a boundary to lie in it
MIN_REST = 0.1
#: the samples around an event that place it [ms]: (before, after) a start; mirrored for an end
EVENT_WINDOW_MS = (100.0, 500.0)
#: the pooled shape's smoothing bandwidth [ms] at the least (else the span of two pooled samples)
SMOOTH_MIN_MS = 2.0
#: how often every occurrence is fitted again to the others (their shape sharpens each time)
ALIGN_PASSES = 2
#: the largest shift [ms] of one occurrence against the others' pooled shape
MAX_SHIFT_MS = 60.0


def runs_of(mask: np.ndarray) -> np.ndarray:
    """(start, stop) index pairs of the runs of True in ``mask`` (stop exclusive)."""
    d = np.diff(np.concatenate([[0], mask.astype(np.int8), [0]]))
    return np.stack([np.flatnonzero(d == 1), np.flatnonzero(d == -1)], 1)


def reading_resolution(values: np.ndarray, tolerance: float = 1e-3) -> float:
    """The step of a quantised reading (a drive's velocity as a count difference per servo
    period: every value a whole multiple of it), 0 for a reading that is not quantised: the
    least nonzero |value|, if at least :data:`QUANTISED_SHARE` of the values lie within
    ``tolerance`` of one of its multiples (relative, for the export's rounding of each value)."""
    v = np.abs(np.asarray(values, float))
    v = v[np.isfinite(v)]
    nonzero = v[v > 0]
    if nonzero.size < 10:
        return 0.0
    q = float(nonzero.min())
    ratio = v / q
    on_grid = np.abs(ratio - np.rint(ratio)) <= tolerance * np.maximum(1.0, ratio)
    return q if on_grid.mean() >= QUANTISED_SHARE else 0.0


def activity(speeds: np.ndarray, floor: np.ndarray | float = 0.0) -> np.ndarray:
    """Each joint's speed relative to its peak speed in the run, 0 within its reading's dead band
    ``floor`` (k,): ``speeds`` (n, k) absolute joint speeds -> (n, k'); a joint that does not move
    in the run (peak at or under its floor) is left out. The dead band (:data:`DEAD_BAND_STEPS`
    steps of a quantised reading, :func:`reading_resolution`) keeps a servo's flicker of a count
    at rest from reading as motion where a step is a few per cent of the peak (an 8000-count
    encoder differenced per 2 ms: 0.039 rad/s at the joint behind a 10:1 gear)."""
    peak = np.percentile(speeds, 99.5, axis=0)
    floor = np.broadcast_to(np.asarray(floor, float), peak.shape)
    use = peak > floor
    return np.where(speeds[:, use] > floor[use], speeds[:, use], 0.0) / peak[use]


def motion_intervals(t_ms: np.ndarray, act: np.ndarray, min_rest_ms: float) -> np.ndarray:
    """(start, end) [ms] of each motion (some joint faster than :data:`REST_FRACTION` of its peak),
    the rests between them at least ``min_rest_ms`` long; a start (end) that the log cuts is NaN.
    ``act``: :func:`activity` (n, k). Each start (end) is the earliest (latest) over the joints
    that move there of the joint's own crossing of the threshold (:func:`onset_time`)."""
    if act.ndim == 1:
        act = act[:, None]
    known = np.isfinite(act).all(axis=1)
    moving = np.nan_to_num(act).max(axis=1) > REST_FRACTION if act.shape[1] else np.zeros(t_ms.size, bool)
    for a, b in runs_of(~known):  # a polling gap is a motion if the log moves on either side of it
        moving[a:b] = (a > 0 and moving[a - 1]) or (b < moving.size and moving[b])
    act = np.nan_to_num(act)
    rest = runs_of(~moving)
    step = float(np.median(np.diff(t_ms)))
    short = (rest[:, 1] - rest[:, 0]) * step < min_rest_ms
    inner = (rest[:, 0] > 0) & (rest[:, 1] < moving.size)
    for a, b in rest[short & inner]:
        moving[a:b] = True  # a short pause inside a motion
    spans = runs_of(moving)
    out = np.full((len(spans), 2), np.nan)
    reach = max(1, int(round(300.0 / step)))  # a joint starting up to 0.3 s after the first
    for i, (a, b) in enumerate(spans):
        if a > 0:
            out[i, 0] = min(
                onset_time(t_ms, act[:, c], j, +1, known) for c, j in _first_above(act, a, min(b - 1, a + reach), +1)
            )
        if b < moving.size:
            out[i, 1] = max(
                onset_time(t_ms, act[:, c], j, -1, known)
                for c, j in _first_above(act, b - 1, max(a, b - 1 - reach), -1)
            )
    return out


def _first_above(act: np.ndarray, i: int, stop: int, direction: int) -> list[tuple[int, int]]:
    """(joint, first index from ``i`` towards ``stop`` where that joint moves) of each joint that does."""
    found = []
    idx = np.arange(i, stop + direction, direction) if stop != i else np.array([i])
    for c in range(act.shape[1]):
        above = np.flatnonzero(act[idx, c] > REST_FRACTION)
        if above.size:
            found.append((c, int(idx[above[0]])))
    return found or [(int(np.argmax(act[i])), i)]


def onset_time(t_ms: np.ndarray, act: np.ndarray, i: int, direction: int, known: np.ndarray | None = None) -> float:
    """The instant the speed crosses :data:`REST_FRACTION` of its peak next to the moving sample
    ``i`` (+1: leaving rest, a start; -1: coming to rest, an end; ``i`` the first (last) sample of
    the motion above the threshold). Seen in the samples: a straight line through those between
    half and four times the threshold about the crossing (two or more), else through the two
    samples either side of it. One definition for every blend and foot: an extrapolated zero of
    speed depends on the law assumed for the foot (square-root or straight), and for a rounded
    foot (a joint held by friction, a servo's rounding) the two laws' zeros lie 16 ms apart.
    ``known`` (n,) False in a polling gap: a crossing a gap hides is extrapolated from the samples
    after (before) it, between 1 and 15 % of the peak, by a square-root law (a jerk-limited
    S-curve's or a cosine's foot) or a straight one (a trapezoid's), whichever fits better, and
    kept inside the gap."""
    prev = i - direction
    seen = 0 <= prev < act.size and (known is None or known[prev])
    if seen:
        lo_i, hi_i = i, i  # the samples near the threshold, contiguous about the crossing
        while 0 <= lo_i - direction < act.size and REST_FRACTION / 2 <= act[lo_i - direction] <= REST_FRACTION:
            lo_i -= direction
        while 0 <= hi_i + direction < act.size and REST_FRACTION <= act[hi_i + direction] <= 4 * REST_FRACTION:
            hi_i += direction
        idx = np.arange(min(lo_i, hi_i), max(lo_i, hi_i) + 1)
        if idx.size < 2:
            idx = np.sort(np.array([prev, i]))
        slope, icpt = np.polyfit(t_ms[idx], act[idx], 1)
        bound = sorted((float(t_ms[prev]), float(t_ms[i])))
        if slope == 0 or np.sign(slope) != direction:
            slope, icpt = np.polyfit(t_ms[[prev, i]], act[[prev, i]], 1)
        return float(np.clip((REST_FRACTION - icpt) / slope, *bound)) if slope else float(t_ms[i])
    gap = prev  # a gap (or the log's edge) hides the crossing: from its far side on
    while known is not None and 0 <= gap < act.size and not known[gap]:
        gap -= direction
    far = float(t_ms[min(max(gap, 0), act.size - 1)])
    j = i  # the samples up to 15 % of the peak, at most 0.3 s on
    while 0 <= j + direction < act.size and act[j] < 0.15 and abs(t_ms[j + direction] - t_ms[i]) <= 300.0:
        j += direction
    idx = np.arange(min(i, j), max(i, j) + 1)
    idx = idx[act[idx] >= 0.01]
    if idx.size < 3:
        return float(t_ms[i])
    t, y = t_ms[idx], act[idx]
    best, t0 = np.inf, float(t_ms[i])
    for power in (2.0, 1.0):  # v ~ (t - t0)^power near a rest: fit y^(1/power) linear in t
        z = y ** (1.0 / power)
        slope, icpt = np.polyfit(t, z, 1)
        if slope == 0 or np.sign(slope) != direction:
            continue
        resid = float(np.mean((slope * t + icpt - z) ** 2) / max(np.var(z), 1e-300))
        if resid < best:
            best, t0 = resid, (REST_FRACTION ** (1.0 / power) - icpt) / slope
    return float(np.clip(t0, *sorted((far, float(t_ms[i])))))


def _best_shift(tw: np.ndarray, aw: np.ndarray, x: np.ndarray, y: np.ndarray, lo: float, hi: float) -> float:
    """The shift [ms] (within :data:`MAX_SHIFT_MS`, to 0.1 ms) that best fits the samples (tw, aw),
    times taken from the occurrence's estimate, to the shape (x, y) over [lo, hi]: least squares,
    the samples' own scale free (a cycle moves a little more or less); every shift is tried (the
    misfit has local minima), then a parabola through the best three."""
    shifts = np.arange(-MAX_SHIFT_MS, MAX_SHIFT_MS + 0.25, 0.5)
    u = tw[None, :] - shifts[:, None]
    inside = (u >= lo) & (u <= hi)
    f = np.where(inside, np.interp(u, x, y), 0.0)
    a = np.where(inside, aw[None, :], 0.0)
    ff, af, aa = (f * f).sum(1), (a * f).sum(1), (a * a).sum(1)
    n = inside.sum(1)
    misfit = np.where((n > 0) & (ff > 0), (aa - af**2 / np.where(ff > 0, ff, 1.0)) / np.maximum(n, 1), np.inf)
    i = int(np.argmin(misfit))
    if 0 < i < shifts.size - 1 and np.isfinite(misfit[i - 1 : i + 2]).all():
        m0, m1, m2 = misfit[i - 1 : i + 2]
        den = m0 - 2.0 * m1 + m2
        if den > 0:
            return float(shifts[i] + 0.25 * (m0 - m2) / den)
    return float(shifts[i])


def align_events(t_ms: np.ndarray, act: np.ndarray, times: np.ndarray, direction: int) -> np.ndarray:
    """One event repeated once a cycle (the start of a move: ``direction`` +1; its end: -1), placed
    on the samples of all its occurrences: ``times`` (k,) first estimates [ms] (NaN: not in the
    log), ``t_ms`` (n,) the sample instants, ``act`` (n,) one joint's activity (:func:`activity`).
    Each occurrence with two moving samples near it is shifted to fit the pooled samples of the
    others (:func:`_best_shift`; :data:`ALIGN_PASSES` passes); the threshold's crossing on all of them
    pooled, a dense equivalent-time picture of the event (:func:`onset_time`), then places it. With fewer than
    three such occurrences the first estimates are returned; NaN everywhere when no sample near
    them moves (the joint has no such event)."""
    from .smoothing_spline import smoothing_spline  # scipy's make_smoothing_spline, its loops vectorised

    times = np.asarray(times, float).copy()
    before, after = EVENT_WINDOW_MS if direction > 0 else EVENT_WINDOW_MS[::-1]
    near = {}
    for e in np.flatnonzero(np.isfinite(times)):
        w = (t_ms >= times[e] - before - MAX_SHIFT_MS) & (t_ms <= times[e] + after + MAX_SHIFT_MS)
        near[e] = (t_ms[w], act[w])
    if not any(np.any(a > REST_FRACTION) for _, a in near.values()):
        return np.full_like(times, np.nan)
    use = [e for e, (_, a) in near.items() if np.count_nonzero(a > REST_FRACTION) >= 2]
    if len(use) < 3:
        return times

    def samples(skip: int | None) -> tuple[np.ndarray, np.ndarray]:
        """The samples of every occurrence but ``skip`` around it, in time order."""
        x = np.concatenate([near[e][0] - times[e] for e in use if e != skip])
        y = np.concatenate([near[e][1] for e in use if e != skip])
        x, inverse = np.unique(np.round(x, 1), return_inverse=True)
        return x, np.bincount(inverse, y) / np.bincount(inverse)

    for _ in range(ALIGN_PASSES):
        for e in use:
            # the others' samples as one smooth shape on a 1 ms grid: a smoothing spline whose
            # equivalent kernel spans two of them (lam = density * bandwidth^4), which averages the
            # cycles' differences out
            x, y = samples(e)
            grid = np.arange(np.ceil(x[0]), np.floor(x[-1]) + 1.0)
            density = x.size / max(x[-1] - x[0], 1.0)
            lam = density * max(SMOOTH_MIN_MS, 2.0 / density) ** 4
            y = smoothing_spline(x, y, lam)(grid) if x.size >= 5 else np.interp(grid, x, y)
            # fitted up to where the others' motion first peaks: how the event begins, not what follows
            side = (direction * grid >= 0) & (direction * grid <= (after if direction > 0 else before))
            top = grid[side][np.argmax(y[side])] if side.any() else (after if direction > 0 else -before)
            lo, hi = (-before, top) if direction > 0 else (top, after)
            times[e] += _best_shift(near[e][0] - times[e], near[e][1], grid, y, lo, hi)
    x, y = samples(None)  # the event's start on the samples themselves: smoothing would round its foot
    inside = (x >= -before) & (x <= after)
    x, y = x[inside], y[inside]
    # the first moving sample of the motion the event begins (ends), wherever the first estimates
    # put the origin: from the first moving sample on the motion's side, back while it moves
    moving = np.flatnonzero((y > REST_FRACTION) & (direction * x >= 0))
    if moving.size == 0:
        return times
    k = int(moving[0] if direction > 0 else moving[-1])
    while 0 <= k - direction < y.size and y[k - direction] > REST_FRACTION:
        k -= direction
    times[use] += onset_time(x, y, k, direction)
    return times

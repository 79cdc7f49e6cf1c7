"""Starts of motion placed on the samples of every cycle (equivalent-time alignment) against the
start the same definition gives on the densely sampled motion."""

from __future__ import annotations

import numpy as np
import pytest

from pipeline.signals.motion_events import align_events, onset_time

PERIOD_MS = 9000.0


def _log(rng, shape, starts, gap_at=None):
    """A 16-42 ms polled log (integer ms) of a motion that starts at each of ``starts`` with
    ``shape(t - start)``, 5 % of the cycles' amplitude varying; optionally a 200 ms polling gap
    from 60 ms before the start of occurrence ``gap_at``."""
    t = np.cumsum(rng.integers(16, 43, size=int((starts[-1] + 2000.0) / 16)))
    t = t[t < starts[-1] + 1500.0].astype(float)
    scale = 1.0 + 0.05 * rng.standard_normal(starts.size)
    act = np.zeros_like(t)
    for s, k in zip(starts, scale):
        act = np.maximum(act, k * shape(t - s))
    if gap_at is not None:
        keep = ~((t > starts[gap_at] - 60.0) & (t < starts[gap_at] + 140.0))
        t, act = t[keep], act[keep]
    return t, act


def _dense_start(shape, start):
    """The start the definition gives on the motion sampled every millisecond."""
    t = start + np.arange(-300.0, 600.0)
    act = shape(t - start)
    return onset_time(t, act, int(np.flatnonzero(act > 0.02)[0]), +1)


def _rise_s(u):
    """A jerk-limited start (an S-curve's or a cosine's): speed ~ t^2, then linear."""
    u = np.maximum(u, 0.0)
    return np.clip(np.where(u < 150.0, 0.3 * (u / 150.0) ** 2, 0.3 + (u - 150.0) / 500.0), 0.0, 1.0)


def _rise_linear(u):
    """A trapezoid's start: speed linear from rest."""
    return np.clip(np.maximum(u, 0.0) / 400.0, 0.0, 1.0)


def _rise_rounded(u):
    """A joint held by friction or rounded by its servo: a 40 ms parabolic foot, then a straight rise
    (for such a foot the zeros of a square-root law and of a straight one lie ~15 ms apart)."""
    u = np.maximum(u, 0.0)
    return np.clip(np.where(u < 40.0, u**2 / 32000.0, 0.05 + (u - 40.0) / 400.0), 0.0, 1.0)


#: one move of 2.5 s: rises from rest, cruises, falls back to rest the same way
SHAPES = {
    "s-curve": lambda u: np.minimum(_rise_s(u), _rise_s(2500.0 - u)),
    "trapezoid": lambda u: np.minimum(_rise_linear(u), _rise_linear(2500.0 - u)),
    "rounded foot": lambda u: np.minimum(_rise_rounded(u), _rise_rounded(2500.0 - u)),
}


@pytest.mark.parametrize("name", list(SHAPES))
@pytest.mark.parametrize("gap", [None, 2])
def test_aligned_starts_stand_where_the_dense_motion_starts(name, gap):
    rng = np.random.default_rng(7)
    shape = SHAPES[name]
    starts = 1000.0 + PERIOD_MS * np.arange(6) + rng.normal(0.0, 4.0, 6)  # each cycle's own jitter
    t, act = _log(rng, shape, starts, gap)
    first = starts + rng.uniform(-25.0, 25.0, starts.size)  # a rough first estimate of each
    placed = align_events(t, act, first, +1)
    truth = np.array([_dense_start(shape, s) for s in starts])
    assert np.abs(placed - truth).max() <= 3.0, placed - truth  # the issue asks 10 ms
    # one cycle's own samples alone place its start far less well (the log's 16-42 ms steps)
    alone = np.array([onset_time(t, act, int(np.flatnonzero((t > s - 100.0) & (act > 0.02))[0]), +1) for s in starts])
    assert np.abs(alone - truth).max() > 2.0 * np.abs(placed - truth).max()


def test_a_joint_that_does_not_move_there_has_no_such_event_and_too_few_cycles_keep_their_estimates():
    rng = np.random.default_rng(3)
    starts = 1000.0 + PERIOD_MS * np.arange(4)
    t, act = _log(rng, SHAPES["s-curve"], starts)
    elsewhere = starts + 4000.0  # the joint rests there
    assert np.isnan(align_events(t, act, elsewhere, +1)).all()
    two = np.array([starts[0] + 7.0, starts[1] - 5.0])
    np.testing.assert_array_equal(align_events(t, act, two, +1), two)


def test_a_start_hidden_by_a_polling_gap_is_extrapolated_into_the_gap():
    """A jerk-limited start (speed ~ (t - t0)^2) at t0 = 100 ms, sampled every 5 ms, with a polling gap
    from 60 to 240 ms over it: the square-root law through the samples after the gap puts the
    crossing of 2 % of the peak where it is, t0 + 400 ms * sqrt(0.02); read as rest, the gap would
    hold the start back at its far end (240 ms)."""
    t = np.arange(0.0, 600.0, 5.0)
    act = np.clip((t - 100.0) / 400.0, 0.0, None) ** 2
    known = ~((t > 60.0) & (t < 240.0))
    act = np.where(known, act, 0.0)  # what motion_intervals hands on: a gap's samples as zeros
    i = int(np.flatnonzero(known & (t >= 240.0))[0])
    assert onset_time(t, act, i, +1, known) == pytest.approx(100.0 + 400.0 * np.sqrt(0.02), abs=2.0)
    assert onset_time(t, act, i, +1) >= 235.0
    # without a gap the bound changes nothing
    full = np.clip((t - 100.0) / 400.0, 0.0, None) ** 2
    j = int(np.flatnonzero(full > 0.02)[0])
    assert onset_time(t, full, j, +1, np.ones(t.size, bool)) == onset_time(t, full, j, +1)


def test_a_rounded_foot_is_placed_alike_on_sparse_and_dense_samples():
    """A start with a rounded foot (:func:`_rise_rounded`) over ten logs: the pooled 16-42 ms samples
    and the dense motion give the same crossing (an extrapolated zero would take the square-root
    law on some logs' samples and the straight one on others': up to 8 ms apart)."""
    shape = SHAPES["rounded foot"]
    worst = 0.0
    for seed in range(10):
        rng = np.random.default_rng(seed)
        starts = 1000.0 + PERIOD_MS * np.arange(6) + rng.normal(0.0, 4.0, 6)
        t, act = _log(rng, shape, starts)
        placed = align_events(t, act, starts + rng.uniform(-25.0, 25.0, starts.size), +1)
        worst = max(worst, np.abs(placed - [_dense_start(shape, s) for s in starts]).max())
    assert worst <= 3.0


def test_a_quantised_readings_step_is_found_and_a_fine_reading_has_none():
    from pipeline.signals.motion_events import reading_resolution

    rng = np.random.default_rng(3)
    step = 2 * np.pi / (8000 * 10 * 0.002)  # an 8000-count encoder differenced per 2 ms behind 10:1
    true = np.concatenate([np.zeros(200), np.sin(np.linspace(0, np.pi, 600)) * 1.2, np.zeros(200)])
    counts = np.floor(true / step + rng.uniform(-1, 1, true.size))  # a count's flicker at rest
    logged = np.round(counts * step * 60 / (2 * np.pi), 3) * 2 * np.pi / 60  # printed in rpm, 3 digits
    assert reading_resolution(logged) == pytest.approx(step, rel=1e-3)
    assert reading_resolution(true + rng.normal(0, 1e-3, true.size)) == 0.0
    assert reading_resolution(np.zeros(50)) == 0.0


def test_a_counts_flicker_at_rest_is_not_motion_but_the_motion_around_it_is():
    from pipeline.signals.motion_events import DEAD_BAND_STEPS, activity, motion_intervals, reading_resolution

    step = 0.039
    t = np.arange(0.0, 9000.0, 5.0)
    v = np.where((t > 2000) & (t < 5000), np.sin(np.pi * (t - 2000) / 3000) * 1.2, 0.0)
    flicker = np.where(np.arange(t.size) % 3 == 0, step, 0.0)  # one count, a third of the ticks
    logged = np.round(v / step) * step + np.where(v == 0, flicker, 0.0)
    plain = motion_intervals(t, activity(np.abs(logged)[:, None]), 100.0)
    assert len(plain) > 1 or np.isnan(plain).any()  # 3 % of the peak: the flicker reads as motion
    floor = DEAD_BAND_STEPS * reading_resolution(logged)
    found = motion_intervals(t, activity(np.abs(logged)[:, None], floor), 100.0)
    assert found.shape == (1, 2)
    # the motion starts (ends) where the reading leaves (enters) the dead band
    above = t[np.abs(logged) > floor]
    assert abs(found[0, 0] - above[0]) < 10.0 and abs(found[0, 1] - above[-1]) < 10.0

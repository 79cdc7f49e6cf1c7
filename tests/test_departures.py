"""Issue 10: logs of a robot whose program departs from the plan the template is built from. Each
departure kind of the rig (``rig.program``) on its own and all combined, written by the rig with
the default seed: cycles bounded at rest, counted only when the log holds them whole, energies and
synchronisation as on the plan. ``pipeline bench signal --program`` measures all kinds on both
Table I sessions; these are the kinds whose targets hold there, and the template wrong in timing."""

from __future__ import annotations

import copy

import pytest

from pipeline.bench.signal import DEPARTURES
from pipeline.rig.simulate import simulate_session
from pipeline.signals.accuracy import compare_with_truth, process_session

KINDS = {
    "template 20 % slower than the robot": DEPARTURES["limits +20 %"],
    "template 20 % faster than the robot": DEPARTURES["limits -20 %"],
    "period -1 %, clock +100 ppm": {"period_scale": 0.99, "clock_drift_ppm": 100.0},
    "logs cut mid-cycle, polling gaps": {"cut_mid_cycle": True, "gaps": 3},
    "all combined": DEPARTURES["all combined"],
}


def _measured(cfg: dict, session: str, root) -> dict:
    """The rig's ``session`` alone under ``cfg``, simulated into ``root``, its signal stages against the truth."""
    cfg["rig"]["sessions"] = {session: cfg["rig"]["sessions"][session]}
    simulate_session(cfg, session, root / "raw" / session, root / "truth" / session)
    res = process_session(cfg, root / "raw" / session, cfg["signal"]["interpolation"])
    return compare_with_truth(res, root / "truth" / session)


@pytest.mark.parametrize("kind", list(KINDS))
def test_a_departing_program_is_measured_as_the_plan_is(config, tmp_path, kind):
    cfg = copy.deepcopy(config)
    cfg["rig"]["program"].update(KINDS[kind])
    cmp = _measured(cfg, "orthogonal", tmp_path)
    runs = cmp["runs"]
    assert runs.incomplete_counted.sum() == 0 and runs.complete_dropped.sum() == 0, runs.to_string()
    assert runs.counted.sum() >= 6
    e = cmp["energy"][cmp["energy"].method == "resampled"]
    worst = e.groupby("axis").rel_error_abs.apply(lambda x: x.abs().max())
    assert (worst <= 0.005).all(), worst.to_dict()
    assert e.groupby("axis").rel_error_abs.mean().abs().max() <= 0.003
    assert cmp["sync_error_ms"].abs().max() <= 2.0
    assert cmp["starts"].start_error_ms.abs().max() <= 10.0
    assert runs.period_rel_error.abs().max() <= 5e-4  # the bias over many runs is within 1e-4


@pytest.mark.parametrize("scale", [0.8, 1.2])
def test_a_cartesian_program_at_another_speed_than_its_plan_is_found(config, tmp_path, scale):
    """The pick-and-place legs run 20 % slower or faster than planned: the planned cycle correlates
    under ``min_quality`` with the log, so segment stretches the plan's motion in time to find the
    cycles (the data still place their edges). Per cycle |E| within 1 % (0.53 / 0.62 % on the base
    and the elbow at 0.8, both well under 1 J a cycle), mean within 0.3 %."""
    cfg = copy.deepcopy(config)
    cfg["rig"]["program"]["limits_scale"] = scale
    cmp = _measured(cfg, "cartesian", tmp_path)
    runs = cmp["runs"]
    assert runs.incomplete_counted.sum() == 0 and runs.complete_dropped.sum() == 0 and runs.counted.sum() >= 20
    e = cmp["energy"][cmp["energy"].method == "resampled"]
    assert e.rel_error_abs.abs().max() <= 0.01 and e.groupby("axis").rel_error_abs.mean().abs().max() <= 0.003
    assert cmp["sync_error_ms"].abs().max() <= 2.0
    # 13.7 ms at 0.8 on the elbow when it is logged alone: its small first swing sticks and slips,
    # another shape from cycle to cycle
    assert cmp["starts"].start_error_ms.abs().max() <= 15.0


def test_another_logger_at_100_records_a_second_is_measured_as_well(config, tmp_path):
    """A host polling every 5-15 ms instead of 16-42: the stages hold no constant of the default
    logger (starts within 10 ms, |E| per cycle within 0.5 %, every cycle counted right)."""
    cfg = copy.deepcopy(config)
    cfg["rig"]["logger"].update(interval_ms=[5, 15], mean_interval_ms=10.0)
    cmp = _measured(cfg, "arbitrary", tmp_path)
    runs = cmp["runs"]
    assert runs.incomplete_counted.sum() == 0 and runs.complete_dropped.sum() == 0 and runs.counted.sum() >= 20
    e = cmp["energy"][cmp["energy"].method == "resampled"]
    assert e.rel_error_abs.abs().max() <= 0.005
    assert cmp["starts"].start_error_ms.abs().max() <= 10.0
    assert cmp["sync_error_ms"].abs().max() <= 2.0


@pytest.mark.parametrize(
    "bias, first_leg",
    [(-480.0, (0.0, 800.0)), (212.0, (0.0, 700.0))],
    ids=["template late, second leg 1.2 s on", "template early, second leg 0.9 s on"],
)
def test_a_cycle_the_log_begins_inside_is_not_counted_when_the_template_sits_off(bias, first_leg):
    """A template of another program puts every cycle's start off by one bias (the rig's pick-and-place
    at 0.8 of its limits, seed + 2: 480 ms late; at 1.2, seed + 1: 212 ms early); the log begins
    inside the first cycle's first leg. That cycle must not take its own second leg for its start
    (it counted, 1.2 s and 0.98 s short, before): it is incomplete, the others keep their starts."""
    import numpy as np
    import pandas as pd

    from pipeline.signals.segment import _place_by_motion

    period = 9000.0
    legs = [first_leg, (1220.0, 2520.0), (2940.0, 3760.0), (4180.0, 4980.0), (5400.0, 6690.0), (7110.0, 7900.0)]
    legs[1] = (first_leg[1] + 200.0, 2520.0)  # a 200 ms dwell after the first leg
    starts = 10000.0 + period * np.arange(5)  # the robot's starts of motion
    motions = np.array([(s + a, s + b) for s in starts for a, b in legs])
    log_start = starts[0] + 350.0  # inside the first leg of the first cycle
    motions = motions[motions[:, 1] > log_start]
    motions[0, 0] = np.nan  # the log cuts that leg
    plan = (59.4, 7182.0)  # the plan's motion in its cycle (shorter: a faster program)
    cycles = pd.DataFrame({"template_ms": starts - bias - plan[0], "quality": [np.nan] + [0.9] * 4, "k": range(5)})
    _place_by_motion(cycles, motions, plan, (15.8, 7185.9), period)
    assert not cycles.complete.iloc[0] and np.isnan(cycles.motion_start_ms.iloc[0])
    assert cycles.complete.iloc[1:].all()
    np.testing.assert_allclose(cycles.motion_start_ms.iloc[1:], starts[1:])
    np.testing.assert_allclose(cycles.motion_end_ms, starts + 7900.0)


def test_every_departure_combined_on_another_seed_counts_every_cycle(config, tmp_path):
    """Rig seed + 2, every departure at once, the Cartesian session: the template missed a cycle
    between two it found (a polling gap in it; two whole cycles were dropped) and a 186 ms gap hid
    another cycle's start (placed 116 ms late). Every cycle the log holds is counted, no other,
    and every start stands within 10 ms."""
    cfg = copy.deepcopy(config)
    cfg["rig"]["seed"] = int(cfg["rig"]["seed"]) + 2
    cfg["rig"]["program"].update(DEPARTURES["all combined"])
    cmp = _measured(cfg, "cartesian", tmp_path)
    runs = cmp["runs"]
    assert runs.incomplete_counted.sum() == 0 and runs.complete_dropped.sum() == 0, runs.to_string()
    assert cmp["starts"].start_error_ms.abs().max() <= 10.0


def test_the_sampling_floor_is_the_truth_on_dense_records_and_what_stands_under_the_trapezoid_blend(config, tmp_path):
    """``sampling_floor`` reads the true signals at the logs' record times: read at every servo
    tick it integrates to the truth's own |E| within 0.2 % (the truth sums each tick's work with
    the torque held over the tick, the floor the trapezoid of the tick samples: a half-tick lag
    between torque and velocity on the elbow's fast torque); at the logs' 16-42 ms it is the
    floor under the stages' per-cycle error, and on the trapezoidal blend, whose torque steps at
    every acceleration corner, that floor alone is over the 0.5 % target on the base."""
    import numpy as np
    import pandas as pd

    from pipeline.signals.accuracy import sampling_floor

    cfg = copy.deepcopy(config)
    cfg["rig"]["program"].update(DEPARTURES["trapezoid blend"])
    cfg["rig"]["sessions"] = {"arbitrary": cfg["rig"]["sessions"]["arbitrary"]}
    simulate_session(cfg, "arbitrary", tmp_path / "raw" / "arbitrary", tmp_path / "truth" / "arbitrary")
    sig = cfg["signal"]
    res = process_session(cfg, tmp_path / "raw" / "arbitrary", sig["interpolation"])
    truth = tmp_path / "truth" / "arbitrary"
    floor = sampling_floor(res, truth, sig["interpolation"], sig["resample_hz"])
    dense = pd.read_parquet(truth / "truth.parquet")
    ticks = {run: dense[dense.run == int(run[3:])].host_ms.to_numpy(float) for run in res["record_ms"]}
    exact = sampling_floor({**res, "record_ms": ticks}, truth, sig["interpolation"], 1000.0)
    assert len(exact) == len(floor) > 0 and set(exact.axis) == {1, 2, 3}
    assert np.abs(exact.rel_error_abs).max() < 2e-3
    worst = floor.groupby("axis").rel_error_abs.apply(lambda x: x.abs().max())
    assert worst[1] > 0.005  # the base: the sampling alone misses the target
    stage = compare_with_truth(res, truth)["energy"]
    stage = stage[stage.method == "resampled"].groupby("axis").rel_error_abs.apply(lambda x: x.abs().max())
    assert worst[1] > 0.5 * stage[1]  # the stage's miss is mostly the floor's

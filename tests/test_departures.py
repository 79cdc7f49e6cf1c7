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
    # another shape from cycle to cycle (issue 10's note)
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

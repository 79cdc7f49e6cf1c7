"""Did the robot run the declared trajectory (pipeline.analysis.departure)? A lag, a late start and
another clock stay inside the bound; a program retimed and a robot sent to other targets are refused."""

from __future__ import annotations

import copy

import numpy as np
import pandas as pd
import pytest

from pipeline.analysis.curves import model_curves
from pipeline.analysis.departure import MAX_DEPARTURE, MAX_WHOLE_DEPARTURE, check_motion, departures, whole_departure
from pipeline.errors import LogFormatError
from pipeline.io.session import read_session
from pipeline.model import Robot
from pipeline.motion.planned import planned_motion
from pipeline.rig.simulate import simulate_session
from pipeline.signals.accuracy import process_session


def _mean_cycle(phase: np.ndarray, qd: np.ndarray) -> pd.DataFrame:
    return pd.DataFrame(
        [
            {"run": "mean", "cycle": 0, "phase": p, "signal": f"velocity_{j + 1}", "value": v[j]}
            for p, v in zip(phase, qd, strict=True)
            for j in range(3)
        ]
    )


def test_a_servo_lag_passes_and_a_retimed_or_shorter_motion_is_refused():
    """The velocity profile against the plan's, a constant lag removed: a joint that follows 50 ms
    late (the servo's tracking) does not depart; the same moves later and slower (the same distance:
    a program retimed) and a joint that travels 40 % less do."""
    phase = np.linspace(0.0, 9.0, 901)[:-1]
    bump = lambda t0, w: np.where(np.abs(phase - t0) < w, np.cos(np.pi * (phase - t0) / (2 * w)) ** 2, 0.0)  # noqa: E731
    plan = np.stack([bump(2.0, 1.0) - bump(6.0, 1.0)] * 3, 1)
    model = pd.DataFrame({"phase": phase, **{f"qd_{j + 1}": plan[:, j] for j in range(3)}})
    lagging = np.stack([bump(2.05, 1.0) - bump(6.05, 1.0)] * 3, 1)
    assert max(departures(_mean_cycle(phase, lagging), model).values()) < 1e-3
    assert whole_departure(_mean_cycle(phase, lagging), model) < 1e-3
    check_motion(_mean_cycle(phase, lagging), model, "s", "t", "s/session.yaml")  # accepted
    later_slower = np.stack([0.8 * (bump(2.3, 1.25) - bump(6.3, 1.25))] * 3, 1)  # the same distance
    assert whole_departure(_mean_cycle(phase, later_slower), model) > 2 * MAX_WHOLE_DEPARTURE
    with pytest.raises(LogFormatError, match=r"session s: the robot ran another motion than trajectory t \(its"):
        check_motion(_mean_cycle(phase, later_slower), model, "s", "t", "s/session.yaml")
    shorter = plan.copy()
    shorter[:, 1] *= 0.6  # joint 2 travels 40 % less, in time
    found = departures(_mean_cycle(phase, shorter), model)
    assert found[2] == pytest.approx(0.4, abs=0.01) and found[1] < 1e-3 and found[2] > MAX_DEPARTURE
    with pytest.raises(LogFormatError, match=r"axis 2 40 %"):
        check_motion(_mean_cycle(phase, shorter), model, "s", "t", "s/session.yaml")


@pytest.mark.parametrize(
    "change, departs",
    [
        ({"rig": {"start_delay": 0.2, "period_scale": 1.008, "clock_drift_ppm": 100.0}}, False),
        ({"rig": {"limits_scale": 0.8}}, True),  # the same moves 20 % slower: a program retimed
        ({"target": [-2.09, 1.4, -1.22]}, True),  # the shoulder sent 1.4 rad instead of 2.36
    ],
    ids=["the same task run late, on another clock", "the moves retimed", "other targets"],
)
def test_a_session_departs_from_its_trajectory_only_when_its_robot_ran_another_motion(
    config, tmp_path, change, departs
):
    cfg = copy.deepcopy(config)
    cfg["rig"]["program"] = {**cfg["rig"]["program"], **change.get("rig", {})}
    if "target" in change:
        cfg["trajectories"]["table_i"]["target"] = change["target"]
    raw = tmp_path / "raw" / "orthogonal"
    simulate_session(cfg, "orthogonal", raw, tmp_path / "truth" / "orthogonal")
    result = process_session(config, raw, config["signal"]["interpolation"])  # read as the declared table_i
    session = read_session(raw)
    robot = Robot.from_config(session.robot_config(config["robot"]))
    spec = session.check_trajectory(config)
    model = model_curves(robot, *planned_motion(session.trajectory, spec, 1.0 / config["signal"]["resample_hz"], robot))
    whole = whole_departure(result["synced"], model)
    if departs:
        assert whole > 1.5 * MAX_WHOLE_DEPARTURE, whole
        with pytest.raises(LogFormatError, match="give its program as a kind: joint_file trajectory"):
            check_motion(result["synced"], model, session.name, session.trajectory, str(raw / "session.yaml"))
    else:
        assert whole < MAX_WHOLE_DEPARTURE / 3 and max(departures(result["synced"], model).values()) < 0.05, whole

"""Did the robot run the declared trajectory (pipeline.analysis.departure)? The rig's imperfect
runs of the same task stay inside the bound; a robot sent to other targets is refused."""

from __future__ import annotations

import copy

import numpy as np
import pandas as pd
import pytest

from pipeline.analysis.curves import model_curves
from pipeline.analysis.departure import MAX_DEPARTURE, check_motion, departures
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


def test_timing_does_not_depart_and_another_distance_does():
    phase = np.linspace(0.0, 9.0, 901)
    bump = lambda t0, w: np.where(np.abs(phase - t0) < w, np.cos(np.pi * (phase - t0) / (2 * w)) ** 2, 0.0)  # noqa: E731
    plan = np.stack([bump(2.0, 1.0) - bump(6.0, 1.0)] * 3, 1)
    model = pd.DataFrame({"phase": phase, **{f"qd_{j + 1}": plan[:, j] for j in range(3)}})
    later_slower = np.stack([0.8 * (bump(2.3, 1.25) - bump(6.3, 1.25))] * 3, 1)  # the same distance
    found = departures(_mean_cycle(phase, later_slower), model)
    assert max(found.values()) < 0.02, found
    shorter = later_slower.copy()
    shorter[:, 1] *= 0.6  # joint 2 travels 40 % less
    found = departures(_mean_cycle(phase, shorter), model)
    assert found[2] == pytest.approx(0.4, abs=0.02) and found[1] < 0.02
    with pytest.raises(
        LogFormatError, match=r"session s: the robot ran another motion than trajectory t \(axis 2 departs 40 %"
    ):
        check_motion(_mean_cycle(phase, shorter), model, "s", "t", "s/session.yaml")
    check_motion(_mean_cycle(phase, later_slower), model, "s", "t", "s/session.yaml")  # accepted


@pytest.mark.parametrize(
    "change, departs",
    [
        ({"rig": {"limits_scale": 0.8, "blend": "cosine", "start_delay": 0.2, "period_scale": 1.008}}, False),
        ({"target": [-2.09, 1.4, -1.22]}, True),  # the shoulder sent 1.4 rad instead of 2.36
    ],
    ids=["the same task run imperfectly", "other targets"],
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
    found = departures(result["synced"], model)
    if departs:
        assert found[2] > MAX_DEPARTURE and found[2] == pytest.approx(1.0 - 1.4 / 2.36, abs=0.05), found
        with pytest.raises(LogFormatError, match="give its program as a kind: joint_file trajectory"):
            check_motion(result["synced"], model, session.name, session.trajectory, str(raw / "session.yaml"))
    else:
        assert max(found.values()) < MAX_DEPARTURE / 2, found

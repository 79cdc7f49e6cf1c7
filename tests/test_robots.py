"""Whose losses pool (pipeline.analysis.robots): one robot's sessions, the sweep's robot by rule."""

from __future__ import annotations

import pytest

from pipeline.analysis.robots import SIMULATED, sweep_robot
from pipeline.errors import ConfigError


def test_the_sweep_takes_the_one_measured_robot_else_the_simulated_rig():
    assert sweep_robot(None, {"orthogonal": SIMULATED, "a": "lab", "b": "lab"}) == "lab"
    assert sweep_robot(None, {"orthogonal": SIMULATED}) == SIMULATED
    assert sweep_robot(None, {"orthogonal": SIMULATED, "a": "lab", "b": "ur5"}) == SIMULATED
    assert sweep_robot("ur5", {"orthogonal": SIMULATED, "a": "lab", "b": "ur5"}) == "ur5"
    assert sweep_robot(None, {"a": "lab", "refused": None}) == "lab"  # a refused session's table: no robot
    with pytest.raises(ConfigError, match="several robots"):
        sweep_robot(None, {"a": "lab", "b": "ur5"})


def test_a_sessions_robot_is_read_from_its_yaml_and_defaults_to_lab(tmp_path):
    import yaml

    from pipeline.errors import LogFormatError
    from pipeline.io.config import load_config
    from pipeline.io.session import read_session, write_session
    from pipeline.rig.simulate import session_yaml

    spec = session_yaml(load_config(), "orthogonal")
    assert spec["robot_id"] == SIMULATED
    write_session(tmp_path / "a", {k: v for k, v in spec.items() if k != "robot_id"})
    assert read_session(tmp_path / "a").robot_id == "lab"
    write_session(tmp_path / "b", {**spec, "robot_id": "ur5-2"})
    assert read_session(tmp_path / "b").robot_id == "ur5-2"
    (tmp_path / "c").mkdir()
    (tmp_path / "c" / "session.yaml").write_text(yaml.safe_dump({**spec, "robot_id": "$(rm -rf)"}))
    with pytest.raises(LogFormatError, match="robot_id"):
        read_session(tmp_path / "c")


def test_a_session_is_predicted_by_the_other_sessions_of_its_robot_only():
    from pipeline.analysis.robots import predicting_sessions

    robots = {"a": "lab", "b": "lab", "c": "other", "d": "lab"}
    counts = {"a": 12, "b": 12, "c": 12, "d": 0}  # d identified nothing
    assert predicting_sessions("a", "lab", counts, robots)[0] == ["b"]
    sessions, source = predicting_sessions("c", "other", counts, robots)
    assert sessions == ["c"] and "a fit, not a prediction" in source
    assert predicting_sessions("d", "lab", counts, robots)[0] == ["a", "b"]

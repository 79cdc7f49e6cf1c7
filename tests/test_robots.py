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

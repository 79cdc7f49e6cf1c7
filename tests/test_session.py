"""session.yaml: schema validation, overrides, unit conversion factors."""

from __future__ import annotations

import numpy as np
import pytest
import yaml

from pipeline.acrview import LogFormatError
from pipeline.io.session import joint_conversion, read_session, write_session

GOOD = {
    "trajectory": "table_i",
    "alpha": [-1.5707963268, 3.1415926536],
    "robot": {"masses": {"mC": 0.5}},
    "axes": [
        {"gear_ratio": 10.0, "encoder_counts_per_rev": 8000, "torque_constant": 0.123, "continuous_current": 4.0},
        {"gear_ratio": 10.0, "encoder_counts_per_rev": 8000, "torque_constant": 0.123, "continuous_current": 4.0},
        {
            "gear_ratio": 10.0,
            "encoder_counts_per_rev": 8000,
            "torque_constant": 0.094,
            "continuous_current": 3.0,
            "gear_efficiency": 0.9,
        },
    ],
}


def test_read_session_round_trip_and_overrides(tmp_path):
    folder = tmp_path / "my_session"
    folder.mkdir()
    write_session(folder, GOOD)
    (folder / "run01.csv").write_text("x")
    s = read_session(folder)
    assert s.name == "my_session" and s.trajectory == "table_i"
    assert s.axes[0].gear_efficiency == 1.0 and s.axes[2].gear_efficiency == 0.9
    assert [p.name for p in s.runs] == ["run01.csv"]
    robot = s.robot_config(
        {
            "a": [1, 2, 3],
            "d": [0, 0, 0],
            "alpha": [0, 0, 0.5],
            "masses": {"mE1": 1, "m1": 1, "mE2": 1, "m2": 1, "mE3": 1, "mC": 0},
        }
    )
    assert robot["masses"]["mC"] == 0.5 and robot["masses"]["m1"] == 1
    assert robot["alpha"] == [-1.5707963268, 3.1415926536, 0.5]


def test_conversion_factors_from_controller_units():
    s_axes = [
        type("A", (), ax)
        for ax in [
            dict(
                gear_ratio=10.0,
                encoder_counts_per_rev=8000,
                torque_constant=0.1,
                continuous_current=4.0,
                gear_efficiency=0.9,
            )
        ]
    ]
    # one motor revolution = 8000 counts = 2 pi / 10 rad at the joint
    assert joint_conversion(s_axes, "position", 0) * 8000 == pytest.approx(2 * np.pi / 10)
    # 600 RPM at the motor = 10 rev/s / 10 = 2 pi rad/s at the joint
    assert joint_conversion(s_axes, "velocity", 0) * 600 == pytest.approx(2 * np.pi)
    # 100 % of 4 A through 0.1 N m/A, times 10 and 0.9
    assert joint_conversion(s_axes, "torque", 0) * 100 == pytest.approx(3.6)


@pytest.mark.parametrize(
    "edit, fragment",
    [
        (lambda s: s.pop("alpha"), "'alpha' is a required property"),
        (lambda s: s["axes"][1].update(gear_ratio=-2), "axes.1.gear_ratio"),
        (lambda s: s["axes"].pop(), "axes"),
        (lambda s: s["axes"][0].update(encoder_counts_per_rev=80.5), "axes.0.encoder_counts_per_rev"),
        (lambda s: s.update(colour="red"), "colour"),
    ],
)
def test_bad_session_yaml_is_refused_naming_the_field(tmp_path, edit, fragment):
    folder = tmp_path / "s"
    folder.mkdir()
    bad = yaml.safe_load(yaml.safe_dump(GOOD))
    edit(bad)
    (folder / "session.yaml").write_text(yaml.safe_dump(bad))
    with pytest.raises(LogFormatError) as info:
        read_session(folder)
    assert str(folder / "session.yaml") in str(info.value) and fragment in str(info.value)
    assert "\n" not in str(info.value)


def test_missing_or_broken_session_file(tmp_path):
    with pytest.raises(LogFormatError, match="cannot read"):
        read_session(tmp_path)
    (tmp_path / "session.yaml").write_text("alpha: [1, 2\n")
    with pytest.raises(LogFormatError, match="not valid YAML"):
        read_session(tmp_path)


def test_a_trajectory_the_config_lacks_is_named_in_one_line(tmp_path):
    folder = tmp_path / "s"
    folder.mkdir()
    write_session(folder, {**GOOD, "trajectory": "figure_eight"})
    with pytest.raises(LogFormatError) as info:
        read_session(folder).check_trajectory({"trajectories": {"table_i": {}, "pick_and_place": {}}})
    assert "figure_eight" in str(info.value) and "session.yaml" in str(info.value) and "table_i" in str(info.value)


def test_the_declared_trajectory_follows_an_edit_of_the_file(tmp_path):
    from pipeline.io.session import declared_trajectory

    path = tmp_path / "session.yaml"
    path.write_text("trajectory: table_i\nalpha: [0, 0]\n")
    assert declared_trajectory(path) == declared_trajectory(path) == "table_i"
    path.write_text("trajectory: pick_and_place\nalpha: [0, 0]\n")  # another size: parsed again
    assert declared_trajectory(path) == "pick_and_place"
    path.write_text("- not a mapping\n")
    assert declared_trajectory(path) is None
    assert declared_trajectory(tmp_path / "missing.yaml") is None

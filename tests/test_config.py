"""The config schema: defaults filled, bad configs refused with one line naming the field."""

from __future__ import annotations

import copy
import re
import subprocess
import sys
from pathlib import Path

import pytest
import yaml

from pipeline.io.config import DEFAULT_CONFIG, ConfigError, load_config, validate_config
from pipeline.model import Robot


@pytest.fixture
def raw():
    with open(DEFAULT_CONFIG, encoding="utf-8") as fh:
        return yaml.safe_load(fh)


def test_default_config_is_valid_and_builds_the_robot(raw):
    cfg = validate_config(copy.deepcopy(raw))
    robot = Robot.from_config(cfg["robot"])
    assert robot.shape == ()
    assert robot.origin_masses.tolist() == [2.3, 1.7, 0.0]
    assert set(cfg["trajectories"]) == {"table_i", "pick_and_place"}


def test_defaults_are_filled(raw):
    del raw["path"]
    del raw["sweep"]
    del raw["robot"]["base_inertia"]
    cfg = validate_config(raw)
    assert cfg["path"] == {"max_step": 0.25, "min_condition": 1e-3}
    assert cfg["sweep"]["grid"] == [100, 100]
    assert cfg["robot"]["base_inertia"] == 0.0


@pytest.mark.parametrize(
    "edit, field",
    [
        (lambda c: c["robot"]["masses"].update(mE1=-1.0), "robot.masses.mE1"),
        (lambda c: c["robot"].update(a=[0.1, 0.2]), "robot.a"),
        (lambda c: c["robot"].pop("d"), "robot"),
        (lambda c: c["trajectories"]["table_i"]["limits"].update(jerk=0), "trajectories.table_i.limits.jerk"),
        (lambda c: c["trajectories"]["table_i"].update(kind="spline"), "trajectories.table_i.kind"),
        (lambda c: c["trajectories"]["pick_and_place"].pop("waypoints"), "trajectories.pick_and_place"),
        (lambda c: c["sweep"].update(objective="peak"), "sweep.objective"),
    ],
)
def test_bad_config_is_refused_with_one_line_naming_the_field(raw, edit, field):
    edit(raw)
    with pytest.raises(ConfigError) as info:
        validate_config(raw, "my.yaml")
    message = str(info.value)
    assert "\n" not in message
    assert message.startswith(f"my.yaml: field {field}:")


def test_cli_refuses_a_bad_config_file_with_exit_status_2(tmp_path, raw):
    raw["robot"]["masses"]["m2"] = "heavy"
    bad = tmp_path / "bad.yaml"
    bad.write_text(yaml.safe_dump(raw))
    proc = subprocess.run(
        [sys.executable, "-m", "pipeline.cli", "bench", "model", "--config", str(bad)], capture_output=True, text=True
    )
    assert proc.returncode == 2
    lines = proc.stderr.strip().splitlines()
    assert len(lines) == 1 and "robot.masses.m2" in lines[0] and str(bad) in lines[0]


def test_unreadable_and_malformed_files(tmp_path):
    with pytest.raises(ConfigError, match="cannot read"):
        load_config(tmp_path / "missing.yaml")
    broken = tmp_path / "broken.yaml"
    broken.write_text("robot: [1, 2\n")
    with pytest.raises(ConfigError, match="not valid YAML"):
        load_config(broken)


def test_a_switch_given_on_the_command_line_as_text_is_a_boolean():
    from pipeline.io.config import command_line_switches

    assert command_line_switches({"simulate": "false"})["simulate"] is False
    assert command_line_switches({"simulate": "True"})["simulate"] is True
    assert command_line_switches({"simulate": "maybe"})["simulate"] == "maybe"  # the schema refuses it
    assert command_line_switches({}) == {}


def test_the_guarded_yaml_loader_reads_what_pyyaml_reads_and_refuses_the_rest(tmp_path):
    """load_yaml (libyaml's parser, the guards from its event stream) gives what yaml.safe_load
    gives for every YAML file of the repository, and refuses, with its own line, aliases, a key
    given twice, and nesting past MAX_YAML_DEPTH however deep (past libyaml's own limit too)."""
    import yaml

    from pipeline.errors import LogFormatError
    from pipeline.io.guard import MAX_YAML_DEPTH, load_yaml

    root = Path(__file__).resolve().parents[1]
    files = [p for d in ("config", ".test", "workflow", "data") for p in (root / d).rglob("*.yaml")]
    assert len(files) >= 4
    for path in files:
        assert load_yaml(path, 1 << 20) == yaml.safe_load(path.read_text(encoding="utf-8")), path
    cases = {
        "a: &x [1, 2]\nb: *x\n": "anchors and aliases",
        "a: &x 1\n": "anchors and aliases",
        "a: 1\nb: 2\na: 3\n": "key 'a' given twice",
        "[" * (MAX_YAML_DEPTH + 1) + "]" * (MAX_YAML_DEPTH + 1): f"nested more than {MAX_YAML_DEPTH} levels",
        "[" * 5000 + "]" * 5000: f"nested more than {MAX_YAML_DEPTH} levels",
        "a: [1, 2\n": "not valid YAML",
    }
    for text, reason in cases.items():
        path = tmp_path / "x.yaml"
        path.write_text(text)
        with pytest.raises(LogFormatError, match=re.escape(reason)):
            load_yaml(path)
    deep = "[" * MAX_YAML_DEPTH + "]" * MAX_YAML_DEPTH  # at the limit: read
    (tmp_path / "x.yaml").write_text(deep)
    assert load_yaml(tmp_path / "x.yaml") == yaml.safe_load(deep)

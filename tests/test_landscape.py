"""The sweep in two rules: ``landscape`` (the landscape and the DE on sweep.objective, which reads
no session on a mechanical objective) and ``sweep`` (every other objective with the pooled
losses), whose de.parquet holds the same searches as one sweep computed at once."""

from __future__ import annotations

import copy

import pandas as pd
import pytest

from pipeline.analysis import landscape_file
from pipeline.analysis.designs import TOLERANCE_COLUMNS
from pipeline.analysis.sweep import ComputedEnergy, sweep
from pipeline.io.config import REPO_ROOT, load_config
from pipeline.model import Robot
from pipeline.motion.trajectory import build_trajectory
from pipeline.stages import rule_config, stage
from pipeline.stages._sweep_inputs import read_sweep_drive

LOSSES = {"rotor_inertia": [0.02, 0.02, 0.005], "coulomb": [0.3, 0.3, 0.1], "viscous": [0.1, 0.1, 0.02]}
LOSSES |= {"efficiency": [0.9, 0.9, 0.85], "coulomb_speed": [0.02, 0.02, 0.04]}


@pytest.fixture(scope="module")
def config():
    cfg = load_config(REPO_ROOT / ".test" / "config" / "config.yaml")
    cfg["drive"]["parameters"] = copy.deepcopy(LOSSES)  # a drive without sessions: the config's losses
    return cfg


def _two_rules(config, out):
    out.mkdir(parents=True, exist_ok=True)
    part = {"landscape": str(out / "landscape.parquet"), "landscape_timing": str(out / "landscape_timing.json")}
    common = {"trajectory": "table_i", "programs": [], "drives": [], "sessions": []}
    stage("landscape").run(rule_config("landscape", config, {"trajectory": "table_i"}), **common, **part)
    de, timing, comparison = str(out / "de.parquet"), str(out / "timing.json"), str(out / "comparison.parquet")
    sweep_config = rule_config("sweep", config, {"trajectory": "table_i"})
    curves = str(out / "architecture_curves.parquet")
    stage("sweep").run(sweep_config, **common, **part, de=de, comparison=comparison, curves=curves, timing=timing)
    land = part["landscape"]
    return pd.read_parquet(land), pd.read_parquet(de)


def test_the_two_rules_give_the_searches_of_one_sweep_computed_at_once(config, tmp_path):
    land, de = _two_rules(config, tmp_path)
    sw, path = config["sweep"], config["path"]
    robot = Robot.from_config(config["robot"])
    traj = build_trajectory("table_i", config["trajectories"]["table_i"], robot)
    train = read_sweep_drive(config["drive"], [], []).train

    def computed(objective):
        return ComputedEnergy(robot, traj, objective, path["max_step"], path["min_condition"], train)

    others = {o: computed(o) for o in sw["objectives"] if o not in ("mechanical", "electrical")}
    once_land, once_de, _, _ = sweep(computed(sw["objective"]), sw, others=others)
    pd.testing.assert_frame_equal(land, once_land)
    added = ["energy_ci_low", "energy_ci_high", "design", "relation", *TOLERANCE_COLUMNS]  # the sweep rule's
    pd.testing.assert_frame_equal(de.drop(columns=added), once_de)
    assert (
        set(de.objective) == {sw["objective"], "drive"}
        and (de.objective == sw["objective"]).sum() == 1 + sw["cells"] ** 2
    )


def test_the_file_carries_the_searches_and_table_vi(config, tmp_path):
    _two_rules(config, tmp_path)
    land, results, compare, timing, measure = landscape_file.read(
        tmp_path / "landscape.parquet", tmp_path / "landscape_timing.json"
    )
    assert measure == "absolute" and len(results) == 1 + config["sweep"]["cells"] ** 2 and results[0].start == "domain"
    assert set(compare) >= {"energy_a", "energy_b", "percent_difference"}
    assert set(timing["de_seconds"]) == {r.start for r in results}
    assert all(r.seconds == timing["de_seconds"][r.start] for r in results)


def test_the_margins_no_loss_decides_are_computed_once_by_the_landscape_and_taken_over(config, tmp_path):
    """landscape.parquet keeps the margins of the fixed references and of the domain optimum, each
    what robustness.margins gives on the path; the sweep's comparison shows those same margins
    for those architectures (taken over, not computed again)."""
    from pipeline.analysis.compared_architectures import fixed_references
    from pipeline.analysis.robustness import MARGINS, margins, path_feasibility

    _two_rules(config, tmp_path)
    kept = landscape_file.margins(tmp_path / "landscape.parquet")
    _, results, _, _, _ = landscape_file.read(tmp_path / "landscape.parquet", tmp_path / "landscape_timing.json")
    expected = [(a1, a2) for _, a1, a2 in fixed_references("table_i", config["sweep"]["compare"])]
    expected.append((results[0].alpha1, results[0].alpha2))
    assert [(m["alpha1"], m["alpha2"]) for m in kept] == expected
    robot = Robot.from_config(config["robot"])
    traj = build_trajectory("table_i", config["trajectories"]["table_i"], robot)
    path = config["path"]
    feasible = path_feasibility(ComputedEnergy(robot, traj, "mechanical", path["max_step"], path["min_condition"]))
    for m in kept[:2]:
        assert {k: m[k] for k in MARGINS} == margins(feasible, (m["alpha1"], m["alpha2"]))
    compared = pd.read_parquet(tmp_path / "comparison.parquet").drop_duplicates("architecture")
    for m in kept:
        row = compared[(compared.alpha1 == m["alpha1"]) & (compared.alpha2 == m["alpha2"])]
        assert len(row) == 1 and all(row[k].iloc[0] == m[k] for k in MARGINS)


def test_the_landscape_holds_no_time_same_config_same_bytes(config, tmp_path):
    _two_rules(config, tmp_path / "a")
    _two_rules(config, tmp_path / "b")
    for name in ("landscape.parquet", "de.parquet", "comparison.parquet"):
        assert (tmp_path / "a" / name).read_bytes() == (tmp_path / "b" / name).read_bytes(), name


def test_a_mechanical_landscape_reads_no_loss_and_a_drive_one_does(config):
    mechanical = rule_config("landscape", config, {"trajectory": "table_i"})
    assert "drive" not in mechanical and "objectives" not in mechanical["sweep"]
    other = copy.deepcopy(config)
    other["drive"]["parameters"]["coulomb"] = [0.5, 0.4, 0.2]  # what a new session changes: the losses
    other["sweep"]["objectives"] = ["mechanical"]
    assert rule_config("landscape", other, {"trajectory": "table_i"}) == mechanical  # the same params: no rerun
    other["sweep"]["objective"] = "drive"
    assert rule_config("landscape", other, {"trajectory": "table_i"})["drive"] == other["drive"]


def test_an_electrical_landscape_without_a_winding_resistance_is_refused_in_one_line(config, tmp_path):
    from pipeline.errors import ConfigError

    other = copy.deepcopy(config)
    other["sweep"]["objective"] = "electrical"
    other["drive"].pop("winding_resistance", None)
    with pytest.raises(ConfigError, match=r"^sweep.objective: electrical needs a winding resistance") as err:
        stage("landscape").run(
            rule_config("landscape", other, {"trajectory": "table_i"}),
            trajectory="table_i",
            programs=[],
            drives=[],
            sessions=[],
            landscape=str(tmp_path / "landscape.parquet"),
            landscape_timing=str(tmp_path / "landscape_timing.json"),
        )
    assert "\n" not in str(err.value) and not list(tmp_path.iterdir())  # nothing written

"""The signal stages, the identification and the drive model on sessions the project's rig did not
make (tests/other_generator.py: another motion program given as a joint_file, the declared loss
form on the exact motion, 8000-count encoders differenced per 2 ms, 0.1 % current noise)."""

from __future__ import annotations

import numpy as np
import other_generator as og
import pytest

from pipeline.analysis.curves import model_curves
from pipeline.analysis.departure import MAX_DEPARTURE, MAX_WHOLE_DEPARTURE, check_motion, departures, whole_departure
from pipeline.analysis.identify import identify
from pipeline.analysis.measured_motion import measured_curves
from pipeline.analysis.pooled_losses import drive_values, pooled
from pipeline.analysis.validation import experiment, validate
from pipeline.errors import LogFormatError
from pipeline.io.session import read_session
from pipeline.model import Robot
from pipeline.model.drive import DriveTrain
from pipeline.motion.planned import planned_motion
from pipeline.signals.accuracy import process_session

ALPHAS = {"lab_a": [-1.5707963268, 3.1415926536], "lab_b": [-2.0943951024, 3.6651914292], "lab_c": [-1.2, 2.8]}
#: the axes whose velocity and torque one run logs together (the generator's signal sets)
RUNS_OF_AXIS = {1: [0, 3], 2: [1, 4], 3: [2, 5]}


@pytest.fixture(scope="module")
def sessions(tmp_path_factory, config):
    root = tmp_path_factory.mktemp("other")
    cfg = {**config, "trajectories": {**config["trajectories"], "lab_program": og.write_program(root / "program.csv")}}
    out = {}
    for seed, (name, alpha) in enumerate(ALPHAS.items(), start=1):
        made = og.write_session_folder(root / "raw" / name, cfg, alpha, "lab_program", seed)
        result = process_session(cfg, root / "raw" / name, cfg["signal"]["interpolation"])
        session = read_session(root / "raw" / name)
        robot = Robot.from_config(session.robot_config(cfg["robot"]))
        spec = cfg["trajectories"]["lab_program"]
        model = model_curves(robot, *planned_motion("lab_program", spec, 1.0 / cfg["signal"]["resample_hz"], robot))
        d = cfg["drive"]
        drive = identify(
            result["synced"], model, robot, d["coulomb_speed"], d["max_vif"], list(result["parsed"].values())
        )
        out[name] = {"result": result, "model": model, "robot": robot, "drive": drive, "friction": made["friction"]}
    return out


def test_the_program_the_robot_ran_is_its_declared_trajectory(sessions):
    for s in sessions.values():
        assert whole_departure(s["result"]["synced"], s["model"]) < MAX_WHOLE_DEPARTURE / 4
        assert max(departures(s["result"]["synced"], s["model"]).values()) < MAX_DEPARTURE / 10


def test_a_session_declaring_a_trajectory_it_did_not_run_is_refused(sessions, config):
    """The same logs declared as table_i, which the robot did not run: refused, every session."""
    for name, s in sessions.items():
        spec = config["trajectories"]["table_i"]
        model = model_curves(
            s["robot"], *planned_motion("table_i", spec, 1.0 / config["signal"]["resample_hz"], s["robot"])
        )
        with pytest.raises(LogFormatError, match="the robot ran another motion than trajectory table_i"):
            check_motion(s["result"]["synced"], model, name, "table_i", f"{name}/session.yaml")


def test_a_program_run_at_other_times_than_its_file_is_refused(tmp_path, config, monkeypatch):
    """The robot runs the program's moves 15 % longer than the joint file it declares: the same
    waypoints at other times, refused (the distances and ranges alone do not tell)."""
    cfg = {**config, "trajectories": {**config["trajectories"], "lab_program": og.write_program(tmp_path / "p.csv")}}
    monkeypatch.setattr(og, "MOVES", og.MOVES * np.array([1.0, 1.0, 1.15, 1.0]))
    og.write_session_folder(tmp_path / "raw" / "retimed", cfg, ALPHAS["lab_a"], "lab_program", 9)
    result = process_session(cfg, tmp_path / "raw" / "retimed", cfg["signal"]["interpolation"])
    robot = Robot.from_config(cfg["robot"]).with_alpha(*ALPHAS["lab_a"])
    spec = cfg["trajectories"]["lab_program"]
    model = model_curves(robot, *planned_motion("lab_program", spec, 1.0 / cfg["signal"]["resample_hz"], robot))
    assert whole_departure(result["synced"], model) > 1.3 * MAX_WHOLE_DEPARTURE
    with pytest.raises(LogFormatError, match="give its program as a kind: joint_file trajectory"):
        check_motion(result["synced"], model, "retimed", "lab_program", "retimed/session.yaml")


def test_identified_losses_hold_the_generators_and_an_unresolvable_transition_is_said(sessions):
    held = excluded = 0
    for name, s in sessions.items():
        table = s["drive"]
        for r in table[table.parameter.isin(["rotor_inertia", "coulomb", "viscous", "efficiency"])].itertuples():
            true = og.TRUTH[r.parameter][r.axis - 1]
            if r.parameter in ("coulomb", "viscous"):
                true *= s["friction"][RUNS_OF_AXIS[r.axis]].mean()  # the cycles' mean friction
            assert r.identifiable, (name, r.reason)
            inside = r.ci_low <= true <= r.ci_high
            held, excluded = held + inside, excluded + (not inside)
            assert r.ci_low >= 0.0 and (r.parameter != "efficiency" or r.ci_high <= 1.0)
        # 0.03-0.06 rad/s of transition under a 0.02-0.04 rad/s velocity step: not identifiable, and why
        speed = table[table.parameter == "coulomb_speed"]
        assert not speed.identifiable.any() and speed.reason.str.contains("velocity resolution").all()
    assert held >= 0.9 * (held + excluded), (held, excluded)


def _friction_level(s: dict) -> np.ndarray:
    """Per axis the mean friction scale of the cycles that log the axis' velocity and torque."""
    return np.array([s["friction"][RUNS_OF_AXIS[a]].mean() for a in (1, 2, 3)])


def _true_at(identified: dict, level: np.ndarray) -> dict:
    """The generator's true losses at the friction ``level`` (3,), the identified dither kept."""
    return {**identified, **{k: og.TRUTH[k] * (level if k in ("coulomb", "viscous") else 1.0) for k in og.TRUTH}}


def test_the_drive_model_with_the_other_sessions_losses_predicts_the_measured_abs_energy(sessions, config):
    """Leave one session out, on the measured motion: |E| per axis as close as the true losses at
    the other sessions' friction level predict it (within 0.3 % of that floor: a session's friction
    level, 2-6 % off the others' here, is what no other session can tell), and the model's form
    with the true losses at its own level within 0.5 %."""
    speed = config["drive"]["coulomb_speed"]

    def abs_errors(s, values):
        measured = measured_curves(s["result"]["synced"], s["model"], s["robot"])
        v = validate(
            s["model"],
            experiment(s["result"]["synced"], s["result"]["power"], s["model"].phase),
            DriveTrain.from_values(values, speed=speed),
            measured,
        )
        return v[(v.model == "drive_measured") & (v.quantity == "energy_abs")].rel_error.to_numpy()

    for name, s in sessions.items():
        rest = [o for other, o in sessions.items() if other != name]
        identified = drive_values(pooled([o["drive"] for o in rest]))
        level = np.mean([_friction_level(o) for o in rest], axis=0)

        loo, floor, own = (
            abs_errors(s, v)
            for v in (identified, _true_at(identified, level), _true_at(identified, _friction_level(s)))
        )
        assert loo.size == 3 and (np.abs(loo - floor) < 0.003).all(), (name, loo, floor)
        assert (np.abs(own) < 0.005).all(), (name, own)

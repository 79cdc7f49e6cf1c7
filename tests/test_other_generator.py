"""The signal stages, the identification and the drive model on sessions the project's rig did not
make (tests/other_generator.py: another motion program given as a joint_file, the declared loss
form on the exact motion, 8000-count encoders differenced per 2 ms, 0.1 % current noise)."""

from __future__ import annotations

import numpy as np
import other_generator as og
import pytest

from pipeline.analysis.curves import model_curves
from pipeline.analysis.departure import MAX_DEPARTURE, departures
from pipeline.analysis.identify import identify
from pipeline.analysis.measured_motion import measured_curves
from pipeline.analysis.pooled_losses import drive_values, pooled
from pipeline.analysis.validation import validate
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
        assert max(departures(s["result"]["synced"], s["model"]).values()) < MAX_DEPARTURE / 4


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
            s["result"]["synced"],
            s["result"]["power"],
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

"""The program generator (tests/program_generator.py) on a task-like motion of a robot other than
the project's: its drive torque is the project's drive model, the signal stages find the cycles
of its logs, and the identification holds most of its true losses (a task is not designed for
identification: not every loss need be told apart on it)."""

from __future__ import annotations

import numpy as np
import program_generator as pg

from pipeline.analysis.curves import model_curves
from pipeline.analysis.identify import identify
from pipeline.io.session import read_session
from pipeline.model import Robot, inverse_dynamics
from pipeline.model.drive import PARAMETERS, DriveTrain, motor_torque
from pipeline.motion.planned import planned_motion
from pipeline.signals.accuracy import process_session


def test_a_task_on_another_robot_is_segmented_and_its_losses_mostly_identified(tmp_path, config):
    case = pg.random_robot(1)
    motion = pg.task_like_motion(1, case)
    assert not np.allclose(case["robot"]["a"], config["robot"]["a"])  # not the project's robot

    # the generator's drive torque is pipeline.model.drive's, friction drift included
    robot = Robot.from_config(pg.robot_config(config["robot"], case))
    q, qd, qdd = motion(np.linspace(0.0, pg.CYCLE, 901))
    tau_rb = inverse_dynamics(robot, q, qd, qdd)
    losses, scale = case["losses"], 1.07
    drifted = {**losses, **{k: losses[k] * scale for k in pg.FRICTION_LOSSES}}
    for values, friction in ((losses, 1.0), (drifted, scale)):
        expected = motor_torque(DriveTrain(**{k: values[k] for k in pg.LOSSES}), tau_rb, qd, qdd)
        np.testing.assert_allclose(pg.drive_torque(losses, tau_rb, qd, qdd, friction), expected, rtol=0, atol=1e-9)

    # the lab declares its task as the joint program it ran
    spec = pg.write_program_file(tmp_path / "program.csv", motion, pg.CYCLE, case["alpha"])
    cfg = {**config, "trajectories": {**config["trajectories"], "lab_program": spec}}
    folder = tmp_path / "raw" / "lab"
    made = pg.write_program_session(folder, cfg, case, motion, pg.CYCLE, seed=1, trajectory="lab_program")
    session = read_session(folder)
    assert session.robot_config(cfg["robot"]) == pg.robot_config(cfg["robot"], case)

    result = process_session(cfg, folder, cfg["signal"]["interpolation"])
    complete = sum(int(cycles.complete.sum()) for _, cycles in result["runs"].values())
    assert complete >= 20, complete  # of 6 runs x 5 cycles

    robot = Robot.from_config(session.robot_config(cfg["robot"]))
    model = model_curves(robot, *planned_motion("lab_program", spec, 1.0 / cfg["signal"]["resample_hz"], robot))
    d = cfg["drive"]
    table = identify(result["synced"], model, robot, d["coulomb_speed"], d["max_vif"], list(result["parsed"].values()))
    rows = table[table.parameter.isin(PARAMETERS)]
    assert len(rows) == 12
    true = np.array([made["truth"][r.parameter][r.axis - 1] for r in rows.itertuples()])
    held = (rows.ci_low.to_numpy() <= true) & (true <= rows.ci_high.to_numpy())
    assert held.sum() >= 8, rows.assign(true=true, held=held)[["axis", "parameter", "true", "ci_low", "ci_high"]]

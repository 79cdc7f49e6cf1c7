"""The identification program on a robot of another generator (tests/program_generator.py: none of
the rig's code, drives sized for a random robot, the sensors labs have): ``pipeline excite``
designs from the session.yaml of the robot's task alone (its losses unknown to it), and the
program, run by that generator, keeps the torque limits under the robot's *true* losses, rests at
both ends, and identifies every torque loss on every axis, its intervals holding the truth."""

from __future__ import annotations

import copy

import numpy as np
import pandas as pd
import program_generator as pg
import pytest

from pipeline.analysis.curves import model_curves
from pipeline.analysis.identification_program import design_for_session, write_program
from pipeline.analysis.identify import identify
from pipeline.io.session import read_session
from pipeline.model import Robot, inverse_dynamics
from pipeline.model.drive import PARAMETERS
from pipeline.motion.planned import planned_motion
from pipeline.signals.accuracy import process_session


def identified(cfg: dict, folder, trajectory: str, truth: dict) -> pd.DataFrame:
    """The four torque losses per axis identify gives on the session in ``folder``, with the truth."""
    result = process_session(cfg, folder, cfg["signal"]["interpolation"])
    session = read_session(folder)
    robot = Robot.from_config(session.robot_config(cfg["robot"]))
    spec = cfg["trajectories"][trajectory]
    model = model_curves(robot, *planned_motion(trajectory, spec, 1.0 / cfg["signal"]["resample_hz"], robot))
    d = cfg["drive"]
    table = identify(result["synced"], model, robot, d["coulomb_speed"], d["max_vif"], list(result["parsed"].values()))
    rows = table[table.parameter.isin(PARAMETERS)].copy()
    rows["true"] = [float(truth[r.parameter][r.axis - 1]) for r in rows.itertuples()]
    rows["held"] = (rows.ci_low <= rows["true"]) & (rows["true"] <= rows.ci_high)
    rows["width"] = rows.ci_high - rows.ci_low
    return rows.reset_index(drop=True)


def both_identified(cfg: dict, root, truths: dict) -> dict:
    """The task's and the program's sessions under ``root`` (:func:`excitation_case`'s), each
    identified against its ``truths``."""
    return {
        "task": identified(cfg, root / "raw" / "lab", "lab_task", truths["task"]),
        "program": identified(cfg, root / "raw" / "lab_excitation", "lab_program", truths["program"]),
    }


def excitation_case(config: dict, seed: int, root, **variation) -> dict:
    """Task and program of the generator's random robot ``seed``: the design, the true torque of
    the program and both identifications; ``variation`` (``drift``, ``jitter_s``) overrides the
    generator's friction drift and timing jitter of both sessions."""
    case = pg.random_robot(seed)
    cfg = copy.deepcopy(config)
    task = pg.task_like_motion(seed, case)
    cfg["trajectories"]["lab_task"] = pg.write_program_file(root / "task.csv", task, pg.CYCLE, case["alpha"])
    made_task = pg.write_program_session(
        root / "raw" / "lab", cfg, case, task, pg.CYCLE, seed, trajectory="lab_task", **variation
    )
    design = design_for_session(cfg, read_session(root / "raw" / "lab"))  # the session.yaml alone
    program = design.design.program
    write_program(design, root / "program.csv")
    cfg["trajectories"]["lab_program"] = {
        "kind": "joint_file",
        "file": str(root / "program.csv"),
        "cycle": program.cycle,
        "reference_alpha": list(case["alpha"]),
        "sweep": False,
    }
    cycles = int(round(5 * pg.CYCLE / program.cycle))  # the task's measurement time
    made_program = pg.write_program_session(
        root / "raw" / "lab_excitation", cfg, case, root / "program.csv", program.cycle, seed + 1,
        trajectory="lab_program", cycles=cycles, **variation,
    )  # fmt: skip
    robot = Robot.from_config(pg.robot_config(cfg["robot"], case))
    t = np.linspace(0.0, program.cycle, int(program.cycle * 1000) + 1)
    q, qd, qdd = program.evaluate(t)
    tau = pg.drive_torque(case["losses"], inverse_dynamics(robot, q, qd, qdd), qd, qdd)
    return {
        "case": case,
        "config": cfg,
        "truths": {"task": made_task["truth"], "program": made_program["truth"]},
        "design": design,
        "q": q,
        "qd": qd,
        "qdd": qdd,
        "tau": tau,
        **both_identified(cfg, root, {"task": made_task["truth"], "program": made_program["truth"]}),
    }


@pytest.fixture(scope="module")
def other_robot(config, tmp_path_factory):
    return excitation_case(config, 2, tmp_path_factory.mktemp("other_robot"))


def test_the_program_keeps_the_torque_limits_of_the_true_losses_and_rests_at_both_ends(other_robot):
    axes = other_robot["case"]["axes"]
    continuous = axes["gear_ratio"] * axes["torque_constant"] * axes["continuous_current"]
    tau = other_robot["tau"]
    assert (np.sqrt(np.mean(tau**2, axis=0)) <= continuous).all()  # rms within N Kt I_cont
    assert (np.abs(tau).max(axis=0) <= 3.0 * continuous).all()  # peak within 3 x
    for x in (other_robot["qd"], other_robot["qdd"]):
        assert np.abs(x[0]).max() < 1e-12 and np.abs(x[-1]).max() < 1e-12
    assert np.allclose(other_robot["q"][0], other_robot["q"][-1])


def test_the_program_identifies_every_torque_loss_with_intervals_that_hold_the_truth(other_robot):
    program, task = other_robot["program"], other_robot["task"]
    shown = program[["axis", "parameter", "true", "value", "ci_low", "ci_high", "identifiable", "held"]]
    assert len(program) == 12 and program.identifiable.all(), shown
    assert program.held.mean() >= 0.9, shown
    assert (program.width > 0).all()
    # and narrower than the task's where both identify the loss (the bench measures by how much)
    both = program.identifiable & task.identifiable
    ratio = (program.width / task.width)[both]
    assert np.median(ratio) < 1.0, ratio

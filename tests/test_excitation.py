"""The identification program (``pipeline excite``): its shape rests at both ends, it keeps the
limits it is given (checked here by the robot's dynamics and the drive model directly), its
criterion is the drive model's own sensitivity to the losses, and it runs through the
``joint_file`` reader, the rig and the segmentation like any program."""

from __future__ import annotations

import copy
from dataclasses import replace

import numpy as np
import pandas as pd
import pytest

from pipeline.analysis import excitation as ex
from pipeline.analysis import excitation_design as ed
from pipeline.analysis.identification_program import design_for_session, limits_of, write_program
from pipeline.analysis.iv_fit import coefficients
from pipeline.io.config import load_config
from pipeline.io.session import AxisSpec, Session
from pipeline.model import Robot
from pipeline.model.drive import PARAMETERS, DriveTrain, motor_torque
from pipeline.model.dynamics import inverse_dynamics
from pipeline.motion.joint_file import JointFileProgram, read_joint_file

AXES = (
    AxisSpec(20.0, 8000, 0.123, 4.0),
    AxisSpec(20.0, 8000, 0.123, 4.0),
    AxisSpec(10.0, 8000, 0.094, 3.0),
)
#: a quick design: two harmonics, one start, few iterations (the optimum is not what is tested)
QUICK = {"harmonics": 2, "starts": 1, "maxiter": 25, "cycle": 9.0}


@pytest.fixture(scope="module")
def config():
    cfg = load_config()
    cfg["excitation"] = {**cfg["excitation"], **QUICK}
    return cfg


def _session(config, folder=None, alpha=(-1.428, 2.126)) -> Session:
    from pathlib import Path
    from types import MappingProxyType

    return Session("lab", Path(folder or "."), "pick_and_place", alpha, MappingProxyType({}), AXES)


@pytest.fixture(scope="module")
def designed(config, tmp_path_factory):
    return design_for_session(config, _session(config, tmp_path_factory.mktemp("s")))


def test_the_basis_derivatives_are_the_derivatives_of_the_basis():
    t = np.linspace(0.0, 12.0, 120001)
    phi, dphi, ddphi = ex.fourier_basis(t, 12.0, 1.0, 3)
    dt = t[1] - t[0]
    np.testing.assert_allclose(np.gradient(phi, dt, axis=0)[1:-1], dphi[1:-1], atol=1e-6 * np.abs(dphi).max())
    np.testing.assert_allclose(np.gradient(dphi, dt, axis=0)[1:-1], ddphi[1:-1], atol=1e-5 * np.abs(ddphi).max())


def test_the_program_rests_at_both_ends_and_keeps_its_limits(config, designed):
    d = designed.design
    assert d.feasible and np.isfinite(designed.criterion_program)
    program = d.program
    t = np.linspace(0.0, program.cycle, int(program.cycle * 1000) + 1)  # every millisecond
    q, qd, qdd = program.evaluate(t)
    settings = config["excitation"]
    dwell = (t <= settings["dwell"]) | (t >= program.cycle - settings["dwell"])
    np.testing.assert_allclose(q[dwell], np.broadcast_to(program.rest, q[dwell].shape), atol=1e-12)
    assert np.abs(qd[dwell]).max() < 1e-12 and np.abs(qdd[dwell]).max() < 1e-12
    assert np.abs(q - program.rest).max() > 0.05  # it moves
    lo, hi = np.asarray(settings["joint_limits"]).T
    assert (q >= lo - 1e-9).all() and (q <= hi + 1e-9).all()
    assert (np.abs(qd) <= np.asarray(settings["velocity"]) * (1 + 1e-6)).all()
    assert (np.abs(qdd) <= np.asarray(settings["acceleration"]) * (1 + 1e-6)).all()
    # the torque, from the robot's dynamics and the prior drive directly
    robot = Robot.from_config(_session(config).robot_config(config["robot"]))
    drive = ex.prior_drive(AXES)
    tau = motor_torque(drive, inverse_dynamics(robot, q, qd, qdd), qd, qdd)
    continuous = np.array([a.gear_ratio * a.torque_constant * a.continuous_current for a in AXES])
    assert (np.sqrt(np.mean(tau**2, axis=0)) <= settings["rms_share"] * continuous * (1 + 1e-6)).all()
    assert (np.abs(tau).max(axis=0) <= settings["peak_ratio"] * continuous * (1 + 1e-6)).all()
    assert settings["peak_ratio"] <= 3.0 and settings["rms_share"] <= 1.0  # the bounds hold with margin


def test_the_printout_compares_with_the_task_in_the_same_measurement_time(designed):
    table = designed.table
    assert len(table) == 15 and set(table.parameter) == {*PARAMETERS, "coulomb_speed"}
    assert designed.criterion_task is not None and designed.task_note == ""
    both = table.dropna(subset=["ratio"])
    np.testing.assert_allclose(both.ratio, both.half_width_program / both.half_width_task)


def test_the_information_is_the_drive_models_own_sensitivity(config):
    """The four losses' information of a cycle equals the one built from central differences of
    :func:`pipeline.model.drive.motor_torque` in each loss, on the fast samples; the Coulomb
    speed's likewise on the slow ones the reading resolves (a reading of 10^9 counts a turn)."""
    robot = Robot.from_config(_session(config).robot_config(config["robot"]))
    fine = (AxisSpec(20.0, 10**9, 0.123, 4.0),) * 2 + (AxisSpec(10.0, 10**9, 0.094, 3.0),)
    reading = ex.Reading.of_axes(fine, 0.002, 0.03, 0.001)
    rng = np.random.default_rng(3)
    program = ex.FourierProgram(9.0, 1.0, np.array([0.2, -0.5, 1.0]), rng.normal(0, 0.4, (3, 5)))
    motion = ex.servo_motion(program.evaluate, 9.0, reading.servo_period)
    drive = DriveTrain(
        rotor_inertia=[2e-3, 2.2e-3, 3e-4], coulomb=[0.1, 0.09, 0.02], viscous=[0.01, 0.012, 0.002],
        efficiency=[0.9, 0.88, 0.92], coulomb_speed=0.02,
    )  # fmt: skip
    F, Fcs = ex.information(robot, motion, drive, reading)
    idx = np.arange(0, motion.t.size, 15)
    q, qdd = motion.q[idx], motion.qdd[idx]
    tau_rb = inverse_dynamics(robot, q, motion.qd[idx], qdd)
    qd = ex.read_velocity(motion, reading)[idx]  # the losses' columns take the velocity as read
    lag = 0.5 * reading.servo_period * np.abs(motion.qdd).max(axis=0) + reading.velocity_step
    assert (np.abs(qd - motion.qd[idx]) <= lag).all()  # half a servo period behind, no count lost

    def torque(**changed):
        return motor_torque(replace(drive, **changed), tau_rb, qd, qdd)

    jac = np.zeros((idx.size, 3, 4))
    for i, name in enumerate(PARAMETERS):
        for j in range(3):
            h = 1e-6 * getattr(drive, name)[j]
            up, down = getattr(drive, name).copy(), getattr(drive, name).copy()
            up[j] += h
            down[j] -= h
            jac[:, j, i] = (torque(**{name: up}) - torque(**{name: down}))[:, j] / (2 * h)
    fast = np.abs(qd) >= 0.15 * np.abs(qd).max(axis=0)
    for j in range(3):
        w = fast[:, j] / reading.torque_sd[j] ** 2
        expected = jac[:, j].T @ (jac[:, j] * w[:, None])
        np.testing.assert_allclose(F[j], expected, rtol=1e-5, atol=1e-8 * np.abs(expected).max())
    h = 1e-7
    dspeed = (torque(coulomb_speed=0.02 + h) - torque(coulomb_speed=0.02 - h)) / (2 * h)
    slow = ~fast & (np.abs(qd) >= reading.velocity_step)
    np.testing.assert_allclose(Fcs, np.sum(slow * dspeed**2, axis=0) / reading.torque_sd**2, rtol=1e-5)


def test_the_velocity_as_read_steps_by_one_count_per_servo_period():
    reading = ex.Reading.of_axes(AXES, 0.002, 0.03, 0.001)
    t = np.linspace(0.0, 1.0, 501)
    q = np.stack([0.3 * t, -0.7 * t, 1.1 * t**2], 1)
    motion = ex.Motion(t, q, np.gradient(q, t, axis=0), np.zeros_like(q))
    v = ex.read_velocity(motion, reading)
    steps = v / reading.velocity_step
    np.testing.assert_allclose(steps, np.round(steps), atol=1e-9)  # whole counts
    np.testing.assert_allclose(v[1:].mean(axis=0), (q[-1] - q[0]) / 1.0, rtol=0.02)
    np.testing.assert_allclose(reading.velocity_step, 2 * np.pi / (np.array([20, 20, 10]) * 8000 * 0.002))


def test_a_program_excites_what_a_one_speed_motion_cannot(config):
    """On a motion of one speed per joint (a triangle wave: theta' = +-v, theta'' = 0 between the
    turns) the rotor inertia has no column and Coulomb and viscous friction nearly one (the
    viscous half-width over half its value); a designed program puts every loss within 25 % (the
    friction's drift between cycles is the two frictions' floor) and halves the viscous
    half-width at least."""
    robot = Robot.from_config(_session(config).robot_config(config["robot"]))
    reading = ex.Reading.of_axes(AXES, 0.002, 0.03, 0.001)
    drive = ex.prior_drive(AXES)
    t = np.linspace(0.0, 9.0, 4501)
    tri = 2 * np.abs(((t / 3.0) % 1.0) - 0.5) - 0.5  # a triangle of period 3 s: slope +-2/3 per s
    q = np.stack([0.8 * tri, -0.6 + 0.6 * tri, 1.2 + 0.8 * tri], 1)
    one_speed = ex.Motion(t, q, np.gradient(q, t, axis=0), np.zeros_like(q))
    _, task = ex.assess(robot, one_speed, drive, reading, 270.0, 9.0)
    session = _session(config)
    limits = limits_of(config["excitation"], AXES)
    made = ed.design(robot, limits, reading, drive, 9.0, 1.0, 2, seed=2, starts=1, maxiter=25)
    _, program = ex.assess(robot, ex.servo_motion(made.program.evaluate, 9.0, 0.002), drive, reading, 270.0, 9.0)
    assert session.trajectory == "pick_and_place"
    prior = np.stack([getattr(drive, n) for n in PARAMETERS], 1)
    assert np.isinf(task[:, 0]).all()  # no acceleration: no rotor inertia
    # one speed: Coulomb and viscous apart only by the reading's count jitter and the turns
    assert (task[:, 2] / prior[:, 2] > 0.5).all()
    assert np.isfinite(program[:, :4]).all() and (program[:, :4] / prior < 0.25).all()  # each within 25 %
    assert (program[:, 2] < 0.5 * task[:, 2]).all()  # the viscous friction told from the Coulomb


def test_the_program_round_trips_through_the_joint_file_reader_and_the_rig(config, designed, tmp_path):
    """The CSV ``pipeline excite`` writes is a program the joint_file reader takes, whose smoothed
    derivatives are the program's; a rig session that runs it is segmented into complete cycles."""
    from pipeline.rig.simulate import simulate_session
    from pipeline.signals.accuracy import compare_with_truth, process_session

    path = tmp_path / "program.csv"
    write_program(designed, path)
    program = designed.design.program
    t, q = read_joint_file(path, program.cycle)
    assert t[0] == 0.0 and t[-1] == pytest.approx(program.cycle) and np.allclose(q[0], q[-1])
    spec = {"kind": "joint_file", "file": str(path), "cycle": program.cycle, "reference_alpha": [-1.428, 2.126]}
    smoothed = JointFileProgram.from_spec(spec)
    grid = np.linspace(0.0, program.cycle, 901)
    for got, want, share in zip(smoothed.evaluate(grid), program.evaluate(grid), (0.002, 0.01, 0.05), strict=True):
        assert np.abs(got - want).max() <= share * np.abs(want).max(), share
    cfg = copy.deepcopy(config)
    cfg["trajectories"]["excitation"] = spec
    cfg["rig"]["cycles_per_run"] = 3
    cfg["rig"]["sessions"] = {"excited": {"alpha": [-1.428, 2.126], "trajectory": "excitation"}}
    simulate_session(cfg, "excited", tmp_path / "raw" / "excited", tmp_path / "truth" / "excited")
    res = process_session(cfg, tmp_path / "raw" / "excited", cfg["signal"]["interpolation"])
    runs = compare_with_truth(res, tmp_path / "truth" / "excited")["runs"]
    assert runs.incomplete_counted.sum() == 0 and runs.complete_dropped.sum() == 0
    assert res["synced"].cycle.max() >= 3


def test_pipeline_excite_writes_the_program_and_refuses_a_bad_cycle(tmp_path, capsys):
    from pipeline.cli import main
    from pipeline.io.session import write_session

    folder = tmp_path / "lab"
    write_session(
        folder,
        {
            "trajectory": "pick_and_place",
            "alpha": [-1.428, 2.126],
            "robot": {},
            "axes": [{k: v for k, v in vars(a).items() if v is not None} for a in AXES],
        },
    )
    config = tmp_path / "config.yaml"
    import yaml

    cfg = load_config()
    cfg["excitation"] = {**cfg["excitation"], **QUICK}
    config.write_text(yaml.safe_dump(cfg))
    out = tmp_path / "program.csv"
    assert main(["excite", "--session-yaml", str(folder), "--out", str(out), "--config", str(config)]) == 0
    printed = capsys.readouterr().out
    assert "within every limit" in printed and "ratio" in printed
    table = pd.read_csv(out)
    assert list(table.columns) == ["t", "q1", "q2", "q3"] and table.t.iloc[-1] == pytest.approx(9.0)
    assert main(["excite", "--session-yaml", str(folder), "--out", str(tmp_path / "x.csv"), "--cycle", "1000"]) == 2
    assert "--cycle" in capsys.readouterr().err and not (tmp_path / "x.csv").exists()


def test_the_report_advises_a_program_where_the_losses_leave_something_open():
    from pipeline.analysis.excitation_advice import advice, command

    def drive(ok: bool):
        rows = [
            {"axis": a, "parameter": p, "identifiable": ok or not (a == 1 and p == "rotor_inertia")}
            for a in (1, 2, 3)
            for p in (*PARAMETERS, "coulomb_speed")
        ]
        return pd.DataFrame(rows).assign(identifiable=lambda d: d.identifiable & (d.parameter != "coulomb_speed"))

    settled = pd.DataFrame(
        {
            "architecture": ["optimum of drive", "the orthogonal arm", "the paper's optimum", "the orthogonal arm"],
            "measure": ["drive", "drive", "drive", "mechanical"],
            "saving": [0.0, 0.4, 3.0, 0.4],
            "saving_low": [0.0, -0.1, 2.0, -0.1],
            "saving_high": [0.0, 0.9, 4.0, 0.9],
        }
    )
    # robot lab: axis 1's rotor inertia identified by no session; robot rig: by one of two
    out = advice({"lab": {"a": drive(False)}, "rig": {"b": drive(False), "c": drive(True)}}, {"table_i": settled})
    assert out["needed"]
    lab, rig = out["robots"]
    assert lab["missing"] == [(1, "rotor_inertia")] and rig["missing"] == []  # the Coulomb speed is no torque loss
    expected = "pipeline excite --session-yaml data/raw/a/session.yaml --out data/excitation/a.csv"
    assert lab["command"] == command("a") == expected
    # the orthogonal arm's drive saving reaches zero: undecided; under the link's measure no loss decides
    assert [(u["architecture"], u["measure"]) for u in out["undecided"]] == [("the orthogonal arm", "drive")]
    calm = advice({"rig": {"c": drive(True)}}, {"table_i": settled[settled.architecture != "the orthogonal arm"]})
    assert not calm["needed"] and calm["undecided"] == []
    # the page says it: the losses, the undecided saving and the command; or that none is needed
    from jinja2 import Environment, PackageLoader

    from pipeline.report import formatting

    template = Environment(loader=PackageLoader("pipeline.report", "templates"), autoescape=True)
    text = template.get_template("excitation.html.j2").render(excitation=out, fmt=formatting.number)
    assert "no session identifies axis 1 rotor_inertia" in text and f"<code>{expected}</code>" in text
    assert "On table_i, under drive, the orthogonal arm saves 0.4 % (-0.1 – 0.9 %)" in text.replace("−", "-")
    calm_text = template.get_template("excitation.html.j2").render(excitation=calm, fmt=formatting.number)
    assert "no identification program is needed" in calm_text and "leave losses open" not in calm_text


def test_the_drift_and_timing_terms_are_the_generalised_least_squares_information(config):
    """With a friction level common to a cycle's samples (sd ``drift``) and a timing misfit, the
    information is J' V^-1 J for V = diag(sigma^2 + (timing tau')^2) + drift^2 f f' on the fast
    samples, inverted here directly; both terms only take information away."""
    robot = Robot.from_config(_session(config).robot_config(config["robot"]))
    reading = ex.Reading.of_axes(AXES, 0.002, 0.03, 0.001)
    program = ex.FourierProgram(9.0, 0.5, np.array([0.2, -0.5, 1.0]), np.random.default_rng(4).normal(0, 0.4, (3, 5)))
    motion = ex.logged_motion(program.evaluate, 9.0, reading)
    drive = ex.prior_drive(AXES)
    plain, _ = ex.information(robot, motion, drive, reading, smooth=True)
    F, _ = ex.information(robot, motion, drive, reading, True, timing=1e-3, drift=0.05)
    fast = ex._soft_step(np.abs(motion.qd) / np.abs(motion.qd).max(axis=0) - 0.15, 0.02)
    tau_rb = inverse_dynamics(robot, motion.q, motion.qd, motion.qdd)
    friction = drive.coulomb * np.tanh(motion.qd / drive.coulomb_speed) + drive.viscous * motion.qd
    for j in range(3):
        m = _motoring(drive, tau_rb, motion)[:, j]  # the smooth split of the power's direction
        X = np.stack(
            [
                tau_rb[:, j] * m,
                motion.qdd[:, j] * m,
                tau_rb[:, j] * (1 - m),
                motion.qdd[:, j] * (1 - m),
                np.tanh(motion.qd[:, j] / drive.coulomb_speed),
                motion.qd[:, j],
            ],
            1,
        )
        c, dc = coefficients(np.array([getattr(drive, n)[j] for n in PARAMETERS]))
        tau = X @ c  # the prior's motor torque, the split blended as the optimiser's
        keep = fast[:, j] > 1e-9  # the weights' support: a weight w is a variance sigma^2 / w
        noise = reading.torque_sd[j] ** 2 + ex.regressor_variance(robot, motion.q, drive, reading, m[:, None])[:, j]
        var = (noise + (1e-3 * np.gradient(tau, motion.t)) ** 2)[keep] / fast[keep, j]
        V = np.diag(var) + 0.05**2 * np.outer(friction[keep, j], friction[keep, j])
        J = X[keep] @ dc
        np.testing.assert_allclose(F[j], J.T @ np.linalg.solve(V, J), rtol=1e-6)
        assert np.all(np.linalg.eigvalsh(plain[j] - F[j]) >= -1e-9 * np.abs(plain[j]).max())


def test_the_acceleration_noise_is_what_the_derivative_of_the_read_velocity_carries():
    """Encoders of 8000 counts differenced per 2 ms, polled every 16-42 ms (30 ms on average),
    resampled and differentiated as identify does: theta'' is off by the reading's
    ``acceleration_sd`` (modelled on an even 30 ms), within 15 %."""
    from pipeline.analysis.measured_motion import derivative
    from pipeline.signals.resample import interpolate

    reading = ex.Reading.of_axes(AXES, 0.002, 0.03, 0.001)
    rng = np.random.default_rng(11)
    servo = np.arange(0.0, 120.0, 0.002)
    omega = 2 * np.pi * np.array([0.31, 0.23, 0.17])  # each joint's own sine, about 1.5 rad/s at its peak
    phase = omega * servo[:, None] + np.array([0.0, 1.0, 2.0])
    q, qd = np.sin(phase), omega * np.cos(phase)
    read = ex.read_velocity(ex.Motion(servo, q, qd, qd), reading)  # whole counts, per servo period
    ticks = np.cumsum(rng.integers(8, 22, size=servo.size // 8))
    ticks = ticks[ticks < servo.size]
    grid = np.arange(servo[ticks[0]], servo[ticks[-1]], 0.005)
    mid = slice(grid.size // 10, -grid.size // 10)
    for j in range(3):
        measured = derivative(interpolate(servo[ticks], read[ticks, j], grid, "cubic"), 0.005)
        exact = derivative(np.interp(grid, servo, qd[:, j]), 0.005)  # the same smoothing, no noise
        sd = np.std((measured - exact)[mid])
        assert sd == pytest.approx(reading.acceleration_sd[j], rel=0.15)


def test_the_regressors_noise_is_the_rigid_body_models_own_sensitivity(config):
    """The torque variance the velocity reading puts into the regressors equals the one built from
    the inverse dynamics' differences in each joint's theta'' (Eq. 13 by Newton-Euler, not the
    mass matrix) and theta' in the viscous term."""
    robot = Robot.from_config(_session(config).robot_config(config["robot"]))
    reading = ex.Reading.of_axes(AXES, 0.002, 0.03, 0.001)
    rng = np.random.default_rng(5)
    q, qd, qdd = rng.uniform(-2, 2, (3, 50, 3))
    drive = ex.prior_drive(AXES)
    motoring = rng.uniform(0, 1, (50, 3))
    ratio = motoring / drive.efficiency + (1 - motoring) * drive.efficiency
    base = inverse_dynamics(robot, q, qd, qdd)
    expected = (drive.viscous * reading.velocity_sd) ** 2 + np.zeros((50, 3))
    for k in range(3):
        step = np.zeros(3)
        step[k] = reading.acceleration_sd[k]
        change = inverse_dynamics(robot, q, qd, qdd + step) - base
        change[:, k] += drive.rotor_inertia[k] * step[k]
        expected += (ratio * change) ** 2
    np.testing.assert_allclose(ex.regressor_variance(robot, q, drive, reading, motoring), expected, rtol=1e-9)


def _motoring(drive, tau_rb, motion):
    power = (tau_rb + drive.rotor_inertia * motion.qdd) * motion.qd
    return ex._soft_step(power / np.abs(power).max(axis=0), 0.02)


def test_a_bad_drive_file_is_refused_in_one_line(tmp_path, capsys):
    from pipeline.cli import main
    from pipeline.io.session import write_session

    folder = tmp_path / "lab"
    axes = [{k: v for k, v in vars(a).items() if v is not None} for a in AXES]
    write_session(folder, {"trajectory": "pick_and_place", "alpha": [-1.428, 2.126], "robot": {}, "axes": axes})
    bad = tmp_path / "drive.parquet"
    bad.write_text("not parquet")
    args = ["excite", "--session-yaml", str(folder), "--out", str(tmp_path / "p.csv"), "--drive", str(bad)]
    assert main(args) == 2
    err = capsys.readouterr().err.strip().splitlines()
    assert len(err) == 1 and "drive.parquet" in err[0] and "not a drive.parquet" in err[0], err
    assert not (tmp_path / "p.csv").exists()
    from pipeline.analysis.identification_program import drive_values
    from pipeline.errors import LogFormatError

    with pytest.raises(LogFormatError, match="not a drive.parquet"):
        drive_values(bad)


def test_an_end_point_that_no_scale_brings_within_the_limits_is_repaired_into_them(config):
    """SLSQP out of iterations can stop where the motion breaks a limit while a joint barely
    clears its onset: scaling it toward rest keeps the limits only once that onset is lost. The
    repair finds the nearest program that keeps both, within every limit every servo period,
    and near the end point it repairs."""
    robot = Robot.from_config(_session(config).robot_config(config["robot"]))
    reading = ex.Reading.of_axes(AXES, 0.002, 0.03, 0.001)
    drive = ex.prior_drive(AXES)
    limits = limits_of(config["excitation"], AXES)
    free = ed._Problem(robot, limits, reading, drive, 9.0, 0.5, 2, 0.5, 0.0)
    z = free.start(np.random.default_rng(3))
    z[3:] *= 1.0 / (1.0 - ed.limit_margin(robot, free.motion(z, "check"), drive, limits))  # about at a limit
    z[3:] *= 1.3  # now past it by a fifth or more
    moved = np.abs(free.motion(z, "open").q - z[None, :3]).min()
    problem = ed._Problem(robot, limits, reading, drive, 9.0, 0.5, 2, 0.5, 0.97 * moved)  # a joint just clears it
    assert problem.onset_margins(z).min() > 0
    assert not problem.holds(z)[0]
    ok, _, _ = problem.scaled_back(z)
    assert not ok  # 0.97 of the motion loses the onset before 0.8 of it keeps the limits
    ok, fixed, motion = problem.scaled_back(problem.repaired(z, 10))
    assert ok and problem.holds(fixed)[0]
    assert ed.limit_margin(robot, motion, drive, limits) >= 0
    assert problem.onset_margins(fixed).min() >= -1e-6
    assert np.linalg.norm(fixed[3:] - z[3:]) < 0.5 * np.linalg.norm(z[3:])  # near it, not rest

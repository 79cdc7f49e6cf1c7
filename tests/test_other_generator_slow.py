"""The issue-37 class of sessions from the other generator (tests/other_generator.py): slow
out-and-back moves of 3 s with dwells (peak theta'' about 1 rad/s^2), small losses (a base with
no gravity whose rotor inertia carries under 1 % of its torque), 8000-count encoders differenced
per 2 ms and 0.1 % current noise. Of the 45 values with a truth (3 sessions x 3 axes x N^2 Jm,
N Tc, N^2 B, eta, v) at least 75 % of the intervals hold it, at most 10 % exclude it, none has
zero width, and the drive model's |E| on the measured motion with the session's own losses is
within 1 % per axis."""

from __future__ import annotations

import numpy as np
import other_generator as og
import pytest

from pipeline.analysis.curves import model_curves
from pipeline.analysis.identify import identify
from pipeline.analysis.measured_motion import measured_curves
from pipeline.analysis.pooled_losses import drive_values
from pipeline.analysis.validation import experiment, validate
from pipeline.io.session import read_session
from pipeline.model import Robot
from pipeline.model.drive import DriveTrain
from pipeline.motion.planned import planned_motion
from pipeline.signals.accuracy import process_session

SLOW = {
    "MOVES": np.array([[1.4, 0.3, 3.0, 4.8], [-1.3, 0.5, 3.0, 5.0], [1.2, 0.4, 3.0, 5.2]]),
    "HOME": np.array([0.2, -0.7, 2.0]),
    "TRUTH": {
        "rotor_inertia": np.array([0.003, 0.003, 0.0008]),
        "coulomb": np.array([0.05, 0.05, 0.02]),
        "viscous": np.array([0.03, 0.03, 0.01]),
        "efficiency": np.array([0.85, 0.85, 0.85]),
        "coulomb_speed": np.array([0.05, 0.05, 0.05]),
    },
    "GEAR": np.array([10.0, 10.0, 10.0]),
}
ALPHAS = {"slow_a": [-1.5707963268, 3.1415926536], "slow_b": [-2.0943951024, 3.6651914292], "slow_c": [-1.2, 2.8]}
RUNS_OF_AXIS = {1: [0, 3], 2: [1, 4], 3: [2, 5]}


@pytest.fixture(scope="module")
def sessions(tmp_path_factory, config):
    saved = {k: getattr(og, k) for k in SLOW}
    for k, v in SLOW.items():
        setattr(og, k, v)
    try:
        root = tmp_path_factory.mktemp("slow")
        spec = og.write_program(root / "program.csv")
        cfg = {**config, "trajectories": {**config["trajectories"], "lab_program": spec}}
        out = {}
        for seed, (name, alpha) in enumerate(ALPHAS.items(), start=11):
            made = og.write_session_folder(root / "raw" / name, cfg, alpha, "lab_program", seed)
            result = process_session(cfg, root / "raw" / name, cfg["signal"]["interpolation"])
            robot = Robot.from_config(read_session(root / "raw" / name).robot_config(cfg["robot"]))
            model = model_curves(robot, *planned_motion("lab_program", spec, 1.0 / cfg["signal"]["resample_hz"], robot))
            d = cfg["drive"]
            parsed = list(result["parsed"].values())
            drive = identify(result["synced"], model, robot, d["coulomb_speed"], d["max_vif"], parsed)
            out[name] = {"result": result, "model": model, "robot": robot, "drive": drive, "friction": made["friction"]}
        yield out
    finally:
        for k, v in saved.items():
            setattr(og, k, v)


def test_the_intervals_hold_the_truth_and_none_is_narrow_where_the_data_say_nothing(sessions):
    held = excluded = missing = 0
    for s in sessions.values():
        t = s["drive"]
        for r in t[t.parameter.isin(list(SLOW["TRUTH"]))].itertuples():
            true = SLOW["TRUTH"][r.parameter][r.axis - 1]
            if r.parameter in ("coulomb", "viscous"):
                true *= s["friction"][RUNS_OF_AXIS[r.axis]].mean()
            if not (np.isfinite(r.ci_low) and np.isfinite(r.ci_high)):
                missing += 1
                continue
            assert r.ci_high - r.ci_low > 0.0, r
            inside = r.ci_low <= true <= r.ci_high
            held, excluded = held + inside, excluded + (not inside)
    total = held + excluded + missing
    assert total == 45
    assert held >= 0.75 * total and excluded <= 0.1 * total, (held, excluded, missing)


def test_the_drive_model_on_the_measured_motion_explains_the_measured_abs_energy(sessions, config):
    for name, s in sessions.items():
        measured = measured_curves(s["result"]["synced"], s["model"], s["robot"])
        train = DriveTrain.from_values(drive_values(s["drive"]), speed=config["drive"]["coulomb_speed"])
        v = validate(
            s["model"], experiment(s["result"]["synced"], s["result"]["power"], s["model"].phase), train, measured
        )
        err = v[(v.model == "drive_measured") & (v.quantity == "energy_abs")].rel_error.to_numpy()
        assert err.size == 3 and (np.abs(err) < 0.01).all(), (name, err)

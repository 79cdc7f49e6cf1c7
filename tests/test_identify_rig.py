"""Drive-train identification on sessions of the simulated rig with known losses: its config's, none,
other gears, and behind the sensors labs have (pipeline.bench.drive), the truth taken from the rig's
own parameters."""

from __future__ import annotations

import numpy as np
import pytest
from program_generator import logged_axes

from pipeline.analysis.measured_motion import measured_curves
from pipeline.analysis.pooled_losses import drive_values, pooled
from pipeline.analysis.validation import experiment, validate
from pipeline.bench.drive import CASES, case_config, session_result, true_values
from pipeline.io.config import load_config
from pipeline.model.drive import PARAMETERS, DriveTrain
from pipeline.rig.simulate import simulate_session


@pytest.mark.parametrize("case", ["config", "zero losses", "other gears", "lab sensors"])
def test_identified_losses_hold_the_rigs_and_predict_its_energy(case, tmp_path):
    config = load_config()
    cfg = case_config(config, CASES[case])
    raw, truth_dir = tmp_path / "raw" / "orthogonal", tmp_path / "truth" / "orthogonal"
    simulate_session(cfg, "orthogonal", raw, truth_dir)
    s = session_result(cfg, raw, truth_dir)
    truth = true_values(cfg["rig"]["axes"], s["scale"])
    table = s["drive"]
    known = table[table.parameter.isin(list(truth))].copy()
    known["true"] = [float(truth[r.parameter][r.axis - 1]) for r in known.itertuples()]
    checked = known[known.identifiable & np.isfinite(known["true"])]
    inside = (checked.ci_low <= checked["true"]) & (checked["true"] <= checked.ci_high)
    # the target behind the sensors labs have: three quarters of one session's intervals hold the
    # truth (over the bench's sessions and seeds nine in ten do)
    assert len(checked) >= 12 and inside.mean() >= (0.75 if case == "lab sensors" else 0.85), checked[~inside]
    # each axis is fitted on the complete cycles of the runs whose signal set logs both its velocity
    # and its torque (2 of the 6), the logs the identification program's printed intervals assume
    both = np.array([len(runs) for runs in logged_axes(cfg["rig"]["signal_sets"])])
    logged = both * cfg["rig"]["cycles_per_run"]
    fitted = table[table.parameter.isin(PARAMETERS)].groupby("axis").cycles.max().to_numpy()
    assert (fitted <= logged).all() and (fitted > logged / 2).all(), (fitted, logged)
    if case == "config":
        assert (logged * config["excitation"]["cycle"] == config["excitation"]["measurement_s"]).all()
    # the friction's smoothing speed follows the gears (the plant's 0.5 rad/s of motor speed over N);
    # without Coulomb friction there is nothing to shape and it is not identifiable
    speed = known[known.parameter == "coulomb_speed"]
    assert len(speed) == 3
    if case == "zero losses":
        assert not speed.identifiable.any()
    elif case == "lab sensors":  # a velocity step of 0.02-0.04 rad/s cannot resolve a turn over 0.025-0.05
        assert not speed.identifiable.any() and speed.reason.str.contains("velocity resolution").all(), speed
        assert (table[table.parameter != "coulomb_speed"].identifiable).all()
    else:
        assert speed.identifiable.all()
        np.testing.assert_allclose(speed.value, speed["true"], rtol=0.15)
    # on the measured motion, the drive model with the session's losses predicts its mean |E| within 1 %
    train = DriveTrain.from_values(drive_values(pooled([table])), speed=cfg["drive"]["coulomb_speed"])
    measured = measured_curves(s["result"]["synced"], s["model"], s["robot"])
    v = validate(s["model"], experiment(s["result"]["synced"], s["result"]["power"], s["model"].phase), train, measured)
    v = v[(v.model == "drive_measured") & (v.quantity == "energy_abs")]
    assert len(v) == 3 and (v.rel_error.abs() < 0.01).all(), v.to_string()
    assert (v.experiment_low < v.experiment_total).all() and (v.experiment_total < v.experiment_high).all()


def test_the_drive_models_band_spans_the_losses_uncertainty(tmp_path):
    """validation.parquet's model_low/high: the totals over draws of the losses; draws without any
    uncertainty collapse it onto the total, a spread between sessions widens it; rigid: no band."""
    from pipeline.analysis.pooled_losses import stacked_drive_train_draws

    cfg = load_config()
    raw, truth_dir = tmp_path / "raw" / "orthogonal", tmp_path / "truth" / "orthogonal"
    simulate_session(cfg, "orthogonal", raw, truth_dir)
    s = session_result(cfg, raw, truth_dir)
    table = pooled([s["drive"]])
    train = DriveTrain.from_values(drive_values(table), speed=cfg["drive"]["coulomb_speed"])
    measured = measured_curves(s["result"]["synced"], s["model"], s["robot"])
    args = (s["model"], experiment(s["result"]["synced"], s["result"]["power"], s["model"].phase), train, measured)

    def band(t):
        draws = stacked_drive_train_draws(t, 100, np.random.default_rng(0), speed=cfg["drive"]["coulomb_speed"])
        d = validate(*args, draws)
        assert d[d.model == "rigid"].model_low.isna().all()
        d = d[(d.model == "drive_measured") & (d.quantity == "energy_abs")]
        eps = 1e-12 * d.model_total.abs()  # cumulative and plain trapezoid sums differ in the last bits
        assert ((d.model_low <= d.model_total + eps) & (d.model_total - eps <= d.model_high)).all(), d.to_string()
        return d

    exact = table.assign(ci_low=table.value, ci_high=table.value, spread=0.0)
    d = band(exact)
    np.testing.assert_allclose(d.model_low, d.model_total, rtol=1e-12)
    np.testing.assert_allclose(d.model_high, d.model_total, rtol=1e-12)
    own, wide = band(table), band(table.assign(spread=0.2 * table.value.abs()))
    assert ((own.model_high - own.model_low) > 0).all()
    assert ((wide.model_high - wide.model_low) > (own.model_high - own.model_low)).all()


def test_the_rigs_true_losses_at_the_sessions_friction_explain_its_energy(tmp_path):
    """The bench's floor (pipeline.bench.drive.true_train): the rig's own losses at the friction
    level of the cycles logged explain the measured |E| per axis within 0.5 %; a friction level
    10 % higher adds about a tenth of what the friction adds to |E| (what a session's friction
    level does to a prediction from other sessions: |E| is convex in the level, |a + s b| is, so
    at least a tenth, and a little more where the friction turns the power's sign)."""
    from pipeline.bench.drive import true_train

    cfg = load_config()
    raw, truth_dir = tmp_path / "raw" / "orthogonal", tmp_path / "truth" / "orthogonal"
    simulate_session(cfg, "orthogonal", raw, truth_dir)
    s = session_result(cfg, raw, truth_dir)
    measured = measured_curves(s["result"]["synced"], s["model"], s["robot"])

    def abs_total(level):
        train = true_train(cfg["rig"]["axes"], level, pooled([s["drive"]]), cfg["drive"]["coulomb_speed"])
        v = validate(
            s["model"], experiment(s["result"]["synced"], s["result"]["power"], s["model"].phase), train, measured
        )
        return v[(v.model == "drive_measured") & (v.quantity == "energy_abs")].set_index("axis")

    own = abs_total(s["scale"])
    assert len(own) == 3 and (own.rel_error.abs() < 0.005).all(), own.to_string()
    friction = own.model_total - abs_total(0.0 * s["scale"]).model_total
    tenth = (abs_total(1.1 * s["scale"]).model_total - own.model_total) / friction
    assert (friction > 0).all() and tenth.between(0.099, 0.15).all(), tenth.to_string()

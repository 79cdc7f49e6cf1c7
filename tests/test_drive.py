"""The drive model (pipeline.model.drive) and its identification from logs (pipeline.analysis.identify)."""

from __future__ import annotations

import re

import numpy as np
import pandas as pd
import pytest
from scipy.stats import t as student_t

from pipeline.analysis.coulomb_transition import coulomb_smoothing
from pipeline.analysis.identify import identify_axis
from pipeline.analysis.measured_motion import AxisSamples
from pipeline.analysis.pooled_losses import drive_values, pooled
from pipeline.io.config import load_config
from pipeline.model import Robot, inverse_dynamics
from pipeline.model.drive import DriveTrain, motor_torque, objective_energies, power_flow
from pipeline.rig.plant import COULOMB_SPEED as RIG_COULOMB_SPEED
from pipeline.rig.plant import joint_acceleration
from pipeline.signals.energy import energy_summary

DRIVE = DriveTrain([0.0022, 0.0022, 0.00026], [0.098, 0.098, 0.021], [0.0096, 0.0096, 0.0017], [0.92, 0.9, 0.85])


def _states(n=400, seed=3):
    rng = np.random.default_rng(seed)
    return rng.normal(0, 1.5, (n, 3)), rng.normal(0, 1.0, (n, 3)), rng.normal(0, 3.0, (n, 3))


def test_motor_power_is_link_power_plus_losses():
    cfg = load_config()
    robot = Robot.from_config(cfg["robot"])
    q, qd, qdd = _states()
    tau_rb = inverse_dynamics(robot, q, qd, qdd)
    flow = power_flow(DRIVE, tau_rb, qd, qdd)
    np.testing.assert_allclose(
        flow["motor"], flow["link"] + flow["rotor"] + flow["gear"] + flow["friction"], atol=1e-12
    )
    assert (flow["gear"] >= -1e-15).all() and (flow["friction"] >= -1e-15).all()
    np.testing.assert_allclose(flow["motor"], motor_torque(DRIVE, tau_rb, qd, qdd) * qd, atol=1e-12)
    # a loss-free drive delivers the link's power, its energies are the link's
    free = DriveTrain()
    np.testing.assert_allclose(power_flow(free, tau_rb, qd, qdd)["motor"], flow["link"], atol=1e-12)


def test_drive_model_inverts_the_rigs_plant():
    """The rig's forward dynamics (a Lagrange formulation of its own, motor side) driven by the drive
    model's motor torque give back the acceleration the torque was computed for."""
    cfg = load_config()
    robot = Robot.from_config(cfg["robot"]).with_alpha(-2.0, 3.6)
    N = np.array([20.0, 20.0, 10.0])
    Jm, Tc, B, eta = (
        np.array([5.5e-6, 5.5e-6, 2.6e-6]),
        np.array([0.0049, 0.0049, 0.0021]),
        np.array([2.41e-5, 2.41e-5, 1.67e-5]),
        np.array([0.92, 0.9, 0.85]),
    )
    rig = np.ascontiguousarray(np.stack([N, Jm, Tc, B, eta]))
    drive = DriveTrain(N**2 * Jm, N * Tc, N**2 * B, eta, coulomb_speed=RIG_COULOMB_SPEED / N)
    q, qd, qdd = _states(60, seed=8)
    tau = motor_torque(drive, inverse_dynamics(robot, q, qd, qdd), qd, qdd)
    M, h = np.empty((3, 3)), np.empty(3)
    back = np.array([joint_acceleration(robot.packed(), rig, q[k], qd[k], tau[k] / N, M, h) for k in range(len(q))])
    np.testing.assert_allclose(back, qdd, rtol=1e-9, atol=1e-9)


def test_objective_energies_follow_regeneration_and_copper():
    t = np.linspace(0.0, 2.0, 801)
    qd = np.stack([np.sin(np.pi * t)] * 3, 1)
    qdd = np.stack([np.pi * np.cos(np.pi * t)] * 3, 1)
    tau_rb = 0.5 * qdd + 0.2
    drive = DriveTrain(DRIVE.rotor_inertia, DRIVE.coulomb, DRIVE.viscous, DRIVE.efficiency, copper=[0.1, 0.2, 0.3])
    dissipated = objective_energies(drive, t, tau_rb, qd, qdd, regenerative=False)
    recovered = objective_energies(drive, t, tau_rb, qd, qdd, regenerative=True)
    assert (recovered["drive"] < dissipated["drive"]).all()  # braking phases count back
    assert (dissipated["electrical"] > dissipated["drive"]).all()  # copper loss on top
    link = np.trapezoid(np.abs(tau_rb * qd), t, axis=0)
    np.testing.assert_allclose(dissipated["mechanical"], link)
    assert "electrical" not in objective_energies(DRIVE, t, tau_rb, qd, qdd)


def _synthetic(drive, axis, noise, cycles=8, seed=1, speed=0.01):
    """Samples of one axis: a varied motion, the drive model's torque plus noise, one cluster per cycle."""
    rng = np.random.default_rng(seed)
    t = np.linspace(0.0, 9.0, 1800, endpoint=False)
    parts = []
    for c in range(cycles):
        qd = 1.2 * np.sin(2 * np.pi * t / 9.0 + 0.1 * c) + 0.4 * np.sin(6 * np.pi * t / 9.0)
        qdd = 1.2 * 2 * np.pi / 9 * np.cos(2 * np.pi * t / 9.0 + 0.1 * c) + 0.4 * 6 * np.pi / 9 * np.cos(
            6 * np.pi * t / 9
        )
        tau_rb = 0.08 * qdd + 1.5 * np.cos(t) + 0.02 * qd
        d = DriveTrain(drive.rotor_inertia, drive.coulomb, drive.viscous, drive.efficiency, coulomb_speed=speed)
        tau = motor_torque(d, np.stack([tau_rb] * 3, 1), np.stack([qd] * 3, 1), np.stack([qdd] * 3, 1))[:, axis - 1]
        parts.append((tau + noise * rng.normal(size=t.size), tau_rb, qd, qdd, np.full(t.size, c)))
    return AxisSamples(*(np.concatenate(x) for x in zip(*parts, strict=True)))


@pytest.mark.parametrize("drive", [DRIVE, DriveTrain()], ids=["losses", "no losses"])
def test_identification_recovers_known_losses(drive):
    for axis in (1, 3):
        rows = pd.DataFrame(identify_axis(_synthetic(drive, axis, noise=0.01), axis))
        assert rows.identifiable.all()
        for r in rows.itertuples():
            true = float(getattr(drive, r.parameter)[axis - 1])
            assert r.ci_low <= true <= r.ci_high, (r.parameter, r.value, r.ci_low, r.ci_high, true)
            assert r.ci_high - r.ci_low < 0.2 * max(abs(true), 0.01)


def test_the_coulomb_smoothing_speed_is_identified_from_the_slow_samples():
    """A drive whose friction turns over 0.04 rad/s, fitted from the default first guess 0.01 with
    the four parameters of the fast samples held: the interval holds 0.04; no Coulomb friction, or
    no dither to set the noise floor: not identifiable, with the reason."""
    dither = {"identifiable": True, "value": 0.001}
    s = _synthetic(DRIVE, 1, noise=0.01, speed=0.04)
    row = coulomb_smoothing(s, identify_axis(s, 1, 0.01), dither, 1, 0.01)
    assert row["identifiable"] and row["ci_low"] <= 0.04 <= row["ci_high"], row
    assert row["ci_high"] / row["ci_low"] < 1.2
    free = _synthetic(DriveTrain(), 1, noise=0.01)
    lost = coulomb_smoothing(free, identify_axis(free, 1, 0.01), dither, 1, 0.01)
    assert not lost["identifiable"] and "no Coulomb friction" in lost["reason"] and np.isnan(lost["value"])
    quiet = coulomb_smoothing(s, identify_axis(s, 1, 0.01), {"identifiable": False, "value": np.nan}, 1, 0.01)
    assert not quiet["identifiable"] and "noise floor" in quiet["reason"]
    # friction that turns over 1 rad/s, most of the motion's speed range: no step for the four to fit
    wide = _synthetic(DRIVE, 1, noise=0.01, speed=1.0)
    spread = coulomb_smoothing(wide, identify_axis(wide, 1, 0.01), dither, 1, 0.01)
    assert not spread["identifiable"] and "fitted on at 0.01 rad/s" in spread["reason"], spread


def test_a_wide_friction_transition_is_fitted_with_the_four_not_after_them():
    """A transition of 0.2 rad/s reaches the fast samples: the four fitted with the sign as a full
    step trade Coulomb for viscous friction (their intervals miss); fitted in turn with the
    transition (joint_speed) the intervals hold both, and the transition is identified."""
    from pipeline.analysis.coulomb_transition import joint_speed

    dither = {"identifiable": True, "value": 0.001}
    truth = DriveTrain(DRIVE.rotor_inertia, DRIVE.coulomb, DRIVE.viscous, DRIVE.efficiency, coulomb_speed=0.2)
    s = _synthetic(truth, 1, noise=0.01, speed=0.2)
    step = pd.DataFrame(identify_axis(s, 1, 0.01)).set_index("parameter")
    missed = [
        n for n in ("coulomb", "viscous") if not step.loc[n].ci_low <= getattr(DRIVE, n)[0] <= step.loc[n].ci_high
    ]
    assert missed, step
    v = joint_speed(s, dither, 0.01)
    assert v == pytest.approx(0.2, rel=0.1)
    rows = identify_axis(s, 1, v)
    table = pd.DataFrame(rows).set_index("parameter")
    for name in ("coulomb", "viscous", "efficiency", "rotor_inertia"):
        true = float(getattr(DRIVE, name)[0])
        assert table.loc[name].ci_low <= true <= table.loc[name].ci_high, (name, table.loc[name].to_dict())
    row = coulomb_smoothing(s, rows, dither, 1, v)
    assert row["identifiable"] and row["ci_low"] <= 0.2 <= row["ci_high"], row


def _samples(drive, qd, qdd, tau_rb, cycles=6, noise=0.01, seed=4):
    rng = np.random.default_rng(seed)
    d = DriveTrain(drive.rotor_inertia, drive.coulomb, drive.viscous, drive.efficiency, coulomb_speed=0.01)
    tau = motor_torque(d, np.stack([tau_rb] * 3, 1), np.stack([qd] * 3, 1), np.stack([qdd] * 3, 1))[:, 0]
    reps = [np.tile(x, cycles) for x in (tau, tau_rb, qd, qdd)]
    reps[0] = reps[0] + noise * rng.normal(size=reps[0].size)
    return AxisSamples(*reps, np.repeat(np.arange(cycles), qd.size))


def test_a_parameter_the_motion_cannot_separate_is_reported_not_identifiable():
    t = np.linspace(0.0, 9.0, 1800, endpoint=False)
    # one speed, both ways: Coulomb and viscous friction have the same regressor
    qd = np.where(np.sin(2 * np.pi * t / 9.0) >= 0, 1.0, -1.0)
    qdd = np.cos(2 * np.pi * t / 3.0)
    rows = pd.DataFrame(identify_axis(_samples(DRIVE, qd, qdd, 0.08 * qdd + np.cos(t)), 1)).set_index("parameter")
    lost = rows[~rows.identifiable]
    assert {"coulomb", "viscous"} <= set(lost.index) and len(lost) < 4
    split = lost.loc[["coulomb", "viscous"]]
    assert split.reason.str.contains("not separable").all()
    # the split is not fixed, but it is reported with its (wide) interval, never dropped or defaulted
    assert (split.ci_high - split.ci_low > 0.05).all() and split.value.notna().all()
    # the combination the data fix: the friction at the one speed, Tc + B * 1
    fixed = re.search(
        r"the data fix coulomb ([+-][0-9.e+-]+) x viscous = ([0-9.e+-]+) \+- ([0-9.e+-]+)", split.reason.iloc[0]
    )
    assert fixed, split.reason.iloc[0]
    slope, value, half = (float(x) for x in fixed.groups())
    assert slope == pytest.approx(1.0, abs=0.02)
    assert abs(value - (DRIVE.coulomb[0] + DRIVE.viscous[0])) <= half < 0.02
    # and the values the drive model runs on keep that combination (held in the physical range together)
    assert split.value.sum() == pytest.approx(DRIVE.coulomb[0] + DRIVE.viscous[0], abs=half)
    # and so do the values pooled from this one session (pooled from the values, not from the
    # unconstrained estimates, which lie anywhere on that line and would be held one by one)
    one = pooled([rows.reset_index().assign(axis=1)]).set_index(["axis", "parameter"]).loc[1]
    assert one.loc[["coulomb", "viscous"], "value"].sum() == pytest.approx(split.value.sum(), rel=1e-9)
    assert rows.loc["efficiency"].ci_low <= DRIVE.efficiency[0] <= rows.loc["efficiency"].ci_high
    # no acceleration at all: the rotor inertia is not excited
    flat = pd.DataFrame(identify_axis(_samples(DRIVE, qd, 0.0 * t, np.cos(t)), 1)).set_index("parameter")
    assert not flat.loc["rotor_inertia"].identifiable and "does not excite" in flat.loc["rotor_inertia"].reason
    s = _synthetic(DRIVE, 1, noise=0.01)
    few = pd.DataFrame(identify_axis(AxisSamples(*(x[s.cluster < 2] for x in vars(s).values())), 1))
    assert not few.identifiable.any() and few.reason.str.contains("fewer than").all()


def test_pooling_weights_the_sessions_by_their_intervals():
    a = pd.DataFrame(identify_axis(_synthetic(DRIVE, 1, noise=0.01, seed=1), 1))
    b = pd.DataFrame(identify_axis(_synthetic(DRIVE, 1, noise=0.04, seed=2), 1))
    p = pooled([a, b]).set_index(["axis", "parameter"]).loc[1]
    for name in ("coulomb", "efficiency"):
        va, vb = a.set_index("parameter").loc[name], b.set_index("parameter").loc[name]
        wa, wb = 1 / va.sd**2, 1 / vb.sd**2  # each session's unconstrained estimate by its standard deviation
        assert p.loc[name, "value"] == pytest.approx((wa * va.estimate + wb * vb.estimate) / (wa + wb))
        assert p.loc[name, "ci_high"] - p.loc[name, "ci_low"] < va.ci_high - va.ci_low
    assert pooled([]).value.isna().all()


def test_random_effects_pooling_recovers_the_spread_between_sessions():
    """DerSimonian-Laird: sessions whose values scatter beyond their errors give that scatter as
    ``spread`` and an interval that holds the drive's mean; sessions that agree give no spread."""
    from pipeline.analysis.pooled_losses import random_effects

    rng = np.random.default_rng(3)
    k, tau, mu = 400, 0.1, 1.0
    se = rng.uniform(0.02, 0.08, k)
    values = mu + tau * rng.standard_normal(k) + se * rng.standard_normal(k)
    mean, error, spread = random_effects(values, se)
    assert spread == pytest.approx(tau, rel=0.1) and abs(mean - mu) < 2.5 * error
    assert error > 1.0 / np.sqrt(np.sum(1.0 / se**2))  # wider than the fixed-effect interval
    same = np.full(5, 2.0)
    mean, error, spread = random_effects(same, np.full(5, 0.1))
    assert spread == 0.0 and mean == pytest.approx(2.0) and error == pytest.approx(0.1 / np.sqrt(5))
    assert np.isnan(random_effects(np.array([1.0]), np.array([0.1]))[2])
    # over many drives of two sessions each, the pooled 95 % interval holds the mean near 95 % of the time
    held = 0
    for _ in range(2000):
        se2 = rng.uniform(0.02, 0.08, 4)
        v = mu + tau * rng.standard_normal(4) + se2 * rng.standard_normal(4)
        m, e, _ = random_effects(v, se2)
        held += abs(m - mu) <= 1.96 * e
    assert 0.85 < held / 2000 <= 0.99


def test_the_draws_of_pooled_losses_carry_the_spread_between_sessions():
    """A new session's losses scatter by sqrt(se^2 + spread^2) about the pooled value."""
    from pipeline.analysis.pooled_losses import drive_draws

    table = pd.DataFrame(
        [
            {"axis": a, "parameter": name, "value": 1.0, "ci_low": 1.0 - 1.96 * 0.03, "ci_high": 1.0 + 1.96 * 0.03}
            | {"spread": 0.04, "sessions": 3}
            for a in (1, 2, 3)
            for name in ("rotor_inertia", "coulomb", "viscous", "efficiency")
        ]
    )
    draws = drive_draws(table, 4000, np.random.default_rng(1))
    coulomb = np.array([d["coulomb"] for d in draws])
    np.testing.assert_allclose(coulomb.std(axis=0), 0.05, rtol=0.05)
    np.testing.assert_allclose(coulomb.mean(axis=0), 1.0, atol=0.005)


def test_energy_summary_is_the_t_interval_of_the_cycles():
    rng = np.random.default_rng(5)
    x = 1.0 + 0.01 * rng.normal(size=12)
    table = pd.DataFrame(
        {"axis": 1, "method": "resampled", "energy": x, "energy_abs": x, "gap_free": True, "cycle": range(12)}
    )
    s = energy_summary(table).iloc[0]
    low, high = student_t.interval(0.95, 11, loc=x.mean(), scale=x.std(ddof=1) / np.sqrt(12))
    assert s.cycles == 12 and s["mean"] == pytest.approx(x.mean()) and s["std"] == pytest.approx(x.std(ddof=1))
    assert s.ci_low == pytest.approx(low) and s.ci_high == pytest.approx(high)


def test_the_servos_dither_at_rest_is_measured_and_counted():
    from pipeline.analysis.identify import holding_dither
    from pipeline.model.drive import logged_abs_power

    rng = np.random.default_rng(9)
    phase = np.arange(0.0, 9.0, 0.005)
    planned = np.where((phase > 1.0) & (phase < 3.0), np.sin(np.pi * (phase - 1.0) / 2.0), 0.0)
    model = pd.DataFrame({"phase": phase, **{f"qd_{j}": planned for j in (1, 2, 3)}})
    rows = []
    for cycle in range(1, 6):
        vel = planned + rng.choice([-1.0, 1.0], phase.size) * 0.002  # a reading flickering by 2 mrad/s
        tau = 0.8 + 0.1 * rng.normal(size=phase.size)
        for signal, value in (("velocity_3", vel), ("torque_3", tau)):
            rows.append(
                pd.DataFrame({"signal": signal, "run": "run03", "cycle": cycle, "phase": phase, "value": value})
            )
    synced = pd.concat(rows, ignore_index=True)
    row = holding_dither(synced, model, 3)
    assert row["identifiable"] and row["ci_low"] <= 0.002 <= row["ci_high"] and row["value"] == pytest.approx(0.002)
    assert not holding_dither(synced[synced.cycle < 3], model, 3)["identifiable"]
    # the logged |P| is |tau| E|theta' + n| for a reading dithering by n of mean speed 0.002 (normal):
    # against the mean over a million draws, at rest, at the dither's speed and well above it
    drive = DriveTrain(dither_speed=[0.0, 0.0, 0.002])
    n = np.random.default_rng(10).normal(0.0, 0.002 * np.sqrt(np.pi / 2), 1_000_000)
    speeds = np.array([0.0, 0.002, 0.005, 1.0])
    qd = np.stack([speeds, -speeds, speeds], 1)
    tau = np.full(qd.shape, 2.0)
    reference = 2.0 * np.array([np.mean(np.abs(v + n)) for v in speeds])
    got = logged_abs_power(drive, tau, qd)
    np.testing.assert_allclose(got[:, 2], reference, rtol=2e-3)
    np.testing.assert_allclose(got[:, :2], np.abs(tau * qd)[:, :2], rtol=0, atol=0)  # no dither: |tau theta'|


def test_the_configs_values_replace_the_identified_ones_and_a_missing_smoothing_falls_back():
    """drive.parameters (the config) over the pooled table, per parameter; a smoothing speed no
    session identified is the config's drive.coulomb_speed, and a zero one is refused."""
    s = _synthetic(DRIVE, 1, noise=0.01, speed=0.04)
    rows = identify_axis(s, 1, 0.01)
    smoothing = coulomb_smoothing(s, rows, {"identifiable": True, "value": 0.001}, 1, 0.01)
    table = pooled([pd.DataFrame([*rows, smoothing])])
    values = drive_values(table)
    assert values["coulomb_speed"][0] == pytest.approx(smoothing["value"]) and np.isnan(values["coulomb_speed"][1])
    train = DriveTrain.from_values(values, speed=0.02)
    np.testing.assert_allclose(train.coulomb_speed, [smoothing["value"], 0.02, 0.02])
    given = drive_values(table, {"coulomb_speed": [0.03, 0.03, 0.06], "coulomb": [0.1, 0.1, 0.02]})
    train = DriveTrain.from_values(given, speed=0.02)
    np.testing.assert_allclose(train.coulomb_speed, [0.03, 0.03, 0.06])
    np.testing.assert_allclose(train.coulomb, [0.1, 0.1, 0.02])
    with pytest.raises(ValueError, match="above zero"):
        DriveTrain(coulomb_speed=[0.0, 0.01, 0.01])


def test_the_reports_pooled_losses_table_carries_the_spread_and_leaves_out_what_no_session_identified():
    from pipeline.report.build import pooled_losses

    def table(coulomb, half):
        row = {"axis": 1, "parameter": "coulomb", "value": coulomb, "identifiable": True}
        return pd.DataFrame([row | {"ci_low": coulomb - half, "ci_high": coulomb + half}])

    rows = pooled_losses([table(0.10, 0.002), table(0.14, 0.002), table(0.12, 0.002)])
    assert [(r["axis"], r["parameter"]) for r in rows] == [(1, "coulomb")]  # nothing else was identified
    r = rows[0]
    assert r["sessions"] == 3 and r["value"] == pytest.approx(0.12) and r["unit"] == "N m"
    # three values 0.02 apart with errors of 0.001: the spread is their scatter, about 0.02
    assert r["spread"] == pytest.approx(0.02, rel=0.05) and r["spread_share"] == pytest.approx(r["spread"] / 0.12)


def test_noisy_regressors_bias_least_squares_and_the_other_cycles_instruments_do_not():
    """theta'' differentiated from a coarse velocity reading: its error (here as large as the signal)
    biases ordinary least squares; with the regressors of an independent reading of the same motion
    as instruments (what the other cycles' mean is) the intervals hold the losses."""
    exact = _synthetic(DRIVE, 1, noise=0.01, cycles=12, seed=5)
    rng = np.random.default_rng(11)
    scale = float(np.sqrt(np.mean(exact.qdd**2)))
    noisy_qdd = exact.qdd + rng.normal(0.0, scale, exact.qdd.size)
    noisy_rb = exact.tau_rb + 0.08 * (noisy_qdd - exact.qdd)  # tau_rb = 0.08 theta'' + ...: the same error
    measured = AxisSamples(exact.tau, noisy_rb, exact.qd, noisy_qdd, exact.cluster)
    ols = pd.DataFrame(identify_axis(measured, 1)).set_index("parameter")
    iv = AxisSamples(exact.tau, noisy_rb, exact.qd, noisy_qdd, exact.cluster, exact.tau_rb, exact.qd, exact.qdd)
    rows = pd.DataFrame(identify_axis(iv, 1)).set_index("parameter")
    for name in ("rotor_inertia", "coulomb", "viscous", "efficiency"):
        true = float(getattr(DRIVE, name)[0])
        assert rows.loc[name].ci_low <= true <= rows.loc[name].ci_high, (name, rows.loc[name].to_dict(), true)
    true = float(DRIVE.rotor_inertia[0])
    # least squares puts it many standard deviations below zero (its interval held at the bound is a one-sided one)
    ols_j = ols.loc["rotor_inertia"]
    assert ols_j.estimate + 3 * ols_j.sd < 0.0 < true and ols_j.at_bound, ols_j


def test_an_estimate_the_fit_would_push_past_its_physical_bound_is_held_there_and_said():
    """No losses at all: the rotor inertia, the friction and 1 - eta scatter about zero; none comes
    out below zero or with an efficiency above one, and one on its bound says so."""
    rows = pd.DataFrame(identify_axis(_synthetic(DriveTrain(), 1, noise=0.01, seed=7), 1)).set_index("parameter")
    assert (rows.loc[["rotor_inertia", "coulomb", "viscous"], "ci_low"] >= 0.0).all()
    assert rows.loc["efficiency", "ci_high"] <= 1.0 and rows.loc["efficiency", "value"] <= 1.0
    bound = rows[rows.at_bound]
    assert len(bound) >= 1 and bound.reason.str.contains("physical bound").all(), rows.to_string()
    assert rows[~rows.at_bound].reason.eq("").all()


def test_a_coarse_velocity_reading_leaves_the_friction_transition_not_identifiable():
    dither = {"identifiable": True, "value": 0.001}
    s = _synthetic(DRIVE, 1, noise=0.01, speed=0.04)
    fine = coulomb_smoothing(s, identify_axis(s, 1, 0.01), dither, 1, 0.01, resolution=0.001)
    assert fine["identifiable"] and fine["ci_low"] <= 0.04 <= fine["ci_high"], fine
    coarse = coulomb_smoothing(s, identify_axis(s, 1, 0.01), dither, 1, 0.01, resolution=0.039)
    assert not coarse["identifiable"] and "velocity resolution 0.039 rad/s" in coarse["reason"], coarse


def test_an_interval_at_a_bound_is_one_sided_with_the_estimators_width_and_covers_over_many_draws():
    """The interval of the unconstrained estimator held in the physical range: over many noisy
    estimates of a rotor inertia truly 0 (half of them below zero), every interval starts at the
    bound, none has zero width, and about 95 % hold the truth; an estimate inside keeps its two sides."""
    from pipeline.analysis.iv_fit import LOWER, intervals

    rng = np.random.default_rng(3)
    sd = np.array([1e-3, 0.01, 0.01, 0.01])
    held, n = 0, 4000
    for _ in range(n):
        p = np.array([0.0, 0.05, 0.02, 0.9]) + sd * rng.standard_normal(4)
        est = intervals(p, sd, 1.96)
        assert (est.low >= LOWER).all() and (est.high - est.low > 0).all() and est.high[3] <= 1.0
        assert (est.low <= est.value).all() and (est.value <= est.high).all()
        held += est.low[0] <= 0.0 <= est.high[0]
    assert 0.93 <= held / n <= 0.99
    # wholly below the bound (the data lean past it): [0, the same width]
    far = intervals(np.array([-0.01, 0.05, 0.02, 0.9]), sd, 1.96)
    assert far.low[0] == 0.0 and far.high[0] == pytest.approx(1.96e-3) and far.at_bound[0] and far.value[0] == 0.0


def test_pooled_intervals_stay_in_the_physical_range_and_a_non_identifiable_loss_widens_the_draws():
    """Sessions whose rotor inertia scatters about zero pool to an interval from zero, never below;
    a parameter that is not identifiable carries its wide interval into the draws (not its value
    alone), which stay in the physical range."""
    from pipeline.analysis.pooled_losses import drive_draws

    def row(a, name, est, sd, ident=True):
        lo, hi = max(est - 2 * sd, 0.0), est + 2 * sd
        value = min(max(est, 0.0), 1.0) if name == "efficiency" else max(est, 0.0)
        hi = min(hi, 1.0) if name == "efficiency" else hi
        return {"axis": a, "parameter": name, "value": value, "ci_low": lo, "ci_high": hi, "identifiable": ident}

    sessions = [
        pd.DataFrame([row(1, "rotor_inertia", e, 0.002) | {"estimate": e, "sd": 0.002}])
        for e in (-0.0015, 0.0005, -0.0004)
    ]
    p = pooled(sessions).set_index(["axis", "parameter"]).loc[(1, "rotor_inertia")]
    assert p.ci_low == 0.0 and p.ci_high > 0.0 and p.value >= 0.0 and p.sessions == 3
    known = pd.DataFrame([row(a, "viscous", 0.02, 0.0005) for a in (1, 2, 3)] + [row(1, "efficiency", 0.9, 0.005)])
    unsure = known.copy()
    unsure.loc[0, ["ci_low", "ci_high", "identifiable"]] = [0.0, 0.06, False]  # axis 1's viscous, not identifiable
    rng = np.random.default_rng(1)
    narrow = np.array([d["viscous"][0] for d in drive_draws(known, 2000, rng)])
    wide = np.array([d["viscous"][0] for d in drive_draws(unsure, 2000, rng)])
    assert wide.std() > 10 * narrow.std() and wide.min() >= 0.0
    assert all(0.0 < d["efficiency"][0] <= 1.0 for d in drive_draws(known, 500, rng))


def test_group_sums_are_np_add_at_for_any_grouping():
    """The moments' per-cycle sums (iv_fit.group_sums) against np.add.at: rows in group order or
    shuffled, groups left empty, no rows at all."""
    from pipeline.analysis.iv_fit import group_sums

    rng = np.random.default_rng(11)
    for trial in range(200):
        n, groups = int(rng.integers(0, 400)), int(rng.integers(1, 15))
        index = rng.integers(0, groups, n)
        if trial % 2:
            index = np.sort(index)
        values = rng.normal(size=(n, 4, 3))
        expected = np.zeros((groups, 4, 3))
        np.add.at(expected, index, values)
        np.testing.assert_allclose(group_sums(index, groups, values), expected, rtol=1e-12, atol=1e-12)


def test_the_fixed_combination_is_the_ridges_slope_and_the_spread_across_it():
    """Two parameters the motion cannot separate scatter along a line over the bootstrap's draws:
    the combination the data fix has that line's slope, and its spread is the scatter across the
    line only (a slope off by the ratio of two variance conventions would add the ridge's whole
    spread to it)."""
    from pipeline.analysis.identify import fixed_combination

    rng = np.random.default_rng(5)
    along = rng.normal(0.0, 3.0, 400)  # far along the ridge: the split is not fixed
    across = rng.normal(0.0, 1e-3, 400)  # what the data do fix
    draws = np.zeros((400, 4))
    draws[:, 2] = along
    draws[:, 1] = 0.25 - 2.0 * along + across  # p1 + 2 p2 = 0.25
    beta, gamma, half = fixed_combination(draws, 1, 2, 1.96)
    assert beta == pytest.approx(-2.0, abs=1e-3) and gamma == pytest.approx(0.25, abs=3e-4)
    assert half == pytest.approx(1.96 * 1e-3, rel=0.15)

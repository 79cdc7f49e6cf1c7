"""The validation against the experiment (Sec. 8.2): the experiment's series computed once
(:func:`pipeline.analysis.validation.experiment`) and a model's rows against them, on a session
built by hand whose every figure is known; and a table read once per version of its file."""

from __future__ import annotations

import os

import numpy as np
import pandas as pd
import pytest
from scipy import stats

from pipeline.analysis.validation import experiment, validate
from pipeline.io.parquet import read_table_once, write_parquet

PHASE = np.round(np.arange(0.0, 1.0 + 1e-9, 0.01), 10)


def _session():
    """Axis 2 logged: the mean cycle's velocity 1 - t rad/s at 50 phases; two cycles of one run
    whose cumulative energies are 1 t and 3 t (|E| 2 t and 4 t), the second cycle 0.9 s long."""
    vphase = np.linspace(0.0, 1.0, 50)
    synced = pd.DataFrame({"cycle": 0, "signal": "velocity_2", "phase": vphase[::-1], "value": 1.0 - vphase[::-1]})
    cycles = []
    for cycle, (k, end) in enumerate(((1.0, 1.0), (3.0, 0.9)), start=1):
        t = PHASE[PHASE <= end + 1e-12]
        cycles.append(
            pd.DataFrame(
                {"axis": 2, "run": "run01", "cycle": cycle, "phase": t, "energy": k * t, "energy_abs": 2 * k * t}
            )
        )
    return synced, pd.concat(cycles, ignore_index=True)


def _model():
    m = pd.DataFrame({"phase": PHASE})
    for i in (1, 2, 3):
        m[f"qd_{i}"] = 1.1 - PHASE  # off by 0.1 rad/s everywhere
        m[f"energy_{i}"] = 2.0 * PHASE  # the experiment's mean cycle exactly
        m[f"energy_abs_{i}"] = 4.0 * PHASE + 0.5  # 0.5 J above it
    return m


def test_the_experiments_series_hold_the_mean_cycle_and_each_cycles_total():
    synced, power = _session()
    e = experiment(synced, power, PHASE)
    assert set(e.axis) == {2}
    s = {k: g for k, g in e.groupby("series")}
    np.testing.assert_array_equal(s["velocity"].phase, np.linspace(0.0, 1.0, 50))  # sorted by phase
    assert s["energy"].phase.max() == pytest.approx(0.9)  # up to the shortest cycle
    np.testing.assert_allclose(s["energy"].value, 2.0 * s["energy"].phase, atol=1e-12)
    np.testing.assert_allclose(s["energy_cycles"].value, [1.0, 2.7])  # each cycle's end
    np.testing.assert_allclose(s["energy_abs_cycles"].value, [2.0, 5.4])  # each cycle's peak
    assert s["energy_cycles"].phase.isna().all()


def test_a_models_rows_against_the_experiment_are_the_known_errors():
    synced, power = _session()
    v = validate(_model(), experiment(synced, power, PHASE)).set_index("quantity")
    assert list(v.model.unique()) == ["rigid"] and set(v.axis) == {2}
    assert v.loc["velocity", "mse"] == pytest.approx(0.01, rel=1e-9)
    assert v.loc["energy", "mse"] == pytest.approx(0.0, abs=1e-20)
    assert v.loc["energy_abs", "mse"] == pytest.approx(0.25, rel=1e-9)
    totals = np.array([1.0, 2.7])
    half = stats.t.ppf(0.975, 1) * totals.std(ddof=1) / np.sqrt(2)  # Student t over two cycles
    row = v.loc["energy"]
    assert row.experiment_total == pytest.approx(1.85)
    assert (row.experiment_low, row.experiment_high) == pytest.approx((1.85 - half, 1.85 + half))
    assert row.model_total == pytest.approx(2.0)
    assert row.rel_error == pytest.approx((1.85 - 2.0) / 2.0)
    assert row.error_share_abs == pytest.approx((1.85 - 2.0) / 3.7)  # over the experiment's |E|


def test_a_table_is_read_once_per_version_of_its_file(tmp_path):
    path = tmp_path / "t.parquet"
    write_parquet(pd.DataFrame({"x": [1.0]}), path, "test", {})
    first = read_table_once(path)
    assert read_table_once(path) is first
    write_parquet(pd.DataFrame({"x": [2.0, 3.0]}), path, "test", {})
    st = path.stat()
    os.utime(path, ns=(st.st_atime_ns, st.st_mtime_ns + 1))  # a new version, whatever the clock's step
    assert read_table_once(path).x.tolist() == [2.0, 3.0]


def test_draws_without_any_spread_collapse_the_band_onto_the_total():
    """Draws that all hold the same losses (no interval anywhere): the band is the total itself,
    per axis, not a scalar."""
    from pipeline.analysis.validation import model_band
    from pipeline.model.drive import DriveTrain

    m = _model()
    for i in (1, 2, 3):
        m[f"qdd_{i}"] = 0.0
        m[f"tau_{i}"] = 1.0
    train = DriveTrain(coulomb=np.full((5, 1, 3), 0.2), efficiency=np.full((5, 1, 3), 0.8))
    band = model_band(m, train)
    assert band["energy_abs"].shape == band["energy"].shape == (2, 3)
    np.testing.assert_array_equal(band["energy"][0], band["energy"][1])


def test_the_stacked_draws_are_the_draws_one_at_a_time():
    """stacked_drive_train_draws: draw i of the stack is drive_train_draws' i-th from the same
    seed (the same stream, the config's overrides held, the bounds applied), so the band
    computed at once equals the band of the draws one by one."""
    from pipeline.analysis.pooled_losses import drive_train_draws, stacked_drive_train_draws
    from pipeline.analysis.validation import model_band
    from pipeline.model.drive import ALL_PARAMETERS, PARAMETERS

    rng = np.random.default_rng(5)
    rows = [
        {"parameter": p, "axis": a, "value": v, "ci_low": v - w, "ci_high": v + w, "spread": 0.1 * v}
        for p, scale in zip(PARAMETERS, (1e-3, 0.1, 0.01, 0.9), strict=True)
        for a in (1, 2, 3)
        for v, w in [(scale * rng.uniform(0.5, 1.0), scale * rng.uniform(0.01, 0.3))]
    ]
    table = pd.DataFrame(rows)
    for overrides in (None, {"viscous": [0.0, 0.02, 0.01]}):
        one = drive_train_draws(table, 40, np.random.default_rng(9), overrides, speed=0.02)
        stack = stacked_drive_train_draws(table, 40, np.random.default_rng(9), overrides, speed=0.02)
        for name in ALL_PARAMETERS:
            got = (
                np.broadcast_to(getattr(stack, name), (40, 1, 3))[:, 0, :]
                if name in PARAMETERS
                else getattr(stack, name)
            )
            want = np.stack([np.broadcast_to(getattr(d, name), (3,)) for d in one])
            np.testing.assert_array_equal(np.broadcast_to(got, want.shape), want, err_msg=name)
        m = _model()
        for i in (1, 2, 3):  # a load that drives and brakes, so that the efficiency's branch matters
            m[f"qdd_{i}"] = np.cos(7.0 * PHASE)
            m[f"tau_{i}"] = np.sin(3.0 * PHASE) + 0.3 * i
        band = model_band(m, stack)
        totals = [model_band(m, _stacked_one(d)) for d in one]  # each draw alone: its band is its total
        for k in band:
            each = np.stack([t[k][0] for t in totals])
            np.testing.assert_allclose(band[k], np.percentile(each, [2.5, 97.5], axis=0), rtol=1e-12)


def _stacked_one(train):
    """One drive train as a stack of one draw."""
    from dataclasses import replace

    from pipeline.model.drive import PARAMETERS

    return replace(train, **{n: np.broadcast_to(getattr(train, n), (1, 1, 3)) for n in PARAMETERS})

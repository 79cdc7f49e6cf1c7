"""How the report prints numbers (pipeline.report.formatting), Table VI's two differences
(pipeline.analysis.paper), Fig. 13's one clock and which sessions ran another motion than their task."""

from __future__ import annotations

import numpy as np
import pandas as pd
import pytest

from pipeline.analysis.paper import table_vi_differences
from pipeline.report import formatting as F
from pipeline.report.figures import on_cycle_clock
from pipeline.report.headline import ran_other_motion


def test_numbers_never_print_an_exponent_and_keep_their_significant_digits():
    rng = np.random.default_rng(5)
    for x in np.concatenate([10.0 ** rng.uniform(-9, 9, 300), -(10.0 ** rng.uniform(-9, 9, 100))]):
        text = F.number(x, 4)
        assert "e" not in text.lower() and text, (x, text)
        assert float(text) == pytest.approx(x, rel=6e-4)  # 4 significant digits
    assert F.number(6.171e-05) == "0.00006171"
    assert F.number(float("nan")) == "" and F.number(None) == "" and F.number(0.0) == "0"


def test_an_interval_prints_enough_digits_to_tell_its_ends_apart():
    assert F.interval(14.6401, 14.6449) == "14.640 – 14.645"  # 14.64 – 14.64 at four digits
    assert F.interval(14.64, 14.7) == "14.64 – 14.70"
    assert F.with_interval(14.6423, 14.6401, 14.6449) == "14.642 (14.640 – 14.645)"
    rng = np.random.default_rng(2)
    for _ in range(200):
        low = 10.0 ** rng.uniform(-6, 4)
        high = low * (1.0 + 10.0 ** rng.uniform(-7, 0))
        a, b = F.interval(low, high).split(" – ") if "–" in F.interval(low, high) else (None, None)
        if a is not None:
            assert a != b and float(a) <= float(b) and "e" not in a + b
        else:
            assert F.interval(low, high).startswith("± <")
    assert F.interval(1.0, 1.0) == "± <0.0000001"


def test_table_vis_differences_follow_their_definitions():
    t = np.linspace(0.0, 9.0, 901)
    curves = []
    for k, scale in enumerate((1.0, 1.3)):  # the second architecture spends 30 % more, all the way
        e = np.outer(np.sin(np.pi * t / 18.0) ** 2, [1.0, 2.0, 3.0]) * scale
        curves.append(
            pd.DataFrame(
                {"phase": t, "energy_abs_1": e[:, 0], "energy_abs_2": e[:, 1], "energy_abs_3": e[:, 2]}
            ).assign(architecture=k)
        )
    d = table_vi_differences(pd.concat(curves, ignore_index=True))
    assert d["ratio"] == pytest.approx(30.0)
    total = 6.0 * np.sin(np.pi * t / 18.0) ** 2
    assert d["rms"] == pytest.approx(100.0 * np.sqrt(np.mean((0.3 * total) ** 2)) / total[-1])
    assert np.isnan(table_vi_differences(curves[0])["ratio"])  # one architecture: no difference


def test_a_measured_cycle_moved_onto_the_models_clock_keeps_its_energy():
    """A cycle window from -0.97 s to 8.03 s on the cycle clock, drawn over [0, 9): the samples
    before zero are the period's end; the cumulative energy ends where the window's does, but for
    the one sample step across the seam."""
    period, dt = 9.0, 0.005
    phase = np.arange(-0.97, 8.03, dt)
    power = np.sin(2 * np.pi * phase / period) + 0.3
    cycle = pd.DataFrame({"phase": phase, "power": power})
    x, e = on_cycle_clock(cycle, period, "energy")
    assert x.min() >= 0.0 and x.max() < period and np.all(np.diff(x) >= 0)
    window = np.trapezoid(power, phase)
    assert e[-1] == pytest.approx(window, abs=3 * dt * np.abs(power).max())
    _, ea = on_cycle_clock(cycle, period, "energy_abs")
    assert ea[-1] == pytest.approx(np.trapezoid(np.abs(power), phase), abs=3 * dt * np.abs(power).max())
    assert np.all(np.diff(ea) >= 0)


def test_a_joint_task_run_on_another_arm_is_another_motion():
    spec = {"kind": "joint_scurve", "reference_alpha": [-1.5707963268, 3.1415926536]}
    assert not ran_other_motion([-1.5707963268, 3.1415926536], spec)
    assert not ran_other_motion([-1.5707963268, -3.1415926536], spec)  # the same arm across the seam
    assert ran_other_motion([-2.0943951024, 3.6651914292], spec)
    assert not ran_other_motion([-2.0943951024, 3.6651914292], {"kind": "cartesian_scurve"})

"""pipeline bench calibration: the coverage it reports is computed right, and one case of the
family runs through the stages to rows with a truth and an interval (the bench itself, 200 cases,
is a command: docs/method.md)."""

from __future__ import annotations

import numpy as np
import pandas as pd
import pytest
from scipy.stats import binomtest

from pipeline.bench.calibration import SEED, clopper_pearson, run_case, summary


@pytest.mark.parametrize("k, n", [(0, 10), (7, 10), (95, 100), (200, 200)])
def test_the_coverage_band_is_the_exact_binomial_one(k, n):
    low, high = clopper_pearson(k, n)
    ref = binomtest(k, n).proportion_ci(0.95, method="exact")
    assert low == pytest.approx(ref.low, abs=1e-9) and high == pytest.approx(ref.high, abs=1e-9)


def test_the_summary_counts_identified_intervals_apart_from_the_ones_not_identifiable():
    rows = pd.DataFrame(
        {
            "parameter": ["coulomb"] * 5,
            "motion": ["a", "a", "b", "b", "b"],
            "true": [1.0, 1.0, 2.0, 2.0, 2.0],
            "ci_low": [0.9, 1.1, 1.5, 1.0, 0.0],
            "ci_high": [1.1, 1.3, 2.5, 3.0, 4.0],
            "identifiable": [True, True, True, True, False],
            "given": [True] * 5,
            "zero_width": [False] * 5,
        }
    )
    rows["holds"] = (rows.ci_low <= rows.true) & (rows.true <= rows.ci_high)
    s = summary(rows).iloc[0]
    assert s["values"] == 5 and s.identified == 4 and s.coverage == pytest.approx(0.75)
    assert s.not_identifiable == pytest.approx(0.2) and s.given_coverage == pytest.approx(0.8)
    assert s.median_width == pytest.approx(np.median([0.2, 0.2, 0.5, 1.0]))
    by = summary(rows, "motion").set_index("motion")
    assert by.loc["a", "coverage"] == 0.5 and by.loc["b", "coverage"] == 1.0


def test_a_case_of_the_family_runs_to_intervals_in_the_physical_range(config):
    rows = pd.DataFrame(run_case(config, SEED + 1, 0))  # a seed apart from the bench's own
    assert (rows.error == "").all(), rows.error.iloc[0]
    assert set(rows.axis) == {1, 2, 3}
    assert {"rotor_inertia", "coulomb", "viscous", "efficiency"} <= set(rows.parameter)
    given = rows[rows.given]
    assert not given.zero_width.any()
    four = given[given.parameter != "coulomb_speed"]
    assert (four.ci_low >= 0.0).all() and (four[four.parameter == "efficiency"].ci_high <= 1.0).all()
    assert np.isfinite(rows.true).all()

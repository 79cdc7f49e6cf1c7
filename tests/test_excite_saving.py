"""The bench's drive optimum of identified losses (pipeline.bench.excite_saving): its saving
against the session's architecture, the interval the losses give it, the truth's saving."""

from __future__ import annotations

import copy

import numpy as np
import pandas as pd
import pytest

from pipeline.analysis.pooled_losses import Z95, drive_values
from pipeline.bench.excite_saving import (
    drive_energy,
    optimum_saving,
    saving_summary,
    true_savings,
    truth_optimum,
)
from pipeline.model.drive import DriveTrain

VALUES = {
    "rotor_inertia": [2.3e-3, 2.2e-3, 1.0e-3],
    "coulomb": [0.10, 0.10, 0.05],
    "viscous": [0.009, 0.010, 0.004],
    "efficiency": [0.92, 0.90, 0.90],
    "coulomb_speed": [0.025, 0.025, 0.025],
    "dither_speed": [3e-4, 3e-4, 3e-4],
}
ALPHA = (-1.428, 2.126)  # the cartesian session's


def drive_table(relative_sd: float) -> pd.DataFrame:
    """A session's drive.parquet with every parameter identified, each with the same relative sd."""
    rows = []
    for name, values in VALUES.items():
        for axis, v in enumerate(values, start=1):
            sd = relative_sd * v
            rows.append(
                {
                    "axis": axis,
                    "parameter": name,
                    "value": v,
                    "ci_low": v - Z95 * sd,
                    "ci_high": v + Z95 * sd,
                    "identifiable": True,
                    "estimate": v,
                    "sd": sd,
                }
            )
    return pd.DataFrame(rows)


@pytest.fixture(scope="module")
def quick(config):
    cfg = copy.deepcopy(config)
    cfg["sweep"]["de"].update(popsize=8, maxiter=40)
    return cfg


def test_the_truth_at_the_identified_values_saves_what_they_say_and_a_narrower_fit_a_narrower_interval(quick):
    narrow, wide = drive_table(0.02), drive_table(0.10)
    truth = DriveTrain.from_values(drive_values(narrow), speed=quick["drive"]["coulomb_speed"])
    task = drive_energy(quick, "pick_and_place", truth)
    a = optimum_saving(task, quick, narrow, ALPHA, truth, seed=3)
    b = optimum_saving(task, quick, wide, ALPHA, truth, seed=3)
    # the same losses, the same search: the same optimum, and its true saving is the point saving
    assert (a["alpha1"], a["alpha2"]) == (b["alpha1"], b["alpha2"])
    assert a["true_saving"] == pytest.approx(a["saving"], rel=1e-9, abs=1e-9)
    # an optimum of the drive measure spends no more than the session's architecture under it
    assert a["saving"] >= 0.0
    assert a["saving_low"] <= a["saving"] <= a["saving_high"]
    width = {k: r["saving_high"] - r["saving_low"] for k, r in (("narrow", a), ("wide", b))}
    assert 0.0 < width["narrow"] < width["wide"]
    # against the session's own architecture, that architecture saves nothing; the truth's own
    # search (its own generator: on this two-basin landscape it may land in the other basin, which
    # is why the bench takes the best of every optimum found) saves too, the same for the same seed
    energy = task
    best = truth_optimum(energy, quick["sweep"], seed=3)
    assert truth_optimum(energy, quick["sweep"], seed=3) == best
    saved = true_savings(energy, ALPHA, [ALPHA, (a["alpha1"], a["alpha2"]), best])
    assert saved[0] == 0.0 and saved[1] == pytest.approx(a["true_saving"], rel=1e-12)
    assert saved[2] > 0.0


def test_the_summary_counts_what_holds_and_the_width_ratio():
    savings = pd.DataFrame(
        {
            "case": ["a", "a", "b", "b"],
            "motion": ["task", "program", "task", "program"],
            "saving": [5.0, 5.0, 3.0, 3.0],
            "saving_low": [2.0, 4.0, 1.0, 2.5],
            "saving_high": [8.0, 6.0, 5.0, 3.5],
            "true_saving": [5.5, 5.5, 4.0, 4.0],
            "best_true_saving": [6.0, 5.5, 4.0, 5.0],
        }
    )
    s = saving_summary(savings)
    assert s["task"] == {"cases": 2, "hold": 2, "median_width": 5.0, "median_left": 0.25, "largest_left": 0.5}
    assert s["program"]["largest_left"] == 1.0
    assert s["program"]["hold"] == 1 and s["program"]["median_width"] == pytest.approx(1.5)
    assert s["ratio"]["cases"] == 2
    assert s["ratio"]["median"] == pytest.approx(np.median([2.0 / 6.0, 1.0 / 4.0]))


def test_the_bench_table_gives_each_motions_counts_and_the_saving_intervals():
    from pipeline.bench.excite import markdown_table, summary

    def rows(motion, width, inside):
        return pd.DataFrame(
            {
                "case": ["a"] * 2,
                "motion": [motion] * 2,
                "axis": [1, 2],
                "parameter": ["coulomb", "viscous"],
                "identifiable": [True, True],
                "inside": inside,
                "width": width,
            }
        )

    both = pd.concat([rows("task", [3.0, 3.0], [True, True]), rows("program", [0.9, 1.5], [True, False])])
    s = summary(both)
    assert s["program"] == {"values": 2, "identified": 2, "hold": 1, "zero_width": 0}
    assert s["ratio"]["within_target"] == 1 and s["ratio"]["median"] == pytest.approx(0.4)
    savings = pd.DataFrame(
        {
            "case": ["a", "a"],
            "motion": ["task", "program"],
            "saving": [5.0, 5.0],
            "saving_low": [2.0, 4.0],
            "saving_high": [8.0, 6.0],
            "true_saving": [5.5, 6.5],
            "best_true_saving": [6.5, 6.5],
        }
    )
    text = markdown_table({"summary": {**s, "saving": saving_summary(savings)}})
    assert "| program | 2 of 2 | 1 of 2 (50 %) | 0 |" in text
    assert "| task | 1 of 1 | 6.00 | 1.00 / 1.00 |" in text and "| program | 0 of 1 | 2.00 | 0.00 / 0.00 |" in text
    assert "median 0.33 over 1 cases" in text


def test_a_warm_started_search_ends_no_worse_than_its_start_where_a_cold_one_misses_the_basin(quick):
    from pipeline.analysis.sweep import search, warm_start

    truth = DriveTrain.from_values(drive_values(drive_table(0.02)), speed=quick["drive"]["coulomb_speed"])
    energy = drive_energy(quick, "pick_and_place", truth)
    domain = (tuple(quick["sweep"]["alpha1"]), tuple(quick["sweep"]["alpha2"]))
    # two basins of this landscape: (-3.128, 1.678) saves about 82 % against the session, (-0.058,
    # 1.438) about 77 %; an infeasible candidate ((0, 0): no branch follows the path) is passed over
    good, other, infeasible = (-3.128, 1.678), (-0.058, 1.438), (0.0, 0.0)
    assert np.isnan(energy(*infeasible).energy)
    assert warm_start(energy, [other, infeasible, good]) == good
    assert warm_start(energy, [infeasible]) is None and warm_start(energy, []) is None
    start = good
    rng = lambda: np.random.default_rng(np.random.SeedSequence([3, 1]))  # noqa: E731
    cold = search(energy, domain, quick["sweep"]["de"], rng())
    warm = search(energy, domain, quick["sweep"]["de"], rng(), x0=start)
    e_start = float(energy(*good).energy)
    assert warm.energy <= e_start  # the population's best never worsens
    assert cold.energy > 1.05 * e_start  # the same search from cold: the other basin

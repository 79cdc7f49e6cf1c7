"""Like with like (pipeline.analysis.comparison): every architecture under every measure, the
optimum's saving against each with the interval of paired draws."""

from __future__ import annotations

import numpy as np
import pytest

from pipeline.analysis.comparison import COLUMNS, architectures, comparison_table


class _Energy:
    """A measure whose energy is base(α) × the drive's scale (a loss that scales every architecture)."""

    def __init__(self, measure, scale=1.0, offset=0.0):
        self.measure, self.scale, self.offset = measure, scale, offset

    def __call__(self, a1, a2):
        a1, a2 = np.asarray(a1, float), np.asarray(a2, float)
        e = self.scale * (3.0 + np.cos(a1) + 0.5 * np.sin(a2)) + self.offset
        return type("Evaluation", (), {"energy": np.where(a1 > 3.2, np.nan, e)})  # α1 > 3.2: infeasible

    def with_drive(self, train):
        return _Energy(self.measure, train["scale"], train["offset"])

    def under_drives(self, trains, a1, a2):  # ComputedEnergy's: each train's energies, stacked
        return np.array([self.with_drive(train)(a1, a2).energy for train in trains])


def test_the_same_architecture_is_one_row_named_by_all_that_share_it():
    rows = architectures([("optimum of drive", 0.5, 1.0), ("the orthogonal arm", -1.5708, 3.1416)]
                         + [("session a", -1.5708, 3.1416 - 2 * np.pi), ("session b", 0.2, 0.3)])  # fmt: skip
    assert [r[0] for r in rows] == ["optimum of drive", "the orthogonal arm = session a", "session b"]


def test_a_saving_from_paired_draws_carries_only_what_differs_between_the_architectures():
    rng = np.random.default_rng(7)
    draws = [{"scale": s, "offset": 0.0} for s in rng.normal(1.0, 0.1, 200)]  # a loss scaling both alike
    rows = [("optimum of drive", np.pi, 0.0), ("the orthogonal arm", 0.0, np.pi / 2), ("infeasible", 3.3, 0.0)]
    energies = {"drive": _Energy("drive_motoring"), "mechanical": _Energy("absolute")}
    table = comparison_table(energies, rows, {"drive": (np.pi, 0.0), "mechanical": (np.pi, 0.0)}, draws)
    assert list(table.columns) == list(COLUMNS) and len(table) == 6
    drive = table[table.measure == "drive"].set_index("architecture")
    arm, best = drive.loc["the orthogonal arm"], drive.loc["optimum of drive"]
    assert arm.energy == pytest.approx(4.5) and best.energy == pytest.approx(2.0)
    assert arm.saving == pytest.approx(100 * (4.5 - 2.0) / 4.5)
    # the scale cancels in a paired saving: its interval is a point, though each energy's is wide
    assert arm.saving_high - arm.saving_low < 1e-9 and arm.energy_high - arm.energy_low > 0.5
    assert best.saving == best.saving_low == best.saving_high == 0.0
    assert drive.loc["infeasible"][["energy", "energy_low", "saving", "saving_high"]].isna().all()
    mech = table[table.measure == "mechanical"].set_index("architecture")  # no loss parameter: a point
    assert (mech.energy_low == mech.energy).loc[["optimum of drive", "the orthogonal arm"]].all()


def test_an_offset_in_the_draws_widens_the_saving_as_an_unpaired_difference_would_not_say():
    rng = np.random.default_rng(8)
    draws = [{"scale": 1.0, "offset": o} for o in rng.normal(0.0, 0.2, 400)]  # a loss alike in joules
    rows = [("optimum of drive", np.pi, 0.0), ("the orthogonal arm", 0.0, np.pi / 2)]
    table = comparison_table({"drive": _Energy("drive_motoring")}, rows, {"drive": (np.pi, 0.0)}, draws)
    arm = table.set_index("architecture").loc["the orthogonal arm"]
    # saving = (4.5 + o − 2 − o) / (4.5 + o): its spread comes from the denominator only
    lo, hi = np.percentile([100 * 2.5 / (4.5 + o["offset"]) for o in draws], [2.5, 97.5])
    assert arm.saving_low == pytest.approx(lo) and arm.saving_high == pytest.approx(hi)

"""Designs, not points (pipeline.analysis.designs): symmetries found on the energy, not assumed;
optima grouped into designs; the tolerance region of an optimum."""

from __future__ import annotations

import numpy as np
import pandas as pd
import pytest

from pipeline.analysis import designs
from pipeline.analysis.sweep import ComputedEnergy
from pipeline.io.config import REPO_ROOT, load_config
from pipeline.model import Robot
from pipeline.motion.trajectory import build_trajectory

DOMAIN = ((-np.pi, np.pi), (-np.pi, np.pi))


def _energy(a1, a2):
    """Invariant under α2 → α2 + π and α2 → −α2 (cos 2α2), not under any map of α1."""
    a1, a2 = np.asarray(a1, float), np.asarray(a2, float)
    return 5.0 + np.sin(a1) + 0.5 * a1 + np.cos(2.0 * a2)


def test_the_symmetries_an_energy_has_are_found_and_no_other():
    found = designs.symmetries(_energy, DOMAIN, np.random.default_rng(1))
    assert set(found) == {"(α1, α2 + π)", "(α1, −α2)", "(α1, −α2 + π)"}
    assert all(dev <= designs.RTOL for _, dev in found.values())


def test_a_near_symmetry_is_kept_with_its_difference_and_a_far_one_is_not():
    def near(a1, a2):
        return _energy(a1, a2) * (1.0 + 0.002 * np.sin(np.asarray(a2, float)))  # breaks α2 → α2 + π by ≤ 0.4 %

    found = designs.symmetries(near, DOMAIN, np.random.default_rng(2))
    assert designs.RTOL < found["(α1, α2 + π)"][1] <= 0.004 / 0.998
    assert "(α1, −α2)" in found and "(α1, −α2 + π)" in found  # each breaks it as much: near too

    def far(a1, a2):
        return _energy(a1, a2) * (1.0 + 0.1 * np.sin(np.asarray(a2, float)))

    assert "(α1, α2 + π)" not in designs.symmetries(far, DOMAIN, np.random.default_rng(2))


def test_an_infeasible_image_is_no_symmetry():
    def partly(a1, a2):
        e = _energy(a1, a2)
        return np.where(np.asarray(a2, float) > 2.5, np.nan, e)  # infeasible where α2 > 2.5 only

    assert "(α1, α2 + π)" not in designs.symmetries(partly, DOMAIN, np.random.default_rng(3))


def test_a_symmetry_is_kept_only_where_every_measure_keeps_it_and_the_worst_is_given():
    """Energies of several measures at once ((measures, ...)): a map one of them breaks is no
    symmetry; a near one carries the largest difference over the measures."""

    def both(a1, a2):
        a2 = np.asarray(a2, float)
        return np.stack(
            [
                _energy(a1, a2),
                _energy(a1, a2) * (1.0 + 0.002 * np.sin(a2)),
                _energy(a1, a2) + 0.3 * (np.sin(a2) + np.cos(a2)),
            ]
        )

    found = designs.symmetries(both, DOMAIN, np.random.default_rng(2))
    alone = designs.symmetries(lambda a, b: both(a, b)[1], DOMAIN, np.random.default_rng(2))
    assert "(α1, α2 + π)" in alone and found == {}  # the third measure keeps none of the maps
    found = designs.symmetries(lambda a, b: both(a, b)[:2], DOMAIN, np.random.default_rng(2))
    assert set(found) == set(alone) and found["(α1, α2 + π)"][1] == alone["(α1, α2 + π)"][1] > designs.RTOL


def test_the_tolerance_region_of_a_bowl_is_its_analytic_half_width():
    k1, k2, c = 4.0, 0.25, (0.3, -1.2)

    def bowl(a1, a2):
        return 2.0 * (1.0 + k1 * (np.asarray(a1) - c[0]) ** 2 + k2 * (np.asarray(a2) - c[1]) ** 2)

    widths = designs.tolerance(bowl, c)  # (bands, angles) [deg]
    for b, band in enumerate(designs.BANDS):
        exact = np.rad2deg(np.sqrt(band / np.array([k1, k2])))  # E = (1 + band) E0 at this distance
        assert np.all(exact - designs.STEP_DEG - 1e-9 <= widths[b]) and np.all(widths[b] <= exact + 1e-9)


def test_a_flat_energy_never_departs_and_an_infeasible_neighbour_bounds_the_region():
    assert np.all(np.isinf(designs.tolerance(lambda a1, a2: np.ones_like(np.asarray(a1, float)), (0.0, 0.0))))

    def cliff(a1, a2):
        return np.where(np.asarray(a1, float) > np.deg2rad(2.0), np.nan, 1.0 + 0 * np.asarray(a2, float))

    widths = designs.tolerance(cliff, (0.0, 0.0))
    assert 2.0 - designs.STEP_DEG - 1e-9 <= widths[0, 0] <= 2.0 + 1e-9 and np.isinf(widths[0, 1])


def test_optima_across_the_seam_or_a_symmetry_are_one_design_and_others_are_not():
    maps = designs.symmetries(_energy, DOMAIN, np.random.default_rng(1))
    alphas = [(1.0, 3.14), (1.0, -3.14), (1.0, 3.14 - np.pi), (1.0, -0.5), (-2.0, 3.14)]
    widths = [(1.0, 1.0)] * len(alphas)
    groups = designs.group(alphas, widths, maps)
    assert groups[0] == (1, "same") and groups[1] == (1, "same")  # 2π apart: the seam, no symmetry needed
    assert groups[2][0] == 1 and groups[2][1] != "same"  # a half turn of α2
    assert groups[3] == (2, "same") and groups[4] == (3, "same")


@pytest.fixture(scope="module")
def table_i():
    cfg = load_config(REPO_ROOT / "config" / "config.yaml")
    robot = Robot.from_config(cfg["robot"])
    traj = build_trajectory("table_i", cfg["trajectories"]["table_i"], robot)
    return ComputedEnergy(robot, traj, "mechanical", cfg["path"]["max_step"], cfg["path"]["min_condition"])


def test_the_robots_half_turn_of_alpha2_is_an_exact_symmetry_and_its_mirror_none(table_i):
    """Tested on the model, not assumed: α2 + π turns joint 3's axis over, which this robot's point
    masses on the links' x axes do not see; a mirror of both angles changes Table I's energy."""
    found = designs.symmetries(lambda a, b: table_i(a, b).energy, DOMAIN, np.random.default_rng(4))
    assert "(α1, α2 + π)" in found and found["(α1, α2 + π)"][1] <= designs.RTOL
    assert "(−α1, −α2)" not in found
    a = np.array([-2.7364, 1.0885])
    assert table_i(a[0], a[1] - np.pi).energy == pytest.approx(float(table_i(*a).energy), rel=1e-9)


def test_annotate_gives_each_domain_optimum_a_design_and_a_tolerance(table_i):
    table = pd.DataFrame(
        {
            "objective": ["mechanical", "mechanical", "mechanical"],
            "start": ["domain", "cell 1,1", "cell 1,2"],
            "alpha1": [-2.7364, -2.7367, -2.7759],
            "alpha2": [1.0885, 1.0885 - np.pi, -1.1892],
            "energy": [10.9916, 10.9916, 11.8927],
            "feasible": [True, True, True],
        }
    )
    out, found = designs.annotate(table, {"mechanical": table_i}, DOMAIN, np.random.default_rng(5))
    assert list(out.design) == [1, 1, 2] and out.relation.iloc[1] == "(α1, α2 + π)"
    assert 0.2 < out.tol1_alpha1_deg.iloc[0] < out.tol5_alpha1_deg.iloc[0] < 45.0
    assert out.tol1_alpha1_deg.iloc[1:].isna().all() and "(α1, α2 + π)" in found

"""The optimum's margin to infeasibility and the robust optimum (pipeline.analysis.robustness),
against landscapes whose feasible region and minimum are known in closed form."""

from __future__ import annotations

import numpy as np
import pytest

from pipeline.analysis.robustness import RAYS, STEP_DEG, margins, neighbourhood, robust_energy, robust_optimum

DE = {"popsize": 20, "maxiter": 200, "tol": 1e-6, "mutation": [0.5, 1.0], "recombination": 0.7, "penalty": 1e6}


def disc(centre_deg, radius_deg):
    """A landscape feasible inside a disc (degrees), its energy rising towards the disc's centre's
    left: the least energy sits on the disc's edge, as the path-following optima do."""
    c = np.deg2rad(np.asarray(centre_deg, float))
    r = np.deg2rad(radius_deg)

    def energy(a1, a2):
        a1, a2 = np.broadcast_arrays(np.asarray(a1, float), np.asarray(a2, float))
        inside = (a1 - c[0]) ** 2 + (a2 - c[1]) ** 2 <= r**2
        e = 10.0 - 2.0 * (a1 - c[0])  # least at the largest alpha1 inside the disc
        return np.where(inside, e, np.nan)

    return energy


def test_the_margins_are_the_distances_to_the_edge_of_the_feasible_region():
    energy = disc((10.0, -20.0), 6.0)
    rng = np.random.default_rng(3)
    for _ in range(20):
        r, phi = 6.0 * np.sqrt(rng.uniform(0.0, 0.8)), rng.uniform(0.0, 2 * np.pi)
        p = np.array([10.0 + r * np.cos(phi), -20.0 + r * np.sin(phi)])  # degrees, inside
        m = margins(energy, np.deg2rad(p))
        d = p - (10.0, -20.0)
        along1 = np.sqrt(36.0 - d[1] ** 2) - abs(d[0])  # the nearer edge along alpha1, alpha2 held
        along2 = np.sqrt(36.0 - d[0] ** 2) - abs(d[1])
        nearest = 6.0 - np.hypot(*d)
        assert m["margin_alpha1_deg"] == pytest.approx(along1, abs=2 * STEP_DEG)
        assert m["margin_alpha2_deg"] == pytest.approx(along2, abs=2 * STEP_DEG)
        # RAYS directions: the nearest edge of a disc is within cos(pi / RAYS) of the rays' distance
        assert nearest - 2 * STEP_DEG <= m["margin_deg"] <= nearest / np.cos(np.pi / RAYS) + 2 * STEP_DEG
        assert m["margin_deg"] <= min(m["margin_alpha1_deg"], m["margin_alpha2_deg"])
    assert margins(energy, np.deg2rad((30.0, 30.0)))["margin_deg"] == 0.0  # infeasible itself
    assert margins(lambda a, b: np.ones_like(np.asarray(a + b, float)), (0.0, 0.0))["margin_deg"] == np.inf


def test_the_robust_optimum_keeps_its_whole_neighbourhood_feasible_and_costs_what_the_edge_gives():
    """The energy 10 - 2 (α1 - c1) inside a disc of 6° is least on the disc's edge (α1 = c1 + 6°);
    with a tolerance of 2°, the whole square ±2° must fit in the disc: its far corners
    (x + 2, ±2) inside it, (x + 2)² + 2² ≤ 6², the least energy at α1 = c1 + √32 − 2 degrees."""
    energy = disc((10.0, -20.0), 6.0)
    bounds = (tuple(np.deg2rad((-5.0, 25.0))), tuple(np.deg2rad((-35.0, -5.0))))
    r = robust_optimum(energy, bounds, 2.0, 0.05, DE, np.random.default_rng(1))
    assert r["checked"]
    best = 10.0 + np.sqrt(32.0) - 2.0
    assert np.rad2deg(r["alpha1"]) == pytest.approx(best, abs=0.1)
    assert np.rad2deg(r["alpha2"]) == pytest.approx(-20.0, abs=1.0)
    assert r["energy"] == pytest.approx(10.0 - 2.0 * np.deg2rad(best - 10.0), rel=1e-3)
    # started from the plain optimum, on the edge: found beside it, the same answer
    edge = np.deg2rad((16.0 - 1e-6, -20.0))
    near = robust_optimum(energy, bounds, 2.0, 0.05, DE, np.random.default_rng(2), edge)
    assert near["searched"] == "local" and near["checked"]
    assert np.rad2deg(near["alpha1"]) == pytest.approx(best, abs=0.1) and near["energy"] == pytest.approx(
        r["energy"], rel=1e-3
    )
    # a rival basin farther away that spends less than that sends the search over the whole domain
    rival = robust_optimum(energy, bounds, 2.0, 0.05, DE, np.random.default_rng(2), edge, [(0.0, -0.1, 9.0)])
    assert rival["searched"] == "domain" and rival["energy"] == pytest.approx(r["energy"], rel=1e-3)
    # the plain optimum, on the edge, is not robust; the robust one's neighbourhood is all feasible
    assert np.isnan(robust_energy(energy, *edge, 2.0, 0.05))
    off = neighbourhood(2.0, 41)
    assert np.isfinite(energy(r["alpha1"] + off[:, 0], r["alpha2"] + off[:, 1])).all()


def test_a_neighbourhood_that_spends_more_than_the_band_is_not_robust():
    def steep(a1, a2):  # feasible everywhere, but 20 % dearer 2° away along alpha2
        a1, a2 = np.broadcast_arrays(np.asarray(a1, float), np.asarray(a2, float))
        return 1.0 + 0.2 * (np.rad2deg(a2) / 2.0) ** 2 + 0.0 * a1

    assert np.isnan(robust_energy(steep, 0.0, 0.0, 2.0, 0.05))
    assert robust_energy(steep, 0.0, 0.0, 0.5, 0.05) == pytest.approx(1.0)
    # a plain optimum that is robust itself is the robust optimum: no search
    itself = robust_optimum(steep, ((-0.1, 0.1), (-0.1, 0.1)), 0.5, 0.05, DE, np.random.default_rng(0), (0.0, 0.0))
    assert itself["searched"] == "none" and itself["checked"] and itself["energy"] == pytest.approx(1.0)
    none = robust_optimum(steep, ((-0.1, 0.1), (-0.1, 0.1)), 5.0, 0.05, DE, np.random.default_rng(0))
    assert np.isnan(none["energy"]) and not none["checked"]


def test_known_margins_are_taken_over_and_the_rest_computed():
    """with_margins takes an architecture's margins from ``known`` (computed before on the same
    path) and computes only the others."""
    import pandas as pd

    from pipeline.analysis.robustness import with_margins

    calls = []

    def energy(a, b):
        calls.append(np.size(a))
        return np.where(np.hypot(np.asarray(a, float), np.asarray(b, float)) < 1.0, 1.0, np.nan)

    rows = [("known", 0.1, 0.2), ("new", -0.3, 0.0)]
    known = [{"alpha1": 0.1, "alpha2": 0.2, "margin_alpha1_deg": 1.0, "margin_alpha2_deg": 2.0, "margin_deg": 0.5}]
    table = with_margins(pd.DataFrame({"architecture": ["known", "new"]}), rows, energy, known)
    assert table.set_index("architecture").loc["known", "margin_deg"] == 0.5
    fresh = margins(energy, (-0.3, 0.0))
    assert table.set_index("architecture").loc["new", "margin_deg"] == fresh["margin_deg"]
    calls.clear()
    with_margins(pd.DataFrame({"architecture": ["known"]}), rows[:1], energy, known)
    assert calls == []  # nothing computed for it

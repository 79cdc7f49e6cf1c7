"""The architecture sweep: DE against an exhaustive 0.5 degree grid, landscape and Table VI."""

from __future__ import annotations

import numpy as np
import pytest

from pipeline.analysis.sweep import ComputedEnergy, landscape, octant_cells, percentage_difference, search
from pipeline.io.config import load_config
from pipeline.model import Robot
from pipeline.motion.trajectory import build_trajectory


@pytest.fixture(scope="module")
def setup():
    cfg = load_config()
    robot = Robot.from_config(cfg["robot"])
    # a coarse trajectory (60 samples a cycle) keeps the exhaustive grid affordable; branch
    # tracking predicts each sample from the last, so the default max_step holds at any sampling
    traj = build_trajectory("pick_and_place", cfg["trajectories"]["pick_and_place"], robot, samples=60)
    return cfg, robot, traj


def _energy(robot, traj):
    return ComputedEnergy(robot, traj)


def test_de_optimum_equals_the_best_point_of_an_exhaustive_half_degree_grid(setup):
    cfg, robot, traj = setup
    domain = ((-np.pi, 0.0), (0.0, np.pi))  # a quarter of the full domain keeps the grid to 129,600 points
    energy = _energy(robot, traj)
    n = int(round(np.degrees(np.pi) / 0.5)) + 1
    a1, a2, ev = landscape(energy, domain[0], domain[1], (n, n))
    assert np.degrees(a1[1] - a1[0]) == pytest.approx(0.5)
    i, j = np.unravel_index(np.nanargmin(ev.energy), ev.energy.shape)
    grid_best = ev.energy[i, j]
    de = search(energy, domain, cfg["sweep"]["de"], np.random.default_rng(3))
    assert de.feasible
    assert de.energy == pytest.approx(grid_best, rel=1e-3)
    assert de.energy <= grid_best * (1 + 1e-3)
    # the same cell of the domain: the grid's best inside the DE optimum's cell is the global best
    for name, b1, b2 in octant_cells(*domain, n=4):
        if b1[0] <= de.alpha1 <= b1[1] and b2[0] <= de.alpha2 <= b2[1]:
            inside = (a1[:, None] >= b1[0]) & (a1[:, None] <= b1[1]) & (a2[None, :] >= b2[0]) & (a2[None, :] <= b2[1])
            assert np.nanmin(np.where(inside, ev.energy, np.nan)) == pytest.approx(grid_best, rel=1e-3), name
            break
    else:
        pytest.fail("DE optimum outside the domain")


@pytest.mark.parametrize("objective", ["drive", "electrical"])
def test_de_optimum_of_a_drive_objective_equals_the_best_point_of_a_dense_grid(setup, objective):
    """With the drive train's losses (and copper loss) the optimum moves, and DE still finds it.
    (Energy fed back dissipated. With it recovered, the energy of a closed cycle is the losses
    alone, and this landscape has one-grid-line ridges that DE does not land on.)"""
    regenerative = False
    from pipeline.model.drive import DriveTrain

    cfg, robot, traj = setup
    drive = DriveTrain(
        [0.0022, 0.0022, 0.00026], [0.1, 0.1, 0.021], [0.01, 0.01, 0.0017], [0.92, 0.92, 0.9], copper=[0.4, 0.4, 1.5]
    )
    energy = ComputedEnergy(robot, traj, objective, drive=drive, regenerative=regenerative)
    domain = ((-np.pi, 0.0), (0.0, np.pi))
    n = int(round(np.degrees(np.pi) / 1.0)) + 1  # a 1 degree grid
    a1, a2, ev = landscape(energy, domain[0], domain[1], (n, n))
    # the grid's best among points whose eight neighbours are feasible too: a lone feasible point
    # at the edge of an infeasible region (a path followed on another branch) is no optimum to build
    ok = np.isfinite(ev.energy)
    interior = ok.copy()
    interior[[0, -1], :] = interior[:, [0, -1]] = False
    for di in (-1, 0, 1):
        for dj in (-1, 0, 1):
            interior[1:-1, 1:-1] &= ok[1 + di : n - 1 + di, 1 + dj : n - 1 + dj]
    grid_best = np.min(ev.energy[interior])
    de = search(energy, domain, cfg["sweep"]["de"], np.random.default_rng(5))
    assert de.feasible and grid_best * (1 - 1e-2) <= de.energy <= grid_best * (1 + 1e-3)  # a 1 degree grid
    mechanical = ComputedEnergy(robot, traj, "mechanical")(de.alpha1, de.alpha2)
    assert mechanical.energy != pytest.approx(de.energy, rel=1e-2)  # the losses count


def test_energy_is_the_best_branch_and_infeasible_is_masked(setup):
    cfg, robot, traj = setup
    energy = _energy(robot, traj)
    a1, a2, ev = landscape(energy, (-np.pi, np.pi), (-np.pi, np.pi), (15, 15))
    assert ev.feasible.any() and (~ev.feasible).any()
    assert np.isnan(ev.energy[~ev.feasible]).all() and (ev.branch[~ev.feasible] == -1).all()
    np.testing.assert_allclose(np.nansum(ev.per_axis, -1)[ev.feasible], ev.energy[ev.feasible], rtol=1e-12)
    assert percentage_difference(10.0, 9.25) == pytest.approx(-7.5)


def test_de_is_deterministic_for_a_seed(setup):
    cfg, robot, traj = setup
    runs = [
        search(_energy(robot, traj), ((-np.pi, np.pi), (-np.pi, np.pi)), cfg["sweep"]["de"], np.random.default_rng(11))
        for _ in range(2)
    ]
    assert (runs[0].alpha1, runs[0].alpha2, runs[0].energy) == (runs[1].alpha1, runs[1].alpha2, runs[1].energy)


def test_the_energy_under_many_drive_trains_is_each_ones_energy():
    """ComputedEnergy.under_drives (the comparison's paired draws) equals the energy through each
    drive train on its own, best branch per train, NaN where infeasible, for every measure."""
    from pipeline.analysis.sweep import ComputedEnergy
    from pipeline.io.config import load_config
    from pipeline.model.drive import DriveTrain
    from pipeline.motion.trajectory import build_trajectory

    cfg = load_config()
    robot = Robot.from_config(cfg["robot"])
    traj = build_trajectory("table_i", cfg["trajectories"]["table_i"], robot, samples=80)
    rng = np.random.default_rng(11)
    trains = [
        DriveTrain(
            *(rng.uniform(lo, hi, 3) for lo, hi in ((0, 0.01), (0, 0.3), (0, 0.05), (0.6, 1.0))),
            copper=rng.uniform(0, 1, 3),
        )
        for _ in range(3)
    ]
    a1, a2 = np.linspace(-3, 3, 7), np.linspace(3, -3, 7)
    for objective in ("drive", "electrical", "mechanical"):
        ce = ComputedEnergy(robot, traj, objective, drive=trains[0])
        drawn = ce.under_drives(trains, a1, a2)
        expected = np.array([ce.with_drive(t)(a1, a2).energy for t in trains])
        assert np.isnan(drawn).any() and np.isfinite(drawn).any()
        np.testing.assert_array_equal(drawn, expected)


def test_every_measure_from_one_pass_is_each_measures_own_call():
    """energies_together (one kernel pass for the sweep's objectives, as the designs' symmetry
    probes use it) gives, bit for bit, what each objective's own call gives; objectives through
    different drive trains share no pass and still get their own numbers."""
    from pipeline.analysis.sweep import ComputedEnergy, energies_together
    from pipeline.io.config import load_config
    from pipeline.model.drive import DriveTrain
    from pipeline.motion.trajectory import build_trajectory

    cfg = load_config()
    robot = Robot.from_config(cfg["robot"])
    traj = build_trajectory("pick_and_place", cfg["trajectories"]["pick_and_place"], robot, samples=80)
    train = DriveTrain([0.002, 0.002, 3e-4], [0.1, 0.1, 0.02], [0.01, 0.01, 0.002], [0.9, 0.85, 0.8], copper=[0.3] * 3)
    rng = np.random.default_rng(12)
    a1, a2 = rng.uniform(-np.pi, np.pi, 40), rng.uniform(-np.pi, np.pi, 40)
    measures = [
        ComputedEnergy(robot, traj, o, drive=train, regenerative=r)
        for o in ("mechanical", "drive", "electrical")
        for r in (False, True)
    ]
    together = energies_together(measures, a1, a2)
    own = np.array([m(a1, a2).energy for m in measures])
    assert np.isnan(own).any() and np.isfinite(own).sum() > 40
    np.testing.assert_array_equal(together, own)
    drive = measures[2]  # the first through the drive train: the pass is its call
    assert measures[0].evaluations == 40 and drive.evaluations == 40 + 40

    other = drive.with_drive(DriveTrain([0.004] * 3, [0.2] * 3, [0.02] * 3, [0.7] * 3))
    assert not drive.same_pass(other) and measures[0].same_pass(other)
    np.testing.assert_array_equal(energies_together([drive, other], a1, a2), [own[2], other(a1, a2).energy])


def test_the_cells_searched_in_lockstep_are_the_cells_searched_one_after_another(setup):
    """One kernel call per generation for every cell gives each cell's search the values it has
    alone: the same optima, generations and evaluations, in as many calls as the longest search
    has generations (and its first population), not the sum over the cells."""
    import dataclasses

    from pipeline.analysis.sweep import searches_in_lockstep

    cfg, robot, traj = setup
    energy = _energy(robot, traj)
    starts = octant_cells((-np.pi, np.pi), (-np.pi, np.pi), n=3)
    settings = {**cfg["sweep"]["de"], "maxiter": 40}

    def rngs():
        return [np.random.default_rng(np.random.SeedSequence([5, k])) for k in range(len(starts))]

    alone = [search(energy, (b1, b2), settings, rng, start=n) for (n, b1, b2), rng in zip(starts, rngs(), strict=True)]
    calls = []
    counted = ComputedEnergy(robot, traj)
    counted_swept = counted._swept

    def counting(*args, **kwargs):
        calls.append(np.size(args[0]))
        return counted_swept(*args, **kwargs)

    counted._swept = counting
    together = searches_in_lockstep(counted, starts, settings, rngs())
    assert [dataclasses.replace(r, seconds=0.0) for r in together] == [
        dataclasses.replace(r, seconds=0.0) for r in alone
    ]
    generations = max(r.generations for r in alone)
    assert len(calls) == generations + 2  # the first populations, each generation, the optima
    assert sum(calls) == sum(r.evaluations for r in alone)
    assert len(calls) < sum(r.generations for r in alone)


def test_a_failed_evaluation_in_lockstep_is_raised_and_blocks_no_search():
    from pipeline.analysis.lockstep import run_in_lockstep

    rounds = []

    def evaluate(x):
        rounds.append(x.shape[1])
        if len(rounds) == 3:
            raise ValueError("kernel failed")
        return x.sum(axis=0)

    def searching(steps):
        def run(objective):
            return [float(objective(np.ones((2, 2))).sum()) for _ in range(steps)]

        return run

    with pytest.raises(ValueError, match="kernel failed"):
        run_in_lockstep(evaluate, [searching(5), searching(1), searching(9)])
    assert rounds == [6, 4, 4]  # the one-step search left after the first round
    results, calls = run_in_lockstep(lambda x: x.sum(axis=0), [searching(2), searching(0), searching(3)])
    assert results == [[4.0, 4.0], [], [4.0, 4.0, 4.0]] and calls == 3

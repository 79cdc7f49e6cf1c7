"""The fused sweep kernel equals path following + inverse dynamics + energy, and is deterministic."""

from __future__ import annotations

import numpy as np
import pytest

from pipeline.io.config import load_config
from pipeline.model import Robot
from pipeline.model.drive import DriveTrain
from pipeline.model.energy import energy
from pipeline.model.path import follow_path
from pipeline.model.sweep_kernel import sweep_energy, sweep_feasible
from pipeline.motion.trajectory import build_trajectory


def test_sweep_kernel_matches_the_staged_computation():
    cfg = load_config()
    robot = Robot.from_config(cfg["robot"])
    for name in ("table_i", "pick_and_place"):
        tr = build_trajectory(name, cfg["trajectories"][name], robot, samples=120)
        a1, a2 = np.meshgrid(np.linspace(-np.pi, np.pi, 9), np.linspace(-np.pi, np.pi, 7), indexing="ij")
        batch = robot.with_alpha(a1, a2)
        fused = sweep_energy(batch, tr.t, tr.p, tr.v, tr.a)
        staged = follow_path(batch, tr.p[None, None], tr.v[None, None], tr.a[None, None], t=tr.t)
        np.testing.assert_array_equal(fused.status, staged.status)
        assert fused.feasible.any() and (~fused.feasible).any()
        e = energy(tr.t, staged.tau, staged.qd)
        for field in ("signed", "absolute", "motoring"):
            np.testing.assert_allclose(getattr(fused.energy, field), getattr(e, field), rtol=1e-12, atol=1e-12)


def test_sweep_kernel_is_deterministic():
    cfg = load_config()
    robot = Robot.from_config(cfg["robot"])
    tr = build_trajectory("table_i", cfg["trajectories"]["table_i"], robot, samples=60)
    batch = robot.with_alpha(*np.meshgrid(np.linspace(-3, 3, 20), np.linspace(-3, 3, 20)))
    a = sweep_energy(batch, tr.t, tr.p, tr.v, tr.a)
    b = sweep_energy(batch, tr.t, tr.p, tr.v, tr.a)
    assert a.energy.absolute.tobytes() == b.energy.absolute.tobytes()
    assert a.status.tobytes() == b.status.tobytes()


def test_sweep_kernel_gives_the_same_bytes_on_any_number_of_threads(monkeypatch):
    """The architectures split over threads (one, two, more threads than architectures): every
    energy and status bit as on one thread, with and without a drive train."""
    cfg = load_config()
    robot = Robot.from_config(cfg["robot"])
    tr = build_trajectory("pick_and_place", cfg["trajectories"]["pick_and_place"], robot, samples=60)
    drive = DriveTrain.from_values({"coulomb": np.full(3, 0.1), "efficiency": np.full(3, 0.9)})
    for batch in (
        robot.with_alpha(*np.meshgrid(np.linspace(-3, 3, 7), np.linspace(-3, 3, 5))),
        robot.with_alpha(0.3, 1.2),
    ):
        runs = []
        for n in (1, 2, 11):
            runs.append(sweep_energy(batch, tr.t, tr.p, tr.v, tr.a, drive=drive, threads=n))
        for r in runs[1:]:
            assert r.status.tobytes() == runs[0].status.tobytes()
            for m in runs[0].measures:
                assert r.measures[m].tobytes() == runs[0].measures[m].tobytes(), m


def test_sweep_kernel_drive_energies_match_the_drive_model():
    """The kernel's drive and electrical energies equal pipeline.model.drive on the staged motion."""
    from pipeline.model.drive import DriveTrain, cycle_energy, power_flow

    cfg = load_config()
    robot = Robot.from_config(cfg["robot"])
    tr = build_trajectory("table_i", cfg["trajectories"]["table_i"], robot, samples=120)
    a1, a2 = np.meshgrid(np.linspace(-np.pi, np.pi, 6), np.linspace(-np.pi, np.pi, 5), indexing="ij")
    batch = robot.with_alpha(a1, a2)
    drive = DriveTrain(
        [0.002, 0.002, 0.0003],
        [0.1, 0.1, 0.02],
        [0.01, 0.01, 0.002],
        [0.9, 0.85, 0.92],
        copper=[0.5, 0.5, 2.0],
        coulomb_speed=0.02,
    )
    fused = sweep_energy(batch, tr.t, tr.p, tr.v, tr.a, drive=drive)
    staged = follow_path(batch, tr.p[None, None], tr.v[None, None], tr.a[None, None], t=tr.t)
    flow = power_flow(drive, staged.tau, staged.qd, staged.qdd)
    ok = fused.feasible
    assert ok.any()
    for name, power in (("drive", flow["motor"]), ("electrical", flow["electrical"])):
        for regen, suffix in ((False, "motoring"), (True, "signed")):
            expected = cycle_energy(power, tr.t, regen)
            np.testing.assert_allclose(fused.measures[f"{name}_{suffix}"][ok], expected[ok], rtol=1e-10, atol=1e-12)
    # a loss-free drive delivers exactly the link's power
    free = sweep_energy(batch, tr.t, tr.p, tr.v, tr.a, drive=DriveTrain())
    assert set(sweep_energy(batch, tr.t, tr.p, tr.v, tr.a).measures) == {"signed", "absolute", "motoring"}
    np.testing.assert_allclose(free.measures["drive_signed"][ok], free.energy.signed[ok], rtol=1e-12, atol=1e-12)
    np.testing.assert_allclose(free.measures["drive_motoring"][ok], free.energy.motoring[ok], rtol=1e-12, atol=1e-12)


def _kernel_inputs():
    cfg = load_config()
    robot = Robot.from_config(cfg["robot"])
    tr = build_trajectory("table_i", cfg["trajectories"]["table_i"], robot, samples=40)
    return robot.with_alpha(*np.meshgrid(np.linspace(-3, 3, 6), np.linspace(-3, 3, 4))), tr


@pytest.mark.parametrize("threads", [1, 2, 3])
def test_the_kernel_runs_exactly_the_threads_it_is_given(monkeypatch, threads):
    """Each share of the architectures runs in a thread of its own, all at once: a barrier of
    ``threads`` parties is passed only if that many run side by side (a timeout fails it)."""
    import threading

    from pipeline.model import sweep_kernel

    batch, tr = _kernel_inputs()
    barrier = threading.Barrier(threads, timeout=60)
    seen = []
    loop = sweep_kernel._sweep_loop

    def counted(*args):
        seen.append(threading.get_ident())
        barrier.wait()
        loop(*args)

    monkeypatch.setattr(sweep_kernel, "_sweep_loop", counted)
    sweep_energy(batch, tr.t, tr.p, tr.v, tr.a, threads=threads)
    assert len(seen) == len(set(seen)) == threads
    if threads == 1:
        assert seen == [threading.get_ident()]  # in the calling thread, no pool
    assert not any(t.name.startswith("r3energy-sweep") for t in threading.enumerate())  # none left running


def test_one_path_following_for_many_drive_trains_gives_each_ones_bits():
    """``drives``: every architecture's path followed once for all the drive trains; each drive
    train's energies are those of a call with that drive alone, bit for bit, on any thread count."""
    cfg = load_config()
    robot = Robot.from_config(cfg["robot"])
    tr = build_trajectory("table_i", cfg["trajectories"]["table_i"], robot, samples=80)
    batch = robot.with_alpha(*np.meshgrid(np.linspace(-3, 3, 5), np.linspace(-3, 3, 4), indexing="ij"))
    rng = np.random.default_rng(5)
    trains = [
        DriveTrain(
            rng.uniform(0, 0.01, 3),
            rng.uniform(0, 0.3, 3),
            rng.uniform(0, 0.05, 3),
            rng.uniform(0.6, 1.0, 3),
            copper=rng.uniform(0, 1, 3),
            coulomb_speed=rng.uniform(0.005, 0.05, 3),
        )
        for _ in range(4)
    ]
    many = sweep_energy(batch, tr.t, tr.p, tr.v, tr.a, drives=trains, threads=2)
    assert many.feasible.any() and (~many.feasible).any()
    for k, train in enumerate(trains):
        one = sweep_energy(batch, tr.t, tr.p, tr.v, tr.a, drive=train)
        np.testing.assert_array_equal(many.status, one.status)
        for name, values in one.measures.items():
            assert many.measures[name][k].shape == values.shape
            assert many.measures[name][k].tobytes() == values.tobytes(), name


@pytest.mark.parametrize("seed", [0, 1, 2])
def test_the_feasibility_pass_answers_as_the_energies_do(seed):
    """sweep_feasible (no dynamics, the first branch that follows the path settles it) says
    feasible exactly where sweep_energy gives some branch a finite energy: random geometries, both
    tasks, a grid of architectures with both answers among them, one and two threads."""
    from conftest import random_robot

    cfg = load_config()
    rng = np.random.default_rng(seed)
    robots = [Robot.from_config(cfg["robot"]), random_robot(rng)]
    a1, a2 = np.meshgrid(np.linspace(-np.pi, np.pi, 13), np.linspace(-np.pi, np.pi, 11), indexing="ij")
    seen = set()
    for robot in robots:
        for name in ("table_i", "pick_and_place"):
            tr = build_trajectory(name, cfg["trajectories"][name], Robot.from_config(cfg["robot"]), samples=90)
            batch = robot.with_alpha(a1, a2)
            full = sweep_energy(batch, tr.t, tr.p, tr.v, tr.a)
            expected = np.isfinite(full.energy.absolute.sum(-1)).any(-1)
            np.testing.assert_array_equal(expected, full.feasible.any(-1))
            for threads in (1, 2):
                np.testing.assert_array_equal(sweep_feasible(batch, tr.t, tr.p, tr.v, tr.a, threads=threads), expected)
            seen.update(np.unique(expected).tolist())
    assert seen == {True, False}

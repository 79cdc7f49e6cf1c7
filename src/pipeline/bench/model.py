"""``pipeline bench model``: throughput of the sweep kernel against Robotics Toolbox baselines.

Measured in one run on this machine, on the configured alpha grid of the Table I trajectory:

* ours: the fused kernel (IK of every sample, path following of all four branches, dynamics,
  absolute energy) over the whole grid, in a fresh process so that its peak memory is its own;
* (a) what a user would write with roboticstoolbox-python: numerical ``ikine_LM`` per sample
  (warm-started from the previous sample), ``jacob0``/``jacob0_dot`` for the joint rates and
  ``rne`` for the torques, timed on a subset of architectures and scaled to the grid;
* (b) roboticstoolbox's batched ``rne`` alone (torques only, no IK) over the whole grid.

Throughput is architectures x samples per second; the ratios are ours / baseline.
"""

from __future__ import annotations

import json
import multiprocessing as mp
import resource
import sys
import time
from dataclasses import dataclass

import numpy as np

from ..io.config import load_config
from ..model import Robot, inverse_dynamics
from ..model.sweep_kernel import sweep_energy
from ..motion.trajectory import TaskTrajectory, build_trajectory


@dataclass(frozen=True)
class BenchSetup:
    robot: Robot
    trajectory: TaskTrajectory
    alpha1: np.ndarray  # (G1, G2)
    alpha2: np.ndarray
    max_step: float
    min_condition: float


def make_setup(config_path: str, grid: tuple[int, int] | None, samples: int, trajectory: str) -> BenchSetup:
    """The sweep kernel bench's inputs: the robot, the alpha grid and the trajectory samples."""
    cfg = load_config(config_path)
    robot = Robot.from_config(cfg["robot"])
    traj = build_trajectory(trajectory, cfg["trajectories"][trajectory], robot, samples)
    g1, g2 = grid if grid is not None else cfg["sweep"]["grid"]
    a1, a2 = np.meshgrid(
        np.linspace(*cfg["sweep"]["alpha1"], g1), np.linspace(*cfg["sweep"]["alpha2"], g2), indexing="ij"
    )
    return BenchSetup(robot, traj, a1, a2, cfg["path"]["max_step"], cfg["path"]["min_condition"])


def _ours_worker(args, threads, queue) -> None:
    """Child process: warm up (compile or load the cache), then time the full grid on 1 and on
    ``threads`` threads (the median of three each)."""
    setup = make_setup(*args)
    tr = setup.trajectory
    batch = setup.robot.with_alpha(setup.alpha1, setup.alpha2)
    small = setup.robot.with_alpha(setup.alpha1[:2, :2], setup.alpha2[:2, :2])
    sweep_energy(small, tr.t, tr.p, tr.v, tr.a, setup.max_step, setup.min_condition)
    seconds = {}
    for n in dict.fromkeys((1, threads)):
        times = []
        for _ in range(3):
            t0 = time.perf_counter()
            res = sweep_energy(batch, tr.t, tr.p, tr.v, tr.a, setup.max_step, setup.min_condition, threads=n)
            times.append(time.perf_counter() - t0)
        seconds[n] = float(np.median(times))
    queue.put(
        {
            "seconds": seconds[threads],
            "seconds_1": seconds[1],
            "feasible_architectures": float(res.feasible.any(-1).mean()),
            "feasible_branches": float(res.feasible.mean()),
            "peak_rss_mib": resource.getrusage(resource.RUSAGE_SELF).ru_maxrss / 1024.0,
        }
    )


def rtb_robot(robot: Robot, alpha1: float, alpha2: float):
    """The same point-mass robot as a roboticstoolbox DHRobot (mass, COM and inertia per link)."""
    import roboticstoolbox as rtb

    links = []
    alphas = [alpha1, alpha2, float(robot.alpha[2])]
    for j in range(3):
        a = float(robot.a[j])
        points = [
            (float(robot.link_masses[j]), np.array([-a / 2.0, 0.0, 0.0])),
            (float(robot.origin_masses[j]), np.zeros(3)),
        ]
        m = sum(pm for pm, _ in points)
        com = sum(pm * x for pm, x in points) / m if m > 0 else np.zeros(3)
        inertia = sum(pm * (np.dot(x - com, x - com) * np.eye(3) - np.outer(x - com, x - com)) for pm, x in points)
        links.append(
            rtb.RevoluteDH(
                a=a, d=float(robot.d[j]), alpha=alphas[j], m=m, r=com, I=inertia, G=1.0, Jm=0.0, B=0.0, Tc=[0.0, 0.0]
            )
        )
    return rtb.DHRobot(links, gravity=[0.0, 0.0, -robot.gravity])


def _rtb_user_sweep(setup: BenchSetup, n_arch: int) -> tuple[float, int, float]:
    """Baseline (a) on ``n_arch`` architectures spread over the feasible part of the grid (on an
    infeasible one ``ikine_LM`` exhausts its restarts, which would flatter us): returns seconds,
    architecture-samples done, and the largest |tau| difference against our dynamics."""
    from spatialmath import SE3

    tr = setup.trajectory
    a1 = setup.alpha1.ravel()
    a2 = setup.alpha2.ravel()
    feasible = sweep_energy(
        setup.robot.with_alpha(a1, a2), tr.t, tr.p, tr.v, tr.a, setup.max_step, setup.min_condition
    ).feasible.any(-1)
    candidates = np.flatnonzero(feasible) if feasible.any() else np.arange(a1.size)
    pick = candidates[np.linspace(0, candidates.size - 1, n_arch).astype(int)]
    done = 0
    worst = 0.0
    t0 = time.perf_counter()
    for k in pick:
        bot = rtb_robot(setup.robot, a1[k], a2[k])
        q = tr.q_ref[0] if tr.q_ref is not None else np.zeros(3)
        power = np.empty((tr.t.size, 3))
        for n in range(tr.t.size):
            sol = bot.ikine_LM(SE3(*tr.p[n]), q0=q, mask=[1, 1, 1, 0, 0, 0])
            q = sol.q
            J = bot.jacob0(q)[:3]
            qd = np.linalg.lstsq(J, tr.v[n], rcond=None)[0]
            Jd = bot.jacob0_dot(q, qd)[:3]
            qdd = np.linalg.lstsq(J, tr.a[n] - Jd @ qd, rcond=None)[0]
            tau = bot.rne(q, qd, qdd)
            power[n] = np.abs(tau * qd)
            done += 1
        np.trapezoid(power, tr.t, axis=0)
    seconds = time.perf_counter() - t0
    # check that the two mass models agree (same torques for the same state)
    bot = rtb_robot(setup.robot, a1[pick[0]], a2[pick[0]])
    rng = np.random.default_rng(0)
    q, qd, qdd = rng.uniform(-2, 2, (3, 20, 3))
    ours = inverse_dynamics(setup.robot.with_alpha(a1[pick[0]], a2[pick[0]]), q, qd, qdd)
    worst = float(np.max(np.abs(bot.rne(q, qd, qdd) - ours)))
    return seconds, done, worst


def _rtb_batched_rne(setup: BenchSetup) -> float:
    """Baseline (b): one batched ``rne`` call per architecture over the trajectory (no IK)."""
    tr = setup.trajectory
    q = tr.q_ref if tr.q_ref is not None else np.zeros((tr.t.size, 3))
    qd = tr.qd_ref if tr.qd_ref is not None else np.zeros_like(q)
    qdd = tr.qdd_ref if tr.qdd_ref is not None else np.zeros_like(q)
    bot = rtb_robot(setup.robot, float(setup.alpha1.flat[0]), float(setup.alpha2.flat[0]))
    bot.rne(q, qd, qdd)  # warm up
    t0 = time.perf_counter()
    for a1, a2 in zip(setup.alpha1.ravel(), setup.alpha2.ravel()):
        bot.links[0].alpha = a1
        bot.links[1].alpha = a2
        bot.rne(q, qd, qdd)
    return time.perf_counter() - t0


def run(
    config: str,
    grid: tuple[int, int] | None,
    samples: int,
    trajectory: str,
    subset: int,
    threads: int = 2,
    out=sys.stdout,
) -> dict:
    """Measure everything and print the table (ours on one thread and on ``threads``); returns the figures."""
    args = (config, grid, samples, trajectory)
    setup = make_setup(*args)
    try:
        import roboticstoolbox  # noqa: F401
    except ImportError:
        raise SystemExit("pipeline bench model: roboticstoolbox-python is missing; pip install -e '.[bench]'") from None
    n_grid = setup.alpha1.size
    work = n_grid * samples

    ctx = mp.get_context("spawn")
    queue = ctx.Queue()
    proc = ctx.Process(target=_ours_worker, args=(args, threads, queue))
    proc.start()
    ours = queue.get()
    proc.join()

    user_s, user_n, tau_diff = _rtb_user_sweep(setup, subset)
    user_scaled = user_s / user_n * work
    rne_s = _rtb_batched_rne(setup)

    figures = {
        "grid": list(setup.alpha1.shape),
        "samples": samples,
        "trajectory": trajectory,
        "threads": threads,
        "ours_s": ours["seconds"],
        "ours_1_thread_s": ours["seconds_1"],
        "ours_rate": work / ours["seconds"],
        "ours_peak_rss_mib": ours["peak_rss_mib"],
        "feasible_architectures": ours["feasible_architectures"],
        "feasible_branches": ours["feasible_branches"],
        "rtb_user_s_scaled": user_scaled,
        "rtb_user_subset_arch_samples": user_n,
        "rtb_user_rate": user_n / user_s,
        "rtb_rne_s": rne_s,
        "rtb_rne_rate": work / rne_s,
        "ratio_vs_user": user_scaled / ours["seconds"],
        "ratio_vs_rne": rne_s / ours["seconds"],
        "ratio_vs_rne_1_thread": rne_s / ours["seconds_1"],
        "rtb_tau_max_abs_diff": tau_diff,
    }
    w = out.write
    w(
        f"sweep kernel bench: {trajectory}, {setup.alpha1.shape[0]}x{setup.alpha1.shape[1]} alpha grid "
        f"x {samples} samples "
        f"= {work:,} architecture-samples\n"
    )
    w(
        f"  feasible: {100 * ours['feasible_architectures']:.1f}% of architectures, "
        f"{100 * ours['feasible_branches']:.1f}% of (architecture, branch)\n"
    )
    w(f"  {'method':58s} {'seconds':>10s} {'arch*samples/s':>15s}\n")
    w(
        f"  {f'ours: IK + path following (4 branches) + dynamics + energy, {threads} threads':58s} "
        f"{ours['seconds']:10.3f} {figures['ours_rate']:15,.0f}\n"
    )
    w(f"  {'ours, 1 thread':58s} {ours['seconds_1']:10.3f} {work / ours['seconds_1']:15,.0f}\n")
    w(
        f"  {'(a) rtb ikine_LM + jacob0/jacob0_dot + rne per sample':58s} {user_scaled:10.1f} "
        f"{figures['rtb_user_rate']:15,.0f}"
        f"   (timed on {user_n} arch-samples of feasible architectures, scaled)\n"
    )
    w(f"  {'(b) rtb batched rne only (no IK)':58s} {rne_s:10.3f} {figures['rtb_rne_rate']:15,.0f}\n")
    w(f"  ratio ours/(a): {figures['ratio_vs_user']:,.0f}x   (target >= 100x)\n")
    w(
        f"  ratio ours/(b): {figures['ratio_vs_rne']:.2f}x on {threads} threads, "
        f"{figures['ratio_vs_rne_1_thread']:.2f}x on 1   (target >= 3x)\n"
    )
    w(f"  peak memory of the kernel process: {ours['peak_rss_mib']:.0f} MiB   (target < 1024 MiB)\n")
    w(f"  rtb and our torques agree to {tau_diff:.1e} N m\n")
    w("json: " + json.dumps(figures) + "\n")
    return figures


def markdown_table(figures: dict) -> str:
    """:func:`run`'s figures as Markdown: each method's time and rate, ours against each baseline."""
    from .markdown import table

    work = figures["grid"][0] * figures["grid"][1] * figures["samples"]
    threads = figures["threads"]
    rows = [
        [
            f"ours: IK + path following (4 branches) + dynamics + energy, {threads} threads",
            f"{figures['ours_s']:.3f}",
            f"{figures['ours_rate']:,.0f}",
            "",
        ],
        ["ours, 1 thread", f"{figures['ours_1_thread_s']:.3f}", f"{work / figures['ours_1_thread_s']:,.0f}", ""],
        [
            f"(a) roboticstoolbox `ikine_LM` + `jacob0`/`jacob0_dot` + `rne` per sample "
            f"(timed on {figures['rtb_user_subset_arch_samples']:,} architecture-samples, scaled)",
            f"{figures['rtb_user_s_scaled']:,.0f}",
            f"{figures['rtb_user_rate']:,.0f}",
            f"{figures['ratio_vs_user']:,.0f}× (≥ 100×)",
        ],
        [
            "(b) roboticstoolbox batched `rne` only, no IK",
            f"{figures['rtb_rne_s']:.3f}",
            f"{figures['rtb_rne_rate']:,.0f}",
            f"{figures['ratio_vs_rne']:.2f}× on {threads} threads, {figures['ratio_vs_rne_1_thread']:.2f}× on 1 (≥ 3×)",
        ],
    ]
    header = ["method", "seconds", "architecture-samples / s", "ours against it (target)"]
    return (
        f"{figures['trajectory']}, {figures['grid'][0]} × {figures['grid'][1]} α grid × {figures['samples']} samples "
        f"= {work:,} architecture-samples; feasible: {100 * figures['feasible_architectures']:.1f} % of the "
        f"architectures. The kernel process's peak memory {figures['ours_peak_rss_mib']:.0f} MiB (target < 1024 MiB); "
        f"roboticstoolbox's and our torques agree to {figures['rtb_tau_max_abs_diff']:.1e} N m.\n\n"
        + table(header, rows)
    )

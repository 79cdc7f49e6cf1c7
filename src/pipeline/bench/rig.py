"""``pipeline bench rig``: time to simulate one session, against a Pinocchio-driven Python loop.

Ours: every run of the session (servo loops at the servo rate, RK4 plant, logger) in memory,
median of three after a warm-up. Baseline: the same servo and RK4 scheme written as a user
would in Python with Pinocchio's ABA for the forward dynamics (rigid body only, no drive train),
timed over a short stretch and scaled to the session's servo ticks.
"""

from __future__ import annotations

import sys
import time

import numpy as np

from ..io.config import REPO_ROOT, load_config
from ..model import Robot
from ..rig.simulate import simulate_run


def _pinocchio_loop_seconds_per_tick(config: dict, session: str, ticks: int = 2000) -> float:
    import pinocchio as pin

    sys.path.insert(0, str(REPO_ROOT / "tests"))
    try:
        from pinocchio_reference import build_model  # the tests' DH -> Pinocchio builder
    finally:
        sys.path.pop(0)
    spec = config["rig"]["sessions"][session]
    robot = Robot.from_config(config["robot"]).with_alpha(*spec["alpha"])
    model = build_model(robot)
    data = model.createData()
    dt = 1.0 / config["rig"]["servo_rate"]
    q = np.asarray(config["trajectories"][spec["trajectory"]]["home"], float)
    v = np.zeros(3)
    kp, kd = 3000.0, 30.0
    t0 = time.perf_counter()
    for _ in range(ticks):
        tau = kp * (q - q) - kd * v + pin.computeGeneralizedGravity(model, data, q)
        k1 = pin.aba(model, data, q, v, tau)
        k2 = pin.aba(model, data, q + 0.5 * dt * v, v + 0.5 * dt * k1, tau)
        k3 = pin.aba(model, data, q + 0.5 * dt * (v + 0.5 * dt * k1), v + 0.5 * dt * k2, tau)
        k4 = pin.aba(model, data, q + dt * (v + 0.5 * dt * k2), v + dt * k3, tau)
        q = q + dt / 6 * (v + 2 * (v + 0.5 * dt * k1) + 2 * (v + 0.5 * dt * k2) + (v + dt * k3))
        v = v + dt / 6 * (k1 + 2 * k2 + 2 * k3 + k4)
    return (time.perf_counter() - t0) / ticks


def run(config_path: str, session: str, out=sys.stdout) -> dict:
    """Time one session's simulation against a Python loop around Pinocchio's ABA; print and return the figures."""
    config = load_config(config_path)
    if session not in config["rig"]["sessions"]:
        raise KeyError(f"rig.sessions.{session}")
    n_runs = len(config["rig"]["signal_sets"])
    simulate_run(config, session, 1)  # warm-up: load the compiled kernels
    times = []
    ticks = 0
    for _ in range(3):
        t0 = time.perf_counter()
        ticks = sum(len(simulate_run(config, session, r)["truth"]) for r in range(1, n_runs + 1))
        times.append(time.perf_counter() - t0)
    ours = float(np.median(times))
    figures = {"session": session, "runs": n_runs, "servo_ticks": ticks, "ours_s": ours}
    w = out.write
    w(f"rig bench: session {session!r}, {n_runs} runs, {ticks:,} servo ticks at {config['rig']['servo_rate']:g} Hz\n")
    w(f"  ours (compiled servo + RK4 plant + logger): {ours:.3f} s per session   (target <= 5 s)\n")
    try:
        per_tick = _pinocchio_loop_seconds_per_tick(config, session)
    except ImportError:
        w("  baseline skipped: pinocchio is not installed (pip install -e '.[bench]')\n")
    else:
        base = per_tick * ticks
        figures.update(baseline_s=base, ratio=base / ours)
        w(f"  baseline (Python loop, Pinocchio ABA, RK4, rigid body only): {base:.1f} s per session (scaled)\n")
        w(f"  ratio: {base / ours:.1f}x\n")
    return figures


def markdown_table(figures: dict) -> str:
    """:func:`run`'s figures as Markdown: one session's simulation against the Pinocchio loop."""
    from .markdown import table

    base = figures.get("baseline_s")
    row = [
        figures["session"],
        str(figures["runs"]),
        f"{figures['servo_ticks']:,}",
        f"{figures['ours_s']:.3f} (≤ 5)",
        "not run: pinocchio is missing" if base is None else f"{base:.1f}",
        "" if base is None else f"{figures['ratio']:.1f}×",
    ]
    header = [
        "session",
        "runs",
        "servo ticks",
        "ours: compiled servo + RK4 plant + logger [s] (target)",
        "Python loop around Pinocchio's ABA, rigid body only [s, scaled]",
        "ratio",
    ]
    return table(header, [row])

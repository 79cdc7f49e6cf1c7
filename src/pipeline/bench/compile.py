"""``pipeline compile``: compile every numba kernel once and cache it, before the workflow runs.

The kernels are compiled on first use and cached on disk (see :mod:`pipeline._numba_cache`), so
the first workflow run compiles them in its jobs; compiling them beforehand leaves the jobs
nothing to compile (before a cluster run, say). Numba compiles on one core, so the kernels are
split into groups compiled by one process each, as many at once as the machine has cores: the
sweep kernel alone is about half of the work.
"""

from __future__ import annotations

import os
import sys
import time
from concurrent.futures import ProcessPoolExecutor
from multiprocessing import get_context

import numpy as np

#: the kernels by compile group, the sweep kernel's about as long to compile as the others together
GROUPS = ("sweep", "model", "rig")


def _needs_no_file(config: dict, trajectory: str) -> bool:
    """Whether the config's ``trajectory`` is planned without a program file (not a joint_file)."""
    return config["trajectories"].get(trajectory, {}).get("kind") != "joint_file"


def compile_trajectory(config: dict) -> str | None:
    """The trajectory the kernels are compiled on: the config's first that needs no program file
    (the samples' types, not their values, decide the machine code); None if there is none."""
    return next((n for n in config["trajectories"] if _needs_no_file(config, n)), None)


def compile_group(config: dict, group: str) -> float:
    """Compile and cache the kernels of one of :data:`GROUPS`; returns the seconds."""
    if group not in GROUPS:
        raise ValueError(f"no compile group {group!r} (groups: {', '.join(GROUPS)})")
    t0 = time.perf_counter()
    from ..model import Robot

    robot = Robot.from_config(config["robot"])
    if group == "rig":
        sessions = config.get("rig", {}).get("sessions", {})
        session = next((n for n, s in sessions.items() if _needs_no_file(config, s["trajectory"])), None)
        if session is not None:  # one cycle of one run
            from ..rig.simulate import simulate_run

            simulate_run({**config, "rig": {**config["rig"], "cycles_per_run": 1}}, session, 1)
        return time.perf_counter() - t0
    from ..motion.trajectory import build_trajectory

    name = compile_trajectory(config)
    if name is None:  # only joint programs from files: their jobs compile what they need
        return time.perf_counter() - t0
    traj = build_trajectory(name, config["trajectories"][name], robot, samples=20)
    if group == "sweep":
        from ..model.sweep_kernel import sweep_energy

        sweep_energy(robot.with_alpha(np.array([-1.5, -1.4]), np.array([3.0, 3.1])), traj.t, traj.p, traj.v, traj.a)
    elif group == "model":
        from ..model import (
            forward_kinematics,
            inverse_dynamics,
            inverse_kinematics,
            jacobian,
            jacobian_dot,
            mass_matrix,
        )
        from ..model.path import follow_path

        q = np.zeros((2, 3)) + 0.3
        forward_kinematics(robot, q)
        jacobian(robot, q)
        jacobian_dot(robot, q, q)
        inverse_dynamics(robot, q, q, q)
        mass_matrix(robot, q)
        inverse_kinematics(robot, forward_kinematics(robot, q))
        follow_path(robot, traj.p, traj.v, traj.a, t=traj.t)
        follow_path(robot, traj.p, traj.v, traj.a, branch=0, t=traj.t)
    return time.perf_counter() - t0


def available_cores() -> int:
    """The cores this process may run on."""
    return len(os.sched_getaffinity(0)) if hasattr(os, "sched_getaffinity") else os.cpu_count() or 1


def compile_all(config: dict, out=sys.stdout, workers: int | None = None) -> float:
    """Compile and cache every numba kernel once (the model's, the sweep's, the rig's), the groups
    in ``workers`` processes at once (default: the available cores; 1: in this process); returns
    the seconds."""
    t0 = time.perf_counter()
    workers = min(len(GROUPS), workers or available_cores())
    if workers <= 1:
        for group in GROUPS:
            compile_group(config, group)
    else:  # spawned (not forked) workers: LLVM is not fork-safe once initialised
        with ProcessPoolExecutor(max_workers=workers, mp_context=get_context("spawn")) as pool:
            list(pool.map(compile_group, [config] * len(GROUPS), GROUPS))
    seconds = time.perf_counter() - t0
    out.write(f"compiled and cached the kernels in {seconds:.1f} s ({workers} process{'es' if workers > 1 else ''})\n")
    return seconds

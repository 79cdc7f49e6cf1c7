"""Rule ``landscape``: one trajectory's sweep on ``sweep.objective`` (Sec. 7, 8.3): the energy
landscape over (alpha1, alpha2), DE from the whole domain and from each of its cells, Table VI.

On a mechanical objective it reads no session at all (the robot, the trajectory, the sweep and
path settings): it runs once per trajectory and setting, while the signal stages run, and a new
session leaves it as it is. The ``sweep`` rule adds the objectives with losses, which pool every
session's. Its searches and Table VI travel in the file's metadata
(:mod:`pipeline.analysis.landscape_file`), their times beside it.
"""

from __future__ import annotations

from collections.abc import Mapping

from ._spec import PROGRAMS, File, Spec

#: the objectives whose energy has the drive-train losses (the sessions' identified ones)
WITH_LOSSES = ("drive", "electrical")


def reads_sessions(config: Mapping) -> bool:
    """Whether the landscape's objective has losses: then it reads every session's drive.parquet."""
    return config.get("sweep", {}).get("objective") in WITH_LOSSES


def _config_paths(config: Mapping, fields: dict) -> tuple[str, ...]:
    sweep = tuple(f"sweep.{k}" for k in ("alpha1", "alpha2", "grid", "objective", "cells", "de", "compare"))
    losses = ("drive", "sweep.robot") if reads_sessions(config) else ()
    return ("robot", "trajectories.{trajectory}", *sweep, "path") + losses


SPEC = Spec(
    help="energy landscape, DE from the domain and from each cell, and Table VI for one trajectory (sweep.objective)",
    inputs={
        **PROGRAMS,
        "drives": File("every session's drive.parquet, when sweep.objective has losses", many=True, optional=True),
        "session_yamls": File(
            "every session's session.yaml, with the drives", many=True, optional=True, read_as="sessions"
        ),
    },
    outputs={
        "landscape": File("landscape.parquet: the energy on the alpha grid, the DE searches in its metadata"),
        "landscape_timing": File("landscape_timing.json: wall-clock times of the grid and of each DE"),
    },
    config=_config_paths,
    wildcards=("trajectory",),
    takes_threads=True,  # the sweep kernel's threads
)


def run(
    config,
    *,
    trajectory: str,
    programs: list[str],
    drives: list[str],
    sessions: list,
    landscape: str,
    landscape_timing: str,
    threads: int = 1,
) -> None:
    """The primary part of ``trajectory``'s sweep (:func:`pipeline.analysis.sweep.primary_sweep`);
    DE progress to stderr (the job log)."""
    import json
    import sys

    from ..analysis import landscape_file
    from ..analysis.compared_architectures import fixed_references
    from ..analysis.robustness import margins_of, path_feasibility
    from ..analysis.sweep import ComputedEnergy, primary_sweep
    from ..analysis.sweep_drive import require_copper
    from ._sweep_inputs import read_sweep_drive, robot_and_trajectory

    settings, path_following = config["sweep"], config["path"]
    robot, traj = robot_and_trajectory(config, trajectory)
    train, regen = None, False
    if reads_sessions(config):
        train = read_sweep_drive(config["drive"], drives, sessions, config["sweep"].get("robot") or None).train
        regen = bool(config["drive"]["regenerative"])
        require_copper(settings["objective"], train)
    energy = ComputedEnergy(
        robot,
        traj,
        settings["objective"],
        path_following["max_step"],
        path_following["min_condition"],
        train,
        regen,
        threads=threads,
    )
    land, results, compare, timing = primary_sweep(energy, settings, lambda msg: print(msg, file=sys.stderr))
    print("Table VI: " + json.dumps(compare), file=sys.stderr)
    # the margins no loss and no session decides, computed here once: the sweep job takes them over
    settled = [(a1, a2) for _, a1, a2 in fixed_references(trajectory, settings["compare"])]
    settled += [(r.alpha1, r.alpha2) for r in results if r.start == "domain" and r.feasible]
    margins = margins_of(path_feasibility(energy), settled)
    landscape_file.write(
        landscape, landscape_timing, land, results, compare, timing, trajectory, energy.measure, traj.p, margins
    )

"""Rule ``sweep``: one trajectory's DE optimum of every objective (the rule ``landscape``'s on
``sweep.objective``, then each of ``sweep.objectives`` with the sessions' losses pooled), each
optimum's energy interval and what it saves."""

from __future__ import annotations

from ..errors import ConfigError
from ._spec import PROGRAMS, File, Spec

SPEC = Spec(
    help="the DE optimum over (alpha1, alpha2) of every objective for one trajectory, with the losses pooled",
    inputs={
        **PROGRAMS,
        "landscape": File("the trajectory's landscape.parquet (rule landscape: the DE on sweep.objective)"),
        "landscape_timing": File("the trajectory's landscape_timing.json (the times of those searches)"),
        "drives": File("every session's drive.parquet (the losses, pooled)", many=True, optional=True),
        "session_yamls": File(
            "every session's session.yaml (torque constants, gear ratios)", many=True, optional=True, read_as="sessions"
        ),
    },
    outputs={
        "de": File("de.parquet: the DE optimum over the domain and from each cell, and per objective"),
        "comparison": File(
            "comparison.parquet: every optimum (and its robust one), the paper's, Table VI's and the sessions' "
            "architectures under every measure, each with its margin to infeasibility"
        ),
        "curves": File("architecture_curves.parquet: Fig. 14-16's curves of Table VI's two architectures"),
        "timing": File("timing.json: wall-clock times of the grid and of each DE"),
    },
    config=("robot", "trajectories.{trajectory}", "sweep", "path", "drive"),
    wildcards=("trajectory",),
    takes_threads=True,  # the sweep kernel's threads
)


def run(
    config,
    *,
    trajectory: str,
    programs: list[str],
    landscape: str,
    landscape_timing: str,
    drives: list[str],
    sessions: list,
    de: str,
    comparison: str,
    curves: str,
    timing: str,
    threads: int = 1,
) -> None:
    """The DE optimum of every objective of ``sweep.objectives`` on one trajectory, beside the
    searches on ``sweep.objective`` that ``landscape`` holds (:func:`pipeline.analysis.sweep.sweep`),
    each with the interval the losses' uncertainty gives its energy, grouped into designs with
    its tolerance region; every optimum and comparison architecture under every measure
    (:mod:`pipeline.analysis.comparison`); DE progress to stderr (the job log)."""
    import json
    import sys

    from ..analysis import landscape_file, paper
    from ..analysis.compared_architectures import compare_architectures, references
    from ..analysis.comparison import UNITS as COMPARISON_UNITS
    from ..analysis.comparison import energies_of, with_energy_intervals
    from ..analysis.robots import drive_robots
    from ..analysis.robustness import MARGINS, ROBUST_BAND, path_feasibility
    from ..analysis.sweep import domain_of, sweep
    from ..analysis.sweep_drive import DRAWS, SKIPPED_ELECTRICAL, loss_draws, objective_measures, require_copper
    from ..io.atomic import write_text_atomic
    from ..io.parquet import write_parquet
    from ._sweep_inputs import read_sweep_drive, robot_and_trajectory

    settings, path_following, drive_config = config["sweep"], config["path"], config["drive"]
    robot, traj = robot_and_trajectory(config, trajectory)
    losses = read_sweep_drive(drive_config, drives, sessions, settings.get("robot") or None)
    train, regen = losses.train, bool(drive_config["regenerative"])
    whose = {"robot_id": losses.robot_id, "loss_sessions": losses.loss_sessions}  # whose losses the objectives pool
    require_copper(settings["objective"], train)
    limits = (path_following["max_step"], path_following["min_condition"])
    energy, others, skipped = objective_measures(settings, train, regen, robot, traj, limits, threads)

    def progress(msg):
        print(msg, file=sys.stderr)

    for o in skipped:
        progress(f"objective {o}: skipped, {SKIPPED_ELECTRICAL}")

    *part, read_measure = landscape_file.read(landscape, landscape_timing)
    if read_measure != energy.measure:
        raise ConfigError(f"{landscape}: holds the sweep on {read_measure}, not on sweep.objective's {energy.measure}")
    _, table, compare, times = sweep(energy, settings, progress, others, primary=tuple(part))
    measures = {settings["objective"]: energy, **others}  # one per measure, each optimum under every one
    domain = table[(table.start == "domain") & table.feasible]
    optima = {r.objective: (r.alpha1, r.alpha2) for r in domain.itertuples()}
    tolerance = float(settings.get("robust_tolerance_deg", 2.0))
    refs = references(trajectory, settings["compare"], drive_robots(drives), sessions)
    draws = loss_draws(losses, settings["de"]["seed"], drive_config.get("parameters"))
    table, symmetries_found, robust, compared = compare_architectures(
        measures, table, optima, domain_of(part[1]), refs, draws,
        tolerance, ROBUST_BAND, settings["de"], path_feasibility(energy), progress, landscape_file.margins(landscape),
    )  # fmt: skip
    link = measures.get("mechanical") or next(iter(measures.values()))  # Fig. 14-16 draw the link's torques
    curve_table = paper.architecture_curves(robot, traj, settings["compare"], *limits, link)
    table = with_energy_intervals(table, compared, optima)
    skipped_reasons = dict.fromkeys(skipped, SKIPPED_ELECTRICAL)
    comparison_meta = {
        "trajectory": trajectory,
        "measures": {o: ce.measure for o, ce in measures.items()},
        "draws": DRAWS,
        "saving": "what the optimum of the measure saves against the architecture, in % of its energy",
        "skipped": skipped_reasons,
        "robust": {"tolerance_deg": tolerance, "band": ROBUST_BAND, **robust},
        "table_vi": paper.table_vi_differences(curve_table),
        **whose,
    }
    write_parquet(compared, comparison, "sweep", comparison_meta, {**COMPARISON_UNITS, **dict.fromkeys(MARGINS, "deg")})
    curve_meta = {"trajectory": trajectory, "architectures": [list(map(float, a)) for a in settings["compare"]]}
    write_parquet(curve_table, curves, "sweep", curve_meta, {})
    meta = {
        "trajectory": trajectory,
        "objective": settings["objective"],
        "objectives": list(others),
        "compare": compare,
        "references": energies_of(refs, compared),  # the orthogonal arm's and the sessions'
        "symmetries": symmetries_found,  # name: largest relative energy difference under it
        "skipped": skipped_reasons,
        "drive": {"source": losses.source, "regenerative": regen, **{k: v.tolist() for k, v in train.values().items()}},
        **whose,  # robot_id, loss_sessions: whose losses the drive objectives pooled
    }
    write_parquet(table, de, "sweep", meta, landscape_file.UNITS)
    write_text_atomic(timing, json.dumps(times, indent=1, sort_keys=True) + "\n")

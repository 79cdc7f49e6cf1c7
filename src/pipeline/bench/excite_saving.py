"""What the identified losses make of the drive measure's optimum: its saving against the
session's own architecture, with the interval the losses' uncertainty gives it, and the saving
the rig's true losses give that same optimum (``pipeline bench excite``).

The saving is the sweep's (:func:`pipeline.analysis.comparison.comparison_table`): the drive
measure's optimum over the config's ``sweep`` domain (:func:`pipeline.analysis.sweep.search`),
with one session's losses pooled alone (as validate treats a lone session), set against the
session's architecture in % of its energy, its interval the 2.5 and 97.5 percentiles over paired
draws of those losses (:func:`pipeline.analysis.pooled_losses.drive_train_draws`). A narrower
interval that still holds the true saving is what better-identified losses buy the designer.
"""

from __future__ import annotations

from collections.abc import Sequence

import numpy as np
import pandas as pd

from ..analysis.comparison import comparison_table
from ..analysis.pooled_losses import drive_train_draws, drive_values, pooled
from ..analysis.sweep import ComputedEnergy, domain_and_cells, search, warm_start
from ..analysis.sweep_drive import DRAWS  # paired draws of the losses behind a saving's interval, as the sweep's
from ..model import Robot
from ..model.drive import DriveTrain
from ..motion.trajectory import build_trajectory


def drive_energy(config: dict, trajectory: str, train: DriveTrain, threads: int = 2) -> ComputedEnergy:
    """The drive measure (``drive``, regenerative as ``drive.regenerative``) on ``trajectory`` of
    the config's robot through ``train``."""
    robot = Robot.from_config(config["robot"])
    traj = build_trajectory(trajectory, config["trajectories"][trajectory], robot)
    limits = (config["path"]["max_step"], config["path"]["min_condition"])
    regenerative = bool(config["drive"]["regenerative"])
    return ComputedEnergy(robot, traj, "drive", *limits, train, regenerative, threads=threads)


def _domain(sweep: dict) -> tuple:
    return tuple(sweep["alpha1"]), tuple(sweep["alpha2"])


def link_optima(task: ComputedEnergy, sweep: dict) -> list[tuple[float, float]]:
    """The optima of the links' own measure (mechanical) on ``task``'s robot and trajectory over
    the domain and from each cell of ``sweep`` (the config's), as the landscape rule searches them:
    the drive searches' warm starts."""
    links = ComputedEnergy(task.robot, task.traj, "absolute", task.max_step, task.min_condition, threads=task.threads)
    return [(r.alpha1, r.alpha2) for r in domain_and_cells(links, sweep) if r.feasible]


def optimum_saving(
    task: ComputedEnergy,
    config: dict,
    drive: pd.DataFrame,
    alpha: Sequence[float],
    truth: DriveTrain,
    seed: int,
    starts: Sequence = (),
) -> dict:
    """The drive optimum (``task``: the drive measure on the task, :func:`drive_energy`) of one
    session's identified losses (``drive``: its drive.parquet table) over the config's sweep
    domain, warm-started as the sweep does from the best of ``starts`` (:func:`link_optima`), and
    its saving against the architecture ``alpha``: the value and interval those losses give it,
    and the value the rig's ``truth`` gives the same two architectures. ``seed`` seeds the search
    and the draws."""
    table = pooled([drive])
    train = DriveTrain.from_values(drive_values(table), speed=config["drive"]["coulomb_speed"])
    energy = task.with_drive(train)
    search_rng, draw_rng = np.random.default_rng(np.random.SeedSequence([seed, 0])).spawn(2)
    best = search(energy, _domain(config["sweep"]), config["sweep"]["de"], search_rng, x0=warm_start(energy, starts))
    rows = [("optimum", best.alpha1, best.alpha2), ("session", float(alpha[0]), float(alpha[1]))]
    draws = drive_train_draws(table, DRAWS, draw_rng, None, None, train.coulomb_speed)
    compared = comparison_table({"drive": energy}, rows, {"drive": (best.alpha1, best.alpha2)}, draws)
    own = compared[compared.architecture == "session"].iloc[0]
    return {
        "alpha1": best.alpha1,
        "alpha2": best.alpha2,
        "saving": float(own.saving),
        "saving_low": float(own.saving_low),
        "saving_high": float(own.saving_high),
        "true_saving": float(true_savings(energy.with_drive(truth), alpha, [(best.alpha1, best.alpha2)])[0]),
    }


def true_savings(truth: ComputedEnergy, alpha: Sequence[float], architectures: Sequence) -> np.ndarray:
    """What each of ``architectures`` ((α1, α2) each) saves against ``alpha`` under the measure
    ``truth`` (the drive measure through the rig's true losses) [% of the energy at ``alpha``]."""
    a = np.array([*architectures, alpha], float)
    e = truth(a[:, 0], a[:, 1]).energy
    return 100.0 * (e[-1] - e[:-1]) / e[-1]


def truth_optimum(truth: ComputedEnergy, sweep: dict, seed: int, starts: Sequence = ()) -> tuple[float, float]:
    """The optimum over the domain of ``sweep`` (the config's) of ``truth``, the drive measure
    through the rig's true losses (the sweep's DE, seeded by ``seed``, warm-started from the best
    of ``starts``): what a perfect identification would have chosen."""
    rng = np.random.default_rng(np.random.SeedSequence([seed, 1]))
    best = search(truth, _domain(sweep), sweep["de"], rng, x0=warm_start(truth, starts))
    return best.alpha1, best.alpha2


def saving_summary(savings: pd.DataFrame) -> dict:
    """Per motion (``savings``: a row per case and motion of :func:`optimum_saving`, with
    ``best_true_saving``, the most any candidate saves under the truth): how many intervals hold
    the true saving, their median width, and the true saving the chosen optimum leaves to the best
    (median and largest) [percentage points]; and the program's width over the task's, per case
    (median)."""
    s = savings.assign(
        width=savings.saving_high - savings.saving_low,
        holds=(savings.saving_low <= savings.true_saving) & (savings.true_saving <= savings.saving_high),
        left=savings.best_true_saving - savings.true_saving,
    )
    out = {
        motion: {
            "cases": len(g),
            "hold": int(g.holds.sum()),
            "median_width": float(g.width.median()),
            "median_left": float(g.left.median()),
            "largest_left": float(g.left.max()),
        }
        for motion, g in s.groupby("motion")
    }
    wide = s.pivot(index="case", columns="motion", values="width")
    if {"task", "program"} <= set(wide.columns):
        ratio = (wide.program / wide.task).replace([np.inf, -np.inf], np.nan).dropna()
        out["ratio"] = {"cases": len(ratio), "median": float(ratio.median()) if len(ratio) else float("nan")}
    return out

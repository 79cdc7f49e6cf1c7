"""The drive train the sweep's drive and electrical objectives run on: one robot's identified
losses pooled over its sessions, the config's fixed values held, the copper coefficient of its
sessions' windings (docs/method.md, "Drive-train losses"); the objectives as measures on it, and
the paired draws of its losses behind every interval the sweep gives."""

from __future__ import annotations

from collections.abc import Mapping
from dataclasses import dataclass, replace

import numpy as np
import pandas as pd

from ..errors import ConfigError
from ..model.drive import DriveTrain

#: draws of the pooled losses behind each optimum's energy interval and each saving's
DRAWS = 200
#: why the electrical objective is left out when it is
SKIPPED_ELECTRICAL = (
    "not computable for this robot: no winding resistance is given (drive.winding_resistance or its sessions' axes)"
)


@dataclass(frozen=True)
class SweepDrive:
    """The sweep's drive train, the pooled table it came from, whose losses those are (the robot
    and its sessions) and the same in words."""

    train: DriveTrain
    table: pd.DataFrame
    robot_id: str
    loss_sessions: list[str]
    source: str


def sweep_drive(
    drive_config: Mapping,
    tables: Mapping[str, pd.DataFrame],
    robots: Mapping[str, str | None],
    sessions: list,
    robot: str | None = None,
) -> SweepDrive:
    """The losses of one robot's sessions pooled (``tables``: per session its drive.parquet;
    ``robots``: per session its robot, None for a refused one; ``robot``: the config's
    ``sweep.robot``, else :func:`pipeline.analysis.robots.sweep_robot`), the config's
    ``drive.parameters`` where given, and the copper coefficient R / (Kt N)² averaged over those of
    its ``sessions`` (:class:`pipeline.io.session.Session`) whose axes all give a winding resistance
    (the config's ``drive.winding_resistance`` replacing theirs); None when none does."""
    from .pooled_losses import drive_values, pooled
    from .robots import sweep_robot

    chosen = sweep_robot(robot, robots)
    mine = sorted(s for s, r in robots.items() if r == chosen)
    table = pooled([tables[s] for s in mine if s in tables])
    overrides = drive_config.get("parameters") or {}
    given = drive_config.get("winding_resistance")
    coefficients = []
    for session in sessions:
        if session.name not in mine:
            continue
        axes = [
            ax if given is None else replace(ax, winding_resistance=float(given[i]))
            for i, ax in enumerate(session.axes)
        ]
        if all(ax.copper() is not None for ax in axes):
            coefficients.append([ax.copper() for ax in axes])
    copper = np.mean(coefficients, axis=0) if coefficients else None
    source = (
        f"robot {chosen}: identified on {len(mine)} session(s) ({', '.join(mine) or 'none'}), pooled (random effects)"
        + (f"; config drive.parameters for {', '.join(sorted(overrides))}" if overrides else "")
    )
    train = DriveTrain.from_values(drive_values(table, overrides), copper=copper, speed=drive_config["coulomb_speed"])
    return SweepDrive(train, table, chosen, mine, source)


def require_copper(objective: str, train: DriveTrain) -> None:
    """Refuse (one line) a landscape objective that needs a winding resistance ``train`` lacks."""
    if objective == "electrical" and train.copper is None:
        raise ConfigError(
            "sweep.objective: electrical needs a winding resistance per axis (drive.winding_resistance "
            "or winding_resistance in the sessions' axes)"
        )


def objective_measures(settings: Mapping, train: DriveTrain, regenerative: bool, robot, traj, limits, threads: int):
    """The sweep's objectives (``settings``: the config's ``sweep``) as
    :class:`~pipeline.analysis.sweep.ComputedEnergy` on ``traj`` through ``train``: (``sweep.objective``'s,
    {every other of ``sweep.objectives`` whose measure differs from it}, [those skipped]); the
    electrical one is skipped without a winding resistance (:data:`SKIPPED_ELECTRICAL`)."""
    from .sweep import ComputedEnergy, measure

    def computed(objective):
        return ComputedEnergy(robot, traj, objective, *limits, train, regenerative, threads=threads)

    skipped = [o for o in settings["objectives"] if o == "electrical" and train.copper is None]
    primary = measure(settings["objective"], regenerative)
    others = {
        o: computed(o) for o in settings["objectives"] if o not in skipped and measure(o, regenerative) != primary
    }
    return computed(settings["objective"]), others, skipped


def loss_draws(losses: SweepDrive, seed: int, overrides: Mapping | None) -> list[DriveTrain]:
    """:data:`DRAWS` drive trains of the pooled losses' uncertainty, paired: the same draws for
    every architecture and measure (seeded by ``seed``, the config's ``sweep.de.seed``;
    ``overrides``: its ``drive.parameters``, held)."""
    from .pooled_losses import drive_train_draws

    rng = np.random.default_rng(np.random.SeedSequence([int(seed), 2]))
    train = losses.train
    return drive_train_draws(losses.table, DRAWS, rng, overrides, train.copper, train.coulomb_speed)

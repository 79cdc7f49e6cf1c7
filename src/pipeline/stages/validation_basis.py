"""Stage ``validation_basis`` (a part of rule ``analyse_session``): what validate compares, computed
once per session: the experiment on the model's cycle clock (experiment.parquet) and the model's
curves of the motion the session measured (measured_model.parquet).

Neither depends on any drive-train loss, so a new session of the same robot, which changes every
session's predicting losses (validate: leave one session out), reruns only the cheap part that
applies them; these two are read, not recomputed."""

from __future__ import annotations

from typing import TYPE_CHECKING

from ._spec import SESSION_YAML, File, Spec

if TYPE_CHECKING:
    from ..io.session import Session

SPEC = Spec(
    help="the experiment on the cycle clock and the measured motion's model curves, for validate",
    inputs={
        "model": File("the session's model.parquet (its cycle clock, where the planned motion rests)"),
        "synced": File("the session's synced.parquet"),
        "power": File("the session's power.parquet"),
        **SESSION_YAML,
    },
    outputs={
        "experiment": File("experiment.parquet: per axis the measured series validate compares"),
        "measured_model": File("measured_model.parquet: model.parquet's curves of the measured mean cycle"),
    },
    config=("robot",),
    per_session=True,
)


def run(config, *, model: str, synced: str, power: str, session: Session, experiment: str, measured_model: str) -> None:
    """:func:`pipeline.analysis.validation.experiment` and
    :func:`pipeline.analysis.measured_motion.measured_curves` of the session's tables."""
    import pandas as pd

    from ..analysis.curves import column_units
    from ..analysis.measured_motion import measured_curves
    from ..analysis.validation import experiment as experiment_of
    from ..io.parquet import write_parquet
    from ..model import Robot

    planned, synced_table = pd.read_parquet(model), pd.read_parquet(synced)
    table = experiment_of(synced_table, pd.read_parquet(power), planned.phase.to_numpy(float))
    units = {"phase": "s", "value": "rad/s (velocity), J (the energies)"}
    write_parquet(table, experiment, "validation_basis", {"session": session.name}, units)
    robot = Robot.from_config(session.robot_config(config["robot"]))
    curves = measured_curves(synced_table, planned, robot)
    write_parquet(curves, measured_model, "validation_basis", {"session": session.name}, column_units(curves))

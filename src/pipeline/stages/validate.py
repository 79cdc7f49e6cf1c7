"""Stage ``validate`` (a part of rule ``validate_sessions``): how well the model explains the
measurement, without and with the drive train
(validation.parquet)."""

from __future__ import annotations

from ._spec import File, Spec

SPEC = Spec(
    help="MSE between model and experiment, rigid and with the drive train (validation.parquet)",
    inputs={
        "model": File("the session's model.parquet"),
        "measured_model": File("the session's measured_model.parquet (validation_basis)"),
        "experiment": File("the session's experiment.parquet (validation_basis)"),
        "drives": File("every session's drive.parquet (the others' losses predict this one's)", many=True),
    },
    outputs={"validation": File("validation.parquet: MSE and totals per axis, quantity and model")},
    config=("drive",),
    wildcards=("session",),
    per_session=True,
)


def run(
    config,
    *,
    session: str,
    model: str,
    measured_model: str,
    experiment: str,
    drives: list[str],
    validation: str,
) -> None:
    """Compare model and experiment on the cycle clock (:func:`pipeline.analysis.validation.validate`).

    The drive model's losses are a prediction, not a fit: those identified on the *other* sessions
    of the same robot (``robot_id``), pooled (leave one session out); the session's own only when
    no other session of its robot has any, and the metadata says so (``drive_from``,
    ``robot_id``, ``loss_sessions``). The session's robot is its drive.parquet's; the experiment and
    the measured motion's curves are read as stage ``validation_basis`` wrote them, once per session."""
    import sys

    import numpy as np
    import pandas as pd

    from ..analysis.pooled_losses import drive_values, pooled
    from ..analysis.robots import drive_robots, predicting_sessions
    from ..analysis.validation import band_draws, validate
    from ..io import layout
    from ..io.parquet import read_table_once, write_parquet
    from ..model.drive import DriveTrain

    d = config["drive"]
    # every part of a validate_sessions job reads every session's drive table: read once a job
    tables = {layout.session_of(p): read_table_once(p) for p in drives}
    robots = drive_robots(drives)
    robot_id = robots[session]
    loss_sessions, source = predicting_sessions(session, robot_id, {n: len(t) for n, t in tables.items()}, robots)
    losses = pooled([tables[n] for n in loss_sessions])
    overrides = d.get("parameters") or {}
    values = drive_values(losses, overrides)
    train = DriveTrain.from_values(values, speed=d["coulomb_speed"])
    # the losses' band: draws of the pooled values (the config's held), seeded by the session's name
    draws = band_draws(losses, session, overrides, d["coulomb_speed"])
    print(
        f"{session}: drive losses from {source}: { ({k: v.round(6).tolist() for k, v in values.items()}) }",
        file=sys.stderr,
    )
    planned = pd.read_parquet(model)
    table = validate(planned, pd.read_parquet(experiment), train, pd.read_parquet(measured_model), draws)
    meta = {"session": session, "drive_from": source, "robot_id": robot_id, "loss_sessions": loss_sessions}
    meta["drive"] = {k: np.asarray(v, float).tolist() for k, v in train.values().items()}  # the losses used
    write_parquet(table, validation, "validate", meta, {})

"""Stage ``validate`` (a part of rule ``validate_sessions``): how well the model explains the
measurement, without and with the drive train
(validation.parquet)."""

from __future__ import annotations

from ._spec import SESSION_YAML, File, Spec

SPEC = Spec(
    help="MSE between model and experiment, rigid and with the drive train (validation.parquet)",
    inputs={
        "model": File("the session's model.parquet"),
        "synced": File("the session's synced.parquet"),
        "power": File("the session's power.parquet"),
        "drives": File("every session's drive.parquet (the others' losses predict this one's)", many=True),
        **SESSION_YAML,
    },
    outputs={"validation": File("validation.parquet: MSE and totals per axis, quantity and model")},
    config=("drive", "robot"),
    wildcards=("session",),
    per_session=True,
)


def run(
    config,
    *,
    session: str,
    model: str,
    synced: str,
    power: str,
    drives: list[str],
    session_yaml: str,
    validation: str,
) -> None:
    """Compare model and experiment on the cycle clock (:func:`pipeline.analysis.validation.validate`).

    The drive model's losses are a prediction, not a fit: those identified on the *other* sessions
    of the same robot (``robot_id``), pooled (leave one session out); the session's own only when
    no other session of its robot has any, and the metadata says so (``drive_from``,
    ``robot_id``, ``loss_sessions``)."""
    import sys

    import numpy as np
    import pandas as pd

    from ..analysis.measured_motion import measured_curves
    from ..analysis.pooled_losses import drive_values, pooled
    from ..analysis.robots import drive_robots, predicting_sessions
    from ..analysis.validation import band_draws, validate
    from ..io import layout
    from ..io.parquet import write_parquet
    from ..io.session import read_session
    from ..model import Robot
    from ..model.drive import DriveTrain

    d = config["drive"]
    own = read_session(session_yaml)
    tables = {layout.session_of(p): pd.read_parquet(p) for p in drives}
    loss_sessions, source = predicting_sessions(
        session, own.robot_id, {n: len(t) for n, t in tables.items()}, drive_robots(drives)
    )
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
    planned, synced_table = pd.read_parquet(model), pd.read_parquet(synced)
    robot = Robot.from_config(own.robot_config(config["robot"]))
    measured = measured_curves(synced_table, planned, robot)
    table = validate(planned, synced_table, pd.read_parquet(power), train, measured, draws)
    meta = {"session": session, "drive_from": source, "robot_id": own.robot_id, "loss_sessions": loss_sessions}
    meta["drive"] = {k: np.asarray(v, float).tolist() for k, v in train.values().items()}  # the losses used
    write_parquet(table, validation, "validate", meta, {})

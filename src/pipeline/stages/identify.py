"""Stage ``identify`` (a part of rule ``analyse_session``): the session's drive-train losses from its
logs, with 95 % intervals (drive.parquet)."""

from __future__ import annotations

from typing import TYPE_CHECKING

from ._spec import SESSION_YAML, File, Spec, per_run

if TYPE_CHECKING:
    from ..io.session import Session

SPEC = Spec(
    help="drive-train losses per axis identified from the logs (drive.parquet)",
    inputs={
        "synced": File("the session's synced.parquet"),
        "model": File("the session's model.parquet (where the planned motion rests; a joint no run logs)"),
        **per_run(parsed="parsed.parquet (the velocity reading's step)"),
        **SESSION_YAML,
    },
    outputs={"drive": File("drive.parquet: rotor inertia, Coulomb, viscous, efficiency per axis, joint side")},
    config=("robot", "drive.coulomb_speed", "drive.max_vif"),
    per_session=True,
)


def run(config, *, synced: str, model: str, parsed: list[str], session: Session, drive: str) -> None:
    """Two-stage least squares of the measured torque (:func:`pipeline.analysis.identify.identify`);
    every parameter the motion cannot separate is one line in the job log."""
    import sys

    import pandas as pd

    from ..analysis.identify import identify
    from ..io.parquet import write_parquet
    from ..model import Robot

    robot = Robot.from_config(session.robot_config(config["robot"]))
    d = config["drive"]
    runs = [pd.read_parquet(p) for p in parsed]
    table = identify(pd.read_parquet(synced), pd.read_parquet(model), robot, d["coulomb_speed"], d["max_vif"], runs)
    for reason in table.loc[~table.identifiable, "reason"]:
        print(f"{session.name}: not identifiable: {reason}", file=sys.stderr)
    params = {
        "session": session.name,
        "robot_id": session.robot_id,  # whose losses these are: the pools take one robot's
        "coulomb_speed": d["coulomb_speed"],
        "max_vif": d["max_vif"],
    }
    write_parquet(table, drive, "identify", params, {"value": "see unit", "ci_low": "see unit", "ci_high": "see unit"})

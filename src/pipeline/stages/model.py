"""Stage ``model`` (a part of rule ``analyse_session``): the analytic curves of a session's motion on
its cycle clock (model.parquet, Eq. 7-16)."""

from __future__ import annotations

from typing import TYPE_CHECKING

from ..motion import JOINT_PROGRAMS
from ._spec import PROGRAMS, SESSION_YAML, File, Spec, trajectory_kind

if TYPE_CHECKING:
    from ..io.session import Session


def _config(config, fields) -> tuple[str, ...]:
    # a Cartesian task's joint motion is its path followed (Algorithms 1, 2): the path settings too
    paths = ("robot", "trajectories.{trajectory}", "signal.resample_hz")
    return paths if trajectory_kind(config, fields["trajectory"]) in JOINT_PROGRAMS else paths + ("path",)


SPEC = Spec(
    help="analytic curves of a session's motion (model.parquet)",
    inputs={
        **SESSION_YAML,
        **PROGRAMS,
        "synced": File("the session's synced.parquet (the motion it ran, against the plan)"),
    },
    outputs={"model": File("model.parquet: theta, theta', theta'', tau = M theta'' + V + G, power, energy")},
    config=_config,
    per_session=True,
)


def run(config, *, session: Session, programs: list[str], synced: str, model: str) -> None:
    """Analytic curves of the session's architecture on its planned cycle (:func:`model_curves`),
    refused for a session whose robot ran another motion than its trajectory
    (:func:`pipeline.analysis.departure.check_motion`: its energy stands, its model does not)."""
    import pandas as pd

    from ..analysis.curves import column_units, model_curves
    from ..analysis.departure import check_motion
    from ..errors import InfeasibleError, LogFormatError
    from ..io.parquet import write_parquet
    from ..model import Robot
    from ..motion.planned import needs_robot, planned_motion

    spec = session.check_trajectory(config)
    robot = Robot.from_config(session.robot_config(config["robot"]))
    step = 1.0 / config["signal"]["resample_hz"]
    try:
        phase, q, qd, qdd = planned_motion(
            session.trajectory, spec, step, robot, config["path"] if needs_robot(spec) else None
        )
    except InfeasibleError as exc:
        raise LogFormatError(session.path, None, f"field alpha: {exc}") from None
    curves = model_curves(robot, phase, q, qd, qdd)
    check_motion(pd.read_parquet(synced), curves, session.name, session.trajectory, session.path)
    write_parquet(
        curves,
        model,
        "model",
        {
            "session": session.name,
            "trajectory": session.trajectory,
            "alpha": list(session.alpha),
            "step_s": step,
            "robot_own": sorted(session.robot),  # what of the geometry its session.yaml gives, not the config
        },
        column_units(curves),
    )

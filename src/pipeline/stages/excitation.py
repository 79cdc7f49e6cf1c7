"""Rule ``excitation``: the identification program of a session's robot (``excitation.sessions``),
designed around the losses its logs gave so far (:mod:`pipeline.analysis.identification_program`);
``pipeline excite`` is the same for any session.yaml, without the workflow."""

from __future__ import annotations

from typing import TYPE_CHECKING

from ._spec import PROGRAMS, SESSION_YAML, File, Spec

if TYPE_CHECKING:
    from ..io.session import Session

SPEC = Spec(
    help="an identification program for the session's robot (joint_file CSV) and its comparison with the task",
    inputs={
        **SESSION_YAML,
        **PROGRAMS,
        "drive": File("the session's drive.parquet: the losses the program is designed around"),
    },
    outputs={
        "program": File("the program, t,q1,q2,q3 over one cycle (the joint_file format)"),
        "assessment": File("its predicted 95 % half-widths against the task motion's (Parquet)"),
    },
    config=(
        "robot",
        "excitation",
        "drive.coulomb_speed",
        "signal.resample_hz",
        "signal.interpolation",
        "trajectories.{trajectory}",
        "path",
    ),
    wildcards=("session",),
    per_session=True,
)


def run(config, *, session: Session, programs: list[str], drive: str, program: str, assessment: str) -> None:
    """Design the program (:func:`pipeline.analysis.identification_program.design_for_session`),
    write it and its assessment; the printout to the job log."""
    import sys

    from ..analysis.identification_program import design_for_session, drive_values, printout, write_program
    from ..io.parquet import write_parquet

    result = design_for_session(config, session, drive_values(drive))
    print(printout(result, config["excitation"]["measurement_s"]), file=sys.stderr)
    meta = {
        "session": session.name,
        "criterion_program": float(result.criterion_program),
        "criterion_task": None if result.criterion_task is None else float(result.criterion_task),
        "feasible": bool(result.design.feasible),
        "task_note": result.task_note,
        "measurement_s": float(config["excitation"]["measurement_s"]),
    }
    write_parquet(result.table, assessment, "excitation", meta, {"prior": "see parameter", "ratio": "1"})
    write_program(result, program)

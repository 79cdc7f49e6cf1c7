"""A session's identification program: its robot, limits and sensors from the config's
``excitation`` section and the session.yaml, the design (:mod:`pipeline.analysis.excitation`),
and what it promises against the session's own task motion, in the same measurement time.

The printout's intervals are predicted from the torque reading's noise, the velocity reading's
noise as the regressors carry it (:func:`pipeline.analysis.excitation.regressor_variance`), a
timing misfit and a friction level that drifts between cycles
(:data:`pipeline.analysis.excitation.TIMING_S`, :data:`~pipeline.analysis.excitation.DRIFT`): a
model of what identify's intervals carry, not those intervals. Both motions are predicted the same
way, so their ratio is the figure to read.
"""

from __future__ import annotations

from collections.abc import Mapping
from dataclasses import dataclass

import numpy as np
import pandas as pd

from ..errors import InfeasibleError
from ..model import Robot
from ..model.drive import COULOMB_SPEED
from . import excitation as ex
from . import excitation_design as ed


@dataclass(frozen=True)
class ProgramResult:
    """The designed program, its criterion and the comparison table (:func:`comparison`)."""

    design: ed.Design
    table: pd.DataFrame
    criterion_program: float
    criterion_task: float | None
    task_note: str


def limits_of(settings: Mapping, axes) -> ed.Limits:
    """The ``excitation`` section's limits with each axis' continuous torque N Kt I_cont."""
    return ed.Limits(
        np.asarray(settings["joint_limits"], float),
        np.asarray(settings["velocity"], float),
        np.asarray(settings["acceleration"], float),
        ex.continuous_torque(axes),
        float(settings["rms_share"]),
        float(settings["peak_ratio"]),
    )


def reading_of(
    settings: Mapping, axes, resample_hz: float = 1.0 / ex.GRID_STEP_S, interpolation: str = ex.INTERPOLATION
) -> ex.Reading:
    """How the session's encoders and current reading see the axes, with the section's servo
    period, logger interval and current noise, and the signal stages' resampling (the config's
    ``signal.resample_hz`` and ``signal.interpolation``)."""
    return ex.Reading.of_axes(
        axes,
        settings["servo_period_ms"] / 1000.0,
        settings["log_interval_ms"] / 1000.0,
        settings["current_noise"],
        1.0 / float(resample_hz),
        str(interpolation),
    )


def task_motion(config: Mapping, session, robot: Robot, servo_period: float):
    """The session's own task motion every servo period, and its cycle; (None, None, why) when the
    config has no such trajectory or the architecture cannot follow it."""
    from ..motion.planned import planned_motion

    spec = config.get("trajectories", {}).get(session.trajectory)
    if spec is None:
        return None, None, f"the config has no trajectory {session.trajectory!r}: no task motion to compare with"
    try:
        t, q, qd, qdd = planned_motion(session.trajectory, spec, servo_period, robot, config.get("path"))
    except InfeasibleError as exc:
        return None, None, str(exc)
    return ex.Motion(t, q, qd, qdd), float(spec["cycle"]), ""


def comparison(program_widths: np.ndarray, task_widths: np.ndarray | None, drive) -> pd.DataFrame:
    """One row per axis and parameter: the prior value, the predicted 95 % half-width from the
    program and from the task motion, and their ratio (program / task; below 1: the program
    narrows it)."""
    prior = np.column_stack([*(getattr(drive, n) for n in ex.ASSESSED[:4]), np.broadcast_to(drive.coulomb_speed, 3)])
    rows = []
    for j in range(3):
        for i, name in enumerate(ex.ASSESSED):
            task = np.nan if task_widths is None else float(task_widths[j, i])
            prog = float(program_widths[j, i])
            rows.append(
                {
                    "axis": j + 1,
                    "parameter": name,
                    "prior": float(prior[j, i]),
                    "half_width_program": prog,
                    "half_width_task": task,
                    "ratio": prog / task if np.isfinite(task) and task > 0 else np.nan,
                }
            )
    return pd.DataFrame(rows)


def design_for_session(
    config: Mapping, session, drive_values: Mapping | None = None, cycle: float | None = None, seed: int | None = None
) -> ProgramResult:
    """The identification program of ``session``'s robot (the config's ``excitation`` section,
    ``cycle`` and ``seed`` overriding it), the losses designed around ``drive_values`` (e.g. an
    identified drive.parquet's) or the prior, compared with the session's task motion."""
    settings = dict(config["excitation"])
    if cycle is not None:
        settings["cycle"] = float(cycle)
    if seed is not None:
        settings["seed"] = int(seed)
    robot = Robot.from_config(session.robot_config(config["robot"]))
    axes = session.axes
    speed = float(config.get("drive", {}).get("coulomb_speed", COULOMB_SPEED))
    drive = ex.prior_drive(axes, drive_values, speed)
    signal = config["signal"]
    limits = limits_of(settings, axes)
    reading = reading_of(settings, axes, signal["resample_hz"], signal["interpolation"])
    made = ed.design(
        robot,
        limits,
        reading,
        drive,
        settings["cycle"],
        settings["dwell"],
        int(settings["harmonics"]),
        int(settings["seed"]),
        int(settings["starts"]),
        int(settings["maxiter"]),
        float(settings["ramp"]),
        float(settings["onset"]),
    )
    seconds = float(settings["measurement_s"])
    program = ex.servo_motion(made.program.evaluate, made.program.cycle, reading.servo_period)
    c_prog, w_prog = ex.assess(robot, program, drive, reading, seconds, made.program.cycle)
    task, task_cycle, note = task_motion(config, session, robot, reading.servo_period)
    c_task, w_task = (None, None) if task is None else ex.assess(robot, task, drive, reading, seconds, task_cycle)
    return ProgramResult(made, comparison(w_prog, w_task, drive), c_prog, c_task, note)


def printout(result: ProgramResult, seconds: float) -> str:
    """What ``pipeline excite`` prints: the criterion of both motions and the table."""
    d = result.design
    lines = [
        f"identification program: {d.program.cycle:g} s cycle, {d.program.harmonics} harmonics, "
        f"{'within every limit' if d.feasible else 'NOT within the limits: do not run it'}",
        f"criterion (regularised D-optimality, lower is better) over {seconds:g} s of logs of each axis' velocity and "
        f"torque together: program "
        f"{result.criterion_program:.2f}"
        + ("" if result.criterion_task is None else f", the session's task motion {result.criterion_task:.2f}"),
    ]
    if result.task_note:
        lines.append(result.task_note)
    lines.append(
        "predicted 95 % half-widths (the torque reading's noise, the velocity reading's in the regressors, a 0.5 ms "
        "timing misfit, a 5 % friction drift between cycles: a model of identify's intervals, read the ratio)"
    )
    lines.append(
        result.table.to_string(
            index=False, float_format=lambda v: f"{v:.3g}", na_rep="-", columns=list(result.table.columns)
        )
    )
    return "\n".join(lines)


def drive_values(path) -> dict[str, np.ndarray]:
    """The four losses per axis (3,) of a drive.parquet (NaN where not fitted: the prior's then);
    :class:`~pipeline.errors.LogFormatError` naming the file if it is no such table."""
    from ..errors import LogFormatError

    try:
        table = pd.read_parquet(path, columns=["axis", "parameter", "value"])
    except FileNotFoundError:
        raise LogFormatError(path, None, "no such drive.parquet") from None
    except (OSError, ValueError, KeyError) as exc:
        why = str(exc).splitlines()[0][:120] if str(exc) else type(exc).__name__
        raise LogFormatError(path, None, f"not a drive.parquet with axis, parameter, value ({why})") from None
    out = {}
    for name in ex.ASSESSED[:4]:
        rows = table[table.parameter == name].sort_values("axis")
        if len(rows) == 3:
            out[name] = rows.value.to_numpy(float)
    return out


def write_program(result: ProgramResult, path) -> None:
    """The program as a joint_file CSV (t, q1, q2, q3 every 10 ms, both ends), written atomically;
    refused (InfeasibleError) when it is not within the limits."""
    from ..io.atomic import write_text_atomic

    if not result.design.feasible:
        raise InfeasibleError(f"{path}: no program within the excitation limits was found: nothing written")
    write_text_atomic(path, result.design.program.table().to_csv(index=False, float_format="%.9f"))

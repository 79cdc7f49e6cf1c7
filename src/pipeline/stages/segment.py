"""Stage ``segment`` (a part of rule ``analyse_session``): a resampled run -> its cycles
(cycles.parquet per sample, cycle_table.parquet per cycle)."""

from __future__ import annotations

from typing import TYPE_CHECKING

from ..motion import JOINT_PROGRAMS
from ._spec import PROGRAMS, SESSION_YAML, File, Spec, trajectory_kind

if TYPE_CHECKING:
    from ..io.session import Session

#: the cycle table's columns (pipeline.signals.segment.segment)
CYCLE_COLUMNS = {
    "cycle": "int64",
    "start_ms": "float64",
    "end_ms": "float64",
    "clock_ms": "float64",
    "motion_start_ms": "float64",
    "motion_end_ms": "float64",
    "quality": "float64",
    "complete": "bool",
    "period_s": "float64",
    "joints": "object",
}


def left_out(resampled):
    """A run with no cycle: its samples in no cycle (``cycle`` 0, ``phase`` NaN) and no cycle row."""
    import numpy as np
    import pandas as pd

    samples = resampled.assign(cycle=np.zeros(len(resampled), dtype=np.int64), phase=np.nan)
    return samples, pd.DataFrame({c: pd.Series(dtype=t) for c, t in CYCLE_COLUMNS.items()})


def _config(config, fields) -> tuple[str, ...]:
    # the template is the planned joint motion: a joint program needs its spec only, a Cartesian
    # path also the robot and the path-following settings
    paths = ("trajectories.{trajectory}", "signal.min_quality")
    return paths if trajectory_kind(config, fields["trajectory"]) in JOINT_PROGRAMS else paths + ("robot", "path")


SPEC = Spec(
    help="resampled run -> cycles (cycles.parquet + cycle_table.parquet)",
    inputs={
        "parsed": File("the run's parsed.parquet (the raw samples place the starts and ends of motion)"),
        "resampled": File("the run's resampled.parquet"),
        **SESSION_YAML,
        **PROGRAMS,
    },
    outputs={
        "cycles": File("cycles.parquet: cycle and phase of every sample"),
        "cycle_table": File("cycle_table.parquet: start, end, completeness and quality per cycle"),
    },
    config=_config,
    per_session=True,
)


def run(
    config, *, parsed: str, resampled: str, session: Session, programs: list[str], cycles: str, cycle_table: str
) -> None:
    """Find the cycles of one run against the planned cycle (:func:`pipeline.signals.segment.segment`)."""
    import sys

    import pandas as pd

    from ..errors import InfeasibleError, LogFormatError, SegmentError
    from ..io.parquet import read_metadata, write_parquet
    from ..motion.planned import session_template
    from ..signals.ingest import column_units, reading_delays_ms
    from ..signals.segment import segment

    min_quality = config["signal"]["min_quality"]
    frame = pd.read_parquet(resampled)
    step = float(frame["time_ms"].diff().median()) / 1000.0
    if not step > 0.0:  # a run too short for a grid (left out below): the grid's rate
        step = 1.0 / float(read_metadata(resampled)["params"]["rate_hz"])
    try:
        template, period = session_template(session, config, step)
    except InfeasibleError as exc:
        raise LogFormatError(session.path, None, f"field alpha: {exc}") from None
    raw = pd.read_parquet(parsed)
    delays = reading_delays_ms(session, raw.columns)
    params = {"session": session.name, "trajectory": session.trajectory, "min_quality": min_quality}
    try:
        samples, table = segment(frame, template, period, min_quality, str(resampled), raw, delays)
    except SegmentError as exc:  # a run without a cycle (aborted, too short): left out, the others go on
        samples, table = left_out(frame)
        params["left_out"] = str(exc).rsplit(": ", 1)[-1] if ": " in str(exc) else str(exc)
        print(f"segment: run left out of session {session.name}: {exc}", file=sys.stderr)
    write_parquet(table, cycle_table, "segment", params, {"start_ms": "ms", "end_ms": "ms", "period_s": "s"})
    write_parquet(samples, cycles, "segment", params, column_units(samples))

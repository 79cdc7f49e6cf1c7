"""Ingest: one ACR-View log + session.yaml -> joint-side SI samples (raw host time kept).

Conversions (docs/formats.md): theta = counts / cpr * 2 pi / N, theta' = RPM * 2 pi / 60 / N,
tau = % / 100 * I_cont * Kt * N * eta. Output columns: ``time_ms`` (host clock, as logged), ``t``
[s] from the first sample, and one column per channel named ``{quantity}_{joint}``
(``velocity_2``, ``torque_2``, ...) in rad, rad/s or N m. The stamps stay as logged: a velocity
reading that lags the torque reading of its poll (session.yaml ``velocity_delay_ms``) is recorded
as the column's ``delay_ms`` field metadata and compensated by ``resample``.
"""

from __future__ import annotations

import re
from pathlib import Path

import pandas as pd

from ..errors import LogFormatError
from ..io.acrview import read_log
from ..io.session import Session, joint_conversion

#: the SI unit of every channel quantity after ingest
UNITS = {"position": "rad", "velocity": "rad/s", "torque": "N m"}


def column_units(frame: pd.DataFrame) -> dict[str, str]:
    """The unit of every column of a signal table: time_ms, t, phase and ``{quantity}_{joint}``."""
    units = {"time_ms": "ms", "t": "s", "phase": "s"}
    for col in frame.columns:
        quantity = col.split("_")[0]
        if quantity in UNITS and col.rsplit("_", 1)[-1].isdigit():
            units[col] = UNITS[quantity]
    return {k: v for k, v in units.items() if k in frame.columns}


def ingest(session: Session, log_path: str | Path) -> tuple[pd.DataFrame, dict]:
    """Parse and convert one run's log; refuses (LogFormatError) a log that does not belong to
    the session: a header naming another session or run, or a channel of an axis the session
    does not describe."""
    log = read_log(log_path)
    path = Path(log_path)
    header_session = log.header.get("session")
    if header_session is not None and header_session != session.name:
        raise LogFormatError(
            path,
            log.lines.get("session"),
            f"header names session {header_session!r}, but the log is in session folder {session.name!r}",
        )
    m = re.fullmatch(r"run0*(\d+)", path.stem)
    header_run = log.header.get("run")
    if m and header_run is not None and header_run.strip().isdigit() and int(header_run) != int(m.group(1)):
        raise LogFormatError(path, log.lines.get("run"), f"header names run {header_run}, but the file is {path.name}")
    start = log.time_ms[0] if log.time_ms.size else 0.0  # a header with no rows: an empty run
    frame = {"time_ms": log.time_ms, "t": (log.time_ms - start) / 1000.0}
    units = {"time_ms": "ms", "t": "s"}
    for k, ch in enumerate(log.channels):
        if ch.axis >= len(session.axes):
            raise LogFormatError(
                path,
                log.lines.get(f"channel {k + 1}"),
                f"channel {k + 1} is {ch.label}, but session.yaml describes {len(session.axes)} axes",
            )
        frame[ch.name] = log.values[:, k] * joint_conversion(session.axes, ch.quantity, ch.axis)
        units[ch.name] = UNITS[ch.quantity]
    out = pd.DataFrame(frame)
    if log.cut_line is not None:
        out.attrs[CUT_OFF] = cut_off_reason(log.cut_line)
    return out, units


#: the key of a parsed run's note (its frame's ``attrs``, then parsed.parquet's params) that the
#: log was cut off mid-line
CUT_OFF = "cut_off"


def cut_off_reason(line: int) -> str:
    """What the report and the console say of a log whose last line, ``line``, has no line end."""
    return f"cut off mid-line (an aborted export?): its last line, {line}, dropped, the complete records kept"


def reading_delays_ms(session: Session, columns) -> dict[str, float]:
    """``{column: delay_ms}`` of the velocity columns whose axis has a non-zero
    ``velocity_delay_ms`` in session.yaml (the reading at stamp t is the velocity at t - delay)."""
    delays = {}
    for col in columns:
        quantity, _, joint = col.partition("_")
        if quantity == "velocity" and joint.isdigit() and 1 <= int(joint) <= len(session.axes):
            delay = float(session.axes[int(joint) - 1].velocity_delay_ms)
            if delay:
                delays[col] = delay
    return delays

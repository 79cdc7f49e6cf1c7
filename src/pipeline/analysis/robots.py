"""Whose losses pool: the sessions of one robot (session.yaml ``robot_id``).

Two robots are two drive trains: a lab's measured sessions are predicted (validate's leave one
session out) and swept (the drive and electrical objectives) with that robot's losses only, never
with the simulated rig's (robot ``simulated``). Each drive.parquet records its session's robot in
its metadata (the identify stage), so whoever pools reads it there.
"""

from __future__ import annotations

from collections.abc import Mapping

from ..errors import ConfigError
from ..io.discover import SIMULATED_ROBOT as SIMULATED  # the robot of the simulated rig's sessions


def drive_robots(drives: list[str]) -> dict[str, str | None]:
    """{session: its robot} of drive.parquet files (None for a refused session's table); each
    file's metadata read once per version of it in a process (validate_sessions asks per session)."""
    from ..io import layout
    from ..io.parquet import read_metadata_once

    return {layout.session_of(p): read_metadata_once(p).get("params", {}).get("robot_id") for p in drives}


def sweep_robot(configured: str | None, robots: Mapping[str, str | None]) -> str:
    """The robot whose pooled losses the sweep's drive objectives use: ``sweep.robot`` if the
    config names one, else the one robot that has measured sessions when there is exactly one,
    else the simulated rig; several measured robots and no simulated one: refused (name one)."""
    if configured:
        return configured
    present = {r for r in robots.values() if r is not None}
    measured = sorted(present - {SIMULATED})
    if len(measured) == 1:
        return measured[0]
    if SIMULATED in present or not measured:
        return SIMULATED
    raise ConfigError(
        f"sweep.robot: the sessions come from several robots ({', '.join(measured)}): name the one to sweep"
    )


def predicting_sessions(
    session: str, robot_id: str, loss_counts: Mapping[str, int], robots: Mapping[str, str | None]
) -> tuple[list[str], str]:
    """Whose losses predict ``session`` in its validation (leave one session out): the other
    sessions of its robot that identified any loss (``loss_counts``: rows of each session's
    drive.parquet), else, when there is none, the session's own (a fit, not a prediction); and the
    sentence that says which."""
    others = sorted(n for n, rows in loss_counts.items() if n != session and robots.get(n) == robot_id and rows)
    if others:
        return others, f"the other sessions of robot {robot_id} ({', '.join(others)})"
    own = f"this session's own: a fit, not a prediction (no other session of robot {robot_id} can predict it)"
    return [session], own

"""The sessions under ``data/raw``, checked before any job runs: each folder is accepted or refused
(quarantined) with one line naming the file, the field or line, and the problem.

A refused session never reaches a job: the workflow goes on with every other session and the
report lists it with its reason. Checked here, cheaply (no log is parsed whole): the folder's name,
its session.yaml (present, within its size, no YAML aliases, the schema, a trajectory the config
has), the simulator's marker on a folder the config does not simulate, and per log its size and
the session its header names. Whatever only a whole read can tell is the jobs' to refuse.
"""

from __future__ import annotations

from collections.abc import Mapping
from pathlib import Path

from ..errors import LogFormatError, bounded, shorten
from .guard import session_name_problem
from .layout import SIMULATED_MARKER

#: the simulated rig's robot_id (pipeline.rig.simulate writes it; no measured session may take it)
SIMULATED_ROBOT = "simulated"

#: the most bytes a log may have per record it may hold (a record is under 60 bytes)
BYTES_PER_RECORD = 60
#: header lines read to find the session a log names
HEADER_LINES = 40


def max_log_records(config: Mapping) -> int:
    """The most records a log may hold: ``signal.max_log_records``."""
    return int(config.get("signal", {}).get("max_log_records", 200_000))


def _header_session(path: Path) -> tuple[str | None, int | None]:
    """The session a log's header names and its line (reads the header only)."""
    with open(path, encoding="utf-8-sig", errors="replace") as fh:
        for lineno, line in enumerate(fh, 1):
            if lineno > HEADER_LINES or not line.startswith(";"):
                break
            key, _, value = line[1:].partition(":")
            if key.strip().lower() == "session":
                return value.strip(), lineno
    return None, None


def check_session(folder: Path, config: Mapping) -> str | None:
    """Why the user session in ``folder`` is refused (one line), or None. A file that cannot be
    read (a dangling link, a folder named like a log, no permission) refuses the session naming it."""
    try:
        return _check_session(folder, config)
    except OSError as exc:
        where = exc.filename or folder
        return f"{where}: cannot be read ({exc.strerror or type(exc).__name__})"


def _check_session(folder: Path, config: Mapping) -> str | None:
    from .session import SESSION_FILE, read_session

    name_problem = session_name_problem(folder.name)
    if name_problem:
        return f"{shorten(str(folder), 80)}: {name_problem}"
    if (folder / SIMULATED_MARKER).exists():
        return (
            f"{folder / SIMULATED_MARKER}: written by the simulator for a session the config's rig.sessions "
            "does not have; delete the folder, or delete this marker to use its logs as your own"
        )
    if not (folder / SESSION_FILE).is_file():
        return f"{folder}: no {SESSION_FILE} (a session folder holds its session.yaml and run*.csv logs)"
    try:
        session = read_session(folder)
        session.check_trajectory(config)
    except LogFormatError as exc:
        return str(exc)
    if session.robot_id == SIMULATED_ROBOT:
        return (
            f"{folder / SESSION_FILE}: field robot_id: {SIMULATED_ROBOT!r} is the simulated rig's robot, and a "
            "measured session's losses must not pool with it: name your robot (or leave the field out: lab)"
        )
    logs = session.runs
    if not logs:
        return f"{folder}: no run*.csv log"
    limit = max_log_records(config)
    for log in logs:
        if session_name_problem(log.stem):
            return f"{shorten(str(log), 120)}: a log's name is run followed by letters, digits, _ . - (rename it)"
        if not log.is_file():
            what = "a link to nothing" if log.is_symlink() and not log.exists() else "not a file"
            return f"{log}: {what} (each run*.csv is one ACR-View log)"
        size = log.stat().st_size
        if size > limit * BYTES_PER_RECORD:
            return (
                f"{log}: {size / 1e6:.0f} MB, more than {limit} records can take "
                f"(signal.max_log_records; about {BYTES_PER_RECORD} bytes a record)"
            )
        named, line = _header_session(log)
        if named is not None and named != folder.name:
            return (
                f"{log}:{line}: the header names session {shorten(repr(named), 40)}, the folder is "
                f"{shorten(repr(folder.name), 40)}: a copied session? Set that line to "
                f"'; session: {shorten(folder.name, 40)}' in each log, or give the folder its old name"
            )
    return None


def folder_refusal(folder: Path, config: Mapping) -> tuple[bool, str | None]:
    """What discovery makes of one folder under data/raw: (whether it is a user session, the
    one-line reason it is refused or None). A folder of a simulated session of the config
    (``rig.sessions``) is the workflow's own, not a user's, unless a user's session.yaml took
    its name without the simulator's marker."""
    simulated = set(config.get("rig", {}).get("sessions", {}))
    if folder.name in simulated:
        if not (folder / SIMULATED_MARKER).exists() and (folder / "session.yaml").exists():
            return True, (
                f"{folder} is a user session with the name of a simulated session of config rig.sessions; "
                "rename the folder or the simulated session"
            )
        return False, None
    reason = check_session(folder, config)
    return True, None if reason is None else bounded(reason)


def discover(raw: str | Path, config: Mapping) -> tuple[list[str], dict[str, str]]:
    """(the user sessions accepted, {folder name: reason} of those refused) under ``raw``; the
    config's simulated sessions are neither (the workflow writes them)."""
    raw = Path(raw)
    accepted, refused = [], {}
    if not raw.is_dir():
        return accepted, refused
    for folder in sorted(p for p in raw.iterdir() if p.is_dir()):
        user, reason = folder_refusal(folder, config)
        if reason is not None:
            refused[folder.name] = reason
        elif user:
            accepted.append(folder.name)
    return accepted, refused


def refusal_line(prefix: str, name: str, reason: str) -> str:
    """The console line of a refused folder ``name``: ``{prefix} session 'name' refused{reason}``
    within :data:`pipeline.errors.MAX_LINE` characters, a long folder name shortened (with an
    ellipsis) wherever it appears, so that the reason itself stays whole."""
    from ..errors import MAX_LINE, bounded, shorten

    short = shorten(name, 40)
    return bounded(f"{prefix} session {short!r} refused{reason.replace(name, short)}", MAX_LINE)


def objective_problem(config: Mapping, raw: str | Path, accepted: list[str]) -> str | None:
    """Why ``sweep.objective`` cannot be computed from what the workflow holds, before any job, or
    None: ``electrical`` needs a winding resistance per axis, from the config's
    ``drive.winding_resistance`` or every axis of some measured session (``accepted``, under
    ``raw``); the simulated rig's sessions give none."""
    from .session import read_session

    if config.get("sweep", {}).get("objective") != "electrical" or config.get("drive", {}).get("winding_resistance"):
        return None
    for name in accepted:
        if all(ax.winding_resistance is not None for ax in read_session(Path(raw) / name).axes):
            return None
    return (
        "config: field sweep.objective: electrical needs a winding resistance per axis, and neither "
        "drive.winding_resistance nor any measured session's axes give one"
    )

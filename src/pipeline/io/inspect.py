"""``pipeline inspect``: read logs strictly and summarise them (channels, rows, intervals)."""

from __future__ import annotations

from collections.abc import Mapping
from pathlib import Path

import numpy as np

from .acrview import read_log
from .session import read_session


def summary(path: Path) -> str:
    """One line on a log: rows, span, rate, polling intervals and channels."""
    log = read_log(path)
    dt = np.diff(log.time_ms)
    span = (log.time_ms[-1] - log.time_ms[0]) / 1000.0
    channels = ", ".join(c.label for c in log.channels)
    rate = (len(log.time_ms) - 1) / span if span > 0 else float("nan")
    return (
        f"{path}: {len(log.time_ms)} rows over {span:.1f} s ({rate:.1f} records/s), intervals "
        f"{dt.min():g}-{dt.max():g} ms (mean {dt.mean():.1f}); channels: {channels}"
    )


def inspect(targets, out, config: Mapping | None = None, err=None) -> int:
    """Check logs or session folders strictly and write a summary of each to ``out``; a folder
    gets exactly the checks the workflow's discovery runs before any job
    (:func:`pipeline.io.discover.folder_refusal`: name, sizes, aliases, schema, the trajectory,
    the headers' session, the simulator's marker, against ``config``) and a refused one is the
    same one line on ``err``. Returns the exit status: 2 if any folder was refused."""
    import sys

    from .discover import folder_refusal, refusal_line

    err = sys.stderr if err is None else err
    status = 0
    for target in map(Path, targets):
        if target.is_dir():
            if config is not None:
                _, reason = folder_refusal(target, config)
                if reason is not None:
                    err.write(refusal_line("pipeline:", target.name, f": {reason}") + "\n")
                    status = 2
                    continue
            session = read_session(target)
            out.write(
                f"{target}: session {session.name!r}, trajectory {session.trajectory!r}, "
                f"alpha = ({session.alpha[0]:.4f}, {session.alpha[1]:.4f}) rad, {len(session.runs)} runs\n"
            )
            for run in session.runs:
                out.write("  " + summary(run) + "\n")
        else:
            out.write(summary(target) + "\n")
    return status

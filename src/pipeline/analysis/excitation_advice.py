"""When a robot needs an identification program (``pipeline excite``), and why.

Two reasons, each read from the tables the workflow already wrote:

* a torque loss (N^2 Jm, N Tc, N^2 B, eta) of an axis that no session of the robot identifies
  (drive.parquet's ``identifiable``): the drive measure then rests on a value the logs do not fix;
* an architecture whose saving under a measure with losses (``drive``, ``electrical``: the
  comparison.parquet rows) has an interval reaching zero while its value is above: within the
  losses' uncertainty it spends as little as the optimum, so the losses' intervals decide which
  one the measure prefers.

Each advice names the command that designs the program for one of the robot's sessions.
"""

from __future__ import annotations

from collections.abc import Mapping

import pandas as pd

from ..io import layout
from ..model.drive import PARAMETERS

#: the measures whose energies carry the identified losses
WITH_LOSSES = ("drive", "electrical")


def command(session: str) -> str:
    """The command that designs the identification program of ``session``'s robot."""
    yaml = layout.SESSION_YAML.format(session=session)
    return f"pipeline excite --session-yaml {yaml} --out data/excitation/{session}.csv"


def unidentified(drives: Mapping[str, pd.DataFrame]) -> list[tuple[int, str]]:
    """(axis, parameter) of each torque loss no session of ``drives`` (session: drive.parquet)
    identifies."""
    table = pd.concat(list(drives.values()), ignore_index=True) if drives else pd.DataFrame()
    if table.empty:
        return []
    torque = table[table.parameter.isin(PARAMETERS)]
    known = torque.groupby(["axis", "parameter"]).identifiable.any()
    return [(int(a), str(p)) for (a, p), ok in known.items() if not ok]


def undecided(comparisons: Mapping[str, pd.DataFrame]) -> list[dict]:
    """Per trajectory and measure with losses, the architectures whose saving's interval reaches
    zero while the saving is above it: the losses' uncertainty decides the preference."""
    out = []
    for trajectory, table in sorted(comparisons.items()):
        rows = table[table.measure.isin(WITH_LOSSES) & (table.saving > 0) & (table.saving_low <= 0)]
        out += [
            {
                "trajectory": trajectory,
                "measure": r.measure,
                "architecture": r.architecture,
                "saving": float(r.saving),
                "saving_low": float(r.saving_low),
                "saving_high": float(r.saving_high),
            }
            for r in rows.itertuples()
        ]
    return out


def advice(drives: Mapping[str, Mapping[str, pd.DataFrame]], comparisons: Mapping[str, pd.DataFrame]) -> dict:
    """What the report says about identification programs: per robot (``drives``: robot, session,
    drive.parquet) the losses no session identifies and the command for its first session; the
    undecided preferences of every trajectory (:func:`undecided`)."""
    robots = []
    for robot, tables in sorted(drives.items()):
        missing = unidentified(tables)
        robots.append({"robot": robot, "missing": missing, "command": command(sorted(tables)[0]) if tables else ""})
    open_choices = undecided(comparisons)
    first = next((r["command"] for r in robots if r["command"]), "")
    needed = any(r["missing"] for r in robots) or bool(open_choices)
    return {"robots": robots, "undecided": open_choices, "needed": needed, "command": first}

"""Did the robot run the declared trajectory? The measured mean cycle against the plan.

The model, the identification and the validation of a session rest on its ``trajectory``: the
plan gives the positions (gravity), where the motion rests and the model's curves. A session
whose robot ran another program (a joint_file the lab forgot to declare, other targets, another
task) still finds its cycles (the segment's correlation with the plan does not see the moves'
size), and without this check would be identified on the wrong motion. Per axis whose velocity
the session logs, the departure compares what timing cannot change: the distance the joint
travels in a cycle and the range of angles it sweeps, measured (the mean cycle) against planned
(:func:`departures`); beyond :data:`MAX_DEPARTURE` on any axis the session ran another motion
(:func:`check_motion`).

The bound: the rig's program departures, the same task run imperfectly (the moves' limits 20 %
slower or faster, another blend, a late start, a period 1 % off, a drifting clock: ``rig.program``)
keep both within a few per cent (the tests hold them under half the bound); a joint sent to
other targets departs by the targets' difference (a shoulder sent 1.4 rad instead of 2.36: 41 %).
"""

from __future__ import annotations

import numpy as np
import pandas as pd

from ..errors import LogFormatError
from ..model.quadrature import cumulative_trapezoid, trapezoid

#: the largest departure (rms difference over the plan's rms) of a session that ran its trajectory
MAX_DEPARTURE = 0.2


def departures(synced: pd.DataFrame, model: pd.DataFrame) -> dict[int, float]:
    """Per joint whose velocity the session logs on the mean cycle (``synced`` cycle 0): how far
    its motion departs from the planned one (``model``, the model stage's curves), whatever the
    timing: the larger relative difference of the distance it travels in a cycle (the integral
    of |theta'|) and of the range of angles it sweeps (its integrated velocity's max - min),
    each over the plan's (NaN for a joint the plan does not move)."""
    mean = synced[(synced.cycle == 0)]
    out = {}
    for j in (1, 2, 3):
        v = mean[mean.signal == f"velocity_{j}"].sort_values("phase")
        ok = np.isfinite(v.value.to_numpy(float))
        if ok.sum() < 2:
            continue
        phase, measured = v.phase.to_numpy(float)[ok], v.value.to_numpy(float)[ok]
        plan = np.interp(phase, model.phase, model[f"qd_{j}"])
        dist = [trapezoid(np.abs(x), phase) for x in (measured, plan)]
        sweep = [np.ptp(cumulative_trapezoid(x, phase, initial=0.0)) for x in (measured, plan)]
        if dist[1] <= 0 or sweep[1] <= 0:
            out[j] = np.nan
            continue
        out[j] = float(max(abs(dist[0] / dist[1] - 1.0), abs(sweep[0] / sweep[1] - 1.0)))
    return out


def check_motion(synced: pd.DataFrame, model: pd.DataFrame, session: str, trajectory: str, source: str) -> None:
    """Refuse (:class:`pipeline.errors.LogFormatError` on ``source``, the session.yaml's
    ``trajectory`` field) a session whose measured motion departs from its trajectory's by more
    than :data:`MAX_DEPARTURE` on any axis (:func:`departures`)."""
    found = {j: d for j, d in departures(synced, model).items() if np.isfinite(d)}
    if not found:
        return
    axis, worst = max(found.items(), key=lambda kv: kv[1])
    if worst > MAX_DEPARTURE:
        raise LogFormatError(
            source,
            None,
            f"field trajectory: session {session}: the robot ran another motion than trajectory {trajectory} "
            f"(axis {axis} departs {100 * worst:.0f} %, more than {100 * MAX_DEPARTURE:.0f} %): give its program "
            "as a kind: joint_file trajectory",
        )

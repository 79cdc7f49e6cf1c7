"""Did the robot run the declared trajectory? The measured mean cycle against the plan.

The model, the identification and the validation of a session rest on its ``trajectory``: the
plan gives the positions (gravity), where the motion rests and the model's curves. A session
whose robot ran another program (a joint_file the lab forgot to declare, other targets, another
task) still finds its cycles (the segment's correlation with the plan does not see the moves'
size), and without this check would be identified on the wrong motion. The check compares the
velocity profiles: per axis whose velocity the session logs, the rms difference of the measured mean
cycle's velocity from the plan's, a constant lag removed (the servo's tracking and the cycles'
placement, up to :data:`MAX_LAG_S`), over the plan's rms (:func:`departures`). A program run at
other times (the same waypoints, moves slower or starting elsewhere) or another program is
refused (:func:`check_motion`): beyond :data:`MAX_WHOLE_DEPARTURE` over the joints together
(:func:`whole_departure`, each joint weighed by how much it moves) or beyond :data:`MAX_DEPARTURE`
on any one joint (a joint sent to other targets).

The bounds, measured (``tests/test_departure.py``): the rig's sessions, its lab sensors, a late
start, a period 1 % off and another generator's sessions run as declared depart 0.4-2.6 % per
joint, the rig's Cartesian elbow (which its servo tracks loosely) 11 % (the whole motion: 3 %), a
servo lag of 50 ms under 1 %; moves 15 % longer than planned depart 13 % on every joint, moves
started 0.3 s elsewhere 36 %, another blend of the same moves (cosine for S-curve) 20 %, the moves'
limits 20 % slower 29 %, another task 130-200 %.
"""

from __future__ import annotations

import numpy as np
import pandas as pd

from ..errors import LogFormatError

#: the largest departure (rms difference over the plan's rms) of a session that ran its
#: trajectory: on any one joint, and over the joints together
MAX_DEPARTURE = 0.3
MAX_WHOLE_DEPARTURE = 0.08
#: the servo's tracking lag the check removes, at most [s]
MAX_LAG_S = 0.5


def profile_misfits(synced: pd.DataFrame, model: pd.DataFrame, max_lag: float = MAX_LAG_S) -> dict[int, tuple]:
    """Per joint whose velocity the session logs on the mean cycle (``synced`` cycle 0): the rms
    difference of its velocity from the plan's (``model``, the model stage's curves) with a constant
    lag of up to ``max_lag`` s removed (the servo's tracking, the cycles' placement: the least over
    circular shifts of the plan within +-``max_lag``), and the plan's rms [rad/s]."""
    mean = synced[(synced.cycle == 0)]
    out = {}
    for j in (1, 2, 3):
        v = mean[mean.signal == f"velocity_{j}"].sort_values("phase")
        ok = np.isfinite(v.value.to_numpy(float))
        if ok.sum() < 2:
            continue
        phase, measured = v.phase.to_numpy(float)[ok], v.value.to_numpy(float)[ok]
        step = float(np.median(np.diff(phase)))
        period = float(phase[-1] - phase[0]) + step  # the mean cycle's grid covers one period
        plan_t = model.phase.to_numpy(float)
        one = plan_t < plan_t[0] + period - 0.5 * step  # the plan's end is its start again
        reach = np.floor(max_lag / step)
        lags = np.arange(-reach, reach + 1) * step
        # the plan at every shifted time (lags, n), wrapped over its cycle
        plan = np.interp(
            phase[None, :] - lags[:, None], plan_t[one], model[f"qd_{j}"].to_numpy(float)[one], period=period
        )
        misfit = np.sqrt(np.mean((measured[None, :] - plan) ** 2, axis=1)).min()
        out[j] = (float(misfit), float(np.sqrt(np.mean(plan[lags.size // 2] ** 2))))
    return out


def departures(synced: pd.DataFrame, model: pd.DataFrame) -> dict[int, float]:
    """Per joint: its velocity profile's departure from the plan's (:func:`profile_misfits`), the
    rms difference over the plan's rms (NaN for a joint the plan does not move)."""
    return {j: m / s if s > 1e-9 else np.nan for j, (m, s) in profile_misfits(synced, model).items()}


def whole_departure(synced: pd.DataFrame, model: pd.DataFrame) -> float:
    """The motion's departure as a whole: the joints' rms differences over the plan's rms, summed
    in squares (each joint weighed by how much it moves): a program run at other times moves every
    joint off its plan; a servo that tracks one small joint loosely does not move the whole."""
    found = profile_misfits(synced, model)
    plan = sum(s**2 for _, s in found.values())
    return float(np.sqrt(sum(m**2 for m, _ in found.values()) / plan)) if plan > 1e-18 else np.nan


def check_motion(synced: pd.DataFrame, model: pd.DataFrame, session: str, trajectory: str, source: str) -> None:
    """Refuse (:class:`pipeline.errors.LogFormatError` on ``source``, the session.yaml's
    ``trajectory`` field) a session whose measured velocity profile departs from its trajectory's
    by more than :data:`MAX_WHOLE_DEPARTURE` over the joints together (:func:`whole_departure`) or
    :data:`MAX_DEPARTURE` on any joint (:func:`departures`)."""
    found = {j: d for j, d in departures(synced, model).items() if np.isfinite(d)}
    if not found:
        return
    axis, worst = max(found.items(), key=lambda kv: kv[1])
    whole = whole_departure(synced, model)
    if worst > MAX_DEPARTURE or whole > MAX_WHOLE_DEPARTURE:
        raise LogFormatError(
            source,
            None,
            f"field trajectory: session {session}: the robot ran another motion than trajectory {trajectory} "
            f"(its velocities depart {100 * whole:.0f} % from the plan's, axis {axis} {100 * worst:.0f} %; over "
            f"{100 * MAX_WHOLE_DEPARTURE:.0f} % or {100 * MAX_DEPARTURE:.0f} % on one): give its program as a "
            "kind: joint_file trajectory",
        )

"""The model stage: the analytic curves of a session's motion on its cycle clock (Eq. 7-16).

For the session's architecture and trajectory: theta, theta', theta'' of the planned cycle (the
joint program for a joint-space task, path following otherwise), the torque split of Eq. 13
(M theta'', V, G and their sum), the power per axis (Eq. 14) and the cumulative signed and
absolute energy (Eq. 15/16), on the phase grid of the signal stages.
"""

from __future__ import annotations

import numpy as np
import pandas as pd
from scipy.integrate import cumulative_trapezoid

from .model import Robot, coriolis_centrifugal, gravity, inverse_dynamics, mass_matrix
from .model.path import follow_path
from .trajectory import build_trajectory, joint_program


def planned_motion(config: dict, robot: Robot, trajectory: str, step: float):
    """(phase, q, qd, qdd) of one planned cycle every ``step`` seconds, both ends included."""
    spec = config["trajectories"][trajectory]
    n = int(round(spec["cycle"] / step)) + 1
    phase = np.linspace(0.0, spec["cycle"], n)
    if spec["kind"] == "joint_scurve":
        q, qd, qdd = joint_program(spec).evaluate(phase)
        return phase, q, qd, qdd
    traj = build_trajectory(trajectory, spec, robot, samples=n)
    res = follow_path(robot, traj.p, traj.v, traj.a, max_step=config["path"]["max_step"], min_condition=config["path"]["min_condition"],
                      t=traj.t)
    feasible = np.flatnonzero(res.feasible)
    if feasible.size == 0:
        raise ValueError(f"trajectory {trajectory!r} is infeasible for this architecture")
    b = feasible[0]
    return phase, res.q[b], res.qd[b], res.qdd[b]


def model_curves(robot: Robot, phase: np.ndarray, q: np.ndarray, qd: np.ndarray, qdd: np.ndarray) -> pd.DataFrame:
    """Wide table of the analytic curves: phase, q_i, qd_i, qdd_i, tau_i, inertial_i (M q''),
    coriolis_i (V), gravity_i (G), power_i, energy_i, energy_abs_i for i = 1..3."""
    M = mass_matrix(robot, q)
    inertial = np.einsum("nij,nj->ni", M, qdd)
    V = coriolis_centrifugal(robot, q, qd)
    G = gravity(robot, q)
    tau = inverse_dynamics(robot, q, qd, qdd)
    P = tau * qd
    out = {"phase": phase}
    for name, arr in (("q", q), ("qd", qd), ("qdd", qdd), ("tau", tau), ("inertial", inertial), ("coriolis", V),
                      ("gravity", G), ("power", P)):
        for i in range(3):
            out[f"{name}_{i + 1}"] = arr[:, i]
    E = cumulative_trapezoid(P, phase, axis=0, initial=0.0)
    Ea = cumulative_trapezoid(np.abs(P), phase, axis=0, initial=0.0)
    for i in range(3):
        out[f"energy_{i + 1}"] = E[:, i]
        out[f"energy_abs_{i + 1}"] = Ea[:, i]
    return pd.DataFrame(out)


UNITS = {"phase": "s", "q": "rad", "qd": "rad/s", "qdd": "rad/s^2", "tau": "N m", "inertial": "N m", "coriolis": "N m",
         "gravity": "N m", "power": "W", "energy": "J", "energy_abs": "J"}


def column_units(frame: pd.DataFrame) -> dict:
    return {c: UNITS[c.rsplit("_", 1)[0]] if c != "phase" else "s" for c in frame.columns}

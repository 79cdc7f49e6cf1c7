"""The analytic curves of a motion on its cycle clock (Eq. 7-16): the model stage's table.

For an architecture and its planned motion (:mod:`pipeline.motion.planned`): the torque split of Eq. 13
(M theta'', V, G and their sum), the power per axis (Eq. 14) and the cumulative signed and
absolute energy (Eq. 15/16), on the phase grid of the signal stages.
"""

from __future__ import annotations

import numpy as np
import pandas as pd

from ..model import Robot, coriolis_centrifugal, gravity, inverse_dynamics, mass_matrix
from ..model.quadrature import cumulative_trapezoid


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
    for name, arr in (
        ("q", q),
        ("qd", qd),
        ("qdd", qdd),
        ("tau", tau),
        ("inertial", inertial),
        ("coriolis", V),
        ("gravity", G),
        ("power", P),
    ):
        for i in range(3):
            out[f"{name}_{i + 1}"] = arr[:, i]
    E = cumulative_trapezoid(P, phase, axis=0, initial=0.0)
    Ea = cumulative_trapezoid(np.abs(P), phase, axis=0, initial=0.0)
    for i in range(3):
        out[f"energy_{i + 1}"] = E[:, i]
        out[f"energy_abs_{i + 1}"] = Ea[:, i]
    return pd.DataFrame(out)


UNITS = {
    "phase": "s",
    "q": "rad",
    "qd": "rad/s",
    "qdd": "rad/s^2",
    "tau": "N m",
    "inertial": "N m",
    "coriolis": "N m",
    "gravity": "N m",
    "power": "W",
    "energy": "J",
    "energy_abs": "J",
}


def column_units(frame: pd.DataFrame) -> dict:
    """The unit of every column of a :func:`model_curves` table."""
    return {c: UNITS[c.rsplit("_", 1)[0]] if c != "phase" else "s" for c in frame.columns}

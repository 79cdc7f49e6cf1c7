"""The validate stage: how well the analytic model explains the measurement (Sec. 8.2, Fig. 12-13).

On the session's cycle clock: the mean-squared error between the analytic and the experimental
(mean-cycle) joint velocity of every axis [rad^2/s^2] (the paper: 0.34 for theta'2, 0.1 for
theta'3), and between the cumulative signed and absolute axis energies [J^2] (the paper: 1e-5 for
axis 2), with the cycle totals' relative error and their error as a share of the energy that flows
(``error_share_abs``: experiment minus model over the experiment's |E| total). A closed cycle's
signed energy is what the drive loses, near zero for a rigid model or a lossless drive, so its
relative error can be any size; the share stays a measure of how well the model explains the axis.
"""

from __future__ import annotations

import numpy as np
import pandas as pd
from scipy.integrate import cumulative_trapezoid

from ..model.drive import DriveTrain, logged_abs_power, motor_torque


def mean_cycle(curves: pd.DataFrame, value: str, phase: np.ndarray, axis: int) -> np.ndarray:
    """Mean over the cycles of one axis' curve, interpolated on ``phase``."""
    rows = []
    for _, c in curves[curves.axis == axis].groupby(["run", "cycle"]):
        rows.append(np.interp(phase, c.phase.to_numpy(), c[value].to_numpy()))
    return np.mean(rows, axis=0) if rows else np.full(phase.size, np.nan)


def model_curves_with_drive(model: pd.DataFrame, drive: DriveTrain) -> pd.DataFrame:
    """The model table's power and cumulative energies with the drive train between motor and link:
    tau_i becomes the motor's joint-side torque (:func:`pipeline.model.drive.motor_torque`), and
    the absolute energy counts the servo's dither at rest (:func:`~pipeline.model.drive.logged_abs_power`)."""
    q = {n: model[[f"{n}_{i}" for i in (1, 2, 3)]].to_numpy(float) for n in ("qd", "qdd", "tau")}
    tau = motor_torque(drive, q["tau"], q["qd"], q["qdd"])
    P = tau * q["qd"]
    phase = model.phase.to_numpy(float)
    E = cumulative_trapezoid(P, phase, axis=0, initial=0.0)
    Ea = cumulative_trapezoid(logged_abs_power(drive, tau, q["qd"]), phase, axis=0, initial=0.0)
    out = model.copy()
    for i in range(3):
        out[f"tau_{i + 1}"], out[f"power_{i + 1}"] = tau[:, i], P[:, i]
        out[f"energy_{i + 1}"], out[f"energy_abs_{i + 1}"] = E[:, i], Ea[:, i]
    return out


def validate(
    model: pd.DataFrame,
    synced: pd.DataFrame,
    power: pd.DataFrame,
    drive: DriveTrain | None = None,
    measured: pd.DataFrame | None = None,
) -> pd.DataFrame:
    """The validation table (Sec. 8.2): per axis and model the MSE of theta' and of the signed and
    absolute energy, and the cycle totals. Models: ``rigid`` (Eq. 13 alone, on the planned motion),
    ``drive`` (with the drive-train losses, when ``drive`` is given) and ``drive_measured`` (the
    same on the measured motion, when ``measured`` curves are given: what the dynamics and the
    losses explain once the servo's tracking error is out; energy rows only)."""
    models = {"rigid": model}
    if drive is not None:
        models["drive"] = model_curves_with_drive(model, drive)
        if measured is not None:
            models["drive_measured"] = model_curves_with_drive(measured, drive)
    tables = []
    for name, m in models.items():
        t = _validate(m, synced, power).assign(model=name)
        tables.append(t[t.quantity != "velocity"] if name == "drive_measured" else t)
    return pd.concat(tables, ignore_index=True)[
        ["axis", "quantity", "model", "mse", "unit", "experiment_total", "model_total", "rel_error", "error_share_abs"]
    ]


def _validate(model: pd.DataFrame, synced: pd.DataFrame, power: pd.DataFrame) -> pd.DataFrame:
    rows = []
    mean = synced[synced.cycle == 0]
    for axis in (1, 2, 3):
        v = mean[mean.signal == f"velocity_{axis}"].sort_values("phase")
        if len(v):
            ph = v.phase.to_numpy()
            v_model = np.interp(ph, model.phase, model[f"qd_{axis}"])
            rows.append(
                {
                    "axis": axis,
                    "quantity": "velocity",
                    "mse": float(np.mean((v.value.to_numpy() - v_model) ** 2)),
                    "unit": "rad^2/s^2",
                    "experiment_total": np.nan,
                    "model_total": np.nan,
                    "rel_error": np.nan,
                    "error_share_abs": np.nan,
                }
            )
        if (power.axis == axis).any():
            cycles = power[power.axis == axis].groupby(["run", "cycle"])
            ph = model.phase.to_numpy()
            ph = ph[ph <= cycles.phase.max().min()]
            # the experiment's cycle totals, mean over the cycles: signed at the cycle's end, |E| its peak
            totals = {"energy": float(cycles.energy.last().mean()), "energy_abs": float(cycles.energy_abs.max().mean())}
            flow = totals["energy_abs"]
            for value, col in (("energy", f"energy_{axis}"), ("energy_abs", f"energy_abs_{axis}")):
                exp = mean_cycle(power, value, ph, axis)
                mod = model[col].to_numpy()[: ph.size]
                exp_total = totals[value]
                mod_total = float(model[col].iloc[-1])
                rows.append(
                    {
                        "axis": axis,
                        "quantity": value,
                        "mse": float(np.mean((exp - mod) ** 2)),
                        "unit": "J^2",
                        "experiment_total": exp_total,
                        "model_total": mod_total,
                        "rel_error": (exp_total - mod_total) / mod_total if mod_total else np.nan,
                        "error_share_abs": (exp_total - mod_total) / flow if flow else np.nan,
                    }
                )
    return pd.DataFrame(
        rows,
        columns=["axis", "quantity", "mse", "unit", "experiment_total", "model_total", "rel_error", "error_share_abs"],
    )

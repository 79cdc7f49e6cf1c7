"""The validate stage: how well the analytic model explains the measurement (Sec. 8.2, Fig. 12-13).

On the session's cycle clock: the mean-squared error between the analytic and the experimental
(mean-cycle) joint velocity of every axis [rad^2/s^2] (the paper: 0.34 for theta'2, 0.1 for
theta'3), and between the cumulative signed and absolute axis energies [J^2] (the paper: 1e-5 for
axis 2), with the cycle totals' relative error and their error as a share of the energy that flows
(``error_share_abs``: experiment minus model over the experiment's |E| total). A closed cycle's
signed energy is what the drive loses, near zero for a rigid model or a lossless drive, so its
relative error can be any size; the share stays a measure of how well the model explains the axis.
The experiment's total carries its 95 % t-interval over the cycles, the drive models' their band
over the losses' uncertainty (:func:`model_band`): a model explains an axis where the two meet.
"""

from __future__ import annotations

import numpy as np
import pandas as pd

from ..model.drive import COULOMB_SPEED, DriveTrain, logged_abs_power, motor_torque
from ..model.quadrature import cumulative_trapezoid, trapezoid
from ..signals.energy import mean_half_width

#: the experiment's cycle total (mean over the cycles) and its 95 % t-interval
EXPERIMENT = ("experiment_total", "experiment_low", "experiment_high")


def mean_cycle(curves: pd.DataFrame, value: str, phase: np.ndarray, axis: int) -> np.ndarray:
    """Mean over the cycles of one axis' curve, interpolated on ``phase``."""
    rows = []
    for _, c in curves[curves.axis == axis].groupby(["run", "cycle"]):
        rows.append(np.interp(phase, c.phase.to_numpy(), c[value].to_numpy()))
    return np.mean(rows, axis=0) if rows else np.full(phase.size, np.nan)


def drive_power(model: pd.DataFrame, drive: DriveTrain) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """The model table's motor torque tau_m (:func:`pipeline.model.drive.motor_torque`), power tau_m
    theta' and the |P| a logger integrates (:func:`~pipeline.model.drive.logged_abs_power`, the
    servo's dither at rest counted), each (T, 3)."""
    q = {n: model[[f"{n}_{i}" for i in (1, 2, 3)]].to_numpy(float) for n in ("qd", "qdd", "tau")}
    tau = motor_torque(drive, q["tau"], q["qd"], q["qdd"])
    return tau, tau * q["qd"], logged_abs_power(drive, tau, q["qd"])


def model_curves_with_drive(model: pd.DataFrame, drive: DriveTrain) -> pd.DataFrame:
    """The model table's power and cumulative energies with the drive train between motor and link
    (:func:`drive_power`): tau_i becomes the motor's joint-side torque."""
    tau, P, abs_power = drive_power(model, drive)
    phase = model.phase.to_numpy(float)
    E = cumulative_trapezoid(P, phase, axis=0, initial=0.0)
    Ea = cumulative_trapezoid(abs_power, phase, axis=0, initial=0.0)
    out = model.copy()
    for i in range(3):
        out[f"tau_{i + 1}"], out[f"power_{i + 1}"] = tau[:, i], P[:, i]
        out[f"energy_{i + 1}"], out[f"energy_abs_{i + 1}"] = E[:, i], Ea[:, i]
    return out


#: draws of the losses behind the drive models' 95 % band
BAND_DRAWS = 200


def band_draws(
    losses: pd.DataFrame, session: str, overrides: dict | None = None, speed: float = COULOMB_SPEED
) -> DriveTrain:
    """The :data:`BAND_DRAWS` drive trains behind one session's band, stacked in one
    (:func:`pipeline.analysis.pooled_losses.stacked_drive_train_draws`: the drawn parameters
    (n, 1, 3)): draws of the pooled ``losses``, the config's ``overrides`` held, seeded by the
    session's name (same inputs, same bytes)."""
    from .pooled_losses import stacked_drive_train_draws

    rng = np.random.default_rng(list(session.encode()))
    return stacked_drive_train_draws(losses, BAND_DRAWS, rng, overrides, speed=speed)


def model_band(model: pd.DataFrame, draws: DriveTrain) -> dict[str, np.ndarray]:
    """The 2.5 and 97.5 percentiles over ``draws`` (:func:`band_draws`: one drive train whose
    drawn parameters are (n, 1, 3)) of the model's cycle totals: ``{"energy": (2, 3),
    "energy_abs": (2, 3)}`` (rows low, high; columns axes). Every draw at once against the
    signals (T, 3); what the draws share (the smoothing speed and the dither, which are not
    drawn: (3,)) shapes the smoothed sign and the dither's |P| once, not once a draw."""
    _, P, abs_power = drive_power(model, draws)
    phase = model.phase.to_numpy(float)
    totals = {"energy": trapezoid(P, phase, axis=-2), "energy_abs": trapezoid(abs_power, phase, axis=-2)}
    return {k: np.percentile(v, [2.5, 97.5], axis=0) for k, v in totals.items()}


#: the experiment table's series per axis: the mean cycle's velocity samples; the mean cycle's
#: signed and absolute energy on the model's phase, up to the shortest cycle; each cycle's totals
SERIES = ("velocity", "energy", "energy_abs", "energy_cycles", "energy_abs_cycles")


def experiment(synced: pd.DataFrame, power: pd.DataFrame, phase: np.ndarray) -> pd.DataFrame:
    """What the session measured, as :func:`validate` compares a model with it, on the model's
    cycle clock ``phase``: per axis the :data:`SERIES` (columns ``axis``, ``series``, ``phase``,
    ``value``; a cycle total's phase is NaN). It depends on no model and no loss, so a session's
    is computed once (stage ``validation_basis``) and read by every validation of it."""
    parts = []

    def add(axis: int, series: str, at, values) -> None:
        values = np.asarray(values, float)
        at = np.full(values.size, np.nan) if at is None else np.asarray(at, float)
        parts.append(pd.DataFrame({"axis": axis, "series": series, "phase": at, "value": values}))

    mean = synced[synced.cycle == 0]
    phase = np.asarray(phase, float)
    for axis in (1, 2, 3):
        v = mean[mean.signal == f"velocity_{axis}"].sort_values("phase")
        if len(v):
            add(axis, "velocity", v.phase, v.value)
        if (power.axis == axis).any():
            cycles = power[power.axis == axis].groupby(["run", "cycle"])
            ph = phase[phase <= cycles.phase.max().min()]
            for value in ("energy", "energy_abs"):
                add(axis, value, ph, mean_cycle(power, value, ph, axis))
            # each cycle's totals: signed at the cycle's end, |E| its peak
            add(axis, "energy_cycles", None, cycles.energy.last())
            add(axis, "energy_abs_cycles", None, cycles.energy_abs.max())
    columns = {"axis": pd.Series(dtype="int64"), "series": pd.Series(dtype=object)}
    empty = pd.DataFrame({**columns, "phase": pd.Series(dtype=float), "value": pd.Series(dtype=float)})
    return pd.concat(parts, ignore_index=True) if parts else empty


def validate(
    model: pd.DataFrame,
    measured_experiment: pd.DataFrame,
    drive: DriveTrain | None = None,
    measured: pd.DataFrame | None = None,
    draws: DriveTrain | None = None,
) -> pd.DataFrame:
    """The validation table (Sec. 8.2): per axis and model the MSE of theta' and of the signed and
    absolute energy, and the cycle totals, against the session's ``measured_experiment``
    (:func:`experiment`). Models: ``rigid`` (Eq. 13 alone, on the planned motion),
    ``drive`` (with the drive-train losses, when ``drive`` is given) and ``drive_measured`` (the
    same on the measured motion, when ``measured`` curves are given: what the dynamics and the
    losses explain once the servo's tracking error is out; energy rows only). With ``draws`` of the
    losses (:func:`band_draws`) the drive models' totals get their 95 %
    band (``model_low``, ``model_high``, :func:`model_band`): where another session's losses may
    put them; NaN otherwise."""
    series = {key: g for key, g in measured_experiment.groupby(["axis", "series"], sort=False)}
    models = {"rigid": (model, None)}
    if drive is not None:
        models["drive"] = (model_curves_with_drive(model, drive), model)
        if measured is not None:
            models["drive_measured"] = (model_curves_with_drive(measured, drive), measured)
    tables = []
    for name, (m, motion) in models.items():
        t = _validate(m, series).assign(model=name, model_low=np.nan, model_high=np.nan)
        if draws is not None and motion is not None:
            band = model_band(motion, draws)
            for quantity, (low, high) in band.items():
                rows = t.quantity == quantity
                t.loc[rows, "model_low"] = low[t.loc[rows, "axis"].to_numpy() - 1]
                t.loc[rows, "model_high"] = high[t.loc[rows, "axis"].to_numpy() - 1]
        tables.append(t[t.quantity != "velocity"] if name == "drive_measured" else t)
    return pd.concat(tables, ignore_index=True)[
        ["axis", "quantity", "model", "mse", "unit", *EXPERIMENT, "model_total", "model_low", "model_high"]
        + ["rel_error", "error_share_abs"]
    ]


def _validate(model: pd.DataFrame, series: dict) -> pd.DataFrame:
    """:func:`validate`'s rows of one model's curves against the experiment's ``series`` (by
    (axis, series name), :func:`experiment`'s groups)."""
    rows = []
    blank = dict.fromkeys(("experiment_total", "experiment_low", "experiment_high", "model_total"), np.nan)
    for axis in (1, 2, 3):
        v = series.get((axis, "velocity"))
        if v is not None:
            v_model = np.interp(v.phase.to_numpy(), model.phase, model[f"qd_{axis}"])
            mse = float(np.mean((v.value.to_numpy() - v_model) ** 2))
            rows.append(
                {"axis": axis, "quantity": "velocity", "mse": mse, "unit": "rad^2/s^2", **blank}
                | {"rel_error": np.nan, "error_share_abs": np.nan}
            )
        if (axis, "energy_cycles") not in series:
            continue
        per_cycle = {k: series[(axis, f"{k}_cycles")].value.to_numpy(float) for k in ("energy", "energy_abs")}
        totals = {k: float(v.mean()) for k, v in per_cycle.items()}
        flow = totals["energy_abs"]
        for value, col in (("energy", f"energy_{axis}"), ("energy_abs", f"energy_abs_{axis}")):
            exp = series[(axis, value)].value.to_numpy(float)
            mod = model[col].to_numpy()[: exp.size]
            exp_total = totals[value]
            half = mean_half_width(per_cycle[value])
            mod_total = float(model[col].iloc[-1])
            rows.append(
                {
                    "axis": axis,
                    "quantity": value,
                    "mse": float(np.mean((exp - mod) ** 2)),
                    "unit": "J^2",
                    "experiment_total": exp_total,
                    "experiment_low": exp_total - half,
                    "experiment_high": exp_total + half,
                    "model_total": mod_total,
                    "rel_error": (exp_total - mod_total) / mod_total if mod_total else np.nan,
                    "error_share_abs": (exp_total - mod_total) / flow if flow else np.nan,
                }
            )
    return pd.DataFrame(
        rows,
        columns=["axis", "quantity", "mse", "unit", *EXPERIMENT, "model_total", "rel_error", "error_share_abs"],
    )

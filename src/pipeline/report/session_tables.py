"""The report's per-session tables: Table V, the summary line, the validation tables, how far
each model misses a task's sessions, the losses pooled over a robot's sessions."""

from __future__ import annotations

from collections.abc import Mapping

import numpy as np
import pandas as pd


def table_v(energy: pd.DataFrame, period: float) -> list[dict]:
    """Table V's rows: per run and cycle the resampled |E| and mean |P| of each axis, and Eq. 17's
    |E| on the raw samples beside it (``raw``: {axis: |E|}); the rows in run and cycle order."""
    raw_of: dict[tuple, dict[int, float]] = {}
    rows: dict[tuple, dict] = {}
    columns = (energy.method, energy.run, energy.cycle, energy.axis, energy.energy_abs)
    for method, run, cycle, axis, value in zip(*(c.to_numpy() for c in columns), strict=True):
        if method == "eq17_raw":
            raw_of.setdefault((run, cycle), {})[int(axis)] = float(value)
        elif method == "resampled":
            row = rows.setdefault((run, cycle), {"run": run, "cycle": int(cycle)})
            row[f"E{axis}"], row[f"P{axis}"] = float(value), float(value) / period
    return [{**rows[key], "raw": raw_of.get(key, {})} for key in sorted(rows)]


def pooled_losses(drives: list[pd.DataFrame]) -> list[dict]:
    """The rows of the report's pooled-losses table: every session's drive.parquet pooled
    (:func:`pipeline.analysis.identify.pooled`, random effects) per axis and parameter, with the
    spread between sessions as a share of the value; none identified: left out."""
    from ..analysis.pooled_losses import pooled
    from ..model.drive import UNITS

    table = pooled(drives)
    table = table[table.sessions > 0]
    return [
        {**r, "unit": UNITS[r["parameter"]], "spread_share": r["spread"] / abs(r["value"]) if r["value"] else np.nan}
        for r in table.to_dict("records")
    ]


def with_drive(model: pd.DataFrame, values: dict | None, axis: int) -> pd.DataFrame | None:
    """Fig. 13's drive-model curves of ``axis``: the model's energies through the drive train the
    validation used (its metadata's ``drive`` values), or None for a validation without them."""
    if not values:
        return None
    from ..analysis.validation import model_curves_with_drive
    from ..model.drive import DriveTrain

    curves = model_curves_with_drive(model, DriveTrain.from_values({k: np.asarray(v) for k, v in values.items()}))
    return curves[["phase", f"energy_{axis}", f"energy_abs_{axis}"]]


def summary_row(name: str, trajectory: str, alpha, summary: pd.DataFrame, validation: pd.DataFrame, drive) -> dict:
    """One session's line of the summary table: per axis the measured |E| (mean, 95 % interval,
    cycles) and the relative error of the model's |E| without and with the drive train."""
    row = {"name": name, "trajectory": trajectory, "alpha": alpha, "axes": []}
    s = summary[summary.method == "resampled"].set_index("axis")
    v = validation[validation.quantity == "energy_abs"].set_index(["model", "axis"]).rel_error
    for axis in (1, 2, 3):
        row["axes"].append(
            {
                "mean": float(s["mean"].get(axis, np.nan)),
                "low": float(s.ci_low.get(axis, np.nan)),
                "high": float(s.ci_high.get(axis, np.nan)),
                "cycles": int(s.cycles.get(axis, 0)),
                "rigid": float(v.get(("rigid", axis), np.nan)),
                "drive": float(v.get(("drive", axis), np.nan)),
                "measured": float(v.get(("drive_measured", axis), np.nan)),
            }
        )
    row["identified"] = int(drive.identifiable.sum())
    row["parameters"] = len(drive)
    return row


def model_misses(validations: Mapping[str, pd.DataFrame]) -> list[dict]:
    """Per session of a task: its measured |E| a cycle (the axes it logs, summed) and each model's
    relative error, (measured − model) / model as validation.parquet's ``rel_error``, in all and per
    axis (mechanical: no losses; drive: the losses of the other sessions, on the plan and on the
    measured motion)."""
    rows = []
    for name, v in sorted(validations.items()):
        v = v[v.quantity == "energy_abs"]
        measured = v[v.model == "rigid"].experiment_total.sum()
        row = {"session": name, "measured": measured, "axes": sorted(v.axis.unique().tolist())}
        for model in ("rigid", "drive", "drive_measured"):
            m = v[v.model == model].sort_values("axis")
            total = m.model_total.sum()
            row[model] = (measured - total) / total if total and len(m) else np.nan  # validation's rel_error
            row[f"{model}_axes"] = m.rel_error.tolist()
        rows.append(row)
    return rows


#: validation.parquet's names in words
QUANTITIES = {"velocity": "joint velocity θ̇", "energy": "signed energy E", "energy_abs": "absolute energy |E|"}
MODELS = {
    "rigid": "mechanical (no losses), on the plan",
    "drive": "drive model, on the plan",
    "drive_measured": "drive model, on the measured motion",
}
#: a signed energy smaller than this share of the axis's |E| is near zero: no relative error of it
NEAR_ZERO = 0.05


def validation_tables(validation: pd.DataFrame, lone: bool = False) -> dict[str, list[dict]]:
    """A session's validation as the report's tables, one measure each: the MSE of every quantity
    against the mean measured cycle, and per energy the cycle totals with the relative error in
    per cent (None where a signed energy is near zero against the axis's |E|: :data:`NEAR_ZERO`);
    ``lone``: the drive model ran on the session's own losses (no other session of its robot)."""
    order = {name: k for k, name in enumerate([*QUANTITIES, *MODELS])}  # the words' order
    v = validation.sort_values(["axis", "quantity", "model"], key=lambda c: c.map(order) if c.name != "axis" else c)
    absolute = v[(v.quantity == "energy_abs") & (v.model == "rigid")].set_index("axis").experiment_total
    rows = []
    for r in v.to_dict("records"):
        scale = abs(float(absolute.get(r["axis"], np.nan)))
        tiny = r["quantity"] == "energy" and abs(r["experiment_total"]) < NEAR_ZERO * scale
        rows.append(
            {
                **r,
                "quantity_words": QUANTITIES.get(r["quantity"], r["quantity"]),
                "model_words": MODELS.get(r["model"], r["model"]).replace(
                    "drive model",
                    "drive model fit to this session (a fit, not a prediction)" if lone else "drive model",
                ),
                "unit_words": str(r["unit"]).replace("^2", "²"),
                "percent": None if tiny or not np.isfinite(r["rel_error"]) else 100.0 * r["rel_error"],
                "share_percent": 100.0 * r["error_share_abs"] if np.isfinite(r["error_share_abs"]) else None,
            }
        )
    return {
        "mse": rows,
        "energy_abs": [r for r in rows if r["quantity"] == "energy_abs"],
        "energy": [r for r in rows if r["quantity"] == "energy"],
    }

"""The losses of one robot pooled over its sessions, and draws of them (docs/method.md).

* :func:`pooled`: per axis and parameter the sessions' unconstrained estimates pooled by random
  effects (DerSimonian-Laird, :func:`random_effects`), the interval held in the physical range
  (:data:`RANGES`; one-sided where it lies beyond a bound), with the between-session spread.
* :func:`drive_values`: the (3,) values of a drive or pooled table a drive model runs on.
* :func:`drive_draws`, :func:`drive_train_draws`: draws of the losses about their values with their
  intervals' spread, folded back into the physical range: what the losses' uncertainty does to an
  energy (the drive model's band, the savings' intervals). A parameter that is not identifiable
  carries its wide interval into the draws; only one without any (no excitation) stays at its value.
"""

from __future__ import annotations

from dataclasses import replace

import numpy as np
import pandas as pd

from ..model.drive import ALL_PARAMETERS, COULOMB_SPEED, PARAMETERS

#: the physical range of every parameter of drive.parquet
RANGES = {
    "rotor_inertia": (0.0, np.inf),
    "coulomb": (0.0, np.inf),
    "viscous": (0.0, np.inf),
    "efficiency": (0.01, 1.0),
    "coulomb_speed": (1e-9, np.inf),
    "dither_speed": (0.0, np.inf),
}
#: the 95 % normal quantile
Z95 = 1.959963984540054


def held(value: np.ndarray, low: np.ndarray, high: np.ndarray, name: str):
    """(value, low, high) held in ``name``'s physical range; an interval wholly beyond a bound is
    the one-sided one of the same width from the bound."""
    lo, hi = RANGES[name]
    width = high - low
    v = np.clip(value, lo, hi)
    a = np.where(high <= lo, lo, np.where(low >= hi, hi - width / 2, np.maximum(low, lo)))
    b = np.where(high <= lo, lo + width / 2, np.where(low >= hi, hi, np.minimum(high, hi)))
    return v, a, b


def estimates(table: pd.DataFrame) -> tuple[np.ndarray, np.ndarray]:
    """Per row of a drive table its unconstrained estimate and standard deviation (the ``estimate``
    and ``sd`` columns) where the row is identified; else, and for a table without them, the value
    and the interval's half-width / 1.96. A parameter the motion cannot separate from a partner
    has an unconstrained estimate anywhere along the line the data fix (+7 N m of Coulomb against
    -0.6 N m s/rad of viscous friction); held in the range one by one, such a pair would no longer
    keep that line, while the session's values, fitted in the range together, do."""
    value = table.value.to_numpy(float)
    half = (table.ci_high - table.ci_low).to_numpy(float) / (2 * Z95)
    ident = table.identifiable.to_numpy(bool) if "identifiable" in table else np.ones(len(table), bool)
    est = table["estimate"].to_numpy(float) if "estimate" in table else value
    sd = table["sd"].to_numpy(float) if "sd" in table else half
    use = ident & np.isfinite(est) & np.isfinite(sd)
    return np.where(use, est, value), np.where(use, sd, half)


def random_effects(values: np.ndarray, se: np.ndarray) -> tuple[float, float, float]:
    """DerSimonian-Laird pooling of per-session estimates ``values`` with standard errors ``se``:
    the between-session variance tau^2 from Cochran's Q (zero when the sessions agree within their
    errors), the weights 1 / (se^2 + tau^2). Returns (mean, its standard error, tau); tau is NaN
    for a single session (no spread can be told from one)."""
    v = se**2
    w = 1.0 / v
    k = values.size
    tau2 = 0.0
    if k > 1:
        fixed = np.sum(w * values) / w.sum()
        q = float(np.sum(w * (values - fixed) ** 2))
        tau2 = max(0.0, (q - (k - 1)) / (w.sum() - np.sum(w**2) / w.sum()))
    w = 1.0 / (v + tau2)
    return float(np.sum(w * values) / w.sum()), float(1.0 / np.sqrt(w.sum())), float(np.sqrt(tau2)) if k > 1 else np.nan


def pooled(tables: list[pd.DataFrame]) -> pd.DataFrame:
    """The parameters pooled over sessions (:func:`random_effects`): per axis and parameter the
    mean of the sessions' unconstrained estimates (each with its standard deviation), its 95 %
    interval held in the physical range (:func:`held`), the between-session standard deviation
    ``spread`` (the rig's friction, a drive's temperature: what one session's value cannot tell of
    another's), the number of sessions and how many of them identified it; no session has an
    interval: NaN, 0 sessions."""
    rows = []
    tables = [t for t in tables if len(t)]  # a refused session's table has no rows
    both = pd.concat(tables, ignore_index=True) if tables else pd.DataFrame(columns=["axis", "parameter", "value"])
    # each row's estimate at once (row by row, the same numbers as per group), then per group
    est_all, se_all = estimates(both) if len(both) else (np.zeros(0), np.zeros(0))
    axes, names = both.axis.to_numpy(), both.parameter.to_numpy()
    ident_all = both.identifiable.to_numpy(bool) if "identifiable" in both else np.ones(len(both), bool)
    for axis in (1, 2, 3):
        for name in ALL_PARAMETERS:
            rows_of = (axes == axis) & (names == name)
            est, se = est_all[rows_of], se_all[rows_of]
            ok = np.isfinite(est) & np.isfinite(se) & (se > 0)
            value, low, high, spread = np.nan, np.nan, np.nan, np.nan
            if ok.any():
                mean, error, spread = random_effects(est[ok], se[ok])
                value, low, high = (float(x) for x in held(mean, mean - Z95 * error, mean + Z95 * error, name))
            rows.append(
                {
                    "axis": axis,
                    "parameter": name,
                    "value": value,
                    "ci_low": low,
                    "ci_high": high,
                    "spread": spread,
                    "sessions": int(ok.sum()),
                    "identified": int(ident_all[rows_of][ok].sum()) if ok.any() else 0,
                }
            )
    return pd.DataFrame(rows)


def drive_values(table: pd.DataFrame, overrides: dict | None = None) -> dict[str, np.ndarray]:
    """Per parameter the (3,) values of a drive or pooled table (NaN where it has none: a
    parameter the motion does not excite, an axis no run logs),
    replaced by the config's ``drive.parameters`` where it gives them."""
    given = {(p, int(a)): float(v) for p, a, v in zip(table.parameter, table.axis, table.value, strict=True)}
    out = {}
    for name in ALL_PARAMETERS:
        out[name] = np.array([given.get((name, axis), np.nan) for axis in (1, 2, 3)])
        if overrides and name in overrides:
            out[name] = np.asarray(overrides[name], float)
    return out


def drive_draws(table: pd.DataFrame, n: int, rng: np.random.Generator) -> list[dict[str, np.ndarray]]:
    """:func:`drawn_parameters` a draw at a time: ``{parameter: (3,)}`` each."""
    x = drawn_parameters(table, n, rng)
    return [{name: x[i, j] for j, name in enumerate(PARAMETERS)} for i in range(n)]


def drawn_parameters(table: pd.DataFrame, n: int, rng: np.random.Generator) -> np.ndarray:
    """``n`` draws of the four parameters of a drive or pooled table, (n, parameter, axis) in
    :data:`PARAMETERS` order, each normal about its value
    with the standard deviation sqrt(se^2 + spread^2), folded back at the physical range's bounds:
    se the larger side of its 95 % interval / 1.96 (one-sided at a bound: its width), spread the
    pooled table's between-session standard deviation (0 for one session's table): the value another
    session of the same drive may have. Parameters without an interval stay at their value."""
    base = drive_values(table)
    sd = np.zeros((len(PARAMETERS), 3))  # per parameter and axis
    spread = table["spread"] if "spread" in table else np.zeros(len(table))
    first = ~table.duplicated(["parameter", "axis"]).to_numpy()  # a row per parameter and axis
    columns = (table.parameter, table.axis, table.value, table.ci_low, table.ci_high, spread)
    for name, a, value, low, high, s in zip(*(np.asarray(c)[first] for c in columns), strict=True):
        if name in PARAMETERS and int(a) in (1, 2, 3):
            se = max(float(high) - float(value), float(value) - float(low)) / Z95
            sd[PARAMETERS.index(name), int(a) - 1] = np.sqrt(np.nan_to_num(se) ** 2 + np.nan_to_num(float(s)) ** 2)
    # (n, parameter, axis): the same stream as a draw at a time, parameter by parameter
    x = np.stack([base[name] for name in PARAMETERS]) + sd * rng.standard_normal((n, len(PARAMETERS), 3))
    lo, hi = (np.array([RANGES[name][i] for name in PARAMETERS])[:, None] for i in (0, 1))
    x = np.where(x < lo, 2 * lo - x, x)  # folded at the bounds: no mass piled on them
    return np.clip(np.where(x > hi, 2 * hi - x, x), lo, hi)


def stacked_drive_train_draws(
    table: pd.DataFrame,
    n: int,
    rng: np.random.Generator,
    overrides: dict | None = None,
    speed: float | np.ndarray = COULOMB_SPEED,
):
    """:func:`drive_train_draws` as one :class:`pipeline.model.drive.DriveTrain` whose four drawn
    parameters are (n, 1, 3), draw by draw against a signal's (T, 3) (the same values, drawn from
    the same stream: a draw at a time is draw ``i`` of this), the others (3,): a model's totals
    over every draw are then one array operation."""
    from ..model.drive import DriveTrain

    values = drive_values(table, overrides)
    fixed = {k: np.asarray(v, float) for k, v in (overrides or {}).items()}
    x = drawn_parameters(table, n, rng)
    stacked = {name: x[:, j, None, :] for j, name in enumerate(PARAMETERS)}
    train = DriveTrain.from_values({**values, **stacked, **fixed}, speed=speed)
    shape = (n, 1, 3)  # a drawn parameter the config holds: its value in every draw
    return replace(train, **{name: np.broadcast_to(getattr(train, name), shape) for name in PARAMETERS})


def drive_train_draws(
    table: pd.DataFrame,
    n: int,
    rng: np.random.Generator,
    overrides: dict | None = None,
    copper=None,
    speed: float | np.ndarray = COULOMB_SPEED,
) -> list:
    """``n`` drive trains (:class:`pipeline.model.drive.DriveTrain`) of :func:`drive_draws`: the
    drawn four parameters, the table's smoothing and dither, the config's ``overrides`` held."""
    from ..model.drive import DriveTrain

    values = drive_values(table, overrides)
    fixed = {k: np.asarray(v, float) for k, v in (overrides or {}).items()}
    return [
        DriveTrain.from_values({**values, **draw, **fixed}, copper=copper, speed=speed)
        for draw in drive_draws(table, n, rng)
    ]

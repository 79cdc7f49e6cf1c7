"""Like with like: every optimum and every comparison architecture of a trajectory under every
objective's measure, each energy with the interval the losses' uncertainty gives it, and what the
optimum of that measure saves against it (``comparison.parquet``).

The intervals come from paired draws of the pooled losses (:func:`pipeline.analysis.identify.
drive_train_draws`): draw k is the same drive train for every architecture, so a saving's interval
is that of the difference, not of two independent energies. The links' own measure (mechanical,
Σ∫|τθ̇|, Eq. 16 absolute) has no loss parameter: its interval is its value.
"""

from __future__ import annotations

from collections.abc import Mapping, Sequence

import numpy as np
import pandas as pd

from .designs import wrap

COLUMNS = (
    "architecture",
    "alpha1",
    "alpha2",
    "measure",
    "energy",
    "energy_low",
    "energy_high",
    "saving",
    "saving_low",
    "saving_high",
)
UNITS = {
    "alpha1": "rad",
    "alpha2": "rad",
    "energy": "J",
    "energy_low": "J",
    "energy_high": "J",
    "saving": "%",
    "saving_low": "%",
    "saving_high": "%",
}
#: the percentiles of an interval
PERCENTILES = (2.5, 97.5)


def same_architecture(a, b) -> bool:
    """Two architectures at the same angles (to 1e-9 rad, across the ±π seam too)."""
    return bool(np.all(np.abs(wrap(np.asarray(a, float) - np.asarray(b, float))) < 1e-9))


def architectures(candidates: Sequence[tuple[str, float, float]]) -> list[tuple[str, float, float]]:
    """The rows to compare, once each, in order (the optima first, then the orthogonal arm and the
    sessions' architectures): one at the angles of one before it joins that row's name ("optimum
    of drive = session x") instead of making a row of its own."""
    rows: list[list] = []
    for name, a1, a2 in candidates:
        row = next((r for r in rows if same_architecture((a1, a2), r[1:])), None)
        if row is None:
            rows.append([name, float(a1), float(a2)])
        else:
            row[0] = f"{row[0]} = {name}"
    return [tuple(r) for r in rows]


def _interval(values: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """The :data:`PERCENTILES` over the draws (axis 0) per column; NaN where a column has none."""
    out = np.full((2, values.shape[1]), np.nan)
    ok = np.isfinite(values).any(axis=0)
    if ok.any():
        out[:, ok] = np.nanpercentile(values[:, ok], PERCENTILES, axis=0)
    return out[0], out[1]


def comparison_table(
    energies: Mapping[str, object],
    rows: Sequence[tuple[str, float, float]],
    best: Mapping[str, tuple[float, float] | None],
    draws: Sequence[object],
) -> pd.DataFrame:
    """``comparison.parquet``: ``energies`` maps each measure's name to its
    :class:`~pipeline.analysis.sweep.ComputedEnergy`; ``rows`` are the (name, α1, α2) to compare;
    ``best`` maps each measure to its optimum's angles (None: no feasible optimum, no
    saving); ``draws`` are drive trains of the
    losses (paired: one draw serves every architecture). Per measure and architecture: the energy
    a cycle with its 95 % interval, and the optimum's saving against it [% of its energy] with the
    interval of that paired difference."""
    names = [r[0] for r in rows]
    a1 = np.array([r[1] for r in rows])
    a2 = np.array([r[2] for r in rows])
    out = []
    for measure, ce in energies.items():
        point = np.asarray(ce(a1, a2).energy, float)
        k = next(
            (
                i
                for i, r in enumerate(rows)
                if best.get(measure) is not None and same_architecture(best[measure], r[1:])
            ),
            None,
        )
        if ce.measure.startswith(("drive", "electrical")) and draws:
            drawn = ce.under_drives(list(draws), a1, a2)  # (draws, rows), each row's path followed once
        else:
            drawn = point[None, :]  # no loss parameter: the draws change nothing
        nan = np.full_like(point, np.nan)
        with np.errstate(invalid="ignore", divide="ignore"):
            saving = 100.0 * (drawn - drawn[:, [k]]) / drawn if k is not None else np.full_like(drawn, np.nan)
            s_point = 100.0 * (point - point[k]) / point if k is not None else nan
        e_lo, e_hi = _interval(drawn)
        s_lo, s_hi = _interval(saving)
        for i, name in enumerate(names):
            feasible = np.isfinite(point[i])
            cells = (point[i], e_lo[i], e_hi[i], s_point[i], s_lo[i], s_hi[i])
            out.append(
                {
                    "architecture": name,
                    "alpha1": a1[i],
                    "alpha2": a2[i],
                    "measure": measure,
                    **dict(zip(COLUMNS[4:], (c if feasible else np.nan for c in cells))),
                }
            )
    return pd.DataFrame(out, columns=list(COLUMNS))


def with_energy_intervals(table: pd.DataFrame, compared: pd.DataFrame, optima: Mapping) -> pd.DataFrame:
    """de.parquet's searches with ``energy_ci_low``/``energy_ci_high``: each domain optimum's
    interval is its own measure's row of the comparison (``optima``: objective -> angles); NaN for
    the other searches."""
    own = {
        r.measure: (r.energy_low, r.energy_high)
        for r in compared.itertuples()
        if r.measure in optima and same_architecture(optima[r.measure], (r.alpha1, r.alpha2))
    }
    domain = (table.start == "domain").to_numpy()
    pairs = [own.get(o, (np.nan, np.nan)) if d else (np.nan, np.nan) for o, d in zip(table.objective, domain)]
    return table.assign(energy_ci_low=[p[0] for p in pairs], energy_ci_high=[p[1] for p in pairs])


def energies_of(references: Sequence[tuple[str, float, float]], compared: pd.DataFrame) -> list[dict]:
    """Each reference architecture (name, α1, α2) with its energy under every measure of the
    comparison: [{"name", "alpha": [α1, α2], "energy": {measure: J}}]."""
    return [
        {
            "name": name,
            "alpha": [a1, a2],
            "energy": {
                r.measure: float(r.energy)
                for r in compared.itertuples()
                if same_architecture((a1, a2), (r.alpha1, r.alpha2))
            },
        }
        for name, a1, a2 in references
    ]

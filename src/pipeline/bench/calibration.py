"""``pipeline bench calibration``: simulation-based calibration of the drive identification.

Each case is a session of :mod:`pipeline.bench.family` (random motions of nine families, losses
across their physical ranges in four classes, three sensor grades, a Stribeck term in some, random
architectures; none of the rig's code), run through the signal stages in memory
(:func:`pipeline.signals.accuracy.process_session`), the model of its declared joint program and
:func:`pipeline.analysis.identify.identify`. Per parameter and axis the identified 95 % interval
is checked against the generator's truth. The table gives, per parameter (and per class of a
case), the share of identified intervals that hold the truth with its 95 % Clopper-Pearson band,
the share of values not identifiable, the share of every interval given (identified or not) that
holds the truth, and the median width relative to the truth. Stribeck cases, whose friction law
the model does not have, are counted apart.

The seeds are the bench's own (:data:`SEED`), apart from the tests' fixtures.
"""

from __future__ import annotations

import sys
import tempfile
from concurrent.futures import ProcessPoolExecutor
from pathlib import Path

import numpy as np
import pandas as pd

#: the family's seed for the bench (the tests draw their cases from other seeds)
SEED = 370037
#: the parameters with a truth
PARAMETERS = ("rotor_inertia", "coulomb", "viscous", "efficiency", "coulomb_speed")


def run_case(config: dict, seed: int, index: int) -> list[dict]:
    """The rows of one case: per axis and parameter its truth, the identified value and interval."""
    from ..analysis.curves import model_curves
    from ..analysis.identify import identify
    from ..model import Robot
    from ..motion.planned import planned_motion
    from ..signals.accuracy import process_session
    from .family import draw_case, write_case

    case = draw_case(seed, index)
    base = {
        "case": index,
        "motion": case.motion,
        "sensor": case.sensor,
        "losses": case.losses,
        "stribeck": bool(case.stribeck),
    }
    with tempfile.TemporaryDirectory(prefix="r3e-cal-") as tmp:
        made = write_case(case, Path(tmp), config)
        cfg = {**config, "trajectories": {**config["trajectories"], "program": made["trajectory"]}}
        folder = Path(tmp) / "raw" / case.name
        try:
            result = process_session(cfg, folder, cfg["signal"]["interpolation"])
            session = result["session"]
            robot = Robot.from_config(session.robot_config(cfg["robot"]))
            step = 1.0 / cfg["signal"]["resample_hz"]
            model = model_curves(robot, *planned_motion("program", made["trajectory"], step, robot))
            d = cfg["drive"]
            table = identify(
                result["synced"], model, robot, d["coulomb_speed"], d["max_vif"], list(result["parsed"].values())
            )
        except Exception as exc:  # a case the signal stages refuse is counted, not hidden
            return [{**base, "axis": 0, "parameter": "", "error": f"{type(exc).__name__}: {exc}"[:200]}]
    rows = []
    truth = made["truth"]
    for r in table[table.parameter.isin(PARAMETERS)].itertuples():
        true = float(np.asarray(truth[r.parameter])[r.axis - 1])
        if r.parameter == "coulomb_speed" and float(np.asarray(truth["coulomb"])[r.axis - 1]) <= 0.0:
            continue  # no Coulomb friction: its smoothing has no truth
        given = bool(np.isfinite(r.ci_low) and np.isfinite(r.ci_high))
        rows.append(
            {
                **base,
                "axis": int(r.axis),
                "parameter": r.parameter,
                "true": true,
                "value": float(r.value),
                "ci_low": float(r.ci_low),
                "ci_high": float(r.ci_high),
                "identifiable": bool(r.identifiable),
                "given": given,
                "holds": bool(given and r.ci_low <= true <= r.ci_high),
                "zero_width": bool(given and r.ci_high - r.ci_low <= 1e-12 * max(abs(true), 1e-12)),
                "reason": r.reason,
                "error": "",
            }
        )
    return rows


def calibrate(config: dict, cases: int, seed: int = SEED, jobs: int = 2) -> pd.DataFrame:
    """Every case's rows (:func:`run_case`), ``jobs`` cases at a time."""
    with ProcessPoolExecutor(max_workers=max(1, jobs)) as pool:
        parts = pool.map(run_case, [config] * cases, [seed] * cases, range(cases))
        return pd.DataFrame([row for part in parts for row in part])


def clopper_pearson(k: int, n: int) -> tuple[float, float]:
    """The 95 % Clopper-Pearson band of a share k / n."""
    from scipy.stats import beta

    low = float(beta.ppf(0.025, k, n - k + 1)) if k > 0 else 0.0
    high = float(beta.ppf(0.975, k + 1, n - k)) if k < n else 1.0
    return low, high


def summary(rows: pd.DataFrame, by: str | None = None) -> pd.DataFrame:
    """Per parameter (and per ``by``, a case's class): values, the share of identified intervals
    holding the truth with its band, the share not identifiable, the share of every interval given
    holding it, zero-width intervals, and the median width of the identified intervals over the truth."""
    ok = rows[rows.parameter != ""]
    keys = ["parameter"] + ([by] if by else [])
    out = []
    for key, d in ok.groupby(keys, sort=False):
        key = key if isinstance(key, tuple) else (key,)
        ident = d[d.identifiable]
        k, n = int(ident.holds.sum()), len(ident)
        low, high = clopper_pearson(k, n) if n else (np.nan, np.nan)
        given = d[d.given]
        width = (ident.ci_high - ident.ci_low) / ident.true.abs().where(ident.true.abs() > 0)
        out.append(
            {
                **dict(zip(keys, key, strict=True)),
                "values": len(d),
                "identified": n,
                "coverage": k / n if n else np.nan,
                "band_low": low,
                "band_high": high,
                "not_identifiable": 1.0 - n / len(d),
                "given_coverage": float(given.holds.mean()) if len(given) else np.nan,
                "zero_width": int(d.zero_width.sum()),
                "median_width": float(width.median()) if width.notna().any() else np.nan,
            }
        )
    order = {p: i for i, p in enumerate(PARAMETERS)}
    frame = pd.DataFrame(out)
    if frame.empty:
        return frame
    return frame.sort_values(keys, key=lambda c: c.map(order) if c.name == "parameter" else c, kind="stable")


def run(
    config_path: str, cases: int = 200, seed: int = SEED, jobs: int = 2, rows_csv: str | None = None, out=sys.stdout
) -> dict:
    """Run the calibration and print its tables (``rows_csv``: every case's rows written there too);
    returns the rows and the summaries."""
    from ..io.config import load_config

    config = load_config(config_path)
    rows = calibrate(config, cases, seed, jobs)
    if rows_csv:
        rows.to_csv(rows_csv, index=False)
    errors = rows[rows.get("error", pd.Series(dtype=str)).fillna("") != ""] if "error" in rows else rows.iloc[:0]
    usual = rows[(rows.parameter != "") & ~rows.stribeck]
    figures = {
        "cases": cases,
        "seed": seed,
        "failed": errors,
        "overall": summary(usual),
        "by": {c: summary(usual, c) for c in ("motion", "sensor", "losses")},
        "stribeck": summary(rows[(rows.parameter != "") & rows.stribeck]),
        "rows": rows,
    }
    w = out.write
    w(f"calibration: {cases} cases of pipeline.bench.family (seed {seed}), {len(errors)} refused by the stages\n")
    for _, e in errors.iterrows():
        w(f"  case {e.case} ({e.motion}, {e.sensor}): {e.error}\n")
    with pd.option_context("display.width", 200, "display.max_columns", 20):
        w(figures["overall"].to_string(index=False, float_format=lambda x: f"{x:.3g}") + "\n")
        for c, t in figures["by"].items():
            w(f"\nby {c}:\n" + t.to_string(index=False, float_format=lambda x: f"{x:.3g}") + "\n")
        w("\nStribeck friction (not in the model):\n")
        w(figures["stribeck"].to_string(index=False, float_format=lambda x: f"{x:.3g}") + "\n")
    return figures


def _cells(r) -> list[str]:
    pct = lambda x: "–" if not np.isfinite(x) else f"{100 * x:.0f} %"  # noqa: E731
    band = "–" if not r.identified else f"{100 * r.band_low:.0f}–{100 * r.band_high:.0f} %"
    width = "–" if not np.isfinite(r.median_width) else f"{r.median_width:.2g}"
    return [pct(r.coverage), band, str(r.identified), pct(r.not_identifiable), pct(r.given_coverage), width]


def markdown_table(figures: dict) -> str:
    """The docs' block: per parameter over the family (Stribeck cases apart), then per class."""
    from .markdown import table

    head = ["identified intervals holding the truth", "95 % band", "identified", "not identifiable"]
    head += ["every interval given holding it", "median width / truth"]
    parts = [
        f"{figures['cases']} cases (seed {figures['seed']}), {len(figures['failed'])} refused by the signal stages. "
        "Without the Stribeck cases:",
        "",
        table(["parameter", *head], [[r.parameter, *_cells(r)] for r in figures["overall"].itertuples()]),
    ]
    for c, t in figures["by"].items():
        rows = [[r.parameter, getattr(r, c), *_cells(r)] for r in t.itertuples()]
        parts += ["", f"By {c}:", "", table(["parameter", c, *head], rows)]
    rows = [[r.parameter, *_cells(r)] for r in figures["stribeck"].itertuples()]
    parts += [
        "",
        "With a Stribeck term (a friction law the model does not have):",
        "",
        table(["parameter", *head], rows),
    ]
    return "\n".join(parts)

"""The report stage: ``reports/index.html``, self-contained (figures embedded as data URIs), Jinja2.

Sections: a headline box (per trajectory the least-energy architecture of each objective, its
energy with the interval the losses' uncertainty gives it, what it saves against the sessions'
architectures and the config's); one summary table over every session (measured |E| with its 95 %
interval, the model's error without and with the drive train); setup; per session, folded,
Table V, raw and per-cycle curves (Fig. 4/5), model against experiment with MSE (Fig. 12/13),
the energy over the cycles and the identified drive train; the two fixed architectures (Table VI,
Fig. 14-16); per trajectory the landscape with the DE optima (Fig. 17/18) and the optimum table
beside the paper's values; accuracy against the rig's truth where a truth exists; versions and config.
"""

from __future__ import annotations

import json
import platform
from collections.abc import Mapping
from importlib.metadata import PackageNotFoundError, version
from pathlib import Path

import numpy as np
import pandas as pd
import yaml
from jinja2 import Environment, PackageLoader, select_autoescape
from markupsafe import Markup

from ..analysis.comparison import architectures
from ..analysis.curves import model_curves
from ..analysis.sweep import ComputedEnergy
from ..errors import unexpected
from ..io.atomic import write_text_atomic
from ..io.parquet import read_metadata
from ..model import Robot
from ..model.path import follow_path
from ..motion.trajectory import build_trajectory
from .names import caption_html
from .render import FigureWriter

PAPER = {
    "optimum": {
        "table_i": {"alpha1": -1.3925, "alpha2": 3.0287, "seconds": 7741.8},
        "pick_and_place": {"alpha1": -1.4302, "alpha2": 3.3581, "seconds": 14134.1},
    },
    "mse": {"velocity_2": 0.34, "velocity_3": 0.1, "energy_2": 1e-5},
    "table_vi_percent": 7.5,
}
#: the config sections the report reads (and shows whole at its end)
SECTIONS = ("simulate", "robot", "trajectories", "path", "sweep", "drive", "rig", "signal")
#: the figure kinds of the page, each with its caption (report/captions/{kind}.rst)
FIGURE_KINDS = ("raw", "cycles", "fig12", "fig13", "fig14", "fig15", "fig16", "fig17")
#: de.parquet's columns that bound a DE's search (a cell of Fig. 18)
CELL_BOUNDS = ("alpha1_lo", "alpha1_hi", "alpha2_lo", "alpha2_hi")
PACKAGES = ("r3energy", "numpy", "scipy", "pandas", "pyarrow", "numba", "matplotlib", "jinja2", "snakemake")


def _version(name: str) -> str:
    try:
        return version(name)
    except PackageNotFoundError:
        return "not installed"


def _table_v(energy: pd.DataFrame, period: float) -> list[dict]:
    e = energy[energy.method == "resampled"]
    rows = []
    for (run, cycle), g in e.groupby(["run", "cycle"]):
        row = {"run": run, "cycle": int(cycle)}
        for r in g.itertuples():
            row[f"E{r.axis}"] = r.energy_abs
            row[f"P{r.axis}"] = r.energy_abs / period
        raw = energy[(energy.method == "eq17_raw") & (energy.run == run) & (energy.cycle == cycle)]
        row["raw"] = {int(r.axis): r.energy_abs for r in raw.itertuples()}
        rows.append(row)
    return rows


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


def _fmt(x, n: int = 4) -> str:
    """A number to ``n`` significant digits; none or NaN: empty."""
    return "" if x is None or (isinstance(x, float) and np.isnan(x)) else f"{x:.{n}g}"


def _with_drive(model: pd.DataFrame, values: dict | None, axis: int) -> pd.DataFrame | None:
    """Fig. 13's drive-model curves of ``axis``: the model's energies through the drive train the
    validation used (its metadata's ``drive`` values), or None for a validation without them."""
    if not values:
        return None
    from ..analysis.validation import model_curves_with_drive
    from ..model.drive import DriveTrain

    curves = model_curves_with_drive(model, DriveTrain.from_values({k: np.asarray(v) for k, v in values.items()}))
    return curves[["phase", f"energy_{axis}", f"energy_abs_{axis}"]]


def _deg(radians) -> str:
    """An angle [rad] in degrees, to 0.1°."""
    return f"{np.rad2deg(radians):.1f}°"


def _band(low, high) -> str:
    """`` [low, high]`` of an interval; none or NaN: empty."""
    return "" if not (_fmt(low) and _fmt(high)) else f" [{_fmt(low)}, {_fmt(high)}]"


def _summary_row(name: str, trajectory: str, alpha, summary: pd.DataFrame, validation: pd.DataFrame, drive) -> dict:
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


#: the headline's tables, one per measure, the energy the motors draw first
MEASURE_TITLES = {
    "drive": "Energy the motors draw a cycle, through the identified drive train",
    "electrical": "Energy drawn from the supply a cycle, the windings' copper loss included",
    "mechanical": "The links' mechanical energy Σ∫|τθ̇| a cycle: the paper's measure, without the drive train",
    "absolute": "The links' absolute energy Σ∫|τθ̇| a cycle (Eq. 16)",
    "signed": "The links' signed energy Σ∫τθ̇ a cycle (Eq. 16)",
    "motoring": "The links' motoring energy Σ∫(τθ̇)⁺ a cycle",
}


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


def validation_tables(validation: pd.DataFrame) -> dict[str, list[dict]]:
    """A session's validation as the report's tables, one measure each: the MSE of every quantity
    against the mean measured cycle, and per energy the cycle totals with the relative error in
    per cent (None where a signed energy is near zero against the axis's |E|: :data:`NEAR_ZERO`)."""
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
                "model_words": MODELS.get(r["model"], r["model"]),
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


def _headline(trajectory: str, de: pd.DataFrame, meta: dict, comparison: pd.DataFrame, misses: list[dict]) -> dict:
    """One task's headline: per measure (the energy the motors draw first) every optimum and
    comparison architecture with its energy and what that measure's optimum saves against it,
    each with its interval (comparison.parquet); how far each model misses the task's sessions;
    the designs the optima form, with their tolerance regions, and the symmetries found."""
    order = sorted(
        comparison.measure.unique(), key=lambda m: list(MEASURE_TITLES).index(m) if m in MEASURE_TITLES else 99
    )
    tables = [
        {
            "measure": m,
            "title": MEASURE_TITLES.get(m, m),
            "rows": comparison[comparison.measure == m].to_dict("records"),
        }
        for m in order
    ]
    domain = de[de.start == "domain"]
    designs = []
    for d in sorted(set(domain.design) - {0}):
        members = de[de.design == d]
        designs.append(
            {
                "design": int(d),
                "optima": domain[domain.design == d].to_dict("records"),
                "members": members.to_dict("records"),
            }
        )
    others = sorted(set(de.design) - set(domain.design) - {0})
    return {
        "trajectory": trajectory,
        "tables": tables,
        "misses": misses,
        "designs": designs,
        "other_designs": len(others),
        "symmetries": meta.get("symmetries", {}),
        "skipped": meta.get("skipped", {}),
        "drive": meta.get("drive", {}),
        "robot_id": meta.get("robot_id", ""),
        "loss_sessions": meta.get("loss_sessions", []),
    }


def plain(value):
    """A config (any nested mappings and sequences) as plain dicts and lists, for YAML and JSON."""
    if isinstance(value, Mapping):
        return {str(k): plain(v) for k, v in value.items()}
    if isinstance(value, (list, tuple)):
        return [plain(v) for v in value]
    return value


def build_report(
    config: Mapping,
    sessions: dict[str, dict],
    sweeps: dict[str, dict],
    out_html: Path,
    fig_dir: Path,
    accuracy: dict[str, dict] | None = None,
    refused: dict[str, str] | None = None,
    figures: FigureWriter | None = None,
    unmodelled: dict[str, dict] | None = None,
    simulated: set[str] | None = None,
) -> dict[str, str]:
    """Write the report: ``sessions`` maps each session to its files (``energy``, ``power``,
    ``model``, ``validation``, ``synced``, ``offsets`` and ``runs``: per run ``parsed``,
    ``resampled``, ``cycle_table``); ``sweeps`` each trajectory to ``landscape``, ``de``, ``timing``.
    ``config``: the sections robot, trajectories, sweep and path. ``figures``: who draws the
    figures (:class:`~pipeline.report.render.FigureWriter`; by default this process). ``unmodelled``:
    the sessions whose energy stands but whose model was refused (``reason``, ``energy_summary``):
    their measured |E| in the summary table, the reason beside it. ``simulated``: the sessions the
    simulated rig made (every other one is measured; the report says which is which). Returns the
    refused sessions with their reasons: those given, and any whose part of the report met a bug."""
    writer = figures or FigureWriter()
    draw = writer.draw
    config = plain({k: config[k] for k in SECTIONS if k in config})  # what the page shows: all of it
    trajectories = list(sweeps)
    fig_dir = Path(fig_dir)
    fig_dir.mkdir(parents=True, exist_ok=True)
    env = Environment(
        loader=PackageLoader("pipeline.report", "templates"), autoescape=select_autoescape(["html", "j2"])
    )
    ctx: dict = {"sessions": [], "trajectories": [], "paper": PAPER, "accuracy": accuracy or {}}
    ctx.update(summary=[], headline=[], refused=dict(sorted((refused or {}).items())))
    robot = Robot.from_config(config["robot"])
    drives: dict[str, dict[str, pd.DataFrame]] = {}  # per robot, per session
    validations: dict[str, tuple[str, pd.DataFrame]] = {}  # per session: its trajectory, validation

    def add_session(s: str, files: dict) -> None:
        energy = pd.read_parquet(files["energy"])
        power = pd.read_parquet(files["power"])
        model = pd.read_parquet(files["model"])
        validation = pd.read_parquet(files["validation"])
        summary = pd.read_parquet(files["energy_summary"])
        validation_meta = read_metadata(files["validation"])["params"]  # whose losses, and their values
        drive = pd.read_parquet(files["drive"])
        robot_id = read_metadata(files["drive"])["params"].get("robot_id", "lab")
        drives.setdefault(robot_id, {})[s] = drive
        synced = pd.read_parquet(files["synced"])
        meta = read_metadata(files["model"])["params"]
        validations[s] = (meta["trajectory"], validation)
        period = float(config["trajectories"][meta["trajectory"]]["cycle"])
        run_files = files["runs"]
        runs = sorted(run_files)
        show = next(
            (r for r in runs if {"velocity_2", "torque_2"} <= set(pd.read_parquet(run_files[r]["parsed"]).columns)),
            runs[0],
        )
        parsed = pd.read_parquet(run_files[show]["parsed"])
        table = pd.read_parquet(run_files[show]["cycle_table"])
        resampling = read_metadata(run_files[show]["resampled"])["params"]
        offsets = pd.read_parquet(files["offsets"])
        signal_note = {
            "rate_hz": resampling["rate_hz"],
            "method": resampling["method"],
            "max_gap_ms": resampling["max_gap_ms"],
            "delays_ms": resampling["delays_ms"],
            "aligned_on": offsets.aligned_on.iloc[0],
            "offsets_ms": {r.run: 1000.0 * r.offset_s for r in offsets.itertuples() if np.isfinite(r.offset_s)},
            "left_out": {  # each run without a complete cycle, and why
                r.run: read_metadata(run_files[r.run]["cycle_table"])["params"].get("left_out", "no complete cycle")
                for r in offsets.itertuples()
                if not np.isfinite(r.offset_s) and r.run in run_files
            },
        }
        rigid = validation[validation.model == "rigid"]
        vel_mse = {int(r.axis): r.mse for r in rigid[rigid.quantity == "velocity"].itertuples()}
        en_mse = {r.quantity: r.mse for r in rigid[(rigid.axis == 2) & (rigid.quantity != "velocity")].itertuples()}
        row = _summary_row(s, meta["trajectory"], meta["alpha"], summary, validation, drive)
        ctx["summary"].append({**row, "source": "simulated" if s in (simulated or ()) else "measured"})
        figs = {
            "raw": draw(
                "raw_run", parsed, table, 2, f"{s}: {show}, raw logged samples, axis 2", path=fig_dir / f"raw_{s}.png"
            ),
            "cycles": draw(
                "cycles_overlay", synced, show, 2, f"{s}: {show} on the cycle clock", path=fig_dir / f"cycles_{s}.png"
            ),
            "fig12": draw(
                "model_vs_experiment_velocity", model, synced, vel_mse, f"{s}: Fig. 12", path=fig_dir / f"fig12_{s}.png"
            ),
            "fig13": draw(
                "model_vs_experiment_energy",
                model,
                power,
                en_mse,
                2,
                f"{s}: Fig. 13",
                _with_drive(model, validation_meta.get("drive"), 2),
                path=fig_dir / f"fig13_{s}.png",
            ),
        }
        ctx["sessions"].append(
            {
                "name": s,
                "source": "simulated" if s in (simulated or ()) else "measured",
                "trajectory": meta["trajectory"],
                "alpha": meta["alpha"],
                "runs": runs,
                "shown_run": show,
                "signal": signal_note,
                "table_v": _table_v(energy, period),
                "validation": validation_tables(validation),
                "validation_source": validation_meta.get("drive_from", ""),
                "drive": drive.to_dict("records"),
                "energy_summary": summary.to_dict("records"),
                "figs": figs,
            }
        )

    for s, files in sessions.items():
        try:
            add_session(s, files)
        except Exception as exc:  # a bug in one session's part: that session is listed, the report goes on
            ctx["summary"] = [row for row in ctx["summary"] if row.get("name") != s]
            ctx["sessions"] = [entry for entry in ctx["sessions"] if entry["name"] != s]
            validations.pop(s, None)
            for per_robot in drives.values():
                per_robot.pop(s, None)
            ctx["refused"][s] = unexpected("report", exc, f"session {s}")
    for s, u in sorted((unmodelled or {}).items()):  # measured, not modelled: the summary's rows only
        params = read_metadata(u["energy_summary"]).get("params", {})
        row = _summary_row(
            s, params.get("trajectory", ""), params.get("alpha", [np.nan, np.nan]),
            pd.read_parquet(u["energy_summary"]), pd.DataFrame(columns=["quantity", "model", "axis", "rel_error"]),
            pd.DataFrame(columns=["identifiable"]),
        )  # fmt: skip
        source = "simulated" if s in (simulated or ()) else "measured"
        ctx["summary"].append({**row, "unmodelled": u["reason"], "source": source})
    # Table VI architectures on the Table I trajectory (Fig. 14-16)
    compare = config["sweep"]["compare"]
    ref_traj = "table_i" if "table_i" in config["trajectories"] else trajectories[0]
    traj = build_trajectory(ref_traj, config["trajectories"][ref_traj], robot)
    curves = {}
    # Figs. 14-16 are the link's torques and powers: the branch of least link energy (a drive or
    # electrical objective's needs the losses, which these figures do not draw)
    objective = config["sweep"]["objective"]
    link_objective = "mechanical" if objective in ("drive", "electrical") else objective
    for a1, a2 in compare:
        arch = robot.with_alpha(a1, a2)
        ev = ComputedEnergy(robot, traj, link_objective, config["path"]["max_step"], config["path"]["min_condition"])(
            a1, a2
        )
        if not ev.feasible:
            continue
        res = follow_path(
            arch,
            traj.p,
            traj.v,
            traj.a,
            branch=int(ev.branch),
            max_step=config["path"]["max_step"],
            t=traj.t,
            min_condition=config["path"]["min_condition"],
        )
        curves[f"alpha = ({a1:g}, {a2:g})"] = model_curves(arch, traj.t, res.q, res.qd, res.qdd)
    ctx["compare_trajectory"] = ref_traj
    ctx["figs"] = {
        k: draw("two_architectures", curves, k, path=fig_dir / f"{k}.png") for k in ("fig14", "fig15", "fig16")
    }
    ctx["pooled_losses"] = [  # one table per robot: two robots are two drive trains
        {"robot": r, "sessions": sorted(tables), "rows": pooled_losses(list(tables.values()))}
        for r, tables in sorted(drives.items())
    ]
    for t, files in sweeps.items():
        land = pd.read_parquet(files["landscape"])
        de = pd.read_parquet(files["de"])
        meta = read_metadata(files["de"])["params"]
        # the figure's columns only: the optimum's interval follows the sessions' losses, the
        # figure does not (kept while the landscape and the optima stand: report.figure_cache)
        first = de.loc[de.objective == de.objective.iloc[0], ["start", "alpha1", "alpha2", "design", *CELL_BOUNDS]]
        marks = architectures([(r["name"], *r["alpha"]) for r in meta.get("references", [])])  # each place once
        fig17 = draw(
            "landscape",
            land,
            first,
            f"{t}: cycle energy over the architectures",
            marks,
            path=fig_dir / f"fig17_{t}.png",
        )
        comparison = pd.read_parquet(files["comparison"])
        misses = model_misses({s: v for s, (traj_, v) in validations.items() if traj_ == t})
        ctx["headline"].append(_headline(t, de, meta, comparison, misses))
        primary = de[de.objective == de.objective.iloc[0]]
        best = primary[primary.start == "domain"].iloc[0].to_dict()
        timing = json.loads(Path(files["timing"]).read_text())
        best["seconds"] = timing["de_seconds"].get("domain", float("nan"))
        cells = primary[primary.start != "domain"].to_dict("records")
        for c in cells:
            c["seconds"] = timing["de_seconds"].get(c["start"], float("nan"))
        ctx["trajectories"].append(
            {
                "name": t,
                "kind": config["trajectories"][t]["kind"],
                "fig17": fig17,
                "best": best,
                "cells": cells,
                "feasible": float(land.feasible.mean()),
                "grid": config["sweep"]["grid"],
                "compare": meta["compare"],
                "grid_seconds": timing["grid_seconds"],
                "de_seconds": float(sum(timing["de_seconds"].values())),
                "paper": PAPER["optimum"].get(t),
            }
        )
    ctx["robot"] = config["robot"]
    ctx["trajectory_specs"] = config["trajectories"]
    ctx["versions"] = {"python": platform.python_version(), **{p: _version(p) for p in PACKAGES}}
    ctx["config_yaml"] = yaml.safe_dump(config, sort_keys=False)
    writer.wait()  # every figure written before the page embeds it
    captions = {k: Markup(caption_html(k)) for k in FIGURE_KINDS}  # the captions Snakemake's report shows too
    html = env.get_template("index.html.j2").render(**ctx, fmt=_fmt, band=_band, deg=_deg, captions=captions)
    write_text_atomic(out_html, html)
    return ctx["refused"]

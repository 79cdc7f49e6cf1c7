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
import pyarrow.parquet as pq
import yaml
from jinja2 import Environment, FileSystemBytecodeCache, PackageLoader, select_autoescape
from markupsafe import Markup

from ..analysis import paper
from ..analysis.comparison import architectures
from ..analysis.excitation_advice import advice
from ..errors import unexpected
from ..io.atomic import write_text_atomic
from ..io.parquet import read_metadata
from ..signals.ingest import CUT_OFF
from . import figure_inputs, formatting
from .headline import headline, paper_claims, paper_tables
from .names import CATEGORIES, SESSION_FIGURES, TABLE_VI_FIGURES, caption_html, figure_file
from .render import FigureWriter
from .session_tables import model_misses, pooled_losses, summary_row, table_v, validation_tables

#: the config sections the report reads (and shows whole at its end)
SECTIONS = ("simulate", "robot", "trajectories", "path", "sweep", "drive", "rig", "signal")
#: the figure kinds of the page, each with its caption (report/captions/{kind}.rst)
FIGURE_KINDS = tuple(CATEGORIES)  # a folder each (pipeline.report.names)
#: Fig. 17's colour bar: the measure of each landscape objective
LANDSCAPE_MEASURES = {
    "mechanical": "the links' mechanical energy Σ∫|τθ̇|",
    "absolute": "the links' absolute energy Σ∫|τθ̇|",
    "signed": "the links' signed energy Σ∫τθ̇",
    "motoring": "the links' motoring energy Σ∫(τθ̇)⁺",
    "drive": "the energy the motors draw",
    "electrical": "the energy drawn from the supply",
}
#: de.parquet's columns that bound a DE's search (a cell of Fig. 18)
CELL_BOUNDS = ("alpha1_lo", "alpha1_hi", "alpha2_lo", "alpha2_hi")
PACKAGES = ("r3energy", "numpy", "scipy", "pandas", "pyarrow", "numba", "matplotlib", "jinja2", "snakemake")


def _version(name: str) -> str:
    try:
        return version(name)
    except PackageNotFoundError:
        return "not installed"


def opening(summary: list[dict], headlines: list[dict], config: Mapping, geometry: dict[str, bool]) -> dict:
    """What the page is, for its first lines: how many sessions are simulated and how many
    measured, the robots whose losses the drive objectives use, and whose geometry the model has
    (the config's ``robot``, or per session its session.yaml's own: ``geometry``)."""
    sources = [r.get("source", "measured") for r in summary]
    losses = sorted({h.get("drive", {}).get("source", "") for h in headlines} - {""})
    own = sorted(s for s, given in geometry.items() if given)
    return {
        "simulated": sources.count("simulated"),
        "measured": sources.count("measured"),
        "all_simulated": bool(sources) and all(x == "simulated" for x in sources),
        "losses": losses,
        "own_geometry": own,
        "tasks": [t for t, spec in config.get("trajectories", {}).items() if spec.get("sweep", True)],
    }


def band(low, high) -> str:
    """`` [low – high]`` of an interval (:func:`pipeline.report.formatting.interval`); none: empty."""
    text = formatting.interval(low, high)
    return f" [{text}]" if text else ""


def plain(value):
    """A config (any nested mappings and sequences) as plain dicts and lists, for YAML and JSON."""
    if isinstance(value, Mapping):
        return {str(k): plain(v) for k, v in value.items()}
    if isinstance(value, (list, tuple)):
        return [plain(v) for v in value]
    return value


def session_section(s: str, files: dict, config: Mapping, draw, fig_dir: Path, source: str) -> dict:
    """One session's part of the report from its files (:func:`build_report`'s ``sessions``): its
    line of the summary (``row``), its folded section (``entry``: signal stages, Table V, the
    figures, validation and drive tables), its ``drive`` table and ``robot_id``, its ``trajectory``
    and ``validation``, and whether its session.yaml gives its own geometry (``own_geometry``).
    ``draw``: the figure writer's :meth:`~pipeline.report.render.FigureWriter.draw_files`;
    ``source``: simulated or measured."""
    energy = pd.read_parquet(files["energy"])
    validation = pd.read_parquet(files["validation"])
    summary = pd.read_parquet(files["energy_summary"])
    validation_meta = read_metadata(files["validation"])["params"]  # whose losses, and their values
    drive = pd.read_parquet(files["drive"])
    robot_id = read_metadata(files["drive"])["params"].get("robot_id", "lab")
    meta = read_metadata(files["model"])["params"]
    period = float(config["trajectories"][meta["trajectory"]]["cycle"])
    run_files = files["runs"]
    runs = sorted(run_files)
    shown_run = next(  # the first run that logs axis 2's velocity and torque (its schema read, not its table)
        (r for r in runs if {"velocity_2", "torque_2"} <= set(pq.read_schema(run_files[r]["parsed"]).names)),
        runs[0],
    )
    resampling = read_metadata(run_files[shown_run]["resampled"])["params"]
    offsets = pd.read_parquet(files["offsets"])
    signal_note = {
        "rate_hz": resampling["rate_hz"],
        "method": resampling["method"],
        "max_gap_ms": resampling["max_gap_ms"],
        "delays_ms": resampling["delays_ms"],
        "aligned_on": offsets.aligned_on.iloc[0],
        "offsets_ms": {
            run: 1000.0 * offset
            for run, offset in zip(offsets.run, offsets.offset_s.to_numpy(float), strict=True)
            if np.isfinite(offset)
        },
        "left_out": {  # each run without a complete cycle, and why
            run: read_metadata(run_files[run]["cycle_table"])["params"].get("left_out", "no complete cycle")
            for run, offset in zip(offsets.run, offsets.offset_s.to_numpy(float), strict=True)
            if not np.isfinite(offset) and run in run_files
        },
        "cut_off": {  # each run whose log was cut off mid-line: its complete records kept
            r: note for r in runs if (note := read_metadata(run_files[r]["parsed"])["params"].get(CUT_OFF))
        },
    }
    rigid = validation[validation.model == "rigid"]
    velocity = rigid[rigid.quantity == "velocity"]
    vel_mse = dict(zip(velocity.axis.astype(int).tolist(), velocity.mse.astype(float).tolist(), strict=True))
    axis2 = rigid[(rigid.axis == 2) & (rigid.quantity != "velocity")]
    en_mse = dict(zip(axis2.quantity.tolist(), axis2.mse.astype(float).tolist(), strict=True))
    row = {**summary_row(s, meta["trajectory"], meta["alpha"], summary, validation, drive), "source": source}
    path = {kind: fig_dir / figure_file(kind, s) for kind in SESSION_FIGURES}
    shown = run_files[shown_run]
    # each figure's tables are read only if it is drawn (report.figure_inputs; the cache keys
    # it on the files' bytes): a report of many sessions reads the large tables of the changed ones
    figs = {
        "raw": draw(
            "raw_run", figure_inputs.raw, (shown["parsed"], shown["cycle_table"]),
            f"{s}: {shown_run}, raw logged samples, axis 2", path=path["raw"],
        ),
        "cycles": draw(
            "cycles_overlay", figure_inputs.cycles, (files["synced"],), shown_run,
            f"{s}: {shown_run} on the cycle clock", path=path["cycles"],
        ),
        "velocity_fit": draw(
            "model_vs_experiment_velocity", figure_inputs.velocity_fit, (files["model"], files["synced"]),
            vel_mse, f"{s}: Fig. 12", path=path["velocity_fit"],
        ),
        "axis2_energy": draw(
            "model_vs_experiment_energy", figure_inputs.axis2_energy,
            (files["model"], files["power"], files["drive"]), en_mse, f"{s}: Fig. 13",
            config["drive"].get("parameters") or {}, config["drive"]["coulomb_speed"], path=path["axis2_energy"],
        ),
    }  # fmt: skip
    entry = {
        "name": s,
        "source": source,
        "trajectory": meta["trajectory"],
        "alpha": meta["alpha"],
        "runs": runs,
        "shown_run": shown_run,
        "signal": signal_note,
        "table_v": table_v(energy, period),
        "validation": validation_tables(validation, validation_meta.get("loss_sessions") == [s]),
        "validation_source": validation_meta.get("drive_from", ""),
        "drive": drive.to_dict("records"),
        "energy_summary": summary.to_dict("records"),
        "figs": figs,
    }
    return {
        "row": row,
        "entry": entry,
        "drive": drive,
        "robot_id": robot_id,
        "trajectory": meta["trajectory"],
        "validation": validation,
        "own_geometry": bool(meta.get("robot_own")),
    }


def sweep_section(t: str, files: dict, config: Mapping, draw, fig_dir: Path, validations: dict, ran: dict) -> dict:
    """One task's part of the report from its sweep's files (:func:`build_report`'s ``sweeps``):
    its ``headline`` (:func:`pipeline.report.headline.headline`), its ``entry`` of sections 3 and
    4 (Fig. 14-17, the optimum, the cells' searches, Table VI) and its ``comparison`` table.
    ``validations``: per session its (trajectory, validation table); ``ran``: per session of the
    task its (α1, α2)."""
    land = pd.read_parquet(files["landscape"])
    de = pd.read_parquet(files["de"])
    meta = read_metadata(files["de"])["params"]
    # the figure's columns only: the optimum's interval follows the sessions' losses, the
    # figure does not (kept while the landscape and the optima stand: report.figure_cache)
    first = de.loc[de.objective == de.objective.iloc[0], ["start", "alpha1", "alpha2", "design", *CELL_BOUNDS]]
    marks = architectures([(r["name"], *r["alpha"]) for r in meta.get("references", [])])  # each place once
    landscape_figure = draw(
        "landscape",
        land,
        first,
        f"{t}: cycle energy over the architectures",
        marks,
        LANDSCAPE_MEASURES.get(config["sweep"]["objective"], config["sweep"]["objective"]),
        read_metadata(files["landscape"])["params"].get("task_path"),
        path=fig_dir / figure_file("landscape", t),
    )
    comparison = pd.read_parquet(files["comparison"])
    misses = model_misses({s: v for s, (traj_, v) in validations.items() if traj_ == t})
    spec = config["trajectories"][t]
    cmeta = read_metadata(files["comparison"])["params"]
    top = headline(t, de, meta, comparison, misses, cmeta, spec, ran)
    # Fig. 14-16: Table VI's two architectures on this task, the curves the sweep job wrote
    curves = pd.read_parquet(files["curves"])
    named = {
        f"α = ({a1:g}, {a2:g})": g.sort_values("phase")
        for (a1, a2), g in curves.groupby(["alpha1", "alpha2"], sort=False)
    }
    compare_figs = {k: draw("two_architectures", named, k, path=fig_dir / figure_file(k, t)) for k in TABLE_VI_FIGURES}
    primary = de[de.objective == de.objective.iloc[0]]
    best = primary[primary.start == "domain"].iloc[0].to_dict()
    timing = json.loads(Path(files["timing"]).read_text())
    best["seconds"] = timing["de_seconds"].get("domain", float("nan"))
    cells = primary[primary.start != "domain"].to_dict("records")
    for c in cells:
        c["seconds"] = timing["de_seconds"].get(c["start"], float("nan"))
    entry = {
        "name": t,
        "kind": config["trajectories"][t]["kind"],
        "landscape": landscape_figure,
        "best": best,
        "cells": cells,
        "feasible": float(land.feasible.mean()),
        "grid": [int(land.alpha1.nunique()), int(land.alpha2.nunique())],  # the landscape's own
        "compare": meta["compare"],
        "grid_seconds": timing["grid_seconds"],
        "de_seconds": float(timing["de_all_seconds"]),  # the domain's and the cells' searches, on the wall
        "paper": paper.OPTIMA.get(t),
        "compare_figs": compare_figs,
        "compare_drawn": len(named),
        "table_vi": cmeta.get("table_vi", {}),
    }
    return {"headline": top, "entry": entry, "comparison": comparison}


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
    template_cache: str | Path | None = None,
) -> dict[str, str]:
    """Write the report: ``sessions`` maps each session to its files (``energy``, ``power``,
    ``model``, ``validation``, ``synced``, ``offsets`` and ``runs``: per run ``parsed``,
    ``resampled``, ``cycle_table``); ``sweeps`` each trajectory to ``landscape``, ``de``, ``timing``.
    ``config``: the sections robot, trajectories, sweep and path. ``figures``: who draws the
    figures (:class:`~pipeline.report.render.FigureWriter`; by default this process). ``unmodelled``:
    the sessions whose energy stands but whose model was refused (``reason``, ``energy_summary``):
    their measured |E| in the summary table, the reason beside it. ``simulated``: the sessions the
    simulated rig made (every other one is measured; the report says which is which).
    ``template_cache``: a folder for the page template's compiled form (Jinja2's
    ``FileSystemBytecodeCache``, checked against the template's source), so that a job does not
    compile it again. Returns the refused sessions with their reasons: those given, and any whose
    part of the report met a bug."""
    writer = figures or FigureWriter()
    draw = writer.draw
    config = plain({k: config[k] for k in SECTIONS if k in config})  # what the page shows: all of it
    fig_dir = Path(fig_dir)
    for kind in FIGURE_KINDS:  # a folder per kind (pipeline.report.names.figure_file)
        (fig_dir / kind).mkdir(parents=True, exist_ok=True)
    ctx: dict = {
        "sessions": [],
        "trajectories": [],
        "paper": {"optimum": paper.OPTIMA, "mse": paper.MSE, "table_vi_percent": paper.TABLE_VI_PERCENT},
        "accuracy": accuracy or {},
    }
    ctx.update(summary=[], headline=[], refused=dict(sorted((refused or {}).items())))
    drives: dict[str, dict[str, pd.DataFrame]] = {}  # per robot, per session
    validations: dict[str, tuple[str, pd.DataFrame]] = {}  # per session: its trajectory, validation
    geometry: dict[str, bool] = {}  # per session: whether its session.yaml gives its own geometry

    for s, files in sessions.items():
        try:
            part = session_section(
                s, files, config, writer.draw_files, fig_dir, "simulated" if s in (simulated or ()) else "measured"
            )
        except Exception as exc:  # a bug in one session's part: that session is listed, the report goes on
            ctx["refused"][s] = unexpected("report", exc, f"session {s}")
            continue
        ctx["summary"].append(part["row"])
        ctx["sessions"].append(part["entry"])
        drives.setdefault(part["robot_id"], {})[s] = part["drive"]
        validations[s] = (part["trajectory"], part["validation"])
        geometry[s] = part["own_geometry"]
    for s, u in sorted((unmodelled or {}).items()):  # measured, not modelled: the summary's rows only
        params = read_metadata(u["energy_summary"]).get("params", {})
        row = summary_row(
            s, params.get("trajectory", ""), params.get("alpha", [np.nan, np.nan]),
            pd.read_parquet(u["energy_summary"]), pd.DataFrame(columns=["quantity", "model", "axis", "rel_error"]),
            pd.DataFrame(columns=["identifiable"]),
        )  # fmt: skip
        source = "simulated" if s in (simulated or ()) else "measured"
        ctx["summary"].append({**row, "unmodelled": u["reason"], "source": source})
    ctx["pooled_losses"] = [  # one table per robot: two robots are two drive trains
        {"robot": r, "sessions": sorted(tables), "rows": pooled_losses(list(tables.values()))}
        for r, tables in sorted(drives.items())
    ]
    comparisons: dict[str, pd.DataFrame] = {}
    for t, files in sweeps.items():
        ran = {e["name"]: e["alpha"] for e in ctx["sessions"] if e["trajectory"] == t}
        part = sweep_section(t, files, config, draw, fig_dir, validations, ran)
        ctx["headline"].append(part["headline"])
        ctx["trajectories"].append(part["entry"])
        comparisons[t] = part["comparison"]
    ctx["excitation"] = advice(drives, comparisons)  # when the losses call for an identification program
    ctx["paper_tables"] = paper_tables(comparisons)
    ctx["paper_claims"] = paper_claims(comparisons)
    ctx["opening"] = opening(ctx["summary"], ctx["headline"], config, geometry)
    ctx["robot"] = config["robot"]
    ctx["trajectory_specs"] = config["trajectories"]
    ctx["versions"] = {"python": platform.python_version(), **{p: _version(p) for p in PACKAGES}}
    ctx["config_yaml"] = yaml.safe_dump(config, sort_keys=False)
    writer.wait()  # every figure written before the page embeds it
    write_text_atomic(out_html, page(ctx, template_cache))
    return ctx["refused"]


def page(ctx: dict, template_cache: str | Path | None = None) -> str:
    """The page (templates/index.html.j2) rendered from ``ctx``, with the number formats and the
    figures' captions; the template's compiled form kept in ``template_cache`` if given."""
    compiled = None
    if template_cache is not None:
        Path(template_cache).mkdir(parents=True, exist_ok=True)
        compiled = FileSystemBytecodeCache(str(template_cache))
    env = Environment(
        loader=PackageLoader("pipeline.report", "templates"),
        autoescape=select_autoescape(["html", "j2"]),
        bytecode_cache=compiled,
    )
    captions = {k: Markup(caption_html(k)) for k in FIGURE_KINDS}  # the captions Snakemake's report shows too
    return env.get_template("index.html.j2").render(
        **ctx,
        fmt=formatting.number,
        sig=lambda x, n=4: formatting.number(x, n, keep=True),  # an energy to n significant digits, zeros kept
        band=band,
        deg=formatting.deg,
        interval=formatting.interval,
        with_interval=formatting.with_interval,
        percent=formatting.percent,
        margin=formatting.margin,
        captions=captions,
    )

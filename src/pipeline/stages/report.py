"""Rule ``report``: every stage output -> reports/index.html, self-contained, and its figures."""

from __future__ import annotations

from pathlib import Path

from ..io import layout
from ._spec import File, Spec

#: a session's measured tables: they stand when only its model is refused
MEASURED = ("energy", "energy_summary", "synced")
PER_SESSION = ("energy", "power", "model", "validation", "synced", "offsets", "drive", "energy_summary")
PER_RUN = {"parsed": "parsed", "resampled": "resampled", "cycle_tables": "cycle_table"}
PER_TRAJECTORY = ("landscape", "de", "comparison", "curves", "timing")

SPEC = Spec(
    help="the HTML report (reports/index.html)",
    inputs={
        **{k: File(f"every session's {k} file, the sessions in report order", many=True) for k in PER_SESSION},
        **{k: File(f"every run's {v}.parquet", many=True) for k, v in PER_RUN.items()},
        **{k: File(f"every trajectory's sweep {k} file", many=True) for k in PER_TRAJECTORY},
        "truth_cycles": File(
            "the truth cycles.parquet of the simulated sessions (none: simulate false)", many=True, optional=True
        ),
    },
    outputs={
        "html": File("reports/index.html"),
        "figures": File("the figure files (reports/figures/*.png)", many=True),
    },
    config=("simulate", "robot", "trajectories", "path", "sweep", "drive", "rig", "signal"),  # the page shows them all
    package_files=("report/templates", "report/captions"),
    # refused: {session folder: the one-line reason it was refused before any job ran}; cache: a
    # folder that keeps each figure between runs (pipeline.report.figure_cache), or none
    params=("refused", "cache"),
    takes_threads=True,  # the figures are drawn by that many worker processes
)


def run(
    config,
    *,
    html: str,
    figures: list[str],
    truth_cycles: list[str],
    refused: dict | None = None,
    cache: str | None = None,
    threads: int = 1,
    **files: list[str],
) -> None:
    """Build the report from the files it is given, grouped by session, run and trajectory (no
    globs); ``threads`` worker processes draw the figures, those a ``cache`` folder holds for the
    same arguments copied from it."""
    import sys

    import pandas  # noqa: F401 (imported before the workers fork: they inherit it)

    from ..report.render import FigureWriter

    with FigureWriter(threads, cache) as writer:  # the workers forked before anything is read
        _build(config, html, figures, truth_cycles, refused, files, writer)
    if cache is not None:
        print(f"report: {writer.drawn} figures drawn, {writer.copied} unchanged copied from {cache}", file=sys.stderr)


def _build(config, html: str, figures: list[str], truth_cycles: list[str], refused, files: dict, writer) -> None:
    """:func:`run`'s work, its figures drawn by ``writer``."""
    import pandas as pd

    from ..errors import unexpected
    from ..io.parquet import refusal_of
    from ..report.build import build_report
    from ..signals.accuracy import accuracy_from_outputs

    refused = dict(refused or {})
    sessions = {layout.session_of(p): {} for p in files["energy"]}
    for kind in PER_SESSION:
        for p in files[kind]:
            sessions[layout.session_of(p)][kind] = p
    for kind, name in PER_RUN.items():
        for p in files[kind]:
            sessions[layout.session_of_run(p)].setdefault("runs", {}).setdefault(layout.run_of(p), {})[name] = p
    unmodelled = {}
    for s in list(sessions):  # a session refused by one of its jobs: listed with its reason, not shown
        reason = next((r for k in PER_SESSION if (r := refusal_of(sessions[s][k]))), None)
        if reason and not any(refusal_of(sessions[s][k]) for k in MEASURED):
            # its energy stands, its model does not (the robot ran another motion than its trajectory)
            unmodelled[s] = {"reason": reason, **{k: sessions[s][k] for k in MEASURED}}
            del sessions[s]
        elif reason:
            refused[s] = reason
            del sessions[s]
    sweeps = {layout.trajectory_of(p): {} for p in files["landscape"]}
    for kind in PER_TRAJECTORY:
        for p in files[kind]:
            sweeps[layout.trajectory_of(p)][kind] = p
    accuracy, truths = {}, {layout.session_of(p): p for p in truth_cycles}
    for s in list(sessions):
        if s in truths:
            truth = truths[s]
            tables = {run: pd.read_parquet(f["cycle_table"]) for run, f in sessions[s]["runs"].items()}
            try:
                accuracy[s] = accuracy_from_outputs(
                    tables, pd.read_parquet(sessions[s]["energy"]), pd.read_parquet(sessions[s]["offsets"]), truth
                )
            except Exception as exc:  # a bug in one session's part of the report: the report goes on without it
                refused[s] = unexpected("report", exc, f"session {s}")
                del sessions[s]
    Path(html).parent.mkdir(parents=True, exist_ok=True)
    fig_dir = Path(figures[0]).parent if figures else Path(html).parent / "figures"
    refused = build_report(
        config, sessions, sweeps, Path(html), fig_dir, accuracy, refused, writer, unmodelled, set(truths)
    )
    from ..report import figures as F

    for path in map(Path, figures):  # a refused session's figures (the rule declares them) say why
        if not path.exists():
            why = {**refused, **{s: u["reason"] for s, u in unmodelled.items()}}
            session = next((s for s in why if path.stem.endswith(f"_{s}")), path.stem)
            F.save(F.refused(session, why.get(session, "no data")), path)

"""Rule ``report``: every stage output -> reports/index.html, self-contained, and its figures."""

from __future__ import annotations

from pathlib import Path

from ..report.inputs import PER_RUN, PER_SESSION, PER_TRAJECTORY
from ._spec import File, Spec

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
        "figures": File("the figure folders, one per kind (reports/figures/{kind}/{session or task}.png)", many=True),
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
        _build(config, html, figures, truth_cycles, refused, files, writer, cache)
    if cache is not None:
        print(f"report: {writer.drawn} figures drawn, {writer.copied} unchanged copied from {cache}", file=sys.stderr)


def _build(config, html, figures, truth_cycles, refused, files: dict, writer, cache=None) -> None:
    """:func:`run`'s work, its figures drawn by ``writer`` (this process loads matplotlib only for
    a refused session's placeholder: the workers draw the rest, the cache copies the unchanged)."""
    from ..report.build import build_report
    from ..report.inputs import grouped, truth_accuracy
    from ..report.names import figures as figure_files

    sessions, sweeps, refused, unmodelled = grouped(files, refused)
    names = [*sessions, *refused, *unmodelled]  # before a bug in a session's part moves it to refused
    accuracy, truths = truth_accuracy(sessions, truth_cycles, refused)
    Path(html).parent.mkdir(parents=True, exist_ok=True)
    fig_dir = Path(figures[0]).parent if figures else Path(html).parent / "figures"
    compiled = Path(cache).parent / "templates" if cache else None  # beside the figures' cache
    refused = build_report(
        config, sessions, sweeps, Path(html), fig_dir, accuracy, refused, writer, unmodelled, truths, compiled
    )
    why = {**refused, **{s: u["reason"] for s, u in unmodelled.items()}}
    for f in figure_files(list(dict.fromkeys(names)), list(sweeps)):  # a refused session's figures say why
        if not (fig_dir / f.name).exists():
            from ..report import figures as drawing

            drawing.save(drawing.refused(f.subcategory, why.get(f.subcategory, "no data")), fig_dir / f.name)

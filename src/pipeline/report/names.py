"""The figure files of the report and where each sits in Snakemake's report (cheap to import: the
workflow lists them when it parses)."""

from __future__ import annotations

from typing import NamedTuple


class Figure(NamedTuple):
    """One figure file: its name, its Snakemake report category, subcategory and kind."""

    name: str
    category: str
    subcategory: str
    kind: str


#: a session's figure kinds: its raw signals, its cycles, the model against the experiment (the
#: paper's Fig. 12: joint velocities; Fig. 13: axis 2's energy, with the drive train)
SESSION_FIGURES = ("raw", "cycles", "velocity_fit", "axis2_energy")
#: a task's Table VI architectures (the paper's Fig. 14-16: their motion, energies, total)
TABLE_VI_FIGURES = ("table_vi_motion", "table_vi_energy", "table_vi_total")
#: each figure kind's category in Snakemake's report (a folder of figures each); a task's
#: sweep is its energy landscape (the paper's Fig. 17)
CATEGORIES = {
    **dict.fromkeys(SESSION_FIGURES, "Sessions"),
    **dict.fromkeys(TABLE_VI_FIGURES, "Architectures (Table VI)"),
    "landscape": "Sweep",
}


def figure_file(kind: str, of: str) -> str:
    """Where figure ``kind`` of session or task ``of`` is written, under the figures folder: one
    folder per kind (the report rule's outputs are these folders, a fixed number however many
    sessions there are: Snakemake records every output with all of its job's inputs)."""
    return f"{kind}/{of}.png"


def figures(sessions: list[str], trajectories: list[str]) -> list[Figure]:
    """Every figure the report writes, with its place in the Snakemake report."""
    task_figures = [k for k in CATEGORIES if k not in SESSION_FIGURES]
    out = [Figure(figure_file(k, s), CATEGORIES[k], s, k) for s in sessions for k in SESSION_FIGURES]
    out += [Figure(figure_file(k, t), CATEGORIES[k], t, k) for t in trajectories for k in task_figures]
    return out


def figure_names(sessions: list[str], trajectories: list[str]) -> list[str]:
    """Every figure file the report writes (the rule's outputs)."""
    return [f.name for f in figures(sessions, trajectories)]


def caption(kind: str) -> str:
    """The caption of a figure kind: the text of ``captions/{kind}.rst``, the one source that
    Snakemake's report (``report(caption=...)``) and the HTML report's ``<figcaption>`` share."""
    from importlib.resources import files

    return " ".join(files(__package__).joinpath("captions", f"{kind}.rst").read_text(encoding="utf-8").split())


def caption_html(kind: str) -> str:
    """:func:`caption` as HTML: escaped, its reStructuredText literals (````x````) as ``<code>``."""
    import html
    import re

    return re.sub(r"``(.+?)``", r"<code>\1</code>", html.escape(caption(kind)))

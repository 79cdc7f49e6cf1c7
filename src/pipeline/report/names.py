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


#: each figure kind's category in Snakemake's report: a session's four, a task's Table VI
#: architectures (Fig. 14-16) and its sweep (Fig. 17)
CATEGORIES = {
    **dict.fromkeys(("raw", "cycles", "fig12", "fig13"), "Sessions"),
    **dict.fromkeys(("fig14", "fig15", "fig16"), "Architectures (Table VI)"),
    "fig17": "Sweep",
}


def figure_file(kind: str, of: str) -> str:
    """Where figure ``kind`` of session or task ``of`` is written, under the figures folder: one
    folder per kind (the report rule's outputs are these folders, a fixed number however many
    sessions there are: Snakemake records every output with all of its job's inputs)."""
    return f"{kind}/{of}.png"


def figures(sessions: list[str], trajectories: list[str]) -> list[Figure]:
    """Every figure the report writes, with its place in the Snakemake report."""
    kinds = list(CATEGORIES)
    out = [Figure(figure_file(k, s), CATEGORIES[k], s, k) for s in sessions for k in kinds[:4]]
    out += [Figure(figure_file(k, t), CATEGORIES[k], t, k) for t in trajectories for k in kinds[4:]]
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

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


def figures(sessions: list[str], trajectories: list[str]) -> list[Figure]:
    """Every figure the report writes, with its place in the Snakemake report."""
    out = [Figure(f"{k}_{s}.png", "Sessions", s, k) for s in sessions for k in ("raw", "cycles", "fig12", "fig13")]
    out += [
        Figure(f"{k}_{t}.png", "Architectures (Table VI)", t, k)
        for t in trajectories
        for k in ("fig14", "fig15", "fig16")
    ]
    out += [Figure(f"fig17_{t}.png", "Sweep", t, "fig17") for t in trajectories]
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

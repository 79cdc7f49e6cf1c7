"""The figure files of the report (cheap to import: the workflow lists them when it parses)."""

from __future__ import annotations


def figure_names(sessions: list[str], trajectories: list[str]) -> list[str]:
    """Every figure file the report writes (the rule's outputs)."""
    names = []
    for s in sessions:
        names += [f"raw_{s}.png", f"cycles_{s}.png", f"fig12_{s}.png", f"fig13_{s}.png"]
    names += ["fig14.png", "fig15.png", "fig16.png"]
    names += [f"fig17_{t}.png" for t in trajectories]
    return names

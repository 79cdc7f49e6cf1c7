"""The report stage as a function of files (the CLI and the rule call it)."""

from __future__ import annotations

from pathlib import Path

from ..signals.accuracy import accuracy_from_outputs
from .build import build_report


def report_stage(config: dict, sessions: list[str], trajectories: list[str], data: str, out: str, figures: str) -> None:
    data = Path(data)
    accuracy = {}
    for s in sessions:
        truth = data / "truth" / s
        if (truth / "cycles.parquet").exists():
            accuracy[s] = accuracy_from_outputs(data / "interim" / s, data / "processed" / s, truth)
    Path(out).parent.mkdir(parents=True, exist_ok=True)
    build_report(config, sessions, trajectories, data, Path(out), Path(figures), accuracy)

"""A trajectory's sweep on ``sweep.objective`` as files: landscape.parquet holds the landscape
table and, in its metadata, the DE searches from the domain and the cells and Table VI; their
wall-clock times go beside it (landscape_timing.json: same config, same Parquet bytes).

The ``landscape`` rule writes them (:func:`write`); the ``sweep`` rule reads them back
(:func:`read`) and adds the DE optimum of each other objective, so that de.parquet holds every
search.
"""

from __future__ import annotations

import json
from pathlib import Path

import numpy as np

from ..io.atomic import write_text_atomic
from ..io.parquet import read_metadata, write_parquet
from .sweep import SearchResult

#: the landscape's column units
UNITS = {"alpha1": "rad", "alpha2": "rad", "energy": "J"}


def write(
    path: str | Path,
    timing_path: str | Path,
    land,
    results: list[SearchResult],
    compare: dict,
    timing: dict,
    trajectory: str,
    measure: str,
    task_path=None,
    margins: list[dict] | None = None,
) -> None:
    """landscape.parquet: the table ``land``, the ``results`` of its searches (their times apart),
    Table VI, the task's end-effector path (``task_path``, (T, 3) [m], to the micrometre: Fig.
    17's left panel) and the margins to infeasibility of the architectures no loss decides
    (``margins``: :func:`pipeline.analysis.robustness.margins_of`, which the sweep job takes
    over); the times (``timing``: the grid's and each search's) to ``timing_path``."""
    searches = [{k: v for k, v in vars(r).items() if k != "seconds"} for r in results]
    meta = {"trajectory": trajectory, "measure": measure, "searches": searches, "compare": compare}
    meta["margins"] = list(margins or [])
    if task_path is not None:
        meta["task_path"] = np.round(np.asarray(task_path, float), 6).tolist()
    write_parquet(land, path, "landscape", meta, UNITS)
    write_text_atomic(timing_path, json.dumps(timing, indent=1, sort_keys=True) + "\n")


def read(path: str | Path, timing_path: str | Path) -> tuple:
    """(landscape, searches, compare, timing, measure) of the files :func:`write` wrote."""
    import pandas as pd

    meta = read_metadata(path)["params"]
    timing = json.loads(Path(timing_path).read_text())
    results = [
        SearchResult(
            **{**r, "bounds": tuple(tuple(b) for b in r["bounds"]), "seconds": timing["de_seconds"][r["start"]]}
        )
        for r in meta["searches"]
    ]
    return pd.read_parquet(path), results, meta["compare"], timing, meta["measure"]


def margins(path: str | Path) -> list[dict]:
    """The margins to infeasibility :func:`write` kept (``alpha1``, ``alpha2`` and the margins of
    each architecture the landscape job could settle), none for a file without them."""
    return read_metadata(path)["params"].get("margins", [])

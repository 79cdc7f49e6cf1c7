"""What a trajectory's sweep keeps between runs: its primary part, when nothing it reads changed.

The sweep job reruns whenever a session's drive.parquet changes (the objectives with losses pool
every session's), but its primary part (:func:`pipeline.analysis.sweep.primary_sweep`: the
landscape, the DE from the domain and from every cell, Table VI) on a mechanical objective reads
no drive at all: the robot, the trajectory, the sweep and path settings and the code. So a new
session would redo the largest part of the sweep for the same bytes. The part is stored once per
trajectory under the digest of everything it reads (:func:`key`); a job whose digest matches
reads it back instead of computing it (the same values, so the same output bytes); any other
digest computes it and replaces the stored one (one file per trajectory: the store never grows).
"""

from __future__ import annotations

import hashlib
import json
from pathlib import Path

from ..io.parquet import read_metadata, write_parquet
from .sweep import SearchResult


def key(parts: dict) -> str:
    """The digest of what the primary part reads (``parts``: JSON-like values and file digests)."""
    text = json.dumps(parts, sort_keys=True, default=str, allow_nan=True)
    return hashlib.sha256(text.encode()).hexdigest()


def file_digest(path: str | Path) -> str:
    """SHA-256 of a file's bytes (a joint program the trajectory reads)."""
    return hashlib.sha256(Path(path).read_bytes()).hexdigest()


def _path(cache_dir: str | Path, trajectory: str) -> Path:
    """The stored part of ``trajectory`` (named by a digest: a trajectory's name never becomes a path)."""
    return Path(cache_dir) / f"primary-{hashlib.sha256(trajectory.encode()).hexdigest()[:16]}.parquet"


def load(cache_dir: str | Path, trajectory: str, digest: str):
    """(landscape, searches, compare, timing) stored for ``trajectory`` under ``digest``, or None
    (nothing stored, another digest, or a file that does not read)."""
    import pandas as pd

    path = _path(cache_dir, trajectory)
    try:
        meta = read_metadata(path).get("params", {})
        if meta.get("key") != digest:
            return None
        land = pd.read_parquet(path)
        results = [SearchResult(**{**r, "bounds": tuple(tuple(b) for b in r["bounds"])}) for r in meta["searches"]]
        return land, results, meta["compare"], meta["timing"]
    except (OSError, ValueError, KeyError, TypeError):
        return None


def kept(cache_dir: str | Path, trajectory: str, digest: str, compute, progress) -> tuple[tuple, bool]:
    """The primary part of ``trajectory``: read back if stored under ``digest``, else ``compute()``d
    and stored (a store that cannot be written is said in ``progress``; the part stands without
    it). Returns (the part, whether it was read back)."""
    part = load(cache_dir, trajectory, digest)
    if part is not None:
        progress(f"{trajectory}: landscape, DE from the domain and its cells and Table VI read from {cache_dir}")
        return part, True
    part = compute()
    try:
        store(cache_dir, trajectory, digest, *part)
    except OSError as exc:
        progress(f"{trajectory}: the primary part is not kept ({exc})")
    return part, False


def store(cache_dir: str | Path, trajectory: str, digest: str, land, results, compare, timing) -> None:
    """Keep the primary part of ``trajectory`` under ``digest`` (atomically, over any older one)."""
    path = _path(cache_dir, trajectory)
    path.parent.mkdir(parents=True, exist_ok=True)
    searches = [vars(r) for r in results]
    meta = {"key": digest, "trajectory": trajectory, "searches": searches, "compare": compare, "timing": timing}
    write_parquet(land, path, "sweep-cache", meta)

"""Parquet files between stages: written atomically, with the stage, its parameters and the
package version in the file's key-value metadata (docs/formats.md, "Conventions")."""

from __future__ import annotations

import functools
import json
import os
from pathlib import Path

import pandas as pd
import pyarrow as pa
import pyarrow.parquet as pq

from .. import __version__
from .atomic import atomic_path

META_KEY = b"r3energy"


def write_parquet(
    df: pd.DataFrame,
    path: str | Path,
    stage: str,
    params: dict,
    units: dict | None = None,
    fields: dict[str, dict[str, str]] | None = None,
) -> None:
    """Write ``df`` to ``path`` (temporary file + rename) with provenance metadata.

    ``units`` maps column names to their unit, stored as field metadata (column names carry none);
    ``fields`` adds more field metadata per column (``{column: {key: value}}``).
    """
    path = Path(path)
    table = pa.Table.from_pandas(df, preserve_index=False)
    per_field = {name: {"unit": unit} for name, unit in (units or {}).items()}
    for name, extra in (fields or {}).items():
        per_field.setdefault(name, {}).update(extra)
    if per_field:
        schema = [
            f.with_metadata({k.encode(): str(v).encode() for k, v in per_field[f.name].items()})
            if f.name in per_field
            else f
            for f in table.schema
        ]
        table = table.cast(pa.schema(schema, metadata=table.schema.metadata))
    meta = dict(table.schema.metadata or {})
    meta[META_KEY] = json.dumps({"stage": stage, "params": params, "version": __version__}, sort_keys=True).encode()
    table = table.replace_schema_metadata(meta)
    # float columns hold measurements (few repeats): byte-stream split instead of a dictionary,
    # which Parquet would try first and give up on (3x faster to write, 20-30 % smaller)
    floats = [f.name for f in table.schema if pa.types.is_floating(f.type)]
    others = [f.name for f in table.schema if f.name not in floats]
    with atomic_path(path) as tmp:
        pq.write_table(table, tmp, compression="zstd", use_dictionary=others, use_byte_stream_split=floats)


def read_metadata(path: str | Path) -> dict:
    """The provenance metadata written by :func:`write_parquet`."""
    meta = pq.read_schema(path).metadata or {}
    return json.loads(meta[META_KEY]) if META_KEY in meta else {}


def _version(path: str | Path) -> tuple[str, int, int, int]:
    """``path`` with what tells one version of its file from another (size, mtime, inode)."""
    st = os.stat(path)
    return str(path), st.st_size, st.st_mtime_ns, st.st_ino


@functools.lru_cache(maxsize=4096)
def _read_version(path: str, size: int, mtime_ns: int, inode: int) -> tuple[pd.DataFrame, dict]:
    return pd.read_parquet(path), read_metadata(path)


def read_table_once(path: str | Path) -> pd.DataFrame:
    """The table at ``path``, read once per version of the file in a process: a job whose parts
    each read every session's table (validate_sessions: each session is predicted by all the
    others) reads each file once, not once a part. The same object each time: do not modify it."""
    return _read_version(*_version(path))[0]


def read_metadata_once(path: str | Path) -> dict:
    """:func:`read_metadata` of ``path``, read once per version of the file (:func:`read_table_once`)."""
    return _read_version(*_version(path))[1]


def read_field_metadata(path: str | Path) -> dict[str, dict[str, str]]:
    """Field metadata per column (``{column: {key: value}}``), e.g. ``unit`` and ``delay_ms``."""
    return {f.name: {k.decode(): v.decode() for k, v in (f.metadata or {}).items()} for f in pq.read_schema(path)}


def write_refusal(path: str | Path, stage: str, reason: str) -> None:
    """A session's output that stands for its refusal: no rows, and in the metadata the stage that
    refused and the one-line reason (downstream jobs of the session pass it on, the report lists it)."""
    write_parquet(pd.DataFrame(), path, stage, {"refused": reason})


def refusal_of(path: str | Path) -> str | None:
    """The reason if ``path`` is a refusal (:func:`write_refusal`), else None (reads the schema only)."""
    try:
        params = read_metadata(path).get("params", {})
    except (OSError, pa.ArrowInvalid):
        return None
    reason = params.get("refused") if isinstance(params, dict) else None
    return str(reason) if reason else None

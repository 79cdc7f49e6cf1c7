"""Parquet files between stages: written atomically, with the stage, its parameters and the
package version in the file's key-value metadata (DESIGN.md, "Conventions")."""

from __future__ import annotations

import json
import os
from pathlib import Path

import pandas as pd
import pyarrow as pa
import pyarrow.parquet as pq

from . import __version__

META_KEY = b"r3energy"


def write_parquet(df: pd.DataFrame, path: str | Path, stage: str, params: dict, units: dict | None = None) -> None:
    """Write ``df`` to ``path`` (temporary file + rename) with provenance metadata.

    ``units`` maps column names to their unit, stored as field metadata (column names carry none).
    """
    path = Path(path)
    table = pa.Table.from_pandas(df, preserve_index=False)
    if units:
        fields = [f.with_metadata({b"unit": units[f.name].encode()}) if f.name in units else f for f in table.schema]
        table = table.cast(pa.schema(fields, metadata=table.schema.metadata))
    meta = dict(table.schema.metadata or {})
    meta[META_KEY] = json.dumps({"stage": stage, "params": params, "version": __version__}, sort_keys=True).encode()
    table = table.replace_schema_metadata(meta)
    tmp = path.with_name(f".{path.name}.tmp{os.getpid()}")
    pq.write_table(table, tmp, compression="zstd")
    os.replace(tmp, path)


def read_metadata(path: str | Path) -> dict:
    """The provenance metadata written by :func:`write_parquet`."""
    meta = pq.read_schema(path).metadata or {}
    return json.loads(meta[META_KEY]) if META_KEY in meta else {}

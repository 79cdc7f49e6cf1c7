"""``pipeline bench tables``: digests of table values (not metadata), and the comparison of two folders."""

from __future__ import annotations

import io

import pandas as pd

from pipeline.bench.tables import run, table_digest
from pipeline.io.parquet import write_parquet


def test_the_digest_follows_the_values_and_ignores_the_metadata(tmp_path):
    frame = pd.DataFrame({"axis": [1, 2, 3], "energy": [0.5, 17.25, 0.31]})
    (tmp_path / "a").mkdir()
    (tmp_path / "b").mkdir()
    write_parquet(frame, tmp_path / "a" / "t.parquet", "energy", {"session": "x"}, {"energy": "J"})
    write_parquet(frame, tmp_path / "b" / "t.parquet", "other", {"session": "y"}, {})
    assert table_digest(tmp_path / "a" / "t.parquet") == table_digest(tmp_path / "b" / "t.parquet")
    out = io.StringIO()
    assert run(str(tmp_path / "a"), str(tmp_path / "b"), out) == 0 and "1 tables with the same values" in out.getvalue()
    changed = frame.assign(energy=[0.5, 17.25, 0.3100000001])
    write_parquet(changed, tmp_path / "b" / "t.parquet", "energy", {}, {})
    write_parquet(frame, tmp_path / "b" / "u.parquet", "energy", {}, {})
    out = io.StringIO()
    assert run(str(tmp_path / "a"), str(tmp_path / "b"), out) == 2
    assert "differs: t.parquet" in out.getvalue() and "u.parquet" in out.getvalue()
    renamed = frame.rename(columns={"energy": "energy_abs"})
    write_parquet(renamed, tmp_path / "b" / "t.parquet", "energy", {}, {})
    assert table_digest(tmp_path / "b" / "t.parquet") != table_digest(tmp_path / "a" / "t.parquet")


def test_the_drive_bench_counts_held_excluded_and_not_identifiable_values_apart():
    import numpy as np
    import pandas as pd

    from pipeline.bench.drive import coverage

    p = pd.DataFrame(
        {
            "true": [1.0, 2.0, 3.0, 4.0, np.nan],
            "identifiable": [True, True, False, True, True],
            "inside": [True, False, None, True, None],
        }
    )
    assert coverage(p) == {"values": 4, "hold": 2, "exclude": 1, "not identifiable": 1}

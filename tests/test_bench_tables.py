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


def test_a_bench_block_replaces_only_itself_and_is_appended_where_missing(tmp_path):
    import datetime

    from pipeline.bench.markdown import block, table, write_block

    doc = tmp_path / "doc.md"
    doc.write_text("# Title\n\nprose before\n\n<!-- bench drive -->\nold\n<!-- /bench drive -->\n\nprose after\n")
    text = block("drive", "pipeline bench drive", table(["a", "b|c"], [["1", "2"]]), datetime.date(2026, 12, 20))
    write_block(doc, "drive", text)
    out = doc.read_text()
    assert out.startswith("# Title\n\nprose before\n\n<!-- bench drive -->\n`pipeline bench drive` (2026-12-20):")
    assert "| a | b\\|c |" in out and "old" not in out and out.endswith("\n\nprose after\n")
    write_block(doc, "drive", text)
    assert doc.read_text() == out  # the same run twice: the same file
    write_block(doc, "signal", block("signal", "pipeline bench signal", "x", datetime.date(2026, 12, 20)))
    assert doc.read_text().startswith(out.rstrip()) and doc.read_text().rstrip().endswith("<!-- /bench signal -->")


def test_the_drive_benchs_markdown_table_counts_what_its_cases_found():
    import numpy as np
    import pandas as pd

    from pipeline.bench.drive import markdown_table

    params = pd.DataFrame(
        {
            "true": [1.0, 2.0, 3.0, np.nan],
            "identifiable": [True, True, False, True],
            "inside": [True, False, None, None],
        }
    )
    validation = pd.DataFrame(
        {
            "quantity": ["energy_abs"] * 3,
            "model": ["drive_measured", "floor", "own_losses"],
            "axis": [1, 1, 1],
            "rel_error": [0.012, -0.01, 0.001],
        }
    )
    text = markdown_table({"lab sensors": [{"parameters": params, "validation": validation}]}, 7)
    lines = text.splitlines()
    assert lines[0].startswith("| rig case (1 seed from 7, 3 sessions each) |") and "\\|E\\|" in lines[0]
    assert lines[2] == "| lab sensors | 1 / 1 / 1 of 3 | 1..2 of 2 | 1.20 / 1.20 % | 1.00 / 1.00 % | 0.10 / 0.10 % |"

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


def test_each_identified_value_is_set_beside_its_truth_and_held_only_by_an_identified_interval():
    import numpy as np
    import pandas as pd

    from pipeline.bench.drive import against_truth, coverage

    drive = pd.DataFrame(
        {
            "axis": [1, 2, 3, 1],
            "parameter": ["coulomb", "coulomb", "viscous", "dither_speed"],
            "value": [0.1, 0.3, 0.02, 1e-4],
            "ci_low": [0.09, 0.25, 0.0, 0.0],
            "ci_high": [0.11, 0.28, 0.05, 1e-3],
            "identifiable": [True, True, False, True],
        }
    )
    truth = {"coulomb": np.array([0.105, 0.29, 0.0]), "viscous": np.array([0.0, 0.0, 0.01])}
    rows = against_truth(drive, truth)
    assert [r["true"] for r in rows[:3]] == [0.105, 0.29, 0.01] and np.isnan(rows[3]["true"])
    assert [r["inside"] for r in rows] == [True, False, None, None]  # 0.29 lies above [0.25, 0.28]
    assert coverage(pd.DataFrame(rows)) == {"values": 3, "hold": 1, "exclude": 1, "not identifiable": 1}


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
    text = markdown_table({"lab sensors": [{"parameters": params, "validation": validation, "seed": 7}]})
    lines = text.splitlines()
    assert lines[0].startswith("| rig case (1 seed from 7, 3 sessions each) |") and "\\|E\\|" in lines[0]
    assert lines[2] == "| lab sensors | 1 / 1 / 1 of 3 | 1..2 of 2 | 1.20 / 1.20 % | 1.00 / 1.00 % | 0.10 / 0.10 % |"


def test_a_bench_block_names_its_command_without_where_it_was_written():
    from pipeline.bench.markdown import command_line

    argv = ["bench", "signal", "--program", "--markdown", "docs/accuracy.md", "--seeds", "2"]
    assert command_line(argv) == "pipeline bench signal --program --seeds 2"
    assert command_line(["bench", "rig", "--markdown=x.md", "--session", "a b"]) == "pipeline bench rig --session 'a b'"


def test_the_workflow_benchs_table_gives_every_run_in_job_floors_of_the_same_run():
    from pipeline.bench.workflow import markdown_table

    figures = {
        "job_floor_s": 0.5,
        "snakemake_noop_s": 1.6,
        "first_s": 45.0,
        "cold_s": 30.0,
        "noop_s": 2.0,
        "noops_s": [2.1, 2.0, 2.2],
        "new_session_s": 15.0,
        "compile_s": 10.0,
        "tracebacks": 0,
        "de": {"table_i": {"domain_s": 0.25, "all_starts_s": 4.0, "landscape_s": 1.0}},
        "job_s": {"report.tsv": 8.0, "sweep/table_i.tsv": 2.0, "sweep/x.tsv": 4.0},
        "max_rss_mib": {"report.tsv": 700.0, "sweep/table_i.tsv": 300.0, "sweep/x.tsv": 310.0},
        "new_session_job_s": {"report.tsv": 7.0},
        "import_s": {"report": 3.0, "sweep": 2.5},
    }
    text = markdown_table(figures)
    rows = {
        line.split(" | ")[0].lstrip("| "): line.split(" | ")[1:] for line in text.splitlines() if line.startswith("|")
    }
    first = next(v for k, v in rows.items() if k.startswith("first report"))
    assert first[:3] == ["45.00", "90.0", "≤ 55 job floors |"]  # 45 s over a 0.5 s floor
    cold = next(v for k, v in rows.items() if k.startswith("cold"))
    assert cold[1] == "60.0" and "(3 jobs)" in next(k for k in rows if k.startswith("cold"))
    noop = next(v for k, v in rows.items() if k.startswith("no-op"))  # against Snakemake's own no-op
    assert noop[1] == "4.0 (1.25 × Snakemake's own)" and noop[2] == "≤ 1.3 × Snakemake's own |"
    assert "700 MiB (report.tsv" in text and "report 1 x 8.00, sweep 2 x 3.00" in text


def test_the_model_and_rig_benchs_tables_carry_their_ratios():
    from pipeline.bench import model, rig

    figures = {
        "grid": [10, 20],
        "samples": 30,
        "trajectory": "table_i",
        "threads": 2,
        "ours_s": 0.5,
        "ours_1_thread_s": 0.9,
        "ours_rate": 12000.0,
        "ours_peak_rss_mib": 240.0,
        "feasible_architectures": 0.5,
        "feasible_branches": 0.4,
        "rtb_user_s_scaled": 5000.0,
        "rtb_user_subset_arch_samples": 1200,
        "rtb_user_rate": 1.2,
        "rtb_rne_s": 2.0,
        "rtb_rne_rate": 3000.0,
        "ratio_vs_user": 10000.0,
        "ratio_vs_rne": 4.0,
        "ratio_vs_rne_1_thread": 2.0 / 0.9,
        "rtb_tau_max_abs_diff": 1e-12,
    }
    text = model.markdown_table(figures)
    assert "= 6,000 architecture-samples" in text and "| ours, 1 thread | 0.900 | 6,667 |  |" in text
    assert "10,000× (≥ 100×)" in text and "4.00× on 2 threads, 2.22× on 1 (≥ 3×)" in text
    row = rig.markdown_table({"session": "s", "runs": 6, "servo_ticks": 1000, "ours_s": 0.5}).splitlines()[2]
    assert row == "| s | 6 | 1,000 | 0.500 (≤ 5) | not run: pinocchio is missing |  |"


def test_the_signal_benchs_tables_give_a_row_per_method_and_per_departure():
    from pipeline.bench.signal import markdown_table, program_markdown_table

    scores = {"max": 0.004, "mean_abs": 0.001, "max_per_axis": [0.004, 0.0002, 0.003]}
    summary = {
        "orthogonal": {"start_error_ms_max": 2.25, "sync_error_ms_max": 0.5},
        "methods": {"cubic": scores},
        "eq17_raw": {**scores, "max_per_axis": [0.01, 0.002, 0.007]},
        "best": "cubic",
    }
    text = markdown_table(summary)
    assert "| orthogonal | 2.25 | 0.50 |" in text and "| cubic | 0.40 / 0.02 / 0.30 % | 0.100 % |" in text
    assert "| Eq. 17 on the raw samples | 1.00 / 0.20 / 0.70 % |" in text and "Pooled" not in text
    kind = {
        "max_per_axis": [0.005, 0.001, 0.002],
        "floor_max_per_axis": [0.003, 0.0, 0.001],
        "mean_per_axis": [0.0004, -0.0001, 0.0],
        "start_ms": 8.04,
        "start_ms_p95": 3.0,
        "period_pct": 0.02,
        "period_bias_pct": 0.003,
        "sync_ms": 1.234,
        "counted": 74,
        "present": 75,
        "incomplete_counted": 0,
        "complete_dropped": 1,
        "refused": [],
    }
    rows = program_markdown_table({"plan": kind, "gaps": {"refused": ["a: no cycle"]}}).splitlines()
    assert rows[2].startswith(
        "| plan | 0.50 / 0.10 / 0.20 % | 0.30 / 0.00 / 0.10 % | +0.04 / -0.01 / +0.00 % | 8.0 / 3.0"
    )
    assert rows[2].endswith("| 1.23 | 74 / 75 | 1 |") and rows[3].startswith(
        "| gaps | every session refused: a: no cycle"
    )


def test_the_cli_writes_a_benchs_figures_as_its_block(tmp_path, monkeypatch):
    from pipeline import cli
    from pipeline.bench import rig

    figures = {
        "session": "orthogonal",
        "runs": 6,
        "servo_ticks": 279400,
        "ours_s": 0.64,
        "baseline_s": 6.4,
        "ratio": 10.0,
    }
    monkeypatch.setattr(rig, "run", lambda config, session: figures)
    doc = tmp_path / "bench.md"
    doc.write_text("# Benchmarks\n\n<!-- bench rig -->\nold\n<!-- /bench rig -->\n\nafter\n")
    assert cli.main(["bench", "rig", "--markdown", str(doc), "--session", "orthogonal"]) == 0
    text = doc.read_text()
    assert "`pipeline bench rig --session orthogonal` (" in text and "old" not in text and text.endswith("after\n")
    assert "| orthogonal | 6 | 279,400 | 0.640 (≤ 5) | 6.4 | 10.0× |" in text


def test_the_sessions_benchs_table_gives_the_last_sessions_update_against_the_first():
    from pipeline.bench.sessions import markdown_table

    figures = {
        "n": 100,
        "job_floor_s": 0.7,
        "one_s": 40.0,
        "many_s": 900.0,
        "last_s": 100.0,
        "ratio": 2.5,
        "one_jobs_s": {"report.tsv": 8.0, "validate_sessions.tsv": 5.0},
        "last_jobs_s": {"report.tsv": 30.0, "validate_sessions.tsv": 9.0},
        "max_rss_mib": 800.0,
        "max_rss_job": "100 sessions: report.tsv",
    }
    text = markdown_table(figures)
    rows = {
        line.split(" | ")[0].lstrip("| "): line.split(" | ")[1:] for line in text.splitlines() if line.startswith("|")
    }
    assert rows["session 101 → updated report"] == ["100.0", "2.50", "≤ 3 × the first |"]
    assert rows["99 more sessions → 100 beside the default ones"][0] == "900.0"
    assert "800 MiB (100 sessions: report.tsv; target ≤ 1024 MiB)" in text
    assert "of session 101: report 1 x 30.00, validate_sessions 1 x 9.00" in text

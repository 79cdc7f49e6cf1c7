"""``pipeline bench workflow``: the job times and memory it reads from the ``benchmark:`` files,
the import times it reads from ``python -X importtime``, the tracebacks it counts."""

from __future__ import annotations

import os
import subprocess
import sys

from pipeline.bench.workflow import _job_benchmarks, _per_rule, busy_share, top_level_import_seconds, tracebacks


def test_the_workflow_bench_reads_the_jobs_a_rerun_wrote(tmp_path):
    """bench workflow's job times and memory: every benchmark file, or only those written after a
    time (the jobs a new session reran), summed per rule."""
    header = "s\th:m:s\tmax_rss\tmax_vms\tmax_uss\tmax_pss\tio_in\tio_out\tmean_load\tcpu_time\n"
    files = {"analyse_session/a.tsv": (0.5, 100), "analyse_session/b.tsv": (0.7, 120), "report.tsv": (6.0, "NA")}
    for name, (s, rss) in files.items():
        path = tmp_path / "benchmarks" / name
        path.parent.mkdir(parents=True, exist_ok=True)
        path.write_text(header + f"{s}\t0:00:01\t{rss}\t1\t1\t1\t0\t0\t1\t1\n")
    os.utime(tmp_path / "benchmarks" / "analyse_session/a.tsv", (1000.0, 1000.0))  # an older job
    jobs = _job_benchmarks(tmp_path)
    seconds = {k: v["s"] for k, v in jobs.items()}
    assert seconds == {"analyse_session/a.tsv": 0.5, "analyse_session/b.tsv": 0.7, "report.tsv": 6.0}
    assert jobs["analyse_session/b.tsv"]["max_rss_mib"] == 120.0 and jobs["report.tsv"]["max_rss_mib"] != 0.0
    assert _per_rule(seconds) == "report 1 x 6.00, analyse_session 2 x 0.60"
    assert set(_job_benchmarks(tmp_path, since=2000.0)) == {"analyse_session/b.tsv", "report.tsv"}


def test_the_import_time_is_the_sum_of_the_top_level_imports():
    report = subprocess.run(
        [sys.executable, "-X", "importtime", "-c", "import json, csv"], capture_output=True, text=True, check=True
    ).stderr
    lines = [
        line for line in report.splitlines() if line.startswith("import time:") and line.split("|")[1].strip().isdigit()
    ]
    top = {
        line.rsplit("|", 1)[1].strip(): int(line.split("|")[1]) for line in lines if line.rsplit("|", 1)[1][1] != " "
    }
    assert {"json", "csv"} <= set(top)  # what the program imports itself; their imports are inside
    assert top_level_import_seconds(report) == sum(top.values()) / 1e6 > 0


def test_tracebacks_are_counted():
    text = "ok\nTraceback (most recent call last):\n  x\n--- Logging error ---\nTraceback (most recent call last):\n"
    assert tracebacks(text) == 3 and tracebacks("Finished jobid: 0") == 0


def test_the_busy_share_is_the_job_time_over_the_cores_time():
    """Two 30 s jobs side by side in a 30 s run keep 2 cores wholly busy; one after the other in a
    60 s run, half."""
    jobs = {"landscape/a.tsv": 30.0, "landscape/b.tsv": 30.0}
    assert busy_share(jobs, 30.0) == 1.0 and busy_share(jobs, 60.0) == 0.5 and busy_share(jobs, 60.0, cores=1) == 1.0


def test_the_printed_lines_set_each_run_beside_its_target_in_floors():
    """write_lines: a run within its target in job floors is met, one over it missed; the no-op in
    Snakemake's own; the busy share of the cold run."""
    import io

    from pipeline.bench.workflow import write_lines

    figures = {
        "job_floor_s": 1.0, "snakemake_noop_s": 2.0, "first_s": 50.0, "cold_s": 40.0, "noop_s": 2.4,
        "noops_s": [2.4, 2.5, 2.6], "new_session_s": 15.0, "compile_s": 30.0, "tracebacks": 0, "de": {},
        "job_s": {"landscape/a.tsv": 40.0, "report.tsv": 20.0}, "max_rss_mib": {"report.tsv": 600.0},
        "new_session_job_s": {"report.tsv": 8.0}, "import_s": {"report": 1.2},
    }  # fmt: skip
    out = io.StringIO()
    write_lines(figures, out)
    text = out.getvalue()
    assert "first report, the kernels compiled in its jobs (fresh NUMBA_CACHE_DIR): 50.0 s = 50.0 job floors" in text
    assert "(target <= 55: met)" in text and "(target <= 35: MISSED)" in text and "(target <= 15: met)" in text
    assert "1.20 x Snakemake's own" in text and "the cores busy 75% of the cold run" in text

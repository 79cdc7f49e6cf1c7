"""``pipeline bench workflow``: the job times it reads from the ``benchmark:`` files."""

from __future__ import annotations

import os

from pipeline.bench.workflow import _job_benchmarks, _peak_memory, _per_rule
from pipeline.jobclient import PEAK_LINE


def test_the_workflow_bench_reads_the_jobs_a_rerun_wrote(tmp_path):
    """bench workflow's job times: every benchmark file, or only those written after a time (the
    jobs a new session reran), summed per rule."""
    header = "s\th:m:s\tmax_rss\tmax_vms\tmax_uss\tmax_pss\tio_in\tio_out\tmean_load\tcpu_time\n"
    files = {"ingest/a/run01.tsv": (0.5, 100), "ingest/a/run02.tsv": (0.7, 120), "report.tsv": (6.0, 700)}
    for name, (s, rss) in files.items():
        path = tmp_path / "benchmarks" / name
        path.parent.mkdir(parents=True, exist_ok=True)
        path.write_text(header + f"{s}\t0:00:01\t{rss}\t1\t1\t1\t0\t0\t1\t1\n")
    os.utime(tmp_path / "benchmarks" / "ingest/a/run01.tsv", (1000.0, 1000.0))  # an older job
    seconds = _job_benchmarks(tmp_path)
    assert seconds == {"ingest/a/run01.tsv": 0.5, "ingest/a/run02.tsv": 0.7, "report.tsv": 6.0}
    assert _per_rule(seconds) == "report 1 x 6.00, ingest 2 x 0.60"
    assert set(_job_benchmarks(tmp_path, since=2000.0)) == {"ingest/a/run02.tsv", "report.tsv"}


def test_the_workflow_bench_reads_peak_memory_from_the_logs_of_jobs_in_their_own_process(tmp_path):
    logs = {"ingest/a/run01.log": f"parsed\n{PEAK_LINE} 163.2 MiB\n", "report.log": f"{PEAK_LINE} 700.5 MiB\n"}
    logs["ingest/a/run02.log"] = "a served job: no line of its own process\n"
    for name, text in logs.items():
        path = tmp_path / "logs" / name
        path.parent.mkdir(parents=True, exist_ok=True)
        path.write_text(text)
    assert _peak_memory(tmp_path) == {"ingest/a/run01.log": 163.2, "report.log": 700.5}

"""``pipeline bench sessions [--n 100]``: a lab's many sessions in one run, their time and memory.

In a fresh copy of the workflow (as :mod:`pipeline.bench.workflow`): the default data's cold run,
then one measured session of the default robot dropped in beside the default three (a user's
copy of ``orthogonal``, :func:`pipeline.bench.workflow._new_session`) and the updated report timed;
then sessions added until ``n`` such sessions stand beside the default ones, and the ``n + 1``-st
added and timed the same way. The target: the ``n + 1``-st session's update at most
:data:`TARGET_RATIO` times the first one's, measured in the same run, and every job's peak memory
(its ``benchmark:`` file) at most :data:`TARGET_MIB`. The jobs each run reran are listed per rule,
so that what grows with the sessions is named.
"""

from __future__ import annotations

import os
import sys
import tempfile
import time
from pathlib import Path

from .workflow import _copy, _job_benchmarks, _new_session, _per_rule, _run, job_floor

#: the n + 1-st session's update against the first's (the same run), at most
TARGET_RATIO = 3.0
#: every job's peak memory [MiB], at most
TARGET_MIB = 1024.0


def session_name(i: int) -> str:
    """The ``i``-th added session's folder name."""
    return f"lab_{i:03d}"


def _timed_run(work: Path, env: dict) -> tuple[float, dict[str, dict[str, float]]]:
    """One ``snakemake --cores 2`` in ``work``: its wall time [s] and the jobs it ran (their
    ``benchmark:`` files written since it started)."""
    since = time.time()
    seconds = _run(work, env)
    return seconds, _job_benchmarks(work, since)


def run(n: int = 100, out=sys.stdout) -> dict:
    """Time one new session beside the default three, then the ``n + 1``-st beside ``n``; print
    and return the figures."""
    if n < 2:
        raise SystemExit("pipeline bench sessions: --n must be at least 2")
    with tempfile.TemporaryDirectory(prefix="r3energy-sessions-") as tmp:
        env = {**os.environ, "NUMBA_CACHE_DIR": str(Path(tmp) / "numba")}
        work = _copy(Path(tmp) / "work")
        _run(work, env)  # the default data's report, the kernels compiled and cached
        _new_session(work, session_name(1))
        one, one_jobs = _timed_run(work, env)
        for i in range(2, n + 1):
            _new_session(work, session_name(i))
        many, many_jobs = _timed_run(work, env)
        _new_session(work, session_name(n + 1))
        last, last_jobs = _timed_run(work, env)
        floor = job_floor(env)
    memory = {f"{phase}: {name}": job["max_rss_mib"] for phase, jobs in (
        (f"{n} sessions", many_jobs), (f"session {n + 1}", last_jobs)) for name, job in jobs.items()}  # fmt: skip
    worst = max(memory, key=memory.get)
    figures = {
        "n": n,
        "job_floor_s": floor,
        "one_s": one,
        "many_s": many,
        "last_s": last,
        "ratio": last / one,
        "one_jobs_s": {k: v["s"] for k, v in one_jobs.items()},
        "last_jobs_s": {k: v["s"] for k, v in last_jobs.items()},
        "max_rss_mib": memory[worst],
        "max_rss_job": worst,
        "last_max_rss_mib": {k: v["max_rss_mib"] for k, v in last_jobs.items()},
    }
    w = out.write
    w(f"job floor: {floor:.2f} s\n")
    w(f"one new session beside the default three -> updated report: {one:.1f} s ({_per_rule(figures['one_jobs_s'])})\n")
    w(f"{n - 1} more sessions -> {n} beside the default ones: {many:.1f} s\n")
    ok = "met" if figures["ratio"] <= TARGET_RATIO else "MISSED"
    w(
        f"session {n + 1} -> updated report: {last:.1f} s = {figures['ratio']:.2f} x the first new session's "
        f"(target <= {TARGET_RATIO:g} x: {ok}) ({_per_rule(figures['last_jobs_s'])})\n"
    )
    ok = "met" if figures["max_rss_mib"] <= TARGET_MIB else "MISSED"
    w(f"largest job peak memory: {figures['max_rss_mib']:.0f} MiB ({worst}) (target <= {TARGET_MIB:g} MiB: {ok})\n")
    return figures


def markdown_table(figures: dict) -> str:
    """:func:`run`'s figures as Markdown: the three runs, the ratio, memory and the jobs per rule."""
    from .markdown import table

    n = figures["n"]
    rows = [
        ["one new session beside the default three → updated report", f"{figures['one_s']:.1f}", "1.00", ""],
        [f"{n - 1} more sessions → {n} beside the default ones", f"{figures['many_s']:.1f}", "", ""],
        [
            f"session {n + 1} → updated report",
            f"{figures['last_s']:.1f}",
            f"{figures['ratio']:.2f}",
            f"≤ {TARGET_RATIO:g} × the first",
        ],
    ]
    return (
        table(["run", "seconds", "× the first new session", "target"], rows)
        + f"\n\nLargest job peak memory {figures['max_rss_mib']:.0f} MiB ({figures['max_rss_job']}; target ≤ "
        f"{TARGET_MIB:g} MiB). Job floor {figures['job_floor_s']:.2f} s. "
        "Jobs of the first new session (jobs × mean s): "
        f"{_per_rule(figures['one_jobs_s'])}; of session {n + 1}: {_per_rule(figures['last_jobs_s'])}."
    )

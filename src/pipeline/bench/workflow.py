"""``pipeline bench workflow``: the workflow's wall-clock and memory figures, measured in one run.

In fresh copies of the workflow (Snakefile, workflow/, config/ and the default profile) in a
temporary folder, with a fresh ``NUMBA_CACHE_DIR`` (issue 13's figures): a cold ``snakemake`` whose
jobs compile the kernels (the first report after ``pip install`` without ``pipeline compile``);
``pipeline compile`` into a second fresh cache and a cold run in a second copy on it, no-op reruns
(the least of :data:`NOOP_REPEATS`), one new session dropped into ``data/raw/`` (a user's copy of
``orthogonal``) and the updated report; the DE time per trajectory (whole domain, and all its
cells), every job's peak memory and the job time per rule from the ``benchmark:`` files; and, as
the baseline measured in the same run, the job floor: the time of a process that imports what
every job imports (:func:`job_floor`), and the cold and new-session runs with every job in its own
process instead of forked by the job server.
"""

from __future__ import annotations

import json
import os
import shutil
import subprocess
import sys
import tempfile
import time
from pathlib import Path

from ..io.config import REPO_ROOT
from ..jobclient import PEAK_LINE

#: no-op reruns timed, the least reported
NOOP_REPEATS = 3
#: what every job's process imports before its stage runs: the baseline a job's time is read against
JOB_FLOOR = "import pandas, pyarrow.parquet, jsonschema, pipeline.stages"


def job_floor(env: dict, repeats: int = 5) -> float:
    """The least wall-clock time [s] over ``repeats`` of a Python process that imports what every
    job imports (:data:`JOB_FLOOR`) and nothing else: measured in the same run as the workflow, the
    share of the job time no stage can save."""
    best = float("inf")
    for _ in range(repeats):
        t0 = time.perf_counter()
        subprocess.run([sys.executable, "-c", JOB_FLOOR], env=env, check=True)
        best = min(best, time.perf_counter() - t0)
    return best


def _run(workdir: Path, env: dict, *args: str) -> float:
    t0 = time.perf_counter()
    proc = subprocess.run(
        [sys.executable, "-m", "snakemake", *args], cwd=workdir, capture_output=True, text=True, env=env
    )
    if proc.returncode != 0:
        raise SystemExit(f"pipeline bench workflow: snakemake failed:\n{proc.stderr[-2000:]}")
    return time.perf_counter() - t0


def run(out=sys.stdout) -> dict:
    """Time the first report (kernels compiled in the jobs), a cold, a no-op and a new-session run in fresh
    copies, with DE times, job memory and job time per rule; print and return. The cold and the
    new-session runs are timed twice, with the job server (:mod:`pipeline.jobserver`, the default
    of a local run) and with every job in its own process (``R3ENERGY_JOBSERVER=0``: the baseline,
    and the jobs' peak memory, which each job's own process writes at the end of its log:
    ``benchmark:`` measures a ``run:`` job with the snakemake process it runs in)."""
    with tempfile.TemporaryDirectory(prefix="r3energy-bench-") as tmp:
        env = {**os.environ, "NUMBA_CACHE_DIR": str(Path(tmp) / "numba")}
        first = _run(_copy(Path(tmp) / "first"), env)  # the kernels compile in the jobs
        env = {**os.environ, "NUMBA_CACHE_DIR": str(Path(tmp) / "numba-compiled")}
        own_env = {**env, "R3ENERGY_JOBSERVER": "0"}
        t0 = time.perf_counter()
        subprocess.run([sys.executable, "-m", "pipeline.cli", "compile"], env=env, check=True, capture_output=True)
        compiled = time.perf_counter() - t0
        own = _copy(Path(tmp) / "own")
        cold_own = _run(own, own_env)  # on the kernels `pipeline compile` cached, every job its own process
        seconds_own = _job_benchmarks(own)
        memory = _peak_memory(own)
        work = _copy(Path(tmp) / "work")
        cold = _run(work, env)
        noops = [_run(work, env) for _ in range(NOOP_REPEATS)]  # the same work each time: the least is its cost
        noop = min(noops)
        seconds = _job_benchmarks(work)
        de = {}
        for timing in sorted((work / "data" / "processed" / "sweep").glob("*/timing.json")):
            t = json.loads(timing.read_text())
            de[timing.parent.name] = {
                "domain_s": t["de_seconds"]["domain"],
                "all_starts_s": sum(t["de_seconds"].values()),
                "landscape_s": t["grid_seconds"],
            }
        added, rerun = {}, {}
        for name, folder, e in (("own", own, own_env), ("served", work, env)):
            _new_session(folder, "bench_new")  # after the cold run's benchmark files are read
            since = time.time()
            added[name] = _run(folder, e)
            rerun[name] = _job_benchmarks(folder, since)  # the jobs the new session ran
        floor = job_floor(env)
    worst = max(memory, key=memory.get)
    w = out.write
    w(f"first report, the kernels compiled in the jobs (fresh NUMBA_CACHE_DIR): {first:.1f} s   (target <= 30 s)\n")
    w(f"`pipeline compile` (fresh NUMBA_CACHE_DIR): {compiled:.1f} s\n")
    w(
        f"cold `snakemake`, after `pipeline compile` (all {len(seconds)} jobs, --cores 2): {cold:.1f} s   "
        f"(target <= 20 s); every job in its own process (R3ENERGY_JOBSERVER=0, same run): {cold_own:.1f} s, "
        f"the job server {cold / cold_own:.2f}x that; with the compile {compiled + cold:.1f} s, "
        f"{(compiled + cold) / first:.2f}x the first report's\n"
    )
    w(f"no-op rerun: {noop:.2f} s, the least of {', '.join(f'{x:.2f}' for x in noops)}   (target <= 1.5 s)\n")
    w(
        f"one new session dropped into data/raw -> updated report: {added['served']:.1f} s   (target <= 10 s); "
        f"every job in its own process {added['own']:.1f} s, "
        f"the job server {added['served'] / added['own']:.2f}x that\n"
    )
    for name, t in de.items():
        w(
            f"DE {name}: {t['domain_s']:.3f} s over the whole domain (target <= 1 s; the paper: 7741.8 s / 14134.1 s), "
            f"{t['all_starts_s']:.2f} s with the cells, landscape {t['landscape_s']:.2f} s\n"
        )
    w(f"peak memory (jobs in their own processes): largest {memory[worst]:.0f} MiB ({worst})   (target <= 1024 MiB)\n")
    for label, secs in (("job server", seconds), ("own processes", seconds_own)):
        slowest = sorted(secs, key=secs.get, reverse=True)[:5]
        w(
            f"job time, {label}: {sum(secs.values()):.1f} s summed over the jobs; slowest: "
            + ", ".join(f"{name} {secs[name]:.1f} s" for name in slowest)
            + "\n"
        )
    w(
        f"job floor (a process importing what every job imports, same run): {floor:.2f} s; x {len(seconds)} jobs = "
        f"{floor * len(seconds):.1f} s, {100 * floor * len(seconds) / sum(seconds_own.values()):.0f} % of the job "
        f"time in own processes\n"
    )
    w(f"job time per rule (jobs x mean s), job server: {_per_rule(seconds)}\n")
    w(f"job time per rule (jobs x mean s), own processes: {_per_rule(seconds_own)}\n")
    for name in ("served", "own"):
        w(
            f"the new session's run, {name}, job time per rule: {_per_rule(rerun[name])}; "
            f"{sum(rerun[name].values()):.1f} s in all\n"
        )
    return {
        "first_s": first,
        "compile_s": compiled,
        "cold_s": cold,
        "cold_own_s": cold_own,
        "noop_s": noop,
        "new_session_s": added["served"],
        "new_session_own_s": added["own"],
        "de": de,
        "max_rss_mib": memory,
        "job_s": seconds,
        "job_own_s": seconds_own,
        "new_session_job_s": rerun["served"],
        "job_floor_s": floor,
    }


def _job_benchmarks(work: Path, since: float = 0.0) -> dict[str, float]:
    """Wall time [s] of every job whose ``benchmark:`` file was written after ``since`` (a time
    stamp; 0: every job), by the file's name under benchmarks/."""
    seconds = {}
    for bench in sorted((work / "benchmarks").rglob("*.tsv")):
        if bench.stat().st_mtime < since:
            continue
        header, row = (line.split("\t") for line in bench.read_text().splitlines()[:2])
        seconds[str(bench.relative_to(work / "benchmarks"))] = float(row[header.index("s")])
    return seconds


def _peak_memory(work: Path) -> dict[str, float]:
    """Peak memory [MiB] of every job that ran in a process of its own, from the last line of its
    log (:data:`pipeline.jobclient.PEAK_LINE`), by the log's name under logs/."""
    memory = {}
    for log in sorted((work / "logs").rglob("*.log")):
        last = (log.read_text().splitlines() or [""])[-1]
        if last.startswith(PEAK_LINE):
            memory[str(log.relative_to(work / "logs"))] = float(last[len(PEAK_LINE) :].split()[0])
    return memory


def _per_rule(seconds: dict[str, float]) -> str:
    """'rule jobs x mean s, ...', the rules by their summed time."""
    per_rule: dict[str, list[float]] = {}
    for name, value in seconds.items():
        per_rule.setdefault(name.split("/")[0].removesuffix(".tsv"), []).append(value)
    return ", ".join(
        f"{rule} {len(v)} x {sum(v) / len(v):.2f}" for rule, v in sorted(per_rule.items(), key=lambda kv: -sum(kv[1]))
    )


def _copy(work: Path) -> Path:
    """A fresh copy of the workflow (Snakefile, workflow/, config/, the profiles link) in ``work``."""
    work.mkdir(parents=True)
    for item in ("Snakefile", "workflow", "config"):
        src = REPO_ROOT / item
        (shutil.copytree if src.is_dir() else shutil.copy)(src, work / item)
    os.symlink("workflow/profiles", work / "profiles")
    return work


def _new_session(work: Path, name: str) -> None:
    """A user's session ``name``: a copy of the simulated ``orthogonal`` without the simulator's
    marker, its logs naming it."""
    folder = work / "data" / "raw" / name
    shutil.copytree(work / "data" / "raw" / "orthogonal", folder)
    (folder / ".simulated").unlink(missing_ok=True)
    for log in folder.glob("run*.csv"):
        log.write_text(log.read_text().replace("; session: orthogonal", f"; session: {name}"))

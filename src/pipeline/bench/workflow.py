"""``pipeline bench workflow``: the workflow's wall-clock and memory figures, measured in one run.

In fresh copies of the workflow (Snakefile, workflow/, config/ and the default profile) in a
temporary folder, with a fresh ``NUMBA_CACHE_DIR``: a first ``snakemake`` whose jobs compile the
kernels (the first report after ``pip install``), a cold run in a second copy on the kernels it
cached, no-op reruns (the least of :data:`NOOP_REPEATS`), one new session dropped into
``data/raw/`` (a user's copy of ``orthogonal``) and the updated report, ``pipeline compile`` into
a third fresh cache; the DE time per trajectory, every job's time and peak memory from its
``benchmark:`` file (each job is a process of its own), the import time of each rule's job
(``python -X importtime``); and, as the baseline measured in the same run, the job floor: the
time of a process that imports numpy, pandas, pyarrow and scipy (:data:`JOB_FLOOR`), by which
the run times are given (a machine twice as slow doubles both), and Snakemake's own no-op on a
one-rule workflow (:data:`ONE_RULE`), by which the no-op is given. The targets
(:data:`TARGETS`) are in those floors.
"""

from __future__ import annotations

import json
import os
import re
import shlex
import shutil
import subprocess
import sys
import tempfile
import time
from pathlib import Path

from ..io.config import REPO_ROOT

#: no-op reruns timed, the least reported
NOOP_REPEATS = 3
#: what a job's process imports before any stage runs: the baseline the runs' times are read against
JOB_FLOOR = "import numpy, pandas, pyarrow, scipy"
#: Snakemake's no-op floor: a workflow of one rule whose output exists
ONE_RULE = 'rule all:\n    output:\n        "done.txt",\n    shell:\n        "touch {output}"\n'
#: the run-time targets: the runs in job floors, the no-op in Snakemake's own no-op, the DE in s
TARGETS = {"first": 55.0, "cold": 35.0, "new_session": 15.0, "noop": 1.3, "de": 1.0}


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


def snakemake_noop(tmp: Path, env: dict, repeats: int = NOOP_REPEATS) -> float:
    """Snakemake's own no-op [s]: the least of ``repeats`` runs of a one-rule workflow
    (:data:`ONE_RULE`) whose output exists, measured in the same run as the workflow's."""
    one = tmp / "one-rule"
    one.mkdir()
    (one / "Snakefile").write_text(ONE_RULE)
    _run(one, env, "--cores", "1")
    return min(_run(one, env, "--cores", "1") for _ in range(repeats))


def _snakemake(workdir: Path, env: dict, *args: str) -> subprocess.CompletedProcess:
    return subprocess.run(
        [sys.executable, "-m", "snakemake", *args], cwd=workdir, capture_output=True, text=True, env=env
    )


def _run(workdir: Path, env: dict, *args: str) -> float:
    t0 = time.perf_counter()
    proc = _snakemake(workdir, env, *args)
    if proc.returncode != 0:
        raise SystemExit(f"pipeline bench workflow: snakemake failed:\n{proc.stderr[-2000:]}")
    return time.perf_counter() - t0


def tracebacks(text: str) -> int:
    """How many Python tracebacks (or logging errors) a console output holds."""
    return text.count("Traceback (most recent call last)") + text.count("--- Logging error ---")


def run(out=sys.stdout) -> dict:
    """Time the first report (kernels compiled in the jobs), a cold, a no-op and a new-session run
    in fresh copies, with DE times, job time and memory per rule and each rule's import time;
    print and return."""
    with tempfile.TemporaryDirectory(prefix="r3energy-bench-") as tmp:
        env = {**os.environ, "NUMBA_CACHE_DIR": str(Path(tmp) / "numba")}
        first_dir = _copy(Path(tmp) / "first")
        floors = [job_floor(env)]  # before each timed run too: the machine's pace drifts over a bench
        t0 = time.perf_counter()
        first_proc = _snakemake(first_dir, env)
        first = time.perf_counter() - t0
        if first_proc.returncode != 0:
            raise SystemExit(f"pipeline bench workflow: snakemake failed:\n{first_proc.stderr[-2000:]}")
        work = _copy(Path(tmp) / "work")
        floors.append(job_floor(env))
        t0 = time.perf_counter()
        cold_proc = _snakemake(work, env)  # on the kernels the first run cached
        cold = time.perf_counter() - t0
        console = first_proc.stdout + first_proc.stderr + cold_proc.stdout + cold_proc.stderr
        jobs = _job_benchmarks(work)
        noops = [_run(work, env) for _ in range(NOOP_REPEATS)]  # the same work each time: the least is its cost
        noop = min(noops)
        de = {}
        for timing in sorted((work / "data" / "processed" / "sweep").glob("*/timing.json")):
            t = json.loads(timing.read_text())
            de[timing.parent.name] = {
                "domain_s": t["de_seconds"]["domain"],
                "all_starts_s": t["de_all_seconds"],
                "landscape_s": t["grid_seconds"],
            }
        _new_session(work, "bench_new")  # after the cold run's benchmark files are read
        floors.append(job_floor(env))
        since = time.time()
        added = _run(work, env)
        rerun = {name: job["s"] for name, job in _job_benchmarks(work, since).items()}  # the new session's jobs
        if "analyse_session/bench_new.tsv" not in rerun:  # refused: the run timed is not the one meant
            raise SystemExit(f"pipeline bench workflow: the new session was not analysed (jobs: {sorted(rerun)})")
        imports = import_times(work, env)
        compile_env = {**os.environ, "NUMBA_CACHE_DIR": str(Path(tmp) / "numba-compiled")}
        t0 = time.perf_counter()
        subprocess.run(
            [sys.executable, "-m", "pipeline.cli", "compile"], env=compile_env, check=True, capture_output=True
        )
        compiled = time.perf_counter() - t0
        floor = min(*floors, job_floor(env))
        own_noop = snakemake_noop(Path(tmp), env)
    figures = {
        "job_floor_s": floor,
        "snakemake_noop_s": own_noop,
        "first_s": first,
        "cold_s": cold,
        "noop_s": noop,
        "noops_s": noops,
        "new_session_s": added,
        "compile_s": compiled,
        "tracebacks": tracebacks(console),
        "de": de,
        "job_s": {name: job["s"] for name, job in jobs.items()},
        "max_rss_mib": {name: job["max_rss_mib"] for name, job in jobs.items()},
        "new_session_job_s": rerun,
        "import_s": imports,
    }
    write_lines(figures, out)
    return figures


def write_lines(figures: dict, out=sys.stdout) -> None:
    """:func:`run`'s figures as the lines it prints, each run beside its target."""
    floor, own_noop, cold = figures["job_floor_s"], figures["snakemake_noop_s"], figures["cold_s"]
    noop, noops, rerun = figures["noop_s"], figures["noops_s"], figures["new_session_job_s"]
    seconds, memory, imports = figures["job_s"], figures["max_rss_mib"], figures["import_s"]
    worst = max(memory, key=memory.get)
    w = out.write
    w(
        f"job floor (a process importing {JOB_FLOOR.removeprefix('import ')}, the least of 5 before each timed "
        f"run and at the end, same run): {floor:.2f} s\n"
    )
    w(f"Snakemake's own no-op (a one-rule workflow, the least of {NOOP_REPEATS}, same run): {own_noop:.2f} s\n")

    def line(label: str, value: float, key: str) -> None:
        met = "met" if value / floor <= TARGETS[key] else "MISSED"
        w(f"{label}: {value:.1f} s = {value / floor:.1f} job floors   (target <= {TARGETS[key]:g}: {met})\n")

    line("first report, the kernels compiled in its jobs (fresh NUMBA_CACHE_DIR)", figures["first_s"], "first")
    line(f"cold `snakemake` on the cached kernels ({len(seconds)} jobs, --cores 2)", cold, "cold")
    met = "met" if noop / own_noop <= TARGETS["noop"] else "MISSED"
    w(
        f"no-op rerun: {noop:.2f} s = {noop / own_noop:.2f} x Snakemake's own, the least of "
        f"{', '.join(f'{x:.2f}' for x in noops)}   (target <= {TARGETS['noop']:g} x: {met})\n"
    )
    line(
        f"one new session dropped into data/raw -> updated report ({len(rerun)} jobs)",
        figures["new_session_s"],
        "new_session",
    )
    w(f"tracebacks on the console (first and cold run): {figures['tracebacks']}\n")
    w(f"`pipeline compile` (fresh NUMBA_CACHE_DIR): {figures['compile_s']:.1f} s\n")
    for name, t in figures["de"].items():
        w(
            f"DE {name}: {t['domain_s']:.3f} s over the whole domain (target <= {TARGETS['de']:g} s; the paper: "
            f"7741.8 s / 14134.1 s), {t['all_starts_s']:.2f} s with the cells, landscape {t['landscape_s']:.2f} s\n"
        )
    w(f"peak memory of a job: largest {memory[worst]:.0f} MiB ({worst})   (target <= 1024 MiB)\n")
    w(
        f"job time: {sum(seconds.values()):.1f} s summed over the jobs (2 cores: {sum(seconds.values()) / 2:.1f} s; "
        f"the cores busy {busy_share(seconds, cold):.0%} of the cold run)\n"
    )
    w(f"job time per rule (jobs x mean s): {_per_rule(seconds)}\n")
    w(f"the new session's run, job time per rule: {_per_rule(rerun)}; {sum(rerun.values()):.1f} s in all\n")
    w(
        "import time per job (python -X importtime, top-level imports): "
        + ", ".join(f"{rule} {s:.2f} s" for rule, s in sorted(imports.items(), key=lambda kv: -kv[1]))
        + "\n"
    )


def busy_share(job_seconds: dict[str, float], wall: float, cores: int = 2) -> float:
    """The share of a run's ``cores`` x ``wall`` seconds its jobs kept busy: near 1, only less job
    time shortens the run; far below, the order the jobs ran in (the chain to the report) did."""
    return sum(job_seconds.values()) / (cores * wall)


def _job_benchmarks(work: Path, since: float = 0.0) -> dict[str, dict[str, float]]:
    """Wall time [s] and peak memory [MiB] of every job whose ``benchmark:`` file was written after
    ``since`` (a time stamp; 0: every job), by the file's name under benchmarks/."""
    jobs = {}
    for bench in sorted((work / "benchmarks").rglob("*.tsv")):
        if bench.stat().st_mtime < since:
            continue
        header, row = (line.split("\t") for line in bench.read_text().splitlines()[:2])
        values = dict(zip(header, row, strict=True))
        rss = values.get("max_rss", "NA")
        jobs[str(bench.relative_to(work / "benchmarks"))] = {
            "s": float(values["s"]),
            "max_rss_mib": float(rss) if rss not in ("", "NA", "-") else float("nan"),
        }
    return jobs


def _per_rule(seconds: dict[str, float]) -> str:
    """'rule jobs x mean s, ...', the rules by their summed time."""
    per_rule: dict[str, list[float]] = {}
    for name, value in seconds.items():
        per_rule.setdefault(name.split("/")[0].removesuffix(".tsv"), []).append(value)
    return ", ".join(
        f"{rule} {len(v)} x {sum(v) / len(v):.2f}" for rule, v in sorted(per_rule.items(), key=lambda kv: -sum(kv[1]))
    )


def top_level_import_seconds(report: str) -> float:
    """The total of the top-level imports [s] in ``python -X importtime``'s report (its stderr)."""
    total = 0
    for line in report.splitlines():
        m = re.match(r"import time:\s+\d+ \|\s+(\d+) \| (\s*)\S", line)
        if m and not m.group(2):  # not indented: imported by the program itself
            total += int(m.group(1))
    return total / 1e6


def import_times(work: Path, env: dict) -> dict[str, float]:
    """Per rule: the import time [s] of one of its jobs, run again with ``python -X importtime``
    (its command from a dry run, its log moved aside; the same outputs, rewritten)."""
    proc = _snakemake(work, env, "--dry-run", "--printshellcmds", "--forceall")
    commands: dict[str, list[str]] = {}
    for command in re.findall(r"^(?:Shell command: )?(pipeline \S+ .*)$", proc.stdout + proc.stderr, re.M):
        words = shlex.split(command)
        commands.setdefault(words[1], words[1:])
    out = {}
    with tempfile.TemporaryDirectory(prefix="r3energy-imports-") as tmp:
        for rule, words in sorted(commands.items()):
            words = list(words)
            words[words.index("--job-log") + 1] = str(Path(tmp) / f"{rule}.log")
            run = subprocess.run(
                [sys.executable, "-X", "importtime", "-m", "pipeline.cli", *words],
                cwd=work,
                env=env,
                capture_output=True,
                text=True,
            )
            out[rule] = top_level_import_seconds(run.stderr)
    return out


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
    marker and robot (a measured session of the default robot, ``lab``), its logs naming it."""
    import yaml

    folder = work / "data" / "raw" / name
    shutil.copytree(work / "data" / "raw" / "orthogonal", folder)
    (folder / ".simulated").unlink(missing_ok=True)
    spec = yaml.safe_load((folder / "session.yaml").read_text())
    spec.pop("robot_id", None)
    (folder / "session.yaml").write_text(yaml.safe_dump(spec, sort_keys=False))
    for log in folder.glob("run*.csv"):
        log.write_text(log.read_text().replace("; session: orthogonal", f"; session: {name}"))


def markdown_table(figures: dict) -> str:
    """:func:`run`'s figures as Markdown: every run's time in seconds and in job floors (the
    baseline measured in the same run) beside its target, then the jobs' time, memory and imports."""
    from .markdown import table

    floor = figures["job_floor_s"]
    jobs, rerun = figures["job_s"], figures["new_session_job_s"]

    own = figures.get("snakemake_noop_s", float("nan"))

    def row(what, seconds, target=None, unit="job floors", base=floor):
        goal = "" if target is None else f"≤ {target:g} {unit}"
        return [what, f"{seconds:.2f}", f"{seconds / base:.1f}", goal]

    rows = [
        row(f"job floor: a process importing {JOB_FLOOR.removeprefix('import ')}", floor),
        row("Snakemake's own no-op: a one-rule workflow", own),
        row(
            "first report, the kernels compiled in its jobs (fresh `NUMBA_CACHE_DIR`)",
            figures["first_s"],
            TARGETS["first"],
        ),
        row(f"cold `snakemake --cores 2` on the cached kernels ({len(jobs)} jobs)", figures["cold_s"], TARGETS["cold"]),
        [
            f"no-op rerun, the least of {len(figures.get('noops_s', [0]))}",
            f"{figures['noop_s']:.2f}",
            f"{figures['noop_s'] / floor:.1f} ({figures['noop_s'] / own:.2f} × Snakemake's own)",
            f"≤ {TARGETS['noop']:g} × Snakemake's own",
        ],
        row(
            f"one new session dropped into `data/raw/` → updated report ({len(rerun)} jobs)",
            figures["new_session_s"],
            TARGETS["new_session"],
        ),
        row("`pipeline compile`, every kernel into a fresh cache", figures["compile_s"]),
    ]
    for name, t in figures["de"].items():
        rows.append(
            row(f"DE {name}, the whole domain (the paper: 7,741.8 s / 14,134.1 s)", t["domain_s"], TARGETS["de"], "s")
        )
        rows.append(row(f"DE {name} with its cells", t["all_starts_s"]))
    memory = figures["max_rss_mib"]
    worst = max(memory, key=memory.get)
    imports = sorted(figures["import_s"].items(), key=lambda kv: -kv[1])
    return (
        table(["run", "seconds", "job floors", "target"], rows)
        + f"\n\nLargest job peak memory {memory[worst]:.0f} MiB ({worst}; target ≤ 1024 MiB). "
        f"Tracebacks on the console of the first and cold runs: {figures['tracebacks']}. "
        f"Job time of the cold run, {sum(jobs.values()):.1f} s in all (the 2 cores busy "
        f"{busy_share(jobs, figures['cold_s']):.0%} of it), per rule (jobs × mean s): {_per_rule(jobs)}. "
        f"The new session's jobs: {_per_rule(rerun)}. Import time of one job per rule "
        "(`python -X importtime`, top-level imports): " + ", ".join(f"{rule} {s:.2f} s" for rule, s in imports) + "."
    )

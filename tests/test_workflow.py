"""The whole workflow on a small config in a temporary folder: outputs, same bytes twice, and a
dropped-in session reruns only its own jobs and the report."""

from __future__ import annotations

import hashlib
import os
import re
import shutil
import subprocess
import sys
from pathlib import Path

import pandas as pd
import pytest
import yaml

from pipeline.parquet import read_metadata

REPO = Path(__file__).resolve().parents[1]


def _snakemake(workdir: Path, *args: str) -> subprocess.CompletedProcess:
    return subprocess.run([sys.executable, "-m", "snakemake", "--cores", "2", *args], cwd=workdir, capture_output=True, text=True)


def _job_counts(output: str) -> dict[str, int]:
    counts = {}
    block = output.split("Job stats:", 1)[1]
    for line in block.splitlines()[3:]:
        m = re.match(r"^(\w+)\s+(\d+)$", line.strip())
        if not m:
            break
        counts[m.group(1)] = int(m.group(2))
    return counts


def _hashes(root: Path) -> dict[str, str]:
    return {str(p.relative_to(root)): hashlib.sha256(p.read_bytes()).hexdigest()
            for p in sorted(root.glob("data/**/*.parquet"))}


@pytest.fixture(scope="module")
def workdir(tmp_path_factory):
    root = tmp_path_factory.mktemp("workflow")
    for item in ("Snakefile", "workflow", "config"):
        src = REPO / item
        (shutil.copytree if src.is_dir() else shutil.copy)(src, root / item)
    os.symlink("workflow/profiles", root / "profiles")
    cfg_path = root / "config" / "config.yaml"
    cfg = yaml.safe_load(cfg_path.read_text())
    cfg["rig"]["cycles_per_run"] = 2
    cfg["rig"]["logger"].update(lead=[0.5, 1.0], tail=[0.5, 1.0])
    cfg["rig"]["sessions"] = {"orthogonal": cfg["rig"]["sessions"]["orthogonal"]}
    cfg["sweep"].update(grid=[20, 20], cells=2)
    cfg["sweep"]["de"].update(popsize=8, maxiter=15)
    cfg_path.write_text(yaml.safe_dump(cfg, sort_keys=False))
    proc = _snakemake(root)
    assert proc.returncode == 0, proc.stderr[-3000:]
    return root


def test_workflow_produces_the_report_and_the_stage_files(workdir):
    html = (workdir / "reports" / "index.html").read_text()
    assert "Session orthogonal" in html and "Table V" in html and "table_i" in html and "pick_and_place" in html
    assert html.count("data:image/png;base64,") >= 9
    assert not re.search(r"""(src|href)=["']https?://""", html), "the report must not load anything from outside"
    # what the signal stages did is stated: the compensated velocity delay of the simulated drive
    assert "velocity_2 2.5 ms" in html and "aligned on their shared velocity and position signals" in html
    for path in ["data/processed/orthogonal/energy.parquet", "data/processed/orthogonal/validation.parquet",
                 "data/processed/sweep/table_i/de.parquet", "data/interim/orthogonal/synced.parquet"]:
        meta = read_metadata(workdir / path)
        assert meta["stage"] and meta["version"]
    energy = pd.read_parquet(workdir / "data/processed/orthogonal/energy.parquet")
    assert {"cycle", "axis", "method", "energy", "energy_abs"} <= set(energy.columns)
    assert set(energy.method) == {"eq17_raw", "resampled"} and set(energy.axis) == {1, 2, 3}
    de = pd.read_parquet(workdir / "data/processed/sweep/table_i/de.parquet")
    assert list(de.start) == ["domain", "cell 1,1", "cell 1,2", "cell 2,1", "cell 2,2"]
    assert "generation 1, best energy" in (workdir / "logs/sweep/table_i.log").read_text()
    for bench in (workdir / "benchmarks").rglob("*.tsv"):
        assert float(bench.read_text().splitlines()[1].split("\t")[2]) < 1024.0, bench  # max_rss [MiB]


def test_a_no_op_rerun_does_nothing_and_a_rerun_gives_the_same_bytes(workdir):
    proc = _snakemake(workdir, "-n")
    assert "Nothing to be done" in proc.stdout + proc.stderr
    before = _hashes(workdir)
    assert len(before) > 30
    proc = _snakemake(workdir, "--forceall")
    assert proc.returncode == 0, proc.stderr[-3000:]
    assert _hashes(workdir) == before


def test_a_new_session_reruns_only_its_jobs_and_the_report(workdir):
    src = workdir / "data" / "raw" / "orthogonal"
    mine = workdir / "data" / "raw" / "mine"
    shutil.copytree(src, mine)
    (mine / ".simulated").unlink()
    for log in mine.glob("run*.csv"):  # a user's own logs name their own session
        log.write_text(log.read_text().replace("; session: orthogonal", "; session: mine"))
    proc = _snakemake(workdir, "-n")
    assert proc.returncode == 0, proc.stderr[-3000:]
    counts = _job_counts(proc.stdout + proc.stderr)
    assert counts == {"all": 1, "energy": 1, "ingest": 6, "model": 1, "report": 1, "resample": 6, "segment": 6,
                      "synchronise": 1, "total": 24, "validate": 1}
    planned = proc.stdout + proc.stderr
    assert "wildcards: session=orthogonal" not in planned and "wildcards: trajectory" not in planned


def test_slurm_profile_plans_one_group_job_per_session(workdir):
    """The cluster profile parses with the SLURM executor plugin and puts each session's per-run
    stages into one group job (group-components runs=6); a dry run submits nothing."""
    proc = subprocess.run([sys.executable, "-m", "snakemake", "--workflow-profile", "workflow/profiles/slurm",
                           "--dry-run", "--forceall"], cwd=workdir, capture_output=True, text=True)
    assert proc.returncode == 0, proc.stderr[-3000:]
    out = proc.stdout + proc.stderr
    counts = _job_counts(out)
    sessions = counts["synchronise"]  # one a session (a dropped-in session may have joined the simulated one)
    assert sessions >= 1 and counts["segment"] == 6 * sessions
    assert out.count("Group job runs") == sessions  # each session's 18 per-run jobs: one cluster job

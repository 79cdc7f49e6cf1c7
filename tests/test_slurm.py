"""Issue 14: the SLURM profile run for real on a throwaway single-node cluster of this machine.

Runs when ``R3ENERGY_SLURM_TEST=1`` (``.ci/run`` sets it; it needs root and Debian's apt): installs
``slurm-wlm`` and ``munge`` if missing, starts munged, slurmctld and slurmd with
``workflow/profiles/slurm/local-slurm.sh`` (a minimal slurm.conf, all state in a temporary folder),
runs the small test config through ``--workflow-profile workflow/profiles/slurm``, and checks that
the jobs went through sbatch (the executor's job logs) and that every Parquet table is the same
bytes as the local run's. The daemons it started are stopped by their PIDs, whatever happens.
Every command is bounded by ``timeout -s KILL``.
"""

from __future__ import annotations

import os
import shutil
import subprocess
import tempfile
import time
from pathlib import Path

import pytest
from conftest import REPO, new_workdir, parquet_hashes, snakemake_command

pytestmark = [
    pytest.mark.workflow,
    pytest.mark.skipif(
        os.environ.get("R3ENERGY_SLURM_TEST") != "1",
        reason="set R3ENERGY_SLURM_TEST=1 (root, apt) to run SLURM for real",
    ),
]

SCRIPT = REPO / "workflow" / "profiles" / "slurm" / "local-slurm.sh"
#: the whole test's budget [s] (at most 5 minutes), and the SLURM run's share of it
BUDGET_S, RUN_S = 300, 240


def _run(cmd: list[str], seconds: float, **kw) -> subprocess.CompletedProcess:
    return subprocess.run(["timeout", "-s", "KILL", str(int(seconds)), *cmd], capture_output=True, text=True, **kw)


def _install() -> None:
    """slurm-wlm and munge from Debian, unless their daemons are there already."""
    if all(shutil.which(c) for c in ("slurmctld", "slurmd", "munged", "sbatch")):
        return
    env = {**os.environ, "DEBIAN_FRONTEND": "noninteractive"}
    for cmd in (["apt-get", "update", "-qq"], ["apt-get", "install", "-y", "-qq", "slurm-wlm", "munge"]):
        proc = _run(cmd, 120, env=env)
        assert proc.returncode == 0, f"{' '.join(cmd)}: {proc.stderr[-2000:]}"


@pytest.fixture
def cluster():
    """A running single-node cluster: the environment that points SLURM's tools at it, and when
    its setup began (the install included)."""
    began = time.monotonic()
    assert os.geteuid() == 0, "the local cluster needs root"
    _install()
    # munged runs as user munge: its folder's parents must be open to it (pytest's tmp_path is not)
    state = Path(tempfile.mkdtemp(prefix="r3energy-slurm-"))
    state.chmod(0o711)
    start = _run(["bash", str(SCRIPT), "start", str(state)], 90)
    started = {p.name: p.read_text().strip() for p in (state / "pids").glob("*.pid")}
    try:
        assert start.returncode == 0, start.stderr[-3000:]
        assert {"munged.pid", "slurmctld.pid", "slurmd.pid"} <= set(started), started
        env = dict(os.environ)
        for line in start.stdout.splitlines():  # export SLURM_CONF=...; export PATH=DIR/bin:$PATH
            key, _, value = line.removeprefix("export ").partition("=")
            env[key] = value.replace("$PATH", os.environ["PATH"])
        yield env, began
    finally:
        stop = _run(["bash", str(SCRIPT), "stop", str(state)], 60)
        assert stop.returncode == 0, stop.stderr[-2000:]
        for name, pid in started.items():  # exactly the daemons it started, by PID
            assert not Path(f"/proc/{pid}").exists(), f"{name}: pid {pid} still running"
        shutil.rmtree(state, ignore_errors=True)


def test_the_slurm_profile_runs_the_workflow_through_sbatch_as_a_local_run_does(cluster, tmp_path, small_workflow):
    env, began = cluster
    work = new_workdir(tmp_path / "work")
    cmd = snakemake_command(
        work,
        "--workflow-profile",
        str(REPO / "workflow" / "profiles" / "slurm"),
        "--default-resources",
        "slurm_partition=local",
        "--slurm-status-command",
        "squeue",  # no accounting on this cluster: sacct would fail and the run wait in silence
        "--slurm-init-seconds-before-status-checks",
        "5",
        "--slurm-keep-successful-logs",
    )
    proc = _run(cmd, RUN_S, env=env, cwd=work)
    out = proc.stdout + proc.stderr
    assert proc.returncode == 0, out[-4000:]
    # every job went through sbatch: the executor keeps one SLURM log per cluster job
    logs = sorted((work / ".snakemake" / "slurm_logs").rglob("*.log"))
    kinds = {p.relative_to(work / ".snakemake" / "slurm_logs").parts[0] for p in logs}
    expected = {"rule_simulate", "rule_analyse_session", "rule_validate_sessions", "rule_landscape", "rule_sweep"}
    assert kinds == expected, kinds
    assert "rule_report" not in kinds and "rule_publish" not in kinds  # local rules run here
    submitted = sum(1 for line in out.splitlines() if "has been submitted with SLURM jobid" in line)
    assert submitted == len(logs), (submitted, len(logs))
    # the same tables as the local run, byte for byte
    assert parquet_hashes(work) == parquet_hashes(small_workflow)
    assert (work / "reports" / "index.html").exists()
    print(f"SLURM: {len(logs)} cluster jobs, {time.monotonic() - began:.1f} s from the install on")
    assert time.monotonic() - began <= BUDGET_S  # the install, the cluster's start and the run

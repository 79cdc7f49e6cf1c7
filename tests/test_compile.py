"""``pipeline compile`` (its kernel groups in parallel processes) caches every kernel the workflow's
jobs run, in the form they call it: a workflow run after it compiles nothing more."""

from __future__ import annotations

import os
import subprocess
import sys

from conftest import REPO, new_workdir, snakemake

from pipeline.bench.compile import GROUPS, available_cores


def _compiled(cache) -> set[str]:
    """The compiled specialisations numba's cache holds (one .nbc file each)."""
    return {str(p.relative_to(cache)) for p in cache.rglob("*.nbc")}


def test_a_workflow_run_after_pipeline_compile_compiles_no_kernel(tmp_path, monkeypatch):
    cache = tmp_path / "numba"
    monkeypatch.setenv("NUMBA_CACHE_DIR", str(cache))
    config = REPO / ".test" / "config" / "config.yaml"
    done = subprocess.run(
        [sys.executable, "-m", "pipeline.cli", "compile", "--config", str(config)],
        env=os.environ,
        capture_output=True,
        text=True,
        timeout=600,
    )
    assert done.returncode == 0, done.stderr[-2000:]
    workers = min(len(GROUPS), available_cores())
    assert f"({workers} process" in done.stdout
    compiled = _compiled(cache)
    assert len(compiled) > 20  # the model's, the path's, the sweep's and the rig's kernels
    proc = snakemake(new_workdir(tmp_path / "w", config))
    assert proc.returncode == 0, proc.stderr[-3000:]
    assert _compiled(cache) == compiled, f"compiled in the jobs: {sorted(_compiled(cache) - compiled)}"

"""``pipeline compile`` (its kernel groups in parallel processes) caches every kernel the workflow's
jobs run, in the form they call it: a workflow run after it compiles nothing more."""

from __future__ import annotations

import os
import subprocess
import sys
from pathlib import Path

import pytest
from conftest import REPO, new_workdir, snakemake

from pipeline.bench.compile import GROUPS, available_cores


def _compiled(cache) -> set[str]:
    """The compiled specialisations numba's cache holds (one .nbc file each)."""
    return {str(p.relative_to(cache)) for p in cache.rglob("*.nbc")}


@pytest.mark.workflow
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
    # against numba itself: the compile slots' question (holds) finds the files numba wrote
    code = (
        "from pipeline import _numba_cache; "
        "print(_numba_cache.holds('sweep_kernel._sweep_loop'), _numba_cache.holds('servo._servo_loop'))"
    )
    held = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, env=os.environ, check=True)
    assert held.stdout.split() == ["True", "True"]
    proc = snakemake(new_workdir(tmp_path / "w", config))
    assert proc.returncode == 0, proc.stderr[-3000:]
    assert _compiled(cache) == compiled, f"compiled in the jobs: {sorted(_compiled(cache) - compiled)}"
    # the console: nothing to compile said, and its last line of ours names the report
    console = proc.stdout + proc.stderr
    assert "not cached yet" not in console
    assert f"r3energy: the report is {(tmp_path / 'w' / 'reports' / 'index.html').resolve()}" in console
    monkeypatch.setenv("NUMBA_CACHE_DIR", str(tmp_path / "empty"))  # a first run: said once, before any job
    proc = snakemake(tmp_path / "w", "--forcerun", "publish")
    assert proc.returncode == 0 and (proc.stdout + proc.stderr).count("the numba kernels are not cached yet") == 1


def test_the_cache_is_said_to_hold_a_kernel_only_with_its_machine_code(tmp_path, monkeypatch):
    """pipeline._numba_cache.holds, which the workflow's compile slots ask: numba's index and a
    machine-code file of that kernel, in the cache folder this process uses."""
    from pipeline import _numba_cache

    monkeypatch.setattr(_numba_cache, "folder", lambda: tmp_path)
    assert not _numba_cache.holds("servo._servo_loop")
    sub = tmp_path / "rig_0123"
    sub.mkdir()
    (sub / "servo._servo_loop-34.py311.nbi").write_bytes(b"index")
    assert not _numba_cache.holds("servo._servo_loop")  # an index without code: nothing compiled
    (sub / "servo._servo_loop-34.py311.1.nbc").write_bytes(b"code")
    assert _numba_cache.holds("servo._servo_loop")
    assert not _numba_cache.holds("sweep_kernel._sweep_loop")
    monkeypatch.setattr(_numba_cache, "folder", lambda: tmp_path / "missing")
    assert not _numba_cache.holds("servo._servo_loop")


def test_another_numba_version_gets_its_own_cache_folder(tmp_path, monkeypatch):
    """The folder is keyed by the kernels' sources and numba's version file: numba discards an
    index another version wrote, so a shared folder would be said to hold what numba recompiles."""
    from pipeline import _numba_cache

    this = _numba_cache.keyed_folder(tmp_path)
    assert Path(this).parent == tmp_path and _numba_cache.keyed_folder(tmp_path) == this
    installed = _numba_cache._numba_version_file()
    assert b'"version"' in installed  # numba's versioneer file, found without importing numba
    monkeypatch.setattr(_numba_cache, "_numba_version_file", lambda: installed.replace(b'"0.', b'"9.'))
    assert _numba_cache.keyed_folder(tmp_path) != this

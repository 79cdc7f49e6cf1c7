"""Shared fixtures: random robot geometries, the default config, and the workflow run on the small
test config (.test/config) in a temporary working directory."""

from __future__ import annotations

import ast
import shutil
import subprocess
import sys
from pathlib import Path

import numpy as np
import pytest

from pipeline.io.config import load_config
from pipeline.model import Robot

DEFAULT_ROBOT = {
    "a": [0.15, 0.25, 0.20],
    "d": [0.30, 0.04, 0.0],
    "alpha": [-np.pi / 2, np.pi, 0.0],
    "masses": {"mE1": 0.56, "m1": 2.3, "mE2": 0.36, "m2": 1.7, "mE3": 0.17, "mC": 0.0},
}


def random_robot(rng: np.random.Generator, base_inertia: bool = True) -> Robot:
    """A robot of general geometry: lengths, offsets, torsions and masses drawn at random."""
    return Robot(
        a=rng.uniform(-0.5, 0.5, 3),
        d=rng.uniform(-0.5, 0.5, 3),
        alpha=rng.uniform(-np.pi, np.pi, 3),
        link_masses=rng.uniform(0.1, 3.0, 3),
        origin_masses=rng.uniform(0.0, 3.0, 3),
        base_inertia=rng.uniform(0.0, 0.05) if base_inertia else 0.0,
    )


@pytest.fixture
def rng() -> np.random.Generator:
    return np.random.default_rng(20221314)


@pytest.fixture
def default_robot() -> Robot:
    return Robot.from_config(DEFAULT_ROBOT)


@pytest.fixture(scope="module")
def config() -> dict:
    """The default config (validated, defaults filled); a fresh copy for every test module."""
    return load_config()


REPO = Path(__file__).resolve().parents[1]


def snakemake_command(workdir: Path, *args: str, cores: int = 2) -> list[str]:
    """The command line that runs the repository's workflow (workflow/Snakefile) in ``workdir``."""
    return [
        sys.executable,
        "-m",
        "snakemake",
        "--snakefile",
        str(REPO / "workflow" / "Snakefile"),
        "--directory",
        str(workdir),
        "--cores",
        str(cores),
        *args,
    ]


def snakemake(workdir: Path, *args: str, cores: int = 2) -> subprocess.CompletedProcess:
    """Run the repository's workflow (workflow/Snakefile) in ``workdir``."""
    return subprocess.run(snakemake_command(workdir, *args, cores=cores), capture_output=True, text=True)


def loaded_modules(code: str, prefixes: tuple[str, ...]) -> list[str]:
    """The modules named by ``prefixes`` (a top-level name or a dotted prefix) that a fresh
    interpreter has loaded after running ``code``: what a job importing that code pays for."""
    probe = f"{code}\nimport sys\nprint(sorted(m for m in sys.modules if m.startswith({prefixes!r})))\n"
    out = subprocess.run([sys.executable, "-c", probe], capture_output=True, text=True, check=True).stdout
    return ast.literal_eval(out)


def as_measured(folder: Path) -> Path:
    """A simulated session's folder made a measured one's: its session.yaml names no robot (lab)."""
    import yaml

    yaml_file = folder / "session.yaml"
    session = yaml.safe_load(yaml_file.read_text())
    session.pop("robot_id", None)
    yaml_file.write_text(yaml.safe_dump(session, sort_keys=False))
    return folder


def user_session(
    root: Path, name: str, trajectory: str | None = None, alpha: list[float] | None = None, rename_header: bool = True
) -> Path:
    """A user's copy of the simulated session ``orthogonal``: no simulator marker, its logs naming
    it (unless not ``rename_header``), optionally another trajectory and alpha."""
    import yaml

    folder = root / "data" / "raw" / name
    shutil.copytree(root / "data" / "raw" / "orthogonal", folder)
    (folder / ".simulated").unlink()
    as_measured(folder)
    if rename_header:
        for log in folder.glob("run*.csv"):
            log.write_text(log.read_text().replace("; session: orthogonal", f"; session: {name}"))
    if trajectory is not None:
        yaml_file = folder / "session.yaml"
        session = yaml.safe_load(yaml_file.read_text())
        session["trajectory"] = trajectory
        session["alpha"] = alpha if alpha is not None else session["alpha"]
        yaml_file.write_text(yaml.safe_dump(session, sort_keys=False))
    return folder


def parquet_hashes(root: Path, pattern: str = "data/**/*.parquet") -> dict[str, str]:
    """SHA-256 of every Parquet file under ``root`` matching ``pattern``, by relative path."""
    import hashlib

    return {str(p.relative_to(root)): hashlib.sha256(p.read_bytes()).hexdigest() for p in sorted(root.glob(pattern))}


def new_workdir(root: Path, config: Path = REPO / ".test" / "config" / "config.yaml") -> Path:
    """A working directory holding only ``config/config.yaml`` (by default the small test config)."""
    (root / "config").mkdir(parents=True)
    shutil.copy(config, root / "config" / "config.yaml")
    return root


@pytest.fixture(scope="session")
def small_workflow(tmp_path_factory) -> Path:
    """The whole workflow run once on the small test config; tests that change it work on a copy."""
    from pipeline.bench.workflow import tracebacks

    root = new_workdir(tmp_path_factory.mktemp("workflow"))
    proc = snakemake(root)
    assert proc.returncode == 0, proc.stderr[-3000:]
    # no traceback and no logging error on the console, on every Snakemake the project allows
    assert tracebacks(proc.stdout + proc.stderr) == 0, proc.stderr[-3000:]
    # the console's last line names the report (after Snakemake's own runtime line)
    last = (proc.stderr.strip().splitlines() or [""])[-1]
    assert last == f"r3energy: the report is {(root / 'reports' / 'index.html').resolve()}", last
    return root


def copy_workdir(src: Path, dst: Path) -> Path:
    """A copy of a finished working directory (outputs, logs and Snakemake's records, times kept)."""
    shutil.copytree(src, dst, symlinks=True)
    return dst


#: the test modules whose workflow tests assert what Snakemake itself does: which jobs run and rerun,
#: how a failed or killed job and a refused config end, Snakemake's report, the SLURM profile. The
#: workflow tests of other modules use the run only for its files (the stages' reads, the report in
#: a browser, the kernel cache, the documented commands), whose bytes no Snakemake version changes
ENGINE_MODULES = frozenset({"test_workflow", "test_workflow_rig", "test_robustness", "test_slurm"})


def pytest_collection_modifyitems(items):
    """Every test that needs the workflow run (the ``small_workflow`` fixture, directly or through
    another fixture) is a ``workflow`` test: ``pytest -m "not workflow"`` is the fast inner loop.
    A test that runs snakemake itself carries the mark in its module. A workflow test of
    :data:`ENGINE_MODULES` is also an ``engine`` test: ``.ci/run`` runs those again with every
    dependency at the lowest version allowed (``.ci/lowest.txt``)."""
    for item in items:
        if "small_workflow" in getattr(item, "fixturenames", ()):
            item.add_marker(pytest.mark.workflow)
        if item.get_closest_marker("workflow") and item.module.__name__.rpartition(".")[2] in ENGINE_MODULES:
            item.add_marker(pytest.mark.engine)

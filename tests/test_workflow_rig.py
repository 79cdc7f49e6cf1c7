"""The Snakemake workflow's rig part: one simulate job per simulated session, user sessions safe."""

from __future__ import annotations

import pytest
import yaml
from conftest import REPO, new_workdir, snakemake

pytestmark = pytest.mark.workflow


@pytest.fixture
def workdir(tmp_path):
    return new_workdir(tmp_path, REPO / "config" / "config.yaml")


def _dry_run(workdir):
    return snakemake(workdir, "-n", "--quiet", "rules", cores=1)


def test_dry_run_plans_one_simulation_per_session(workdir):
    proc = _dry_run(workdir)
    assert proc.returncode == 0, proc.stderr
    n = len(yaml.safe_load((workdir / "config" / "config.yaml").read_text())["rig"]["sessions"])
    assert n >= 3 and "simulate" in proc.stdout and f" {n}" in proc.stdout.split("simulate", 1)[1].splitlines()[0]


def test_a_users_session_folder_is_never_a_simulation_target(workdir):
    mine = workdir / "data" / "raw" / "mine"
    mine.mkdir(parents=True)
    (mine / "session.yaml").write_text("trajectory: table_i\n")
    proc = _dry_run(workdir)
    assert proc.returncode == 0, proc.stderr
    n = len(yaml.safe_load((workdir / "config" / "config.yaml").read_text())["rig"]["sessions"])
    assert f" {n}" in proc.stdout.split("simulate", 1)[1].splitlines()[0]
    clash = workdir / "data" / "raw" / "orthogonal"
    clash.mkdir(parents=True)
    (clash / "session.yaml").write_text("trajectory: table_i\n")
    proc = _dry_run(workdir)
    assert proc.returncode != 0
    assert "data/raw/orthogonal is a user session" in proc.stdout + proc.stderr


def test_a_bad_config_is_refused_before_any_job(workdir):
    cfg = workdir / "config" / "config.yaml"
    cfg.write_text(cfg.read_text().replace("mE1: 0.56", "mE1: -0.56"))
    proc = _dry_run(workdir)
    assert proc.returncode != 0
    assert "mE1" in proc.stdout + proc.stderr

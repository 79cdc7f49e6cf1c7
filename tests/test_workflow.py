"""The whole workflow on the small test config (.test/config): outputs, same bytes twice, reruns
that follow exactly what changed (a new session, a removed run, an edited config value), the
Snakemake report and the SLURM profile's plan."""

from __future__ import annotations

import re
import zipfile
from pathlib import Path

import numpy as np
import pandas as pd
import pytest
import yaml
from conftest import copy_workdir, parquet_hashes, snakemake, user_session

from pipeline.io.parquet import read_metadata
from pipeline.report.names import caption


def _job_counts(output: str) -> dict[str, int]:
    counts = {}
    if "Job stats:" not in output:
        return counts
    block = output.split("Job stats:", 1)[1]
    for line in block.splitlines()[3:]:
        m = re.match(r"^(\w+)\s+(\d+)$", line.strip())
        if not m:
            break
        counts[m.group(1)] = int(m.group(2))
    return counts


def _edit_config(root: Path, edit) -> None:
    path = root / "config" / "config.yaml"
    cfg = yaml.safe_load(path.read_text())
    edit(cfg)
    path.write_text(yaml.safe_dump(cfg, sort_keys=False))


def _planned(proc) -> tuple[dict[str, int], str]:
    out = proc.stdout + proc.stderr
    assert proc.returncode == 0, out[-3000:]
    return _job_counts(out), out


def test_workflow_produces_the_report_and_the_stage_files(small_workflow):
    workdir = small_workflow
    html = (workdir / "reports" / "index.html").read_text()
    assert "Session orthogonal" in html and "Table V" in html and "table_i" in html and "pick_and_place" in html
    assert html.count("data:image/png;base64,") >= 9
    assert not re.search(r"""(src|href)=["']https?://""", html), "the report must not load anything from outside"
    # what the signal stages did is stated: the compensated velocity delay of the simulated drive
    assert "velocity_2 2.5 ms" in html and "aligned on their shared velocity and position signals" in html
    for path in [
        "data/processed/orthogonal/energy.parquet",
        "data/validation/orthogonal/validation.parquet",
        "data/processed/sweep/table_i/de.parquet",
        "data/interim/orthogonal/synced.parquet",
    ]:
        meta = read_metadata(workdir / path)
        assert meta["stage"] and meta["version"]
    energy = pd.read_parquet(workdir / "data/processed/orthogonal/energy.parquet")
    assert {"cycle", "axis", "method", "energy", "energy_abs"} <= set(energy.columns)
    assert set(energy.method) == {"eq17_raw", "resampled"} and set(energy.axis) == {1, 2, 3}
    de = pd.read_parquet(workdir / "data/processed/sweep/table_i/de.parquet")
    assert list(de[de.objective == "absolute"].start) == ["domain", "cell 1,1", "cell 1,2", "cell 2,1", "cell 2,2"]
    # and the optima of the drive and electrical objectives (the rig writes its winding resistance)
    assert list(de[de.objective != "absolute"].objective) == ["drive", "electrical"]
    assert read_metadata(workdir / "data/processed/sweep/table_i/de.parquet")["params"]["skipped"] == {}
    comparison = pd.read_parquet(workdir / "data/processed/sweep/table_i/comparison.parquet")
    names = set(" = ".join(comparison.architecture).split(" = "))
    assert {"robust optimum of absolute", "the paper's optimum", "Table VI architecture 1"} <= names, names
    assert (comparison.margin_deg <= comparison[["margin_alpha1_deg", "margin_alpha2_deg"]].min(axis=1)).all()
    assert "The paper's architectures in this model" in html and "margin to infeasibility" in html
    drive = pd.read_parquet(workdir / "data/processed/orthogonal/drive.parquet")
    assert len(drive) == 18 and drive.identifiable.any()  # 3 axes x 6 parameters
    assert set(drive.parameter) == {
        "rotor_inertia",
        "coulomb",
        "viscous",
        "efficiency",
        "coulomb_speed",
        "dither_speed",
    }
    summary = pd.read_parquet(workdir / "data/processed/orthogonal/energy_summary.parquet")
    assert ((summary.ci_low <= summary["mean"]) & (summary["mean"] <= summary.ci_high)).all()
    validation = pd.read_parquet(workdir / "data/validation/orthogonal/validation.parquet")
    assert set(validation.model) == {"rigid", "drive", "drive_measured"}
    # the error as a share of the axis' |E|: for |E| itself, one minus model over experiment
    v = validation[validation.quantity == "energy_abs"]
    assert np.allclose(v.error_share_abs, 1.0 - v.model_total / v.experiment_total)
    signed = validation[validation.quantity == "energy"].merge(v, on=["axis", "model"], suffixes=("", "_abs"))
    share = (signed.experiment_total - signed.model_total) / signed.experiment_total_abs
    assert np.allclose(signed.error_share_abs, share)
    assert "generation 1, best energy" in (workdir / "logs/sweep/table_i.log").read_text()


def test_a_no_op_rerun_does_nothing_and_a_rerun_gives_the_same_bytes(small_workflow, tmp_path):
    workdir = copy_workdir(small_workflow, tmp_path / "w")
    proc = snakemake(workdir, "-n")
    assert "Nothing to be done" in proc.stdout + proc.stderr
    before = parquet_hashes(workdir)
    assert len(before) > 30
    proc = snakemake(workdir, "--forceall")
    assert proc.returncode == 0, proc.stderr[-3000:]
    assert parquet_hashes(workdir) == before


def test_a_new_session_reruns_only_its_jobs_and_the_report(small_workflow, tmp_path):
    workdir = copy_workdir(small_workflow, tmp_path / "w")
    user_session(workdir, "mine")
    counts, planned = _planned(snakemake(workdir, "-n"))
    # its own job; and, as its losses join the pool: the validations (each session's is predicted
    # by the others' losses) and the sweeps (pooled losses); not the simulation, not the landscape
    assert counts == {
        "all": 1,
        "analyse_session": 1,
        "publish": 1,
        "report": 1,
        "sweep": 2,
        "total": 7,
        "validate_sessions": 1,
    }
    session_jobs = [
        b for b in re.split(r"(?m)^(?=(?:local)?rule \w+:|\[)", planned) if b.startswith("rule analyse_session:")
    ]
    assert len(session_jobs) == 1 and "wildcards: session=mine" in session_jobs[0]


def test_a_removed_run_is_no_longer_read(small_workflow, tmp_path):
    """A run cut off mid-line keeps its complete records, named on the console and in the report;
    removing a run's log drops that run from every per-session table: synchronise, energy and
    their dependants rerun on the runs that are left; the stale interim files are not read."""
    workdir = copy_workdir(small_workflow, tmp_path / "w")
    mine = user_session(workdir, "mine")
    cut = mine / "run05.csv"  # an export cut off mid-line: the run goes on with its complete records
    cut.write_text(cut.read_text()[:-5])
    before = cut.read_bytes()
    proc = snakemake(workdir)
    assert proc.returncode == 0, proc.stderr[-3000:]
    assert "ingest: mine/run05: cut off mid-line" in proc.stderr and cut.read_bytes() == before
    assert "run05" in set(pd.read_parquet(workdir / "data/processed/mine/energy.parquet").run)
    html = (workdir / "reports" / "index.html").read_text()
    assert re.search(r"kept in part: run05 \(cut off mid-line.{0,40}: its last line, \d+, dropped", html), re.findall(
        r".{80}cut off.{80}", html
    )
    (mine / "run06.csv").unlink()
    counts, _ = _planned(snakemake(workdir, "-n"))
    assert counts == {
        "all": 1,
        "analyse_session": 1,
        "publish": 1,
        "report": 1,
        "sweep": 2,
        "total": 7,
        "validate_sessions": 1,
    }
    proc = snakemake(workdir)
    assert proc.returncode == 0, proc.stderr[-3000:]
    runs = workdir / "data/interim/mine/runs"  # the session job's folder output, written anew
    assert sorted(p.name for p in runs.iterdir() if p.is_dir()) == [f"run{r:02d}" for r in range(1, 6)]
    for table in (
        "data/processed/mine/energy.parquet",
        "data/processed/mine/power.parquet",
        "data/interim/mine/synced.parquet",
        "data/interim/mine/offsets.parquet",
    ):
        runs = set(pd.read_parquet(workdir / table).run)
        assert "run06" not in runs and {"run01", "run05"} <= runs, table


def test_an_edited_config_value_reruns_exactly_the_jobs_that_read_it(small_workflow, tmp_path):
    """path.max_step is read by every landscape and sweep and by the model of a session on a Cartesian trajectory
    (not by a joint-space session's model or its signal stages); signal.max_lag_s by the
    synchronisation and what depends on it."""
    workdir = copy_workdir(small_workflow, tmp_path / "w")
    sweeps = [f"data/processed/sweep/{t}/de.parquet" for t in ("table_i", "pick_and_place")]
    _edit_config(workdir, lambda cfg: cfg["path"].update(max_step=0.3))
    counts, _ = _planned(snakemake(workdir, "-n", *sweeps, "data/processed/orthogonal/model.parquet"))
    assert counts == {"landscape": 2, "sweep": 2, "total": 4}
    # a signal setting: the synchronisation and what depends on it, nothing upstream (the
    # validation predicts with the other sessions' losses: here there is none)
    _edit_config(workdir, lambda cfg: cfg["path"].update(max_step=0.25) or cfg["signal"].update(max_lag_s=0.4))
    counts, _ = _planned(snakemake(workdir, "-n", "data/validation"))
    assert counts == {"analyse_session": 1, "total": 2, "validate_sessions": 1}
    _edit_config(workdir, lambda cfg: cfg["signal"].update(max_lag_s=0.5))
    best = pd.read_parquet(workdir / "data/processed/sweep/pick_and_place/de.parquet").iloc[0]
    assert best.feasible
    user_session(workdir, "pp", trajectory="pick_and_place", alpha=[float(best.alpha1), float(best.alpha2)])
    targets = ["data/processed/pp/model.parquet", "data/processed/orthogonal/model.parquet"]
    proc = snakemake(workdir, *targets)
    assert proc.returncode == 0, proc.stderr[-3000:]
    _edit_config(workdir, lambda cfg: cfg["path"].update(max_step=0.3))
    counts, planned = _planned(snakemake(workdir, "-n", *targets))
    assert counts == {"analyse_session": 1, "total": 1} and "wildcards: session=pp" in planned


def test_snakemakes_own_report_has_every_figure_in_its_category(small_workflow, tmp_path):
    workdir = copy_workdir(small_workflow, tmp_path / "w")
    proc = snakemake(workdir, "--report", "report.zip", cores=1)
    assert proc.returncode == 0, proc.stderr[-3000:]
    with zipfile.ZipFile(workdir / "report.zip") as zf:
        names = zf.namelist()
        text = "".join(zf.read(n).decode("utf-8", "replace") for n in names if n.endswith((".html", ".js")))
    pngs = [Path(n).name for n in names if n.endswith(".png")]
    # a session's four figures (raw, cycles, Fig. 12, 13), a task's four (Fig. 14-17), each once
    assert pngs.count("orthogonal.png") == 4 and pngs.count("table_i.png") == pngs.count("pick_and_place.png") == 4
    assert "Sessions" in text and "Sweep" in text and "Architectures (Table VI)" in text
    for kind in ("raw", "velocity_fit", "landscape"):  # each kind's caption, the same file the page's figcaption reads
        assert caption(kind)[:30] in text, kind


def test_slurm_profile_plans_one_cluster_job_per_session(small_workflow):
    """The cluster profile parses with the SLURM executor plugin and plans a session's whole
    analysis as one job (its runs' stages inside it); a dry run submits nothing."""
    repo = Path(__file__).resolve().parents[1]
    proc = snakemake(
        small_workflow, "--workflow-profile", str(repo / "workflow" / "profiles" / "slurm"), "--dry-run", "--forceall"
    )
    out = proc.stdout + proc.stderr
    assert proc.returncode == 0, out[-3000:]
    counts = _job_counts(out)
    assert counts["analyse_session"] == counts["simulate"] == 1 and counts["validate_sessions"] == 1
    assert "Group job" not in out


def _sweep_threads(out: str) -> set[int]:
    blocks = [b for b in re.split(r"(?m)^(?=(?:local)?rule \w+:|\[)", out) if b.startswith("rule sweep:")]
    assert len(blocks) == 2, out[-3000:]  # one per trajectory
    return {int(m.group(1)) if (m := re.search(r"threads: (\d+)", b)) else 1 for b in blocks}


def test_the_sweeps_share_the_cores_side_by_side(small_workflow):
    """Two trajectories on 2 cores: one thread each (both sweeps run at once); on 4 cores, 2 each."""
    _, two = _planned(snakemake(small_workflow, "-n", "--forcerun", "sweep", cores=2))
    _, four = _planned(snakemake(small_workflow, "-n", "--forcerun", "sweep", cores=4))
    assert _sweep_threads(two) == {1} and _sweep_threads(four) == {2}


@pytest.mark.workflow
def test_only_a_cold_kernel_cache_makes_the_compiling_jobs_wait_for_each_other(tmp_path, monkeypatch):
    """The default profile's compile slots (workflow/rules/common.smk, compile_slot): a job of the
    simulations or of the landscape claims its slot while the cache lacks the rule's kernels, none
    once it holds them; the simulations go first (priority)."""
    from conftest import new_workdir

    def planned(cache: Path) -> str:
        monkeypatch.setenv("NUMBA_CACHE_DIR", str(cache))
        work = new_workdir(tmp_path / f"work-{cache.name}")
        proc = snakemake(work, "-n")
        assert proc.returncode == 0, proc.stderr[-3000:]
        return proc.stdout + proc.stderr

    cold = planned(tmp_path / "cold")
    assert re.search(r"rule simulate:(?:(?!\n\n).)*compile_rig=1", cold, re.S)
    assert re.search(r"rule landscape:(?:(?!\n\n).)*compile_sweep=1", cold, re.S)
    warm = tmp_path / "warm" / "numba" / "kernels_0123"
    warm.mkdir(parents=True)
    for kernel in ("servo._servo_loop", "sweep_kernel._sweep_loop"):  # the files numba writes for a kernel
        (warm / f"{kernel}-34.py311.nbi").write_bytes(b"index")
        (warm / f"{kernel}-34.py311.1.nbc").write_bytes(b"code")
    hot = planned(warm.parent)
    assert re.search(r"rule simulate:(?:(?!\n\n).)*compile_rig=0", hot, re.S)
    assert re.search(r"rule landscape:(?:(?!\n\n).)*compile_sweep=0", hot, re.S)


def test_only_your_logs_runs_the_measured_sessions_alone(small_workflow, tmp_path):
    """``--config simulate=false``: the measured sessions only (the rig's folders left alone), no
    truth and no accuracy section; the report says which sessions are measured. With no measured
    session at all it says so in one line before any job."""
    workdir = copy_workdir(small_workflow, tmp_path / "w")
    proc = snakemake(workdir, "-n", "--config", "simulate=false")
    out = proc.stdout + proc.stderr
    assert proc.returncode != 0 and "no session to analyse: simulate is false" in out, out[-2000:]
    assert "Traceback" not in out
    user_session(workdir, "mine")
    proc = snakemake(workdir, "--config", "simulate=false")
    assert proc.returncode == 0, (proc.stdout + proc.stderr)[-3000:]
    html = (workdir / "reports" / "index.html").read_text()
    assert "Session mine" in html and "Session orthogonal" not in html
    assert ">measured</td>" in html and ">simulated</td>" not in html
    assert "Accuracy against the simulated rig" not in html and "5. Versions and configuration" in html
    validation = read_metadata(workdir / "data" / "validation" / "mine" / "validation.parquet")
    assert "orthogonal" not in str(validation["params"].get("drive_from", "")), validation
    # by default both, each marked
    proc = snakemake(workdir)
    assert proc.returncode == 0, proc.stderr[-3000:]
    html = (workdir / "reports" / "index.html").read_text()
    assert ">measured</td>" in html and ">simulated</td>" in html and "Accuracy against the simulated rig" in html


def test_losses_pool_over_one_robots_sessions_only(small_workflow, tmp_path):
    """Two measured sessions of robot lab beside the simulated one: each is predicted by the other
    lab session only, the simulated session by none of them, and the sweep's drive objective pools
    robot lab's (the one robot with measured sessions); the metadata says whose. A session of
    another robot alone: no other session can predict it, and the sweep falls back to the rig."""
    workdir = copy_workdir(small_workflow, tmp_path / "w")
    for name in ("mine", "mine2"):
        user_session(workdir, name)
    proc = snakemake(workdir)
    assert proc.returncode == 0, proc.stderr[-3000:]
    processed, validations = workdir / "data" / "processed", workdir / "data" / "validation"

    def params(path):
        return read_metadata(path)["params"]

    mine = params(validations / "mine" / "validation.parquet")
    assert mine["robot_id"] == "lab" and mine["loss_sessions"] == ["mine2"], mine
    own = params(validations / "orthogonal" / "validation.parquet")
    assert own["robot_id"] == "simulated" and own["loss_sessions"] == ["orthogonal"], own
    assert "no other session of robot simulated can predict it" in own["drive_from"]
    de = params(processed / "sweep" / "table_i" / "de.parquet")
    assert de["robot_id"] == "lab" and de["loss_sessions"] == ["mine", "mine2"], de
    html = (workdir / "reports" / "index.html").read_text()
    assert "The losses of robot lab pooled over its sessions mine, mine2" in html
    assert "The losses of robot simulated pooled over its sessions orthogonal" in html
    # another robot's lone session
    figures = workdir / "reports" / "figures"
    before = {str(p.relative_to(figures)): p.read_bytes() for p in figures.glob("*/*.png")}
    solo = user_session(workdir, "solo")
    spec = yaml.safe_load((solo / "session.yaml").read_text())
    (solo / "session.yaml").write_text(yaml.safe_dump({**spec, "robot_id": "ur5"}, sort_keys=False))
    proc = snakemake(workdir)
    assert proc.returncode == 0, proc.stderr[-3000:]
    # the report draws the new session's four figures and at most the tasks' ones: the other
    # sessions' figures read only their own files, so the cache gives them without drawing
    line = re.search(r"report: (\d+) figures drawn, (\d+) unchanged", (workdir / "logs" / "report.log").read_text())
    drawn, copied = int(line[1]), int(line[2])
    tasks = 2 * 4  # two trajectories, four figures each (Table VI's three, the landscape)
    kept = {k: v for k, v in before.items() if k.split("/")[1] in ("orthogonal.png", "mine.png", "mine2.png")}
    assert len(kept) == 12 and copied >= 12 and 4 <= drawn <= 4 + tasks, line[0]
    assert {k: (figures / k).read_bytes() for k in kept} == kept
    lone = params(validations / "solo" / "validation.parquet")
    assert lone["robot_id"] == "ur5" and "no other session of robot ur5 can predict it" in lone["drive_from"]
    assert params(validations / "mine" / "validation.parquet")["loss_sessions"] == ["mine2"]
    de = params(processed / "sweep" / "table_i" / "de.parquet")
    assert de["robot_id"] == "simulated" and de["loss_sessions"] == ["orthogonal"], de


def test_the_report_and_validation_outputs_stay_few_as_sessions_are_added(small_workflow, tmp_path):
    """The report rule's outputs are the page and a folder per figure kind, and validate_sessions'
    one folder, however many sessions: Snakemake records each output of a job with a checksum of
    each of its inputs, so outputs that grew with the sessions would make that time grow with
    their square."""
    from pipeline.report.names import CATEGORIES

    def outputs(root: Path, rule: str = "report") -> list[str]:
        _, out = _planned(snakemake(root, "-n", "--forcerun", rule))
        blocks = re.split(r"(?m)^(?=(?:local)?rule \w+:)", out)
        block = next(b for b in blocks if b.startswith((f"rule {rule}:", f"localrule {rule}:")))
        return re.search(r"(?m)^\s+output: (.*)$", block).group(1).split(", ")

    workdir = copy_workdir(small_workflow, tmp_path / "w")
    before = outputs(workdir)
    assert outputs(workdir, "validate_sessions") == ["data/validation"]  # every session's, one folder
    for name in ("lab_a", "lab_b"):
        user_session(workdir, name)
    after = outputs(workdir)
    assert len(before) == len(after) == 1 + len(CATEGORIES)
    assert {f"reports/figures/{kind}" for kind in CATEGORIES} < set(after)
    assert outputs(workdir, "validate_sessions") == ["data/validation"]


def test_the_excitation_rule_writes_a_listed_sessions_program_and_reruns_nothing_else(small_workflow, tmp_path):
    """excitation.sessions lists a session: its identification program is one more job (the others'
    config is unchanged), a program the joint_file reader takes; an unknown name stops the workflow
    in one line before any job."""
    from pipeline.motion.joint_file import read_joint_file

    workdir = copy_workdir(small_workflow, tmp_path / "w")
    listed = tmp_path / "excitation.yaml"
    quick = {"sessions": ["orthogonal"], "harmonics": 1, "starts": 1, "maxiter": 10, "cycle": 9.0}
    listed.write_text(yaml.safe_dump({"excitation": quick}))
    counts, _ = _planned(snakemake(workdir, "-n", "--configfile", str(listed)))
    assert counts == {"all": 1, "excitation": 1, "total": 2}, counts
    proc = snakemake(workdir, "--configfile", str(listed))
    assert proc.returncode == 0, proc.stderr[-3000:]
    t, q = read_joint_file(workdir / "data/excitation/orthogonal/program.csv", 9.0)
    assert t[0] == 0.0 and np.allclose(q[0], q[-1])
    table = pd.read_parquet(workdir / "data/excitation/orthogonal/assessment.parquet")
    assert (
        len(table) == 15
        and read_metadata(workdir / "data/excitation/orthogonal/assessment.parquet")["params"]["feasible"]
    )
    assert "predicted 95 % half-widths" in (workdir / "logs/excitation/orthogonal.log").read_text()
    listed.write_text(yaml.safe_dump({"excitation": {"sessions": ["nosuch"]}}))
    proc = snakemake(workdir, "-n", "--configfile", str(listed))
    assert proc.returncode != 0
    assert "excitation.sessions: 'nosuch' is not a session" in proc.stdout + proc.stderr

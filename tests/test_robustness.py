"""A bad session never sinks the others, never runs code, never goes stale; every refusal is one line.

A corpus of broken user sessions is dropped beside a good one into a copy of the small workflow:
each is refused before any job runs, with its reason in one line on the console and in the report,
while the good session and the report complete. A bad config stops everything before any job; a
job that fails on an input error says why in one line and leaves the previous report in place.
"""

from __future__ import annotations

import copy
import shutil
import time
from pathlib import Path

import pytest
import yaml
from conftest import as_measured, copy_workdir, parquet_hashes, snakemake, snakemake_command, user_session

from pipeline.errors import refusal
from pipeline.io.discover import check_session
from pipeline.io.guard import load_yaml, session_name_problem

ALIAS_BOMB = "a: &a [x, x, x, x, x, x, x, x, x]\n" + "".join(
    f"{c}: &{c} [{', '.join(['*' + p] * 9)}]\n" for p, c in zip("abcdefgh", "bcdefghi", strict=True)
)


def _corpus(root: Path) -> dict[str, str]:
    """Drop the broken sessions; returns {folder name: a phrase its refusal must contain}."""
    expect = {}
    user_session(root, "$(touch INJECTED)")
    expect["$(touch INJECTED)"] = "not a session name"
    user_session(root, "with space")
    expect["with space"] = "not a session name"
    user_session(root, "-dash")
    expect["-dash"] = "not a session name"
    bomb = user_session(root, "bomb")
    (bomb / "session.yaml").write_text(ALIAS_BOMB)
    expect["bomb"] = "aliases"
    big = user_session(root, "big")
    (big / "run01.csv").write_text((big / "run01.csv").read_text() * 40)
    expect["big"] = "signal.max_log_records"
    user_session(root, "copied", rename_header=False)
    expect["copied"] = "a copied session?"
    nofile = user_session(root, "noyaml")
    (nofile / "session.yaml").unlink()
    expect["noyaml"] = "no session.yaml"
    leftover = user_session(root, "leftover")
    (leftover / ".simulated").write_text("")
    expect["leftover"] = "delete this marker"
    unknown = user_session(root, "unknown_trajectory")
    spec = yaml.safe_load((unknown / "session.yaml").read_text())
    spec["trajectory"] = "no_such_task"
    (unknown / "session.yaml").write_text(yaml.safe_dump(spec))
    expect["unknown_trajectory"] = "is not a trajectory of the config"
    bad_field = user_session(root, "bad_field")
    spec = yaml.safe_load((bad_field / "session.yaml").read_text())
    spec["alpha"] = ["x" * 5000, 1.0]
    (bad_field / "session.yaml").write_text(yaml.safe_dump(spec))
    expect["bad_field"] = "field alpha.0"
    posing = user_session(root, "posing")
    spec = yaml.safe_load((posing / "session.yaml").read_text())
    (posing / "session.yaml").write_text(yaml.safe_dump({**spec, "robot_id": "simulated"}))
    expect["posing"] = "is the simulated rig's robot"
    for name, alpha, phrase in (
        ("nan_alpha", [float("nan"), 0.0], "alpha.0: nan is not a finite number"),
        ("inf_alpha", [0.5, float("inf")], "alpha.1: inf is not a finite number"),
        ("degrees", [-90.0, 180.0], "radians expected; did you give degrees?"),
    ):
        folder = user_session(root, name)
        spec = yaml.safe_load((folder / "session.yaml").read_text())
        (folder / "session.yaml").write_text(yaml.safe_dump({**spec, "alpha": alpha}))
        expect[name] = phrase
    twice = user_session(root, "twice")
    (twice / "session.yaml").write_text((twice / "session.yaml").read_text() + "alpha: [0.1, 0.2]\n")
    expect["twice"] = "key 'alpha' given twice"
    return expect


def test_name_and_yaml_guards():
    assert session_name_problem("run.1_a-b") is None
    for bad in ("$(touch x)", "a b", "-x", ".hidden", "a/b", "", "x" * 101):
        assert session_name_problem(bad), bad
    assert len(ALIAS_BOMB) < 900


def test_the_alias_bomb_is_refused_without_expanding(tmp_path):
    path = tmp_path / "session.yaml"
    path.write_text(ALIAS_BOMB)
    t0 = time.perf_counter()
    with pytest.raises(Exception, match="aliases") as info:
        load_yaml(path)
    assert time.perf_counter() - t0 < 1.0
    assert len(str(info.value)) <= 300


def test_refusals_are_one_bounded_line(tmp_path):
    from pipeline.errors import ConfigError

    assert refusal(ConfigError("x" * 1000)).endswith("…") and len(refusal(ConfigError("x" * 1000))) == 300
    full = OSError(28, "No space left on device", str(tmp_path / "out.parquet"))
    assert refusal(full) == f"no space left on device writing {tmp_path / 'out.parquet'}"
    assert refusal(RuntimeError("a bug")) is None  # not an input error: it must raise


def test_bad_sessions_are_quarantined_and_the_good_ones_and_the_report_complete(small_workflow, tmp_path):
    workdir = copy_workdir(small_workflow, tmp_path / "w")
    cfg = yaml.safe_load((workdir / "config" / "config.yaml").read_text())
    cfg.setdefault("signal", {})["max_log_records"] = 2000
    (workdir / "config" / "config.yaml").write_text(yaml.safe_dump(cfg, sort_keys=False))
    expect = _corpus(workdir)
    user_session(workdir, "mine")
    t0 = time.perf_counter()
    proc = snakemake(workdir, "-n")
    assert time.perf_counter() - t0 < 60.0  # the alias bomb and the oversized log cost nothing
    assert proc.returncode == 0, proc.stderr[-3000:]
    console = proc.stdout + proc.stderr
    for name, phrase in expect.items():
        lines = [ln for ln in console.splitlines() if f"session {name!r} refused" in ln]
        assert len(lines) == 1 and phrase in lines[0] and len(lines[0]) < 420, (name, lines)
    assert "Traceback" not in console
    proc = snakemake(workdir)
    assert proc.returncode == 0, proc.stderr[-3000:]
    assert not list(workdir.rglob("INJECTED")) and not list(Path.cwd().glob("INJECTED"))
    html = (workdir / "reports" / "index.html").read_text()
    assert "Session mine" in html and "Session orthogonal" in html
    for name, phrase in expect.items():
        assert phrase.replace("'", "&#39;") in html or phrase in html, name
    assert f"{len(expect)} session folders" in html
    for name in expect:
        assert not (workdir / "data" / "processed" / name).exists()


def test_a_bad_config_stops_everything_before_any_job(small_workflow, tmp_path):
    workdir = copy_workdir(small_workflow, tmp_path / "w")
    path = workdir / "config" / "config.yaml"
    for edit, phrase in (
        (lambda c: c["sweep"].update(alpha1=[1.0, 1.0]), "sweep.alpha1"),
        (lambda c: c["signal"].update(resample_hz=0.001), "signal.resample_hz"),
        (lambda c: c["sweep"]["de"].update(popsize=0), "sweep.de.popsize"),
    ):
        cfg = yaml.safe_load((small_workflow / "config" / "config.yaml").read_text())
        edit(cfg)
        path.write_text(yaml.safe_dump(cfg, sort_keys=False))
        proc = snakemake(workdir, "--forceall")
        out = proc.stdout + proc.stderr
        assert proc.returncode != 0 and phrase in out, out[-2000:]
        assert "Traceback" not in out and "rule " not in out.split(phrase)[0][-2000:].lower().replace("rules", "")


def test_a_config_gets_the_guards_of_a_session_yaml_and_names_only_known_keys(small_workflow, tmp_path):
    """A typo at the top, a key twice, an alias bomb, a number that is not finite, a joint program
    file that is missing or too large: each stops the run before any job, in one line, fast."""
    from pipeline.errors import MAX_PROGRAM_BYTES as MAX_BYTES

    workdir = copy_workdir(small_workflow, tmp_path / "w")
    path = workdir / "config" / "config.yaml"
    good = (small_workflow / "config" / "config.yaml").read_text()
    cfg = yaml.safe_load(good)
    missing = {**cfg, "trajectories": {**cfg["trajectories"], "mine": {"kind": "joint_file", "file": "no/such.csv",
               "cycle": 9.0, "reference_alpha": [-1.5707963268, 3.1415926536]}}}  # fmt: skip
    huge = workdir / "huge.csv"
    with open(huge, "wb") as fh:  # sparse: the size is refused before a byte is read
        fh.truncate(MAX_BYTES + 1)
    too_big = copy.deepcopy(missing)
    too_big["trajectories"]["mine"]["file"] = str(huge)
    for text, phrase in (
        (good + "\nsweeep: {grid: [3, 3]}\n", "'sweeep' was unexpected"),
        (good + "\npath: {max_step: 0.2}\n", "key 'path' given twice"),
        (ALIAS_BOMB, "anchors and aliases"),
        (yaml.safe_dump({**cfg, "path": {**cfg.get("path", {}), "max_step": float("nan")}}), "path.max_step: nan"),
        (yaml.safe_dump(missing, sort_keys=False), "no such joint program file: no/such.csv"),
        (yaml.safe_dump(too_big, sort_keys=False), f"more than the {MAX_BYTES} a joint program file may hold"),
    ):
        path.write_text(text)
        t0 = time.perf_counter()
        proc = snakemake(workdir, "-n")
        out = proc.stdout + proc.stderr
        assert proc.returncode != 0 and phrase in out, (phrase, out[-2000:])
        assert time.perf_counter() - t0 < 60.0 and "Traceback" not in out
        assert max(len(line) for line in out.splitlines() if phrase in line) <= 300


def test_a_run_without_a_complete_cycle_is_left_out_and_named(small_workflow, tmp_path):
    """An aborted run (its log 4 s of a 9 s cycle): left out of its session with its reason, the
    session's other runs analysed, the report naming the run and why."""
    workdir = copy_workdir(small_workflow, tmp_path / "w")
    mine = user_session(workdir, "mine")
    lines = (mine / "run02.csv").read_text().splitlines()
    head = [ln for ln in lines if not ln[:1].isdigit()]
    body = [ln for ln in lines if ln[:1].isdigit()]
    t0 = float(body[0].split(",")[0])
    (mine / "run02.csv").write_text("\n".join(head + [ln for ln in body if float(ln.split(",")[0]) - t0 < 4000]) + "\n")
    proc = snakemake(workdir)
    out = proc.stdout + proc.stderr
    assert proc.returncode == 0 and "Traceback" not in out, out[-3000:]
    html = (workdir / "reports" / "index.html").read_text()
    assert "Session mine" in html and "left out: run02 (the log (4.0 s) is shorter than one cycle" in html


def test_a_session_refused_by_one_of_its_jobs_is_quarantined_too(small_workflow, tmp_path):
    """A bad row only a whole read finds: ingest refuses it in one line, the session's later jobs
    pass the refusal on, the other sessions, the sweeps and the report complete, and the report
    lists the session with the reason."""
    workdir = copy_workdir(small_workflow, tmp_path / "w")
    mine = user_session(workdir, "mine")
    lines = (mine / "run02.csv").read_text().splitlines()
    row = next(i for i, ln in enumerate(lines) if ln[:1].isdigit()) + 5
    lines[row] = lines[row].split(",")[0] + ",not-a-number"
    (mine / "run02.csv").write_text("\n".join(lines) + "\n")
    assert check_session(mine, yaml.safe_load((workdir / "config" / "config.yaml").read_text())) is None
    proc = snakemake(workdir)
    out = proc.stdout + proc.stderr
    assert proc.returncode == 0, out[-3000:]
    refusals = [ln for ln in out.splitlines() if ln.startswith("ingest: ")]
    assert len(refusals) == 1 and "run02.csv" in refusals[0] and len(refusals[0]) <= 300, refusals
    assert "(session mine refused, the others go on)" in refusals[0] and "Traceback" not in out
    html = (workdir / "reports" / "index.html").read_text()
    assert "Session orthogonal" in html and "Session mine" not in html
    assert "run02.csv" in html and "<code>mine</code>" in html
    # the fix reruns the session
    (mine / "run02.csv").write_text((small_workflow / "data/raw/orthogonal/run02.csv").read_text().replace(
        "; session: orthogonal", "; session: mine"))  # fmt: skip
    proc = snakemake(workdir)
    assert proc.returncode == 0, proc.stderr[-3000:]
    assert "Session mine" in (workdir / "reports" / "index.html").read_text()


def test_a_failed_report_job_keeps_the_previous_report(small_workflow, tmp_path):
    workdir = copy_workdir(small_workflow, tmp_path / "w")
    before = (workdir / "reports" / "index.html").read_bytes()
    (workdir / "data/processed/orthogonal/energy.parquet").write_bytes(b"not parquet")  # newer: the report reruns
    proc = snakemake(workdir, "--keep-going")
    assert proc.returncode != 0
    assert (workdir / "reports" / "index.html").read_bytes() == before


def test_after_kill_9_unlock_and_rerun_give_the_same_bytes(small_workflow, tmp_path):
    import os
    import signal
    import subprocess

    workdir = copy_workdir(small_workflow, tmp_path / "w")
    before = parquet_hashes(workdir, "data/processed/**/*.parquet")
    shutil.rmtree(workdir / "data" / "processed")
    proc = subprocess.Popen(
        snakemake_command(workdir), stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL, start_new_session=True
    )
    deadline = time.monotonic() + 120
    while time.monotonic() < deadline and not list((workdir / "data" / "processed").rglob("*.parquet")):
        time.sleep(0.2)
    os.killpg(proc.pid, signal.SIGKILL)
    proc.wait()
    assert list((workdir / ".snakemake" / "locks").iterdir())  # the lock a killed run leaves
    assert snakemake(workdir, "--unlock").returncode == 0
    done = snakemake(workdir)
    assert done.returncode == 0, done.stderr[-3000:]
    assert parquet_hashes(workdir, "data/processed/**/*.parquet") == before


def test_a_session_whose_robot_ran_another_motion_keeps_its_energy_and_nothing_else(small_workflow, tmp_path):
    """A lab's robot sent the shoulder to 1.4 rad where its declared table_i says 2.36: the cycles
    are still found (the correlation with the plan does not see a move's size) and the energy is
    measured, but the model, the losses and the validation are refused in one line, and its losses
    are in no pool."""
    import copy

    import pandas as pd

    from pipeline.io.config import load_config
    from pipeline.io.parquet import refusal_of
    from pipeline.rig.simulate import simulate_session

    workdir = copy_workdir(small_workflow, tmp_path / "w")
    config = load_config(workdir / "config" / "config.yaml")
    other = copy.deepcopy(config)
    other["trajectories"]["table_i"]["target"][1] = 1.4
    made = tmp_path / "made"
    simulate_session(other, "orthogonal", made / "raw" / "orthogonal", made / "truth" / "orthogonal")
    mine = workdir / "data" / "raw" / "mine"
    shutil.copytree(made / "raw" / "orthogonal", mine)
    (mine / ".simulated").unlink()
    as_measured(mine)
    for log in mine.glob("run*.csv"):
        log.write_text(log.read_text().replace("; session: orthogonal", "; session: mine"))
    proc = snakemake(workdir)
    out = proc.stdout + proc.stderr
    assert proc.returncode == 0, out[-3000:]
    lines = [ln for ln in out.splitlines() if "ran another motion" in ln]
    assert len(lines) == 1 and len(lines[0]) <= 300 and "Traceback" not in out, lines
    assert "trajectory table_i (axis 2 departs 4" in lines[0] and "kind: joint_file" in lines[0], lines[0]
    processed = workdir / "data" / "processed" / "mine"
    assert len(pd.read_parquet(processed / "energy.parquet")) > 0
    for table in ("model", "drive", "validation"):
        assert len(pd.read_parquet(processed / f"{table}.parquet")) == 0
        assert "ran another motion" in refusal_of(str(processed / f"{table}.parquet"))
    # the report gives its measured |E| beside the others', and why it has no model
    html = (workdir / "reports" / "index.html").read_text()
    assert "<code>mine</code>" not in html and "Session orthogonal" in html  # its energy stands
    assert "mine*" in html and "mine: measured, not modelled" in html and "ran another motion" in html


def test_inspect_refuses_exactly_what_discovery_refuses(small_workflow, tmp_path, capsys):
    """``pipeline inspect DIR`` runs the discovery's checks: every folder of the corpus exits 2 with
    the very reason the workflow gives it; a good one passes and is summarised."""
    from pipeline.cli import main
    from pipeline.io.discover import discover, refusal_line

    workdir = copy_workdir(small_workflow, tmp_path / "w")
    config_file = workdir / "config" / "config.yaml"
    cfg = yaml.safe_load(config_file.read_text())
    cfg.setdefault("signal", {})["max_log_records"] = 2000
    config_file.write_text(yaml.safe_dump(cfg, sort_keys=False))
    expect = _corpus(workdir)
    user_session(workdir, "mine")
    from pipeline.io.config import load_config

    _, refused = discover(workdir / "data" / "raw", load_config(config_file))
    assert set(refused) == set(expect)
    for name, reason in refused.items():
        status = main(["inspect", str(workdir / "data" / "raw" / name), "--config", str(config_file)])
        err = capsys.readouterr().err
        line = refusal_line("pipeline:", name, f": {reason}")  # the reason, within 300 characters
        assert status == 2 and err.strip() == line and len(line) <= 300, (name, err)
    status = main(["inspect", str(workdir / "data" / "raw" / "mine"), "--config", str(config_file)])
    out = capsys.readouterr()
    assert status == 0 and "session 'mine'" in out.out and not out.err


def test_a_bug_in_a_sessions_job_quarantines_that_session_and_the_job_succeeds(tmp_path, monkeypatch, capsys):
    """An unexpected exception (a bug no check foresaw) in a stage of one session's job: one line on
    the console naming the stage, the session and the exception, the traceback in the job's log
    only, refusals for the stage's outputs (the session's later stages pass them on), exit 0."""
    from pipeline import stages
    from pipeline.io.parquet import refusal_of
    from pipeline.stages import energy

    def broken(config, **files):
        raise ZeroDivisionError("float division by zero")

    monkeypatch.setattr(energy, "run", broken)
    spec = energy.SPEC
    files = {k: str(tmp_path / "data" / "interim" / "s" / f"{k}.parquet") for k in spec.inputs}
    files |= {k: str(tmp_path / "data" / "processed" / "s" / f"{k}.parquet") for k in spec.outputs}
    (tmp_path / "data" / "processed" / "s").mkdir(parents=True)
    log = tmp_path / "energy.log"
    assert stages.run_job("energy", {}, files, {"session": "s"}, str(log)) == 0
    console = capsys.readouterr().err.strip().splitlines()
    assert len(console) == 1 and len(console[0]) <= 300
    assert console[0].startswith("energy: unexpected ZeroDivisionError: float division by zero (session s refused")
    assert "Traceback (most recent call last)" in log.read_text() and "Traceback" not in console[0]
    for k in spec.outputs:
        assert refusal_of(files[k]).startswith("energy: unexpected ZeroDivisionError")


@pytest.mark.parametrize(
    "error",
    [OSError(28, "No space left on device"), OSError("IOError: No space left on device. Detail: [errno 28]")],
    ids=["a write", "pyarrow's message only"],
)
def test_a_full_disk_is_one_line_naming_the_file(tmp_path, error):
    from pipeline.io.atomic import atomic_path

    target = tmp_path / "data" / "processed" / "s" / "energy.parquet"
    with pytest.raises(OSError) as caught:
        with atomic_path(target) as tmp:
            tmp.write_bytes(b"partial")
            raise error
    assert refusal(caught.value) == f"no space left on device writing {target}"
    assert not target.exists() and not list(target.parent.iterdir())  # no partial output


def test_every_yaml_refuses_a_key_twice_and_a_config_a_number_that_is_not_finite(tmp_path):
    from pipeline.errors import ConfigError, LogFormatError
    from pipeline.io.config import load_config, non_finite

    twice = tmp_path / "twice.yaml"
    twice.write_text("a: 1\nb:\n  c: 2\n  c: 3\n")
    with pytest.raises(LogFormatError, match=r"twice.yaml:4: key 'c' given twice in one mapping"):
        load_yaml(twice)
    found = list(non_finite({"a": [1.0, float("nan")], "b": {"c": float("-inf"), "d": 2}, "e": "nan"}))
    assert [f for f, _ in found] == ["a.1", "b.c"] and found[1][1] == float("-inf")
    cfg = tmp_path / "config.yaml"
    cfg.write_text((Path(__file__).resolve().parents[1] / "config" / "config.yaml").read_text() + "\nsimulate: false\n")
    with pytest.raises(ConfigError, match="key 'simulate' given twice"):
        load_config(cfg)


def test_a_joint_program_file_is_bounded_before_it_is_read(tmp_path):
    from pipeline.errors import LogFormatError, program_file_problem
    from pipeline.motion.joint_file import MAX_ROWS, read_joint_file

    assert program_file_problem(tmp_path / "none.csv") == f"no such joint program file: {tmp_path / 'none.csv'}"
    long = tmp_path / "long.csv"
    long.write_text("t,q1,q2,q3\n" + "".join(f"{i * 1e-5:.5f},0,0,0\n" for i in range(MAX_ROWS + 5)))
    with pytest.raises(LogFormatError, match=f"more than {MAX_ROWS} rows"):
        read_joint_file(long, 1.0)

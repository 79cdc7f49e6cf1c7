"""A bad session never sinks the others, never runs code, never goes stale; every refusal is one line.

A corpus of broken user sessions is dropped beside a good one into a copy of the small workflow:
each is refused before any job runs, with its reason in one line on the console and in the report,
while the good session and the report complete. A bad config stops everything before any job; a
job that fails on an input error says why in one line and leaves the previous report in place.
"""

from __future__ import annotations

import copy
import re
import shutil
import time
from pathlib import Path

import pytest
import yaml
from conftest import as_measured, copy_workdir, parquet_hashes, snakemake, snakemake_command, user_session

from pipeline.errors import refusal
from pipeline.io import layout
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
    user_session(root, "lab_" + "0" * 20)  # Snakemake would take it for a runaway wildcard
    expect["lab_" + "0" * 20] = "ends in one piece repeated 20 times"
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
    deep = user_session(root, "deep")
    (deep / "session.yaml").write_text("trajectory: " + "[" * 5000 + "]" * 5000 + "\n")
    expect["deep"] = "nested more than 20 levels deep"
    for name, edit, phrase in (
        ("gear", lambda s: s["axes"][0].update(gear_ratio=1e300), "axes.0.gear_ratio: 1e+300 is greater than"),
        ("millimetres", lambda s: s.update(robot={"a": [150.0, 250.0, 200.0]}), "robot.a.0: 150.0 is greater than"),
    ):
        folder = user_session(root, name)
        spec = yaml.safe_load((folder / "session.yaml").read_text())
        edit(spec)
        (folder / "session.yaml").write_text(yaml.safe_dump(spec))
        expect[name] = phrase
    dangling = user_session(root, "dangling")
    (dangling / "run01.csv").unlink()
    (dangling / "run01.csv").symlink_to(root / "no" / "such.csv")
    expect["dangling"] = "run01.csv: a link to nothing"
    folder_log = user_session(root, "folder_log")
    (folder_log / "run07.csv").mkdir()
    expect["folder_log"] = "run07.csv: not a file"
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
        (yaml.safe_dump({**cfg, "sweep": {**cfg["sweep"], "alpha1": [-180, 180]}}), "radians expected; did you give"),
        (good.replace("pick_and_place:", "t" + "x" * 30 + ":"), "ends in one piece repeated 20 times"),
        ("!!python/object/apply:os.system ['touch INJECTED']\n", "not valid YAML (could not determine a constructor"),
        (
            yaml.safe_dump({**cfg, "rig": {**cfg["rig"], "logger": {**cfg["rig"]["logger"], "lead": [1e6, 1e6]}}}),
            "more than 2000000",
        ),  # fmt: skip
        (yaml.safe_dump(too_big, sort_keys=False), f"more than the {MAX_BYTES} a joint program file may hold"),
    ):
        path.write_text(text)
        t0 = time.perf_counter()
        proc = snakemake(workdir, "-n")
        out = proc.stdout + proc.stderr
        assert proc.returncode != 0 and phrase in out, (phrase, out[-2000:])
        assert time.perf_counter() - t0 < 60.0 and "Traceback" not in out and 'File "' not in out, out[-2000:]
        assert max(len(line) for line in out.splitlines() if phrase in line) <= 300
    assert not list(workdir.rglob("INJECTED"))
    # a --configfile is parsed by Snakemake, not by the guard: its values are counted before any walk
    path.write_text(good)
    (workdir / "bomb.yaml").write_text(ALIAS_BOMB)
    t0 = time.perf_counter()
    proc = snakemake(workdir, "-n", "--configfile", str(workdir / "bomb.yaml"))
    out = proc.stdout + proc.stderr
    assert proc.returncode != 0 and "config: more than 100000 values" in out and "Traceback" not in out, out[-2000:]
    assert time.perf_counter() - t0 < 60.0


def _cut(log: Path, keep) -> None:
    """Keep the header of ``log`` and those of its records ``keep(k, time since the first [ms])`` holds."""
    lines = log.read_text().splitlines()
    head = [ln for ln in lines if not ln[:1].isdigit()]
    body = [ln for ln in lines if ln[:1].isdigit()]
    t0 = float(body[0].split(",")[0])
    log.write_text("\n".join(head + [ln for k, ln in enumerate(body) if keep(k, float(ln.split(",")[0]) - t0)]) + "\n")


def test_a_run_without_a_complete_cycle_is_left_out_and_named(small_workflow, tmp_path):
    """Aborted runs (a log of 4 s of a 9 s cycle, a header with no record, three records): each
    left out of its session with its reason, the session's other runs analysed, the report naming
    each run and why; a session whose every run is aborted is refused, each run named once."""
    workdir = copy_workdir(small_workflow, tmp_path / "w")
    mine = user_session(workdir, "mine")
    _cut(mine / "run02.csv", lambda k, t: t < 4000)
    _cut(mine / "run03.csv", lambda k, t: False)
    _cut(mine / "run04.csv", lambda k, t: k < 3)
    aborted = user_session(workdir, "aborted")
    for log in aborted.glob("run*.csv"):
        _cut(log, lambda k, t: k < 2)
    untorqued = user_session(workdir, "untorqued")  # every torque channel logged as a position instead
    for log in untorqued.glob("run*.csv"):
        log.write_text(re.sub(r"AXIS(\d) torque \[% continuous\]", r"AXIS\1 actual position [counts]", log.read_text()))
    proc = snakemake(workdir)
    out = proc.stdout + proc.stderr
    assert proc.returncode == 0 and "Traceback" not in out, out[-3000:]
    html = (workdir / "reports" / "index.html").read_text()
    assert "Session mine" in html and "left out: run02 (the log (4.0 s) is shorter than one cycle" in html
    assert "run03 (the log of 0 records is too short to hold a cycle" in html
    assert "run04 (the log of 3 records is too short to hold a cycle" in html
    refusals = [ln for ln in out.splitlines() if "session aborted refused" in ln]
    assert len(refusals) == 1 and len(refusals[0]) <= 300, refusals
    assert (
        "no run has a complete cycle to synchronise (run01, run02, run03, run04, run05, run06: the log of 2"
        in (refusals[0])
    )
    assert "Session aborted" not in html and "<code>aborted</code>" in html
    refusals = [ln for ln in out.splitlines() if "session untorqued refused" in ln]
    assert len(refusals) == 1 and refusals[0].startswith("energy: data/raw/untorqued: no run logs an axis' velocity")
    assert "Session untorqued" not in html and "<code>untorqued</code>" in html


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
    """A session's file the report cannot read (overwritten by hand, newer: the report reruns)
    leaves that session out of the report, named with the error in one line; a sweep's file it
    cannot read fails the report job, and the previous report stays."""
    workdir = copy_workdir(small_workflow, tmp_path / "w")
    before = (workdir / "reports" / "index.html").read_bytes()
    (workdir / "data/processed/orthogonal/energy.parquet").write_bytes(b"not parquet")
    proc = snakemake(workdir)
    out = proc.stdout + proc.stderr
    assert proc.returncode == 0 and "Traceback" not in out, out[-3000:]
    lines = [ln for ln in out.splitlines() if ln.startswith("report: unexpected")]
    assert len(lines) == 1 and "(session orthogonal left out, the rest goes on" in lines[0] and len(lines[0]) <= 300
    html = (workdir / "reports" / "index.html").read_text()
    assert "Session orthogonal" not in html and "<code>orthogonal</code>" in html
    before = (workdir / "reports" / "index.html").read_bytes()
    (workdir / "data/processed/sweep/table_i/de.parquet").write_bytes(b"not parquet")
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
    assert "trajectory table_i (its velocities depart " in lines[0] and "kind: joint_file" in lines[0], lines[0]
    processed = workdir / "data" / "processed" / "mine"
    assert len(pd.read_parquet(processed / "energy.parquet")) > 0
    for path in (processed / "model.parquet", processed / "drive.parquet", layout.VALIDATION.format(session="mine")):
        assert len(pd.read_parquet(workdir / path)) == 0
        assert "ran another motion" in refusal_of(str(workdir / path))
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
    from pipeline.io.session import write_session
    from pipeline.stages import energy

    def broken(config, **files):
        raise ZeroDivisionError("float division by zero")

    monkeypatch.setattr(energy, "run", broken)
    spec = energy.SPEC
    files = {k: str(tmp_path / "data" / "interim" / "s" / f"{k}.parquet") for k in spec.inputs}
    files |= {k: str(tmp_path / "data" / "processed" / "s" / f"{k}.parquet") for k in spec.outputs}
    (tmp_path / "data" / "processed" / "s").mkdir(parents=True)
    axis = {"gear_ratio": 10.0, "encoder_counts_per_rev": 8000, "torque_constant": 0.1, "continuous_current": 3.0}
    session = {
        "trajectory": "table_i",
        "alpha": [-1.5707963268, 3.1415926536],
        "robot": {},
        "axes": [dict(axis) for _ in range(3)],
    }
    files["session_yaml"] = str(write_session(tmp_path / "data" / "raw" / "s", session))  # read before the stage
    log = tmp_path / "energy.log"
    assert stages.run_job("energy", {}, files, {"session": "s"}, str(log)) == 0
    console = capsys.readouterr().err.strip().splitlines()
    assert len(console) == 1 and len(console[0]) <= 300
    assert console[0].startswith("energy: unexpected ZeroDivisionError: float division by zero (session s refused")
    assert "Traceback (most recent call last)" in log.read_text() and "Traceback" not in console[0]
    for k in spec.outputs:
        assert refusal_of(files[k]).startswith("energy: unexpected ZeroDivisionError")


#: a bug planted in the jobs (not in the workflow's own process): each ``pipeline`` job imports it
#: at start-up through PYTHONPATH; the stage named for a session raises in that session's job
FAULTS = """
import os, sys
faults = dict(f.split("=") for f in os.environ.get("R3ENERGY_TEST_FAULTS", "").split(",") if f)
if faults and os.path.basename(sys.argv[0]) == "pipeline":
    import importlib
    full = faults.pop("full_disk", None)  # every Parquet write of that session's jobs: a full disk
    if full:
        import pyarrow.parquet as pq
        def write_table(table, where, *args, _write=pq.write_table, **kwargs):
            if f"/{full}/" in str(where):
                raise OSError("IOError: No space left on device. Detail: [errno 28]")  # pyarrow's: no errno
            return _write(table, where, *args, **kwargs)
        pq.write_table = write_table
    for session, stage in faults.items():
        module = importlib.import_module("pipeline.stages." + stage)
        def broken(config, _run=module.run, _session=session, **kwargs):
            named = kwargs.get("session")  # a wildcard, or the Session its session.yaml was read as
            if getattr(named, "name", named) == _session:
                raise ZeroDivisionError("planted by the test")
            return _run(config, **kwargs)
        module.run = broken
"""


def test_a_bug_in_any_job_of_a_session_quarantines_it_and_the_run_completes(small_workflow, tmp_path):
    """A bug no check foresaw (planted: an exception in a stage), in the session's own job
    (analyse_session's energy) or in the job of every session (validate_sessions' validate): one
    line naming the stage, the session and the exception, no traceback on the console (it is in
    the job's log), exit 0 with plain ``snakemake``, the other sessions and the report complete."""
    import os
    import subprocess
    from html import unescape

    workdir = copy_workdir(small_workflow, tmp_path / "w")
    for name in ("broken", "late", "mine"):
        user_session(workdir, name)
    plant = tmp_path / "plant"
    plant.mkdir()
    (plant / "sitecustomize.py").write_text(FAULTS)
    env = {**os.environ, "PYTHONPATH": str(plant), "R3ENERGY_TEST_FAULTS": "broken=energy,late=validate"}
    proc = subprocess.run(snakemake_command(workdir), capture_output=True, text=True, env=env)
    out = proc.stdout + proc.stderr
    assert proc.returncode == 0 and "Traceback" not in out, out[-3000:]
    lines = [ln for ln in out.splitlines() if "planted by the test" in ln]
    assert len(lines) == 2 and all(len(ln) <= 300 for ln in lines), lines
    assert any(
        ln.startswith("energy: unexpected ZeroDivisionError: planted by the test (session broken refused")
        for ln in lines
    )
    assert any(
        ln.startswith("validate: unexpected ZeroDivisionError: planted by the test (session late refused")
        for ln in lines
    )
    assert "Traceback (most recent call last)" in (workdir / "logs" / "analyse_session" / "broken.log").read_text()
    assert "Traceback (most recent call last)" in (workdir / "logs" / "validate_sessions.log").read_text()
    html = (workdir / "reports" / "index.html").read_text()
    assert "Session mine" in html and "Session orthogonal" in html and "Session broken" not in html
    assert "<code>broken</code>" in html and "late: measured, not modelled" in html
    page = unescape(html)
    assert all(ln in page for ln in lines), "the console and the report name the same stage and reason"
    # a full disk: the job fails in one line naming the file, no partial output, no traceback
    user_session(workdir, "filling")
    env["R3ENERGY_TEST_FAULTS"] = "full_disk=filling"
    proc = subprocess.run(snakemake_command(workdir), capture_output=True, text=True, env=env)
    out = proc.stdout + proc.stderr
    assert proc.returncode != 0 and "Traceback" not in out, out[-3000:]
    full = [ln for ln in out.splitlines() if "no space left on device writing" in ln]
    assert len(full) == 1 and len(full[0]) <= 300, full
    assert full[0].startswith("ingest: no space left on device writing data/interim/filling/runs/run0"), full[0]
    written = [p for p in (workdir / "data").rglob("*") if "filling" in p.parts and p.is_file()]
    assert all("raw" in p.parts for p in written), written  # no partial output beside the logs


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


SESSION_YAML = {
    "trajectory": "table_i",
    "alpha": [-1.5707963268, 3.1415926536],
    "axes": [
        {"gear_ratio": 20.0, "encoder_counts_per_rev": 65536, "torque_constant": 0.123, "continuous_current": 4.0}
        for _ in range(3)  # three mappings, not one thrice (safe_dump would write it with an anchor)
    ],
}


def _repo_config():
    from pipeline.io.config import load_config

    return load_config(Path(__file__).resolve().parents[1] / "config" / "config.yaml")


@pytest.mark.parametrize(
    "make, phrase",
    [
        (lambda log: log.symlink_to("/nonexistent/run01.csv"), "a link to nothing"),
        (lambda log: log.mkdir(), "not a file"),
    ],
    ids=["dangling link", "a folder named like a log"],
)
def test_discovery_refuses_a_log_that_is_not_a_file_in_one_line(tmp_path, make, phrase):
    folder = tmp_path / "raw" / "mine"
    folder.mkdir(parents=True)
    (folder / "session.yaml").write_text(yaml.safe_dump(SESSION_YAML))
    make(folder / "run01.csv")
    reason = check_session(folder, _repo_config())
    assert reason == f"{folder / 'run01.csv'}: {phrase} (each run*.csv is one ACR-View log)"


@pytest.mark.parametrize(
    "edit, phrase",
    [
        (
            lambda s: s["axes"][0].update(gear_ratio=1e300),
            "axes.0.gear_ratio: 1e+300 is greater than the maximum of 10000",
        ),
        (lambda s: s["axes"][1].update(gear_efficiency=1e-9), "axes.1.gear_efficiency: 1e-09 is less than the minimum"),
        (lambda s: s["axes"][2].update(velocity_delay_ms=1e9), "axes.2.velocity_delay_ms"),
        (lambda s: s.update(robot={"a": [150.0, 250.0, 200.0]}), "robot.a.0: 150.0 is greater than the maximum of 10"),
        (lambda s: s.update(robot={"masses": {"m1": 2300.0}}), "robot.masses.m1: 2300.0 is greater than the maximum"),
    ],
    ids=["gear ratio", "efficiency", "velocity delay", "link length in mm", "mass in g"],
)
def test_a_session_number_outside_its_physical_range_is_refused_naming_the_field(tmp_path, edit, phrase):
    from pipeline.errors import LogFormatError
    from pipeline.io.session import read_session

    spec = copy.deepcopy(SESSION_YAML)
    edit(spec)
    (tmp_path / "session.yaml").write_text(yaml.safe_dump(spec))
    with pytest.raises(LogFormatError, match=re.escape(phrase)):
        read_session(tmp_path)


def test_yaml_nested_past_the_limit_is_refused_before_the_parser_recurses(tmp_path):
    from pipeline.errors import LogFormatError
    from pipeline.io.guard import MAX_YAML_DEPTH

    path = tmp_path / "session.yaml"
    path.write_text("a: " + "[" * 30_000 + "]" * 30_000 + "\n")  # deeper than Python's recursion limit, under 64 KiB
    with pytest.raises(LogFormatError, match=f"nested more than {MAX_YAML_DEPTH} levels deep"):
        load_yaml(path)
    # the limit counts every node: the top mapping, 18 lists, the number are 20
    path.write_text("a: " + "[" * (MAX_YAML_DEPTH - 2) + "1" + "]" * (MAX_YAML_DEPTH - 2) + "\n")
    value = load_yaml(path)["a"]
    for _ in range(MAX_YAML_DEPTH - 3):
        value = value[0]
    assert value == [1]
    path.write_text("a: " + "[" * (MAX_YAML_DEPTH - 1) + "1" + "]" * (MAX_YAML_DEPTH - 1) + "\n")
    with pytest.raises(LogFormatError, match="nested more than"):
        load_yaml(path)


def test_a_run_too_short_for_a_grid_is_left_out_by_segmentation():
    """Fewer records than an interpolation needs (an aborted run): an empty grid, and segment
    names the run as too short instead of failing."""
    import numpy as np
    import pandas as pd

    from pipeline.errors import SegmentError
    from pipeline.signals.resample import MIN_SAMPLES, resample
    from pipeline.signals.segment import segment

    for n in range(MIN_SAMPLES):
        parsed = pd.DataFrame({"time_ms": 1000.0 + 30.0 * np.arange(n), "t": 0.03 * np.arange(n),
                               "velocity_1": np.ones(n), "torque_1": np.ones(n)})  # fmt: skip
        grid = resample(parsed, 200.0, "cubic", 100.0)
        assert len(grid) == 0 and list(grid.columns) == ["time_ms", "t", "velocity_1", "torque_1", "gap"]
        with pytest.raises(SegmentError, match=f"the log of {n} record.? is too short to hold a cycle"):
            segment(grid, {1: np.ones(1800)}, 9.0, parsed=parsed)


def test_a_session_with_no_usable_run_names_each_run_with_its_reason_once():
    import pandas as pd

    from pipeline.errors import SyncError
    from pipeline.signals.synchronise import synchronise

    empty = (pd.DataFrame(), pd.DataFrame({"complete": pd.Series(dtype=bool)}))
    runs = {"run01": empty, "run02": empty, "run03": empty}
    reasons = {"run01": "too short", "run02": "too short", "run03": "no cycle found"}
    with pytest.raises(SyncError) as info:
        synchronise(runs, 9.0, 0.005, 0.5, source="data/raw/s", reasons=reasons)
    assert str(info.value) == (
        "data/raw/s: no run has a complete cycle to synchronise (run01, run02: too short; run03: no cycle found)"
    )


def test_a_refused_session_in_a_job_of_many_leaves_the_others_to_run(tmp_path, monkeypatch, capsys):
    """validate_sessions runs every session's validation in one job: a session that fails is
    refused (one line), every later part of it passes the refusal on, and the other sessions run."""
    from pipeline import stages
    from pipeline.io.parquet import refusal_of
    from pipeline.stages import validate

    ran = []

    def fake(config, *, session, validation, **files):
        if session == "bad":
            raise ZeroDivisionError("float division by zero")
        ran.append(session)
        Path(validation).write_text("validated")

    monkeypatch.setattr(validate, "run", fake)
    names = ["a", "bad", "c"]
    files = {
        plural: [str(tmp_path / "data" / "processed" / s / f"{single}.parquet") for s in names]
        for single, plural in stages.stage("validate_sessions").SESSION_ITEMS
        if plural != "sessions"
    }
    for s in names:
        (tmp_path / "data" / "processed" / s).mkdir(parents=True)
    assert stages.run_job("validate_sessions", {}, files, {"sessions": names}, str(tmp_path / "v.log")) == 0
    console = capsys.readouterr().err.strip().splitlines()
    assert ran == ["a", "c"] and len(console) == 1 and "session bad refused" in console[0]
    assert refusal_of(files["validations"][1]).startswith("validate: unexpected ZeroDivisionError")
    assert [Path(p).read_text() for p in (files["validations"][0], files["validations"][2])] == ["validated"] * 2


def test_a_config_angle_in_degrees_a_simulated_run_too_long_and_a_task_that_cannot_be_planned_are_refused():
    from pipeline.errors import ConfigError
    from pipeline.io.config import check_config
    from pipeline.motion.trajectory import check_plans

    def waypoint_twice(c):
        points = c["trajectories"]["pick_and_place"]["waypoints"]
        points.insert(1, list(points[0]))

    slow = {"velocity": 0.1, "acceleration": 3.0, "deceleration": 3.0, "jerk": 15.0}
    for edit, phrase in (
        (waypoint_twice, "trajectories.pick_and_place: two consecutive waypoints coincide"),
        (lambda c: c["trajectories"]["pick_and_place"]["waypoints"].__setitem__(1, [5.0, 5.0, 5.0]),
         "trajectories.pick_and_place: the moves take 48.213 s, longer than the 9.000 s cycle"),
        (lambda c: c["trajectories"]["table_i"].update(limits=slow), "move 1 of axis 1 lasts 21.063 s and overlaps"),
        (lambda c: c["trajectories"]["table_i"].update(return_at=8.0), "the return move of joint 2 ends at 10.567 s"),
        (lambda c: c["trajectories"]["table_i"].update(target=[0, 0, 0]), "every target distance is 0"),
        (lambda c: c["sweep"].update(alpha1=[-180.0, 180.0]), "sweep.alpha1.0: -180 is outside [-2π, 2π]: radians"),
        (lambda c: c["sweep"]["compare"].append([90.0, 0.0]), "sweep.compare.2.0: 90 is outside"),
        (lambda c: c["rig"]["sessions"]["orthogonal"].update(alpha=[-90.0, 180.0]), "rig.sessions.orthogonal.alpha.0"),
        (lambda c: c["rig"]["logger"].update(lead=[1e6, 1e6]), "servo periods at rig.servo_rate, more than 2000000"),
        (lambda c: c["rig"]["logger"].update(mean_interval_ms=0.05, interval_ms=[0, 1]), "more than signal.max_log"),
    ):  # fmt: skip
        cfg = _repo_config()
        edit(cfg)
        with pytest.raises(ConfigError, match=re.escape(phrase)):
            check_plans(check_config(cfg))
    check_plans(check_config(_repo_config()))  # the documented config passes


@pytest.mark.parametrize(
    "text, phrase",
    [
        ("t,q1,q2,q3\n" + "".join(f"{i * 0.01:.2f},{'nan' if i == 50 else 0.01 * i},0,0\n" for i in range(901)),
         "prog.csv:52: not a finite number"),
        ("t,q1,q2,q3\n" + "".join(f"{(900 - i) * 0.01:.2f},0,0,0\n" for i in range(901)), "is not after"),
        ("time,a,b\n0,0,0\n9,0,0\n", "columns must include"),
        ("t,q1,q2,q3\n" + "".join(f"{i * 0.01:.2f},0,0,0\n" for i in range(901)), "the cycle does not move"),
    ],
    ids=["NaN", "time backwards", "columns", "no motion"],
)  # fmt: skip
def test_a_joint_program_file_that_is_not_one_cycle_is_refused_before_any_job(tmp_path, text, phrase):
    from pipeline.errors import ConfigError
    from pipeline.motion.trajectory import check_plans

    (tmp_path / "prog.csv").write_text(text)
    cfg = _repo_config()
    cfg["trajectories"]["mine"] = {"kind": "joint_file", "file": str(tmp_path / "prog.csv"), "cycle": 9.0,
                                   "reference_alpha": [-1.5707963268, 3.1415926536], "samples": 300}  # fmt: skip
    with pytest.raises(ConfigError, match=f"config: field trajectories.mine.file: .*{re.escape(phrase)}"):
        check_plans(cfg)


def test_an_electrical_objective_with_no_winding_resistance_anywhere_is_refused(tmp_path):
    from pipeline.io.discover import objective_problem

    cfg = _repo_config()
    cfg["sweep"]["objective"] = "electrical"
    folder = tmp_path / "raw" / "mine"
    folder.mkdir(parents=True)
    spec = copy.deepcopy(SESSION_YAML)
    (folder / "session.yaml").write_text(yaml.safe_dump(spec))
    assert "electrical needs a winding resistance per axis" in objective_problem(cfg, tmp_path / "raw", ["mine"])
    for axis in spec["axes"]:
        axis["winding_resistance"] = 1.2
    (folder / "session.yaml").write_text(yaml.safe_dump(spec))
    assert objective_problem(cfg, tmp_path / "raw", ["mine"]) is None
    assert objective_problem({**cfg, "drive": {"winding_resistance": [1.0, 1.0, 1.0]}}, tmp_path / "raw", []) is None

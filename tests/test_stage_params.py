"""Every stage reads only what its rule passes: run each stage function with the whole config
wrapped in a recorder of the keys it reads, and check them against the config paths the stage
declares (which are exactly what its rule passes as the ``config`` param, pipeline.stages)."""

from __future__ import annotations

import re
from collections.abc import Mapping
from pathlib import Path

import pandas as pd
import pytest
import yaml

from pipeline.errors import LogFormatError, SegmentError
from pipeline.io import layout
from pipeline.io.config import load_config
from pipeline.stages import command, config_subset, job_fields, run_stage, stage, stages


class Recorder(Mapping):
    """A read-only view of a config that records every key path read: ``(path, how)`` with how
    ``"node"`` (a mapping reached, or a key looked up), ``"value"`` (a leaf read) or ``"keys"``
    (a mapping iterated: every key of it)."""

    def __init__(self, data: Mapping, reads: set, path: tuple = ()):
        self._data, self._reads, self._path = data, reads, path

    def __getitem__(self, key):
        value = self._data[key]
        path = self._path + (key,)
        if isinstance(value, Mapping):
            self._reads.add((path, "node"))
            return Recorder(value, self._reads, path)
        self._reads.add((path, "value"))
        return value

    def __contains__(self, key):
        self._reads.add((self._path + (key,), "node"))
        return key in self._data

    def __iter__(self):
        self._reads.add((self._path, "keys"))
        return iter(self._data)

    def __len__(self):
        self._reads.add((self._path, "keys"))
        return len(self._data)


def _inside(path: tuple, declared: list[tuple]) -> bool:
    return any(path[: len(d)] == d for d in declared)


def _check(rule: str, reads: set, paths: tuple[str, ...]) -> None:
    declared = [tuple(p.split(".")) for p in paths]
    for path, how in sorted(reads, key=str):
        if how == "node":  # reaching a declared value, or looking up a key on the way to one
            ok = _inside(path, declared) or any(d[: len(path)] == path for d in declared)
        else:
            ok = _inside(path, declared)
        assert ok, f"rule {rule} reads config {'.'.join(map(str, path))} ({how}), not among its params {paths}"
    for d in declared:  # and every value the rule passes is used: editing it reruns only readers
        assert any(p[: len(d)] == d or d[: len(p)] == p and how != "node" for p, how in reads), (
            f"rule {rule} passes config {'.'.join(d)} but its stage never reads it"
        )


def _files(root: Path, session: str, runs: list[str]) -> dict:
    def f(pattern, **kw):
        return str(root / pattern.format(session=session, **kw))

    return {
        "session_yaml": f(layout.SESSION_YAML),
        "log": f(layout.RUN_LOG, run=runs[1]),
        "parsed": [f(layout.PARSED, run=r) for r in runs],
        "resampled": [f(layout.RESAMPLED, run=r) for r in runs],
        "cycles": [f(layout.CYCLES, run=r) for r in runs],
        "cycle_tables": [f(layout.CYCLE_TABLE, run=r) for r in runs],
        **{
            k: f(getattr(layout, k.upper()))
            for k in (
                "synced",
                "offsets",
                "energy",
                "power",
                "model",
                "validation",
                "drive",
                "energy_summary",
                "experiment",
                "measured_model",
            )
        },
        "drives": [f(layout.DRIVE)],
        "session_yamls": [f(layout.SESSION_YAML)],
        "programs": [],  # no joint_file trajectory in the small config
    }


def _job(rule: str, src: dict, out: Path, **given) -> tuple[str, dict, dict]:
    """One job of ``rule`` on the small workflow's files: each declared input from ``src`` (the
    first file where the stage takes one, all of them where it takes a list), outputs in ``out``."""
    spec = stage(rule).SPEC
    files = {}
    for name, f in spec.inputs.items():
        value = given.get(name, src[name])
        files[name] = value if f.many or isinstance(value, str) else value[0]
    files.update({name: str(out / f"{name}.parquet") for name in spec.outputs})
    return rule, {}, files


def _jobs(root: Path, out: Path):
    """(rule, wildcards, files) of one job of every rule, plus the Cartesian session's model and
    segment jobs (path following reads more of the config)."""
    runs = [f"run{r:02d}" for r in range(1, 7)]
    src = _files(root, "orthogonal", runs)
    trajectories = ["table_i", "pick_and_place"]
    yield (
        "simulate",
        {"session": "orthogonal"},
        {
            "session_yaml": str(out / "raw/orthogonal/session.yaml"),
            "truth": str(out / "truth/orthogonal/truth.parquet"),
            "truth_cycles": str(out / "truth/orthogonal/cycles.parquet"),
            "runs": [str(out / f"raw/orthogonal/{r}.csv") for r in runs],
            "programs": [],
        },
    )
    yield _job("ingest", src, out)
    yield _job("resample", src, out)
    for session_yaml in (src["session_yaml"], str(out / "pp" / "session.yaml")):
        yield _job("segment", src, out, session_yaml=session_yaml, resampled=src["resampled"][1])
        yield _job("model", src, out, session_yaml=session_yaml)
    for rule in ("synchronise", "energy", "identify", "validation_basis"):
        yield _job(rule, src, out)
    validate = _job("validate", src, out)
    yield validate[0], {"session": "orthogonal"}, validate[2]
    # the composites: a session's whole analysis, every session's validation
    per_run = {k: [str(out / "runs" / r / f"{k}.parquet") for r in runs] for k in ("parsed", "resampled", "cycles")}
    yield (
        "analyse_session",
        {"session": "orthogonal"},
        {
            "logs": [str(root / layout.RUN_LOG.format(session="orthogonal", run=r)) for r in runs],
            "session_yaml": src["session_yaml"],
            "programs": [],
            **per_run,
            "cycle_tables": [str(out / "runs" / r / "cycle_table.parquet") for r in runs],
            **{k: str(out / "session" / f"{k}.parquet") for k in ("synced", "offsets", "energy", "power", "model")},
            "summary": str(out / "session" / "summary.parquet"),
            "drive": str(out / "session" / "drive.parquet"),
            "experiment": str(out / "session" / "experiment.parquet"),
            "measured_model": str(out / "session" / "measured_model.parquet"),
        },
    )
    yield (
        "validate_sessions",
        {},
        {
            "sessions": ["orthogonal"],
            "models": [src["model"]],
            "measured_models": [src["measured_model"]],
            "experiments": [src["experiment"]],
            "drives": src["drives"],
            "validations": [str(out / "validations" / "orthogonal.parquet")],
        },
    )
    yield (
        "excitation",
        {"session": "orthogonal"},
        {
            "session_yaml": src["session_yaml"],
            "programs": [],
            "drive": src["drive"],
            "program": str(out / "excitation" / "program.csv"),
            "assessment": str(out / "excitation" / "assessment.parquet"),
        },
    )
    for t in trajectories:
        part = {"landscape": str(out / f"{t}.landscape"), "landscape_timing": str(out / f"{t}.landscape_timing")}
        yield "landscape", {"trajectory": t}, {"programs": [], "drives": [], "session_yamls": [], **part}
        yield (
            "sweep",
            {"trajectory": t},
            {
                "programs": [],
                **part,
                "drives": src["drives"],
                "session_yamls": src["session_yamls"],
                **{k: str(out / f"{t}.{k}") for k in ("de", "comparison", "curves", "timing")},
            },
        )
    names = {"curves": "ARCHITECTURE_CURVES"}
    sweep = {
        k: [str(root / getattr(layout, names.get(k, k.upper())).format(trajectory=t)) for t in trajectories]
        for k in ("landscape", "de", "comparison", "curves", "timing")
    }
    per_session = {
        k: [src[k]] for k in ("energy", "power", "model", "validation", "synced", "offsets", "drive", "energy_summary")
    }
    yield "publish", {}, {"built": str(root / layout.REPORT_BUILD), "html": str(out / "published.html")}
    yield (
        "report",
        {},
        {
            **per_session,
            "parsed": src["parsed"],
            "resampled": src["resampled"],
            "cycle_tables": src["cycle_tables"],
            **sweep,
            "truth_cycles": [str(root / layout.TRUTH_CYCLES.format(session="orthogonal"))],
            "html": str(out / "report" / "index.html"),
            "figures": [str(out / "report" / "figures" / kind) for kind in ("raw", "landscape")],
        },
    )


@pytest.fixture(scope="module")
def recorded(small_workflow, tmp_path_factory):
    """Per rule: the config paths read (recorded) and the paths declared, over all its jobs."""
    config = load_config(small_workflow / "config" / "config.yaml")
    out = tmp_path_factory.mktemp("stages")
    pp = out / "pp"
    pp.mkdir()
    session = yaml.safe_load((small_workflow / "data/raw/orthogonal/session.yaml").read_text())
    best = pd.read_parquet(small_workflow / "data/processed/sweep/pick_and_place/de.parquet").iloc[0]
    session.update(trajectory="pick_and_place", alpha=[float(best.alpha1), float(best.alpha2)])
    (pp / "session.yaml").write_text(yaml.safe_dump(session))
    result = {}
    for rule, wildcards, files in _jobs(small_workflow, out):
        reads: set = set()
        fields = job_fields(config, wildcards, files.get("session_yaml"))
        paths = stage(rule).SPEC.config_paths(config, fields)
        try:
            run_stage(rule, Recorder(config, reads), files, {**wildcards, **files})
        except SegmentError:
            pass  # the Cartesian template on a Table I log: the reads up to the refusal count
        except LogFormatError as exc:  # the Cartesian model on a Table I session's motion: the same
            assert "ran another motion" in str(exc), exc
        prev = result.setdefault(rule, (set(), set()))
        prev[0].update(reads)
        prev[1].update(paths)
    return result


def test_every_stage_is_exercised(recorded):
    assert set(recorded) == set(stages())


@pytest.mark.parametrize("rule", stages())
def test_a_stage_reads_only_the_config_its_rule_passes(recorded, rule):
    reads, paths = recorded[rule]
    _check(rule, reads, tuple(sorted(paths)))


def test_the_cartesian_model_reads_the_path_settings_and_the_joint_space_one_does_not(small_workflow):
    config = load_config(small_workflow / "config" / "config.yaml")
    model = stage("model").SPEC
    assert "path" not in model.config_paths(config, {"trajectory": "table_i"})
    assert "path" in model.config_paths(config, {"trajectory": "pick_and_place"})


def test_a_config_subset_holds_exactly_the_declared_values():
    config = {"a": {"x": 1, "y": {"z": 2, "w": 3}}, "b": [1, 2], "c": {"t1": {"k": 1}}}
    assert config_subset(config, ("a.y.z", "b")) == {"a": {"y": {"z": 2}}, "b": [1, 2]}
    assert config_subset(config, ("a.y.z", "a")) == {"a": config["a"]}  # the whole section covers its parts
    assert config_subset(config, ("c.missing",)) == {"c": config["c"]}  # a missing key keeps its section
    sub = config_subset(config, ("a.y",))
    sub["a"]["y"]["z"] = 99
    assert config["a"]["y"]["z"] == 2  # a copy


def test_the_recorder_catches_a_read_outside_the_declaration():
    reads: set = set()
    cfg = Recorder({"signal": {"resample_hz": 200.0, "max_lag_s": 0.5}, "path": {"max_step": 0.25}}, reads)
    _ = cfg["signal"]["resample_hz"], cfg["path"]["max_step"]
    _check("ok", {r for r in reads if r[0][0] == "signal"}, ("signal.resample_hz",))
    with pytest.raises(AssertionError, match="reads config path.max_step"):
        _check("bad", reads, ("signal.resample_hz",))
    with pytest.raises(AssertionError, match="never reads it"):
        _check("unused", {r for r in reads if r[0][0] == "signal"}, ("signal.resample_hz", "signal.max_lag_s"))


def _rules() -> dict[str, str]:
    """The workflow's rules: name -> the rule's text."""
    repo = Path(__file__).resolve().parents[1]
    blocks = {}
    for smk in (repo / "workflow" / "rules").glob("*.smk"):
        for block in re.split(r"(?m)^(?=rule |# )", smk.read_text()):
            if m := re.match(r"rule (\w+):", block):
                blocks[m.group(1)] = block
    return blocks


def test_every_rule_runs_its_stage_as_the_generated_shell_command():
    """No run: block, no script:, no private runtime: each rule's shell: is ``pipeline <stage>``
    (pipeline.stages.command), its named files those of the stage (or, inside a folder output,
    params of the same name), every user-named value quoted by Snakemake (``:q``)."""
    repo = Path(__file__).resolve().parents[1]
    assert not (repo / "workflow" / "scripts").exists()
    rules = _rules()
    assert {
        "simulate",
        "analyse_session",
        "validate_sessions",
        "landscape",
        "sweep",
        "excitation",
        "report",
        "publish",
    } == set(rules)
    for name, block in rules.items():
        assert "    run:" not in block and "script:" not in block, name
        assert re.search(rf'    shell:\n        command\(\s*"{name}"(,\s*from_params=\([^)]*\))?,?\s*\)\n', block), name
        spec = stage(name).SPEC
        declared = set(re.findall(r"^        (\w+)=", block, re.M))
        assert set(spec.inputs) | set(spec.outputs) <= declared, (name, set(spec.inputs) | set(spec.outputs) - declared)
        template = command(name, from_params=tuple(spec.inputs) + tuple(spec.outputs))
        fields = re.findall(r"\{([^{}]*)\}", template)
        assert all(f.endswith(":q") for f in fields if f != "threads"), (name, fields)
    snakefiles = [repo / "Snakefile", repo / "workflow" / "Snakefile", *(repo / "workflow" / "rules").glob("*.smk")]
    text = "".join(p.read_text() for p in snakefiles)
    # nothing outside Snakemake's documented API: of the workflow object, its cores and include only
    assert set(re.findall(r"(?<![\w/\"'.])workflow\.(\w+)", text)) <= {"cores", "include"}


def test_a_user_named_value_reaches_the_stage_as_one_argument(tmp_path):
    """The command Snakemake formats from pipeline.stages.command: a session name with spaces,
    quotes and shell syntax, a path list, the config as JSON: each arrives unchanged, nothing runs."""
    import json
    import shlex
    from types import SimpleNamespace

    from snakemake.utils import format as snakemake_format

    from pipeline.cli import build_parser

    session = "a b'c\"$(touch pwned);`x`"
    files = {
        "session_yaml": f"data/raw/{session}/session.yaml",
        "programs": [],
        "synced": f"data/interim/{session}/synced.parquet",
    }
    config = {"robot": {"a": [0.1, 0.2, 0.3]}, "note": 'it\'s "quoted" $HOME'}
    text = snakemake_format(
        command("model"),
        input=SimpleNamespace(**files),
        output=SimpleNamespace(model=f"data/processed/{session}/model.parquet"),
        params=SimpleNamespace(config=json.dumps(config)),
        wildcards=SimpleNamespace(session=session),
        log=[f"logs/model/{session}.log"],
        threads=1,
    )
    words = shlex.split(text)
    assert words[:2] == ["pipeline", "model"]
    args = build_parser("model").parse_args(words[1:])
    assert args.job_config == config and args.session_yaml == files["session_yaml"] and args.programs == []
    assert args.synced == files["synced"]
    assert args.model == f"data/processed/{session}/model.parquet" and args.job_log == f"logs/model/{session}.log"
    assert not (tmp_path / "pwned").exists()


def test_the_stage_runs_the_sweep_kernel_on_exactly_the_threads_its_job_is_given(monkeypatch, tmp_path):
    """The rule's threads reach the kernel: ``--threads {threads}`` -> the stage -> every kernel call."""
    from pipeline import stages as stage_api
    from pipeline.model import sweep_kernel

    config = load_config(Path(__file__).resolve().parents[1] / ".test" / "config" / "config.yaml")
    seen = set()
    loop = sweep_kernel._run_loop

    def counted(*args, threads):
        seen.add(threads)
        loop(*args, threads=threads)

    monkeypatch.setattr(sweep_kernel, "_run_loop", counted)
    files = {"programs": [], "drives": [], "session_yamls": []}
    files |= {"landscape": str(tmp_path / "l.parquet"), "landscape_timing": str(tmp_path / "t.json")}
    for threads in (1, 3):
        seen.clear()
        fields = {"trajectory": "table_i", "threads": threads}
        sub = config_subset(config, stage("landscape").SPEC.config_paths(config, fields))
        stage_api.run_stage("landscape", sub, files, fields)
        assert seen == {threads}
    assert "--threads {threads}" in command("landscape") and "--threads {threads}" in command("sweep")


def test_a_jobs_shell_runs_this_environments_pipeline_activated_or_not(tmp_path, monkeypatch):
    """The workflow's shell.prefix puts this interpreter's scripts first on a job's PATH; a folder
    name with spaces, quotes, braces and shell syntax stays one word (Snakemake formats the prefix)."""
    import subprocess
    import sys

    from snakemake.utils import format as snakemake_format

    from pipeline.stages import shell_prefix

    bindir = tmp_path / "my env's {bin} $(touch pwned)"
    bindir.mkdir()
    (bindir / "pipeline").write_text('#!/bin/sh\necho "this environment\'s"\n')
    (bindir / "pipeline").chmod(0o755)
    monkeypatch.setattr(sys, "executable", str(bindir / "python"))
    prefix = snakemake_format(shell_prefix())
    out = subprocess.run(
        ["bash", "-c", prefix + "pipeline"], env={"PATH": "/usr/bin:/bin"}, capture_output=True, text=True, cwd=tmp_path
    )
    assert out.stdout.strip() == "this environment's", out.stderr
    assert not (tmp_path / "pwned").exists()


def test_a_jobs_config_keeps_the_configs_order():
    """--job-config is the JSON of the config subset in the config's own order: a stage that lists
    trajectories or masses lists them as the user wrote them."""
    import json

    from pipeline.stages import rule_config, rule_config_json

    config = load_config()
    given = json.loads(rule_config_json("report", config, {}))
    assert given == rule_config("report", config, {})
    assert list(given["trajectories"]) == list(config["trajectories"])
    assert list(given["robot"]["masses"]) == list(config["robot"]["masses"])


def test_the_stage_contracts_the_workflow_reads_when_it_parses_import_no_heavy_library():
    """The workflow imports every stage's SPEC at each start, a no-op included: the contracts
    load none of the libraries the stages' work needs (they import them inside ``run``)."""
    from conftest import loaded_modules

    code = (
        "import pipeline.stages as S\n[S.stage(n) for n in S.stages()]\nfrom pipeline.source_hash import stage_hashes\n"
    )
    assert loaded_modules(code, ("pandas", "pyarrow", "numba", "scipy", "matplotlib", "jinja2")) == []

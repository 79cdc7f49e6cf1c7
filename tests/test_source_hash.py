"""Which source a stage runs (import closure) and its hash: reruns follow code changes."""

from __future__ import annotations

import re
from pathlib import Path

from pipeline.io.config import REPO_ROOT
from pipeline.source_hash import code_hash, source_closure, stage_entries, stage_hash, stage_hashes


def _package(root: Path) -> Path:
    pkg = root / "pipeline"
    (pkg / "sub").mkdir(parents=True)
    (pkg / "__init__.py").write_text("")
    (pkg / "sub" / "__init__.py").write_text("")
    (pkg / "entry.py").write_text("from .sub.leaf import f\n\ndef g():\n    from . import lazy\n    return f()\n")
    (pkg / "sub" / "leaf.py").write_text("import numpy\nfrom ..base import K\n\ndef f():\n    return K\n")
    (pkg / "base.py").write_text("K = 1\n")
    (pkg / "lazy.py").write_text("")
    (pkg / "unrelated.py").write_text("import pipeline.base\n")
    return pkg


def test_closure_follows_relative_absolute_and_function_level_imports(tmp_path):
    pkg = _package(tmp_path)
    names = {p.relative_to(pkg).as_posix() for p in source_closure(["pipeline.entry"], pkg)}
    assert names == {"__init__.py", "entry.py", "lazy.py", "sub/__init__.py", "sub/leaf.py", "base.py"}
    assert {p.relative_to(pkg).as_posix() for p in source_closure(["pipeline.unrelated"], pkg)} == {
        "__init__.py",
        "unrelated.py",
        "base.py",
    }


def test_hash_changes_with_the_code_a_stage_runs_and_only_with_it(tmp_path):
    pkg = _package(tmp_path)
    before = code_hash(["pipeline.entry"], root=pkg)
    assert code_hash(["pipeline.entry"], root=pkg) == before
    (pkg / "unrelated.py").write_text("import pipeline.base\nX = 2\n")
    assert code_hash(["pipeline.entry"], root=pkg) == before
    (pkg / "base.py").write_text("K = 2\n")  # two imports away (same size: content, not mtime)
    assert code_hash(["pipeline.entry"], root=pkg) != before


def test_the_import_cache_gives_the_same_hashes_and_follows_edits(tmp_path, monkeypatch):
    import pipeline.source_hash as sh

    cache = tmp_path / "imports.json"
    plain = stage_hashes()
    assert stage_hashes(cache=cache) == plain and cache.exists()
    parsed = []
    real = sh.package_imports
    monkeypatch.setattr(sh, "package_imports", lambda *a: parsed.append(a[0]) or real(*a))
    assert stage_hashes(cache=cache) == plain and not parsed  # every module from the cache
    # a module whose source differs from the one cached is parsed again (and what it now imports)
    pkg = _package(tmp_path / "pkg")
    monkeypatch.setattr(sh, "stage_entries", lambda: {"r": (("pipeline.entry",), ())})
    own = tmp_path / "own.json"
    before = stage_hashes(pkg, cache=own)
    (pkg / "base.py").write_text("K = 2\nfrom . import unrelated\n")
    parsed.clear()
    after = stage_hashes(pkg, cache=own)
    assert sorted(p.name for p in parsed) == ["base.py", "unrelated.py"] and after != before
    assert after == stage_hashes(pkg) and "unrelated.py" in own.read_text()


def test_the_real_stages_closures():
    stages = stage_entries()
    sim = {p.name for p in source_closure(stages["simulate"][0])}
    assert {"simulate.py", "servo.py", "plant.py", "acrview.py"} <= sim
    assert not {"sweep.py", "segment.py", "build.py"} & sim
    segment = {p.relative_to(REPO_ROOT / "src").as_posix() for p in source_closure(stages["segment"][0])}
    assert {"pipeline/signals/segment.py", "pipeline/motion/planned.py", "pipeline/stages/segment.py"} <= segment
    assert not {"pipeline/rig/servo.py", "pipeline/analysis/sweep.py", "pipeline/signals/synchronise.py"} & segment
    assert "index.html.j2" in {
        p.name for p in Path(source_closure(["pipeline"])[0]).parent.joinpath("report", "templates").iterdir()
    }


def test_every_rule_carries_its_code_hash():
    rules = {}
    for smk in (REPO_ROOT / "workflow" / "rules").glob("*.smk"):
        for block in re.split(r"(?m)^(?=rule |# )", smk.read_text()):
            m = re.match(r"rule (\w+):", block)
            if m:
                rules[m.group(1)] = block
    rules.pop("all", None)
    assert len(rules) >= 7 and set(rules) <= set(stage_entries())  # each rule runs the stage of its name
    for name, block in rules.items():  # stage_params: the code hash and the config the stage reads
        assert f'**stage_params("{name}"' in block and re.search(rf'command\(\s*"{name}"', block), name


def test_one_stages_hash_is_the_one_every_stage_is_given():
    every = stage_hashes()
    assert {rule: stage_hash(rule) for rule in ("sweep", "ingest", "report")} == {
        rule: every[rule] for rule in ("sweep", "ingest", "report")
    }


def test_the_stored_hashes_are_reused_only_while_no_file_is_written_anew(tmp_path, monkeypatch):
    import pipeline.source_hash as sh

    pkg = _package(tmp_path / "pkg")
    monkeypatch.setattr(sh, "stage_entries", lambda: {"r": (("pipeline.entry",), ())})
    cache = tmp_path / "cache" / "imports.json"
    first = stage_hashes(pkg, cache=cache)
    computed = []
    real = sh.code_hash
    monkeypatch.setattr(sh, "code_hash", lambda *a, **k: computed.append(a) or real(*a, **k))
    assert stage_hashes(pkg, cache=cache) == first and not computed  # the stored hashes, nothing hashed
    (pkg / "base.py").write_text((pkg / "base.py").read_text().replace("1", "3"))  # same size, new contents
    again = stage_hashes(pkg, cache=cache)
    assert computed and again != first and again == stage_hashes(pkg)
    (cache.parent / sh.HASHES_FILE).write_text("{not json")  # a broken store is no store
    assert stage_hashes(pkg, cache=cache) == again


def test_a_stage_that_imports_a_name_of_the_model_package_hashes_the_module_defining_it():
    # pipeline.model resolves its names lazily; its TYPE_CHECKING imports keep them in the closure
    files = {p.name for p in source_closure(["pipeline.analysis.sweep"])}
    assert {"robot.py", "dynamics.py", "kinematics.py"} <= files


def test_the_model_package_names_resolve_to_their_modules():
    import pipeline.model as model

    assert set(model.__all__) == set(model._SOURCES)
    for name in model.__all__:
        assert getattr(model, name).__module__ == f"pipeline.model.{model._SOURCES[name]}"


def test_the_fingerprint_ignores_the_compiled_files_python_writes(tmp_path):
    from pipeline.source_hash import source_fingerprint

    pkg = _package(tmp_path / "pkg")
    before = source_fingerprint(pkg)
    (pkg / "__pycache__").mkdir()
    (pkg / "__pycache__" / "entry.cpython-311.pyc").write_bytes(b"\0")
    assert source_fingerprint(pkg) == before
    (pkg / "new.py").write_text("")
    assert source_fingerprint(pkg) != before

"""The package's layout (docs/layout.md): imports flow one way, the public API, and the
documents that describe the tree, the config and the session file are true."""

from __future__ import annotations

import graphlib
import re
from pathlib import Path

import pytest
import yaml

from pipeline.io.config import REPO_ROOT, config_readme, load_schema, schema_keys
from pipeline.io.session import SESSION_SCHEMA
from pipeline.source_hash import import_graph


def _cycle(graph) -> list[str] | None:
    try:
        tuple(graphlib.TopologicalSorter(graph).static_order())
    except graphlib.CycleError as exc:
        return exc.args[1]
    return None


def test_the_package_has_no_import_cycle():
    graph = import_graph()
    assert {"pipeline.io.acrview", "pipeline.io.session", "pipeline.signals.ingest", "pipeline.stages.ingest"} <= set(
        graph
    )
    assert _cycle(graph) is None


def test_a_cycle_is_found(tmp_path):
    pkg = tmp_path / "pipeline"
    (pkg / "io").mkdir(parents=True)
    (pkg / "__init__.py").write_text("")
    (pkg / "io" / "__init__.py").write_text("")
    (pkg / "io" / "a.py").write_text("from .b import x\n")
    (pkg / "io" / "b.py").write_text("def f():\n    from . import a\n")  # function-level imports count
    assert set(_cycle(import_graph(pkg))) == {"pipeline.io.a", "pipeline.io.b"}


def test_the_layers_import_downwards_only():
    """io knows no physics, the model no motion or stages; only stages, bench and the CLI see everything."""
    layers = {
        "io": {"io", "errors", ""},
        "model": {"model"},
        "motion": {"model", "motion", "errors"},
        "signals": {"signals", "io", "motion", "model", "errors"},
    }
    for module, imports in import_graph().items():
        parts = module.split(".")
        if len(parts) > 2 and parts[1] in layers:
            for target in imports:
                layer = target.split(".")[1] if "." in target else ""
                assert layer in layers[parts[1]], f"{module} imports {target}"


def test_the_public_api_of_design_md():
    from pipeline.acrview import LogFormatError, read_log
    from pipeline.model import Robot, forward_kinematics, inverse_dynamics, inverse_kinematics

    assert callable(read_log) and issubclass(LogFormatError, ValueError)
    assert all(map(callable, (Robot.from_config, forward_kinematics, inverse_kinematics, inverse_dynamics)))


def _readme_layout() -> list[str]:
    text = (REPO_ROOT / "docs" / "layout.md").read_text()
    block = text.split("## Layout", 1)[1].split("```", 2)[1]
    return [line.split()[0] for line in block.splitlines() if line.strip() and not line.startswith(" " * 20)]


def test_the_readme_layout_matches_the_tree():
    listed = _readme_layout()
    assert len(listed) > 20
    stack: list[tuple[int, str]] = []
    text = (REPO_ROOT / "docs" / "layout.md").read_text().split("## Layout", 1)[1].split("```", 2)[1]
    for line in text.splitlines():
        if not line.strip() or line.startswith(" " * 20):
            continue
        indent = len(line) - len(line.lstrip())
        name = line.split()[0]
        while stack and stack[-1][0] >= indent:
            stack.pop()
        path = "/".join([p for _, p in stack] + [name]).replace("//", "/").rstrip("/")
        for item in path.split(","):
            assert (REPO_ROOT / item).exists(), f"docs/layout.md lists {item}, not in the tree"
        if name.endswith("/"):
            stack.append((indent, name.rstrip("/")))
    # and every module of the package is listed
    for path in (REPO_ROOT / "src" / "pipeline").rglob("*.py"):
        rel = path.relative_to(REPO_ROOT / "src" / "pipeline")
        if path.name != "__init__.py" and not rel.parts[0].startswith("_"):
            assert re.search(rf"\b{re.escape(path.stem)}\b", text), f"docs/layout.md does not name {rel}"


@pytest.mark.parametrize("schema_path", [REPO_ROOT / "workflow/schemas/config.schema.yaml", SESSION_SCHEMA])
def test_every_schema_key_has_a_description(schema_path):
    rows = schema_keys(load_schema(schema_path))
    assert len(rows) > 5
    missing = [key for key, _, _, text in rows if not text]
    assert not missing, f"{schema_path.name}: no description for {missing}"


def test_config_readme_is_generated_from_the_schema():
    assert (REPO_ROOT / "config" / "README.md").read_text() == config_readme(), (
        "run: pipeline config-doc > config/README.md"
    )


def test_every_key_of_the_configs_is_documented():
    documented = {key for key, *_ in schema_keys()}

    def keys(node, prefix=""):
        for k, v in node.items():
            name = "<name>" if prefix in ("trajectories.", "rig.sessions.") else k
            yield prefix + name
            if isinstance(v, dict):
                yield from keys(v, prefix + name + ".")

    for cfg in ("config/config.yaml", ".test/config/config.yaml"):
        undocumented = set(keys(yaml.safe_load((REPO_ROOT / cfg).read_text()))) - documented
        assert not undocumented, f"{cfg}: {sorted(undocumented)}"


def test_the_workflow_catalog_finds_the_workflow():
    meta = yaml.safe_load((REPO_ROOT / ".snakemake-workflow-catalog.yml").read_text())
    assert (REPO_ROOT / "workflow" / "Snakefile").exists() and meta["usage"]
    assert "workflow/Snakefile" in (REPO_ROOT / "Snakefile").read_text()
    assert Path(REPO_ROOT / ".test" / "config" / "config.yaml").exists()


def test_ci_tests_the_lowest_versions_the_project_allows():
    """.ci/lowest.txt pins every runtime dependency (and the SLURM plugin) at exactly the lower
    bound of its pyproject.toml range, and every range is closed above: below the next major
    version for Snakemake and its plugin (their internals move between minor releases), below a
    major version for every library that versions by semantic majors (pandas spans 2.3 and 3);
    pyarrow (a major version each release) and numba (0.x) below the release after the newest
    tested."""
    import tomllib

    project = tomllib.loads((REPO_ROOT / "pyproject.toml").read_text())["project"]
    specs = project["dependencies"] + project["optional-dependencies"]["cluster"]
    ranges = {}
    for spec in specs:
        m = re.match(r"([A-Za-z0-9_.-]+)(?:\[[^\]]*\])?(.*)", spec)
        ranges[m.group(1).lower()] = m.group(2)
    pins = dict(
        line.split("==")
        for line in (REPO_ROOT / ".ci" / "lowest.txt").read_text().splitlines()
        if line.strip() and not line.startswith("#")
    )
    assert set(pins) == set(ranges), set(pins) ^ set(ranges)
    for name, version in pins.items():
        low = re.search(r">=([\d.]+)", ranges[name]).group(1)
        high = re.search(r"<([\d.]+)", ranges[name]).group(1)
        assert version.split(".")[: len(low.split("."))] == low.split("."), (name, version, low)
        if name.startswith("snakemake"):
            assert high == str(int(version.split(".")[0]) + 1), (name, ranges[name])
        elif name not in ("pyarrow", "numba"):  # a major version bound above the lowest's
            assert high.isdigit() and int(high) > int(version.split(".")[0]), (name, ranges[name])
    ci = (REPO_ROOT / ".ci" / "run").read_text()
    assert "lowest.txt" in ci and '.venv-lowest/bin/python -m pytest -m "engine or not workflow"' in ci


def test_the_engine_tests_are_workflow_modules_that_exist():
    """The modules whose workflow tests .ci/run repeats on the lowest versions (conftest's
    ENGINE_MODULES) are test files that run snakemake: a renamed file does not silently drop out."""
    from conftest import ENGINE_MODULES

    for name in ENGINE_MODULES:
        text = (REPO_ROOT / "tests" / f"{name}.py").read_text()
        assert "small_workflow" in text or "mark.workflow" in text, name


def test_the_readme_is_a_front_door_and_no_document_points_outside_the_repository():
    """README.md at most 150 lines; no path of it or of docs/ climbs out of the repository (a
    user's clone has nothing beside it), every Markdown file that they, the code or the tests name
    is in the tree, and every relative link of theirs finds its file."""
    pages = [REPO_ROOT / "README.md", *sorted((REPO_ROOT / "docs").glob("*.md"))]
    assert len((REPO_ROOT / "README.md").read_text().splitlines()) <= 150
    in_tree = {p.name for p in REPO_ROOT.rglob("*.md") if ".venv" not in p.parts}
    # the docs and the code may name any Markdown file; the tests make their own (x.md), so of theirs
    # a capitalised note's name only (README.md, a team's note)
    named_by = [(p, r"\b([A-Za-z][\w-]*\.md)\b") for p in [*pages, *sorted((REPO_ROOT / "src").rglob("*.py"))]]
    named_by += [(p, r"\b([A-Z][A-Z_-]*\.md)\b") for p in sorted((REPO_ROOT / "tests").rglob("*.py"))]
    for source, pattern in named_by:
        named = set(re.findall(pattern, source.read_text())) - in_tree
        assert not named, f"{source.relative_to(REPO_ROOT)} names {sorted(named)}, not in the repository"
    for page in pages:
        text = page.read_text()
        for up in re.findall(r"(?:\.\./)+[\w.-]+", text):
            assert (page.parent / up).resolve().is_relative_to(REPO_ROOT), f"{page.name}: {up} is outside"
        for target in re.findall(r"\]\(([^)#:]+)(?:#[^)]*)?\)", text):
            assert (page.parent / target).exists(), f"{page.name} links to {target}, not in the tree"


def test_every_place_the_workflow_writes_is_ignored_by_git():
    """Every output path of the layout (pipeline.io.layout) but the raw data a user drops in is
    ignored by git, so that no run's output is ever committed (a clone with a stale output folder
    would look done to Snakemake); the raw folder itself keeps its placeholder."""
    import subprocess

    from pipeline.io import layout

    if not (REPO_ROOT / ".git").exists():
        pytest.skip("not a git checkout")
    written = [
        v.format(session="s", run="run01", trajectory="t", kind="k", of="o")
        for k, v in vars(layout).items()
        if k.isupper() and isinstance(v, str) and v.startswith(("data/", "reports/")) and not v.startswith("data/raw")
    ]
    written += ["logs/x.log", "benchmarks/x.tsv", "data/raw/s/run01.csv", "data/raw/s/session.yaml"]
    # a folder output (no suffix) is asked for by a file in it: a clone has no such folder, and git
    # cannot tell a folder pattern ("data/validation/") matches a path it cannot see
    written = [p if Path(p).suffix else f"{p}/file.parquet" for p in written]
    assert len(written) > 20
    check = subprocess.run(
        ["git", "check-ignore", "--no-index", "--stdin"], input="\n".join(written), text=True,
        capture_output=True, cwd=REPO_ROOT,
    )  # fmt: skip
    ignored = set(check.stdout.split())
    assert [p for p in written if p not in ignored] == []
    tracked = subprocess.run(["git", "ls-files", "data", "reports"], capture_output=True, text=True, cwd=REPO_ROOT)
    assert set(tracked.stdout.split()) <= {"data/raw/.gitkeep", "reports/.gitkeep"}

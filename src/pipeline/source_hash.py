"""The package source a workflow stage runs, and a hash of it, so that editing or upgrading the
code reruns exactly the jobs it changes.

Snakemake reruns a job when its rule's code or params change, not when the Python package the
rule calls does; a new version of ``pipeline`` would leave every result stale. Each rule
therefore carries ``params: code=`` the hash of the files its stage can execute: the closure
of the stage's entry module over the package's own imports (found with :mod:`ast`, function-level
imports included, with the ``__init__`` of every package on the way), plus data files it reads
(the report's templates). Editing ``pipeline/analysis/sweep.py`` reruns the sweeps and the report,
not the rig or the signal stages.
"""

from __future__ import annotations

import ast
import hashlib
import json
from pathlib import Path

PACKAGE = "pipeline"
ROOT = Path(__file__).resolve().parent
#: where the workflow keeps :func:`stage_hashes`' import cache (relative to its working directory)
IMPORTS_CACHE = ".snakemake/r3energy/source-imports.json"


def stage_entries() -> dict[str, tuple[tuple[str, ...], tuple[str, ...]]]:
    """Per stage (a workflow rule runs one): the package module it enters (its stage module) and
    the package data files it reads besides its code (:attr:`Spec.package_files`)."""
    from .stages import stage, stages

    return {name: ((f"{PACKAGE}.stages.{name}",), stage(name).SPEC.package_files) for name in stages()}


def module_file(name: str, root: Path = ROOT) -> Path | None:
    """The file of package module ``name`` (``pipeline.x.y``), None if it is not a module."""
    base = root.joinpath(*name.split(".")[1:])
    for candidate in (base / "__init__.py", base.with_suffix(".py")):
        if candidate.is_file():
            return candidate
    return None


def package_imports(path: Path, module: str, root: Path = ROOT) -> frozenset[str]:
    """Names of the package's modules that ``path`` (module ``module``) imports, anywhere in it:
    ``from . import x`` names submodule ``x`` (not the package) when ``x`` is a module."""
    package = module if path.name == "__init__.py" else module.rpartition(".")[0]
    found = set()
    for node in ast.walk(ast.parse(path.read_bytes(), str(path))):
        if isinstance(node, ast.Import):
            found |= {a.name for a in node.names}
        elif isinstance(node, ast.ImportFrom):
            if node.level:
                parts = package.split(".")
                base = ".".join(parts[: len(parts) - node.level + 1])
                target = f"{base}.{node.module}" if node.module else base
            else:
                target = node.module or ""
            for alias in node.names:  # `from . import x` of a submodule, or a name of module `target`
                sub = f"{target}.{alias.name}"
                found.add(sub if module_file(sub, root) is not None else target)
    return frozenset(n for n in found if n == PACKAGE or n.startswith(PACKAGE + "."))


def source_closure(entries: tuple[str, ...] | list[str], root: Path = ROOT, _imports: dict | None = None) -> list[Path]:
    """The files of the entry modules, of every package module they import (transitively) and of
    the packages' ``__init__`` files, sorted. (``_imports``: a cache shared by several calls.)"""
    _imports = {} if _imports is None else _imports
    seen: set[str] = set()
    files: set[Path] = set()
    todo = list(entries)
    while todo:
        name = todo.pop()
        if name in seen:
            continue
        seen.add(name)
        path = module_file(name, root)
        if path is None:
            continue  # an attribute (`from .x import f`), not a module
        files.add(path)
        parts = name.split(".")
        todo += [".".join(parts[:k]) for k in range(1, len(parts))]  # parent packages run first
        if path not in _imports:
            _imports[path] = package_imports(path, name, root)
        todo += sorted(_imports[path])
    return sorted(files)


def code_hash(
    entries, extra: tuple[str, ...] | list[str] = (), root: Path = ROOT, _caches: tuple[dict, dict] | None = None
) -> str:
    """A short hash of the closure's files and of ``extra`` files or folders (relative to the
    package), names included. (``_caches``: import and digest caches shared by several calls.)"""
    imports, digests = _caches if _caches is not None else ({}, {})
    paths = set(source_closure(entries, root, imports))
    for rel in extra:
        target = root / rel
        paths |= {p for p in target.rglob("*") if p.is_file()} if target.is_dir() else {target}
    digest = hashlib.sha256()
    for path in sorted(p for p in paths if "__pycache__" not in p.parts):
        digest.update(path.relative_to(root).as_posix().encode() + b"\0")
        if path not in digests:
            digests[path] = hashlib.sha256(path.read_bytes()).digest()
        digest.update(digests[path])
    return digest.hexdigest()[:16]


def stage_hash(rule: str, root: Path = ROOT) -> str:
    """The code hash of one rule's stage (what :func:`stage_hashes` gives it), its closure alone parsed."""
    from .stages import stage

    return code_hash((f"{PACKAGE}.stages.{rule}",), stage(rule).SPEC.package_files, root)


def stage_hashes(root: Path = ROOT, cache: str | Path | None = None) -> dict[str, str]:
    """``{rule: code hash}`` for the workflow's rules (:func:`stage_entries`). ``cache``: a JSON file
    that keeps each module's package imports under the digest of its source, so that the workflow,
    which computes these hashes every time it starts, parses only the modules that changed; and,
    beside it (:data:`HASHES_FILE`), the hashes themselves under the :func:`source_fingerprint` of
    the package, returned as they are while no file of it was written anew."""
    fingerprint = source_fingerprint(root) if cache is not None else ""
    if cache is not None and (stored := _stored_hashes(Path(cache).with_name(HASHES_FILE), fingerprint)):
        return stored
    imports, digests = {}, {}  # the stages share most of their files: read and parse each once
    known = _load_imports(cache, root, imports, digests) if cache is not None else set()
    hashes = {
        rule: code_hash(entries, extra, root, (imports, digests)) for rule, (entries, extra) in stage_entries().items()
    }
    if cache is not None and set(imports) != known:  # a module parsed anew
        _store_imports(cache, root, imports, digests)
    if cache is not None:
        _store_json(Path(cache).with_name(HASHES_FILE), {"fingerprint": fingerprint, "hashes": hashes})
    return hashes


#: beside the import cache: the last hashes, under the fingerprint of the files they were computed from
HASHES_FILE = "stage-hashes.json"


def source_fingerprint(root: Path = ROOT) -> str:
    """A hash of every package file's name, size, modification time and inode: what
    :func:`stage_hashes` checks before it reuses the hashes it stored (a file written anew, by an
    edit, a checkout or an install, has a new time or inode; the hashes themselves are of the
    contents). Reading the folder is a few milliseconds; computing the hashes, a tenth of a second
    of every workflow start."""
    import os

    entries = []
    for folder, dirs, names in os.walk(root):
        dirs[:] = [d for d in dirs if d != "__pycache__"]  # the compiled files Python writes itself
        for name in names:
            st = os.stat(os.path.join(folder, name))
            rel = os.path.relpath(os.path.join(folder, name), root)
            entries.append(f"{rel}\0{st.st_size}\0{st.st_mtime_ns}\0{st.st_ino}\n")
    return hashlib.sha256("".join(sorted(entries)).encode()).hexdigest()


def _stored_hashes(path: Path, fingerprint: str) -> dict[str, str] | None:
    """The hashes stored at ``path`` under ``fingerprint``, None if there are none (or others)."""
    try:
        stored = json.loads(path.read_text())
    except (OSError, ValueError):
        return None
    if not isinstance(stored, dict) or stored.get("fingerprint") != fingerprint:
        return None
    hashes = stored.get("hashes")
    ok = isinstance(hashes, dict) and all(isinstance(k, str) and isinstance(v, str) for k, v in hashes.items())
    return hashes if ok and hashes else None


def _load_imports(cache: str | Path, root: Path, imports: dict, digests: dict) -> set[Path]:
    """Fill ``imports`` and ``digests`` from ``cache`` for every module whose source has the digest
    stored with it; returns those modules' paths. A missing or unreadable cache is an empty one."""
    try:
        stored = json.loads(Path(cache).read_text())
    except (OSError, ValueError):
        return set()
    for rel, entry in stored.items() if isinstance(stored, dict) else ():
        path = root / rel
        try:
            digest = hashlib.sha256(path.read_bytes()).digest()
        except OSError:
            continue
        if isinstance(entry, list) and len(entry) == 2 and entry[0] == digest.hex():
            digests[path], imports[path] = digest, frozenset(entry[1])
    return set(imports)


def _store_imports(cache: str | Path, root: Path, imports: dict, digests: dict) -> None:
    """Write the import cache."""
    entries = {p.relative_to(root).as_posix(): [digests[p].hex(), sorted(imports[p])] for p in sorted(imports)}
    _store_json(cache, entries)


def _store_json(path: str | Path, value) -> None:
    """Write a cache file (atomically; a folder that cannot take it is left alone)."""
    from .io.atomic import write_text_atomic

    try:
        Path(path).parent.mkdir(parents=True, exist_ok=True)
        write_text_atomic(path, json.dumps(value, indent=0, sort_keys=True) + "\n")
    except OSError:
        pass


def import_graph(root: Path = ROOT) -> dict[str, frozenset[str]]:
    """Every module of the package and the package modules it imports (for the no-cycle check)."""
    graph = {}
    for path in sorted(root.rglob("*.py")):
        rel = path.relative_to(root).with_suffix("")
        parts = rel.parts[:-1] if rel.name == "__init__" else rel.parts
        name = ".".join((PACKAGE, *parts))
        graph[name] = frozenset(m for m in package_imports(path, name, root) if m != name)
    return graph

"""Guards on what a user can name or drop in: session folder names, YAML without aliases and within
a size (refusal lines are bounded by :func:`pipeline.errors.bounded`).

Everything here is a pure check: it reads at most a file's first bytes, never runs anything, and
answers with one line (a :class:`~pipeline.errors.LogFormatError` or a reason string).
"""

from __future__ import annotations

import re
from pathlib import Path

import yaml

from ..errors import LogFormatError, shorten

#: a session's name is its folder's: letters, digits, ``_ . -``, not starting with ``.`` or ``-``
SESSION_NAME = re.compile(r"[A-Za-z0-9_][A-Za-z0-9_.-]{0,99}")
#: the largest session.yaml read [bytes] (a hand-written one is well under 4 KiB)
MAX_SESSION_YAML_BYTES = 64 * 1024
#: the largest config file read [bytes] (the documented one is about 12 KiB)
MAX_CONFIG_YAML_BYTES = 1024 * 1024
#: the deepest nesting of lists and mappings read (the config's deepest is 4)
MAX_YAML_DEPTH = 20


#: a name ending in a piece repeated 20 times: what Snakemake refuses as a runaway (periodic) wildcard
PERIODIC_TAIL = re.compile(r"(.+?)\1{19,}$")


def name_problem(name: str) -> str | None:
    """Why a session's or a trajectory's ``name`` (a wildcard of the workflow's paths) cannot be
    one, or None: its tail repeated 20 times (``aaaa…``, ``_0_0_0…``) would stop Snakemake's
    DAG with a "periodic wildcard" error."""
    if PERIODIC_TAIL.search(name):
        return (
            f"{shorten(repr(name), 40)} ends in one piece repeated 20 times or more, which Snakemake refuses in a path"
        )
    return None


def session_name_problem(name: str) -> str | None:
    """Why ``name`` cannot be a session's name, or None."""
    if not SESSION_NAME.fullmatch(name):
        return (
            f"folder name {shorten(repr(name), 40)} is not a session name (letters, digits, _ . -, "
            "not starting with . or -, at most 100 characters): rename the folder"
        )
    problem = name_problem(name)
    return f"folder name {problem}: rename the folder" if problem else None


def _refused(what: str, mark) -> yaml.constructor.ConstructorError:
    return yaml.constructor.ConstructorError(None, None, what, mark)


def _unique_keys(constructor, node, deep=False) -> None:
    """Refuse a key given twice in one mapping (YAML lets the last silently win)."""
    seen = set()
    for key_node, _ in node.value:
        key = constructor.construct_object(key_node, deep=deep)
        if key in seen:
            raise _refused(f"key {shorten(repr(key), 40)} given twice in one mapping", key_node.start_mark)
        seen.add(key)


#: libyaml's parser and composer where PyYAML has them (the wheels do), else PyYAML's own
_SafeLoader = getattr(yaml, "CSafeLoader", yaml.SafeLoader)


class _GuardedLoader(_SafeLoader):
    """A safe YAML loader (libyaml's, where PyYAML has it: about ten times faster than the pure
    Python one, which matters when a workflow of a hundred sessions parses each session.yaml)
    that refuses a key given twice in one mapping. Anchors, aliases and deep nesting are refused
    before it runs, from the parser's events (:func:`_check_events`)."""

    def construct_mapping(self, node, deep=False):
        _unique_keys(self, node, deep)
        return super().construct_mapping(node, deep=deep)


def _check_events(text: str) -> None:
    """Refuse anchors and aliases (a few hundred bytes of nested aliases expand to gigabytes: a
    session description or a config has no use for them) and nesting deeper than
    :data:`MAX_YAML_DEPTH` nodes, the document's top one and a scalar included (a few kilobytes of
    brackets would exhaust the composer's recursion), from the parser's event stream: it keeps no
    tree and does not recurse."""
    depth = 0
    try:
        for event in yaml.parse(text, Loader=_SafeLoader):
            if isinstance(event, yaml.AliasEvent) or getattr(event, "anchor", None):
                raise _refused("YAML anchors and aliases (&name, *name) are not accepted", event.start_mark)
            if isinstance(event, yaml.NodeEvent) and depth + 1 > MAX_YAML_DEPTH:  # every node counts
                raise _refused(f"nested more than {MAX_YAML_DEPTH} levels deep", event.start_mark)
            if isinstance(event, yaml.CollectionStartEvent):
                depth += 1
            elif isinstance(event, yaml.CollectionEndEvent):
                depth -= 1
    except yaml.MarkedYAMLError as exc:  # libyaml's scanner, reading ahead, stops at its own depth
        if "nesting depth" not in str(exc.problem):
            raise
        raise _refused(f"nested more than {MAX_YAML_DEPTH} levels deep", exc.problem_mark) from None


def load_yaml(path: str | Path, max_bytes: int = MAX_SESSION_YAML_BYTES):
    """The YAML document at ``path``: refused (:class:`LogFormatError`, one line) when larger than
    ``max_bytes``, not UTF-8, not YAML, using anchors or aliases, or giving a key twice."""
    path = Path(path)
    try:
        size = path.stat().st_size
        if size > max_bytes:
            raise LogFormatError(path, None, f"{size} bytes, more than the {max_bytes} accepted")
        with open(path, encoding="utf-8-sig") as fh:
            text = fh.read(max_bytes + 1)
        _check_events(text)
        return yaml.load(text, Loader=_GuardedLoader)  # noqa: S506 (a SafeLoader)
    except OSError as exc:
        raise LogFormatError(path, None, f"cannot read: {exc.strerror}") from None
    except UnicodeDecodeError:
        raise LogFormatError(path, None, "not UTF-8 text") from None
    except yaml.YAMLError as exc:
        mark = getattr(exc, "problem_mark", None)
        problem = getattr(exc, "problem", exc)
        ours = any(w in str(problem) for w in ("twice", "anchors", "nested more"))
        what = problem if ours else f"not valid YAML ({problem})"
        raise LogFormatError(path, mark.line + 1 if mark else None, shorten(str(what), 120)) from None

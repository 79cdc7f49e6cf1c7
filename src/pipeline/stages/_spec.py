"""What a stage module declares (:class:`Spec`) and the config values a job of it is given.

A stage reads only what its rule passes: its input files and, as the rule's ``config`` param,
:func:`config_subset` of the config at the stage's declared paths (``"signal.resample_hz"``,
``"trajectories.{trajectory}"``: dotted keys, wildcards filled per job by :func:`job_fields`).
Snakemake's params trigger then reruns exactly the jobs whose values changed.
"""

from __future__ import annotations

import copy
from collections.abc import Callable, Mapping
from dataclasses import dataclass, field, replace

from ..io.session import declared_trajectory


@dataclass(frozen=True)
class File:
    """One named input or output of a stage: a help text, and whether it is a list of files.

    ``read_as``: the stage's ``run`` takes the file already read under this keyword instead of its
    path (``session``: a session.yaml as the :class:`~pipeline.io.session.Session` the job parsed
    and validated once; see :func:`pipeline.stages.run_stage`)."""

    help: str
    many: bool = False
    optional: bool = False  # (a list) may be empty
    read_as: str | None = None


@dataclass(frozen=True)
class Spec:
    """A stage's contract: files in and out, config paths it reads, wildcards it takes by name."""

    help: str
    inputs: dict[str, File]
    outputs: dict[str, File]
    config: tuple[str, ...] | Callable[[Mapping, dict], tuple[str, ...]] = ()
    wildcards: tuple[str, ...] = ()
    package_files: tuple[str, ...] = field(default=())  # package data files it reads (for the code hash)
    params: tuple[str, ...] = field(default=())  # rule params (JSON-like values) passed by name
    takes_threads: bool = False  # the stage takes the job's threads (``threads=``): it runs that many workers
    per_session: bool = False  # a job of it belongs to one session: an input error refuses that session only
    parts: tuple[Part, ...] = field(default=())  # a composite: the stages it runs in order (:func:`composite`)

    def declared_paths(self, config: Mapping, fields: dict) -> tuple[str, ...]:
        """The config paths as declared, wildcards not yet filled in."""
        return tuple(self.config(config, fields) if callable(self.config) else self.config)

    def config_paths(self, config: Mapping, fields: dict) -> tuple[str, ...]:
        """The dotted config paths a job with these ``fields`` reads."""
        return tuple(p.format(**fields) for p in self.declared_paths(config, fields))


@dataclass(frozen=True)
class Part:
    """One stage a composite runs: once, or once per item of the lists ``per_item`` names (pairs of
    the stage's own name of a file or wildcard and the composite's list of them, e.g. ``("log",
    "logs")``: the stage runs on the i-th item of every list, the composite's other files as they
    are; a mapped wildcard is a list param of the composite, e.g. ``("session", "sessions")``)."""

    stage: str
    spec: Spec
    per_item: tuple[tuple[str, str], ...] = ()

    def files(self) -> tuple[dict[str, File], dict[str, File]]:
        """The part's inputs and outputs under the composite's names (a list where mapped)."""
        names = dict(self.per_item)

        def renamed(files: dict[str, File]) -> dict[str, File]:
            return {names.get(k, k): replace(f, many=True) if k in names else f for k, f in files.items()}

        return renamed(self.spec.inputs), renamed(self.spec.outputs)


def composite(help: str, *parts: Part, wildcards: tuple[str, ...] = ()) -> Spec:
    """The contract of a stage that runs ``parts`` one after the other in one job: the inputs the
    parts read that no earlier part writes, every part's outputs, the union of their config paths,
    wildcards (and ``wildcards``, the job's own), params and data (one rule, one process; each part
    still its own stage with its own function and command)."""
    inputs: dict[str, File] = {}
    outputs: dict[str, File] = {}
    mapped_wildcards: list[str] = []  # the list params of mapped wildcards
    for part in parts:
        ins, outs = part.files()
        inputs.update({k: f for k, f in ins.items() if k not in outputs and k not in inputs})
        outputs.update(outs)
        names = dict(part.per_item)
        mapped_wildcards += [names[w] for w in part.spec.wildcards if w in names]
        wildcards = (*wildcards, *(w for w in part.spec.wildcards if w not in names))
    specs = tuple(part.spec for part in parts)

    def paths(config: Mapping, fields: dict) -> tuple[str, ...]:
        return tuple(dict.fromkeys(p for spec in specs for p in spec.declared_paths(config, fields)))

    def union(attribute: str) -> tuple[str, ...]:
        return tuple(dict.fromkeys(v for spec in specs for v in getattr(spec, attribute)))

    return Spec(
        help=help,
        inputs=inputs,
        outputs=outputs,
        config=paths,
        wildcards=tuple(dict.fromkeys(wildcards)),
        package_files=union("package_files"),
        params=tuple(dict.fromkeys((*union("params"), *mapped_wildcards))),
        takes_threads=any(spec.takes_threads for spec in specs),
        per_session=any(spec.per_session for spec in specs),
        parts=parts,
    )


#: the input every stage that reads a session's description names so: its ``run`` takes the
#: Session (``session=``), read once a job
SESSION_YAML = {"session_yaml": File("the session's session.yaml", read_as="session")}


#: the input of every stage that plans a trajectory's motion: the joint program file of a
#: ``joint_file`` trajectory (no file for any other kind), read through the trajectory's ``file``
PROGRAMS = {
    "programs": File("the joint program file of a joint_file trajectory (none otherwise)", many=True, optional=True)
}


def per_run(**files: str) -> dict[str, File]:
    """Inputs that list one file of every run of a session: ``name="parsed.parquet"``."""
    return {name: File(f"every run's {file}", many=True) for name, file in files.items()}


def trajectory_kind(config: Mapping, name: str | None) -> str | None:
    """The kind of trajectory ``name`` of the config, None if the config has no such trajectory."""
    spec = config.get("trajectories", {}).get(name) if name is not None else None
    return spec.get("kind") if isinstance(spec, Mapping) else None


def job_fields(config: Mapping, wildcards: Mapping, session_yaml: str | None = None) -> dict:
    """The values the config paths are filled with: the job's wildcards, and the session's
    ``trajectory`` (from the config's simulated sessions, else from its session.yaml)."""
    fields = {str(k): str(v) for k, v in dict(wildcards).items()}
    if "trajectory" not in fields:
        simulated = config.get("rig", {}).get("sessions", {})
        session = fields.get("session")
        if session in simulated:
            fields["trajectory"] = simulated[session]["trajectory"]
        else:
            fields["trajectory"] = declared_trajectory(session_yaml) if session_yaml else None
    return fields


def _resolve(config: Mapping, path: str) -> tuple[str, ...]:
    """The longest prefix of ``path`` that the config holds (a missing trajectory: the section)."""
    keys = tuple(path.split("."))
    node = config
    for depth, key in enumerate(keys):
        if not isinstance(node, Mapping) or key not in node:
            return keys[:depth]
        node = node[key]
    return keys


def config_subset(config: Mapping, paths: tuple[str, ...] | list[str]) -> dict:
    """A config holding only the values at ``paths`` (nested as in the config; a path the config
    lacks keeps its longest existing prefix, so that the stage still refuses it with the choices)."""
    resolved = {p for p in (_resolve(config, path) for path in paths) if p}
    kept = [p for p in resolved if not any(q != p and p[: len(q)] == q for q in resolved)]
    out: dict = {}
    for keys in sorted(kept):
        node, src = out, config
        for key in keys[:-1]:
            src = src[key]
            node = node.setdefault(key, {})
        node[keys[-1]] = copy.deepcopy(src[keys[-1]])
    return out

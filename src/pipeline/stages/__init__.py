"""One module per stage: ``pipeline.stages.<name>`` is the command ``pipeline <name>``.

Each module declares ``SPEC`` (:class:`~pipeline.stages._spec.Spec`: its files, the config paths
it reads, its wildcards) and ``run(config, **wildcards, **files)``, its file-to-file function: the
only code that reads or writes stage files. A *composite* stage (``SPEC.parts``, e.g.
``analyse_session``: every run's ingest, resample, segment, then synchronise, energy, model,
identify) declares no ``run`` of its own: :func:`run_stage` runs its parts one after the other in
one process (any stage, composite or not, from a notebook):
a workflow rule is one stage, and where a job would be mostly interpreter start-up the rule runs
a composite (docs/workflow.md).

Every workflow rule runs its stage as a shell command, :func:`command` (``pipeline <stage>`` with
each file, wildcard and param quoted by Snakemake's ``:q``); the command's ``--job-config`` is
the config subset the workflow computed and validated when it parsed, ``--job-log`` the job's
log, and the job runs through :func:`run_job`. Modules import their heavy dependencies inside
``run``: building a job's command line costs nothing, and a job imports only what its stage uses.
"""

from __future__ import annotations

import importlib
import json
import pkgutil
import shlex
import sys
import traceback
from collections.abc import Mapping
from pathlib import Path
from types import ModuleType

from ..errors import INPUT_ERRORS, MAX_LINE, bounded, refusal, shorten
from ..io import layout
from ._spec import File, Part, Spec, config_subset, job_fields

__all__ = [
    "File",
    "Part",
    "Spec",
    "command",
    "config_subset",
    "job_fields",
    "notice",
    "option",
    "parts",
    "rule_config",
    "rule_config_json",
    "run_job",
    "run_stage",
    "shell_prefix",
    "stage",
    "stages",
]


def stages() -> list[str]:
    """Every stage: the modules of this folder (each a ``pipeline`` command)."""
    return sorted(m.name for m in pkgutil.iter_modules(__path__) if not m.name.startswith("_"))


def stage(name: str) -> ModuleType:
    """The stage module ``name``."""
    if name not in stages():
        raise KeyError(f"no stage named {name!r} (stages: {', '.join(stages())})")
    return importlib.import_module(f"{__name__}.{name}")


def parts(name: str) -> tuple[Part, ...]:
    """The stages a job of ``name`` runs, in order: its parts for a composite, else itself once."""
    spec = stage(name).SPEC
    return spec.parts or (Part(name, spec),)


def _items(part: Part, files: Mapping, values: Mapping) -> list[tuple[dict, dict]]:
    """The files and values (wildcards, params) of each run of ``part`` under the stage's own
    names: one set, or one per item of its mapped lists (:attr:`~pipeline.stages._spec.Part.per_item`)."""
    if not part.per_item:
        return [(dict(files), dict(values))]
    lists = {single: files[plural] for single, plural in part.per_item if plural in files}
    given = {single: values[plural] for single, plural in part.per_item if plural in values}
    counts = {len(v) for v in (*lists.values(), *given.values())}
    if len(counts) != 1:
        raise ValueError(f"{part.stage}: the lists {sorted(dict(part.per_item).values())} differ in length")
    return [
        ({**files, **{k: v[i] for k, v in lists.items()}}, {**values, **{k: v[i] for k, v in given.items()}})
        for i in range(counts.pop())
    ]


def rule_config(name: str, config: Mapping, wildcards) -> dict:
    """The config values a job of stage ``name`` reads (its ``config`` param), for these wildcards."""
    session = dict(wildcards).get("session")
    session_yaml = layout.SESSION_YAML.format(session=session) if session else None
    spec = stage(name).SPEC
    return config_subset(config, spec.config_paths(config, job_fields(config, wildcards, session_yaml)))


def rule_config_json(name: str, config: Mapping, wildcards) -> str:
    """:func:`rule_config` as the JSON text a job's ``--job-config`` takes, in the config's own
    order (a stage may list trajectories or masses as the config does; the same config gives the
    same text, so Snakemake's params trigger sees only edits)."""
    return json.dumps(rule_config(name, config, wildcards), separators=(",", ":"))


def notice(line: str) -> None:
    """A line a user should read though the job succeeds (a run kept in part, left out): in the
    job's log and on the console (:func:`run_job` sends a stage's stderr to its log)."""
    print(line, file=sys.stderr)
    if sys.stderr is not sys.__stderr__ and sys.__stderr__ is not None:
        print(line, file=sys.__stderr__)


def option(name: str) -> str:
    """The command-line option of a stage's file, wildcard or param ``name``: ``--session-yaml``."""
    return "--" + name.replace("_", "-")


def command(name: str, from_params: tuple[str, ...] = ()) -> str:
    """The ``shell:`` command of the rule that runs stage ``name``, a Snakemake format string:
    every named input and output, wildcard and param of the stage as ``{…:q}`` (each element of a
    list quoted on its own), the rule's ``threads`` where the stage takes them, the config subset
    as ``--job-config`` (the rule's ``config`` param) and the job's log. The files ``from_params``
    are the rule's params of that name: files inside a folder that the rule declares instead
    (``directory()``, e.g. every run's files of a session, whose number the rule cannot know)."""
    spec = stage(name).SPEC
    words = ["pipeline", name, "--job-config {params.config:q}", "--job-log {log:q}"]
    words += [f"{option(w)} {{wildcards.{w}:q}}" for w in spec.wildcards]
    words += [f"{option(p)} {{params.{p}:q}}" for p in spec.params]
    if spec.takes_threads:
        words.append("--threads {threads}")
    for kind, files in (("input", spec.inputs), ("output", spec.outputs)):
        words += [f"{option(f)} {{{'params' if f in from_params else kind}.{f}:q}}" for f in files]
    return " ".join(words)


def shell_prefix() -> str:
    """What the workflow puts before every job's shell command (Snakemake's ``shell.prefix``):
    this Python environment's scripts first on the PATH, so that a job's ``pipeline`` is this
    environment's own whether it was activated or not (``.venv/bin/snakemake``), on one machine
    and in a cluster job alike (also under ``--sdm conda``: Snakemake activates the rule's
    environment around the prefixed command). Prepended, so that no other program of that name on
    the PATH runs instead. Kept out of the rule's command text: a rule's shell command is
    Snakemake's code trigger, and another environment's path is no change of the workflow's code.
    Braces doubled for Snakemake's format."""
    bindir = shlex.quote(str(Path(sys.executable).parent))
    return f'PATH={bindir}:"$PATH"; '.replace("{", "{{").replace("}", "}}")


def _paths(files: Mapping) -> list[str]:
    """Every path of a job's named files (a name holds one path or a list)."""
    return [p for value in files.values() for p in ([value] if isinstance(value, str) else value)]


def _own_refusal(session: str, inputs: Mapping) -> str | None:
    """The refusal among the job's inputs of its own session (data/*/{session}/...), if any."""
    from ..io.parquet import refusal_of

    for path in _paths(inputs):
        if path.endswith(".parquet") and session in Path(path).parts[1:3] and (reason := refusal_of(path)):
            return reason
    return None


def _refuse(name: str, outputs: Mapping, reason: str) -> None:
    from ..io.parquet import write_refusal

    for path in _paths(outputs):
        write_refusal(path, name, reason)


def _select(names: Mapping[str, File], files: Mapping) -> dict:
    return {n: files[n] for n in names if n in files}


def _read_inputs(spec: Spec, kwargs: dict) -> dict:
    """``kwargs`` with every input that the stage takes read (its :attr:`File.read_as`) in place
    of its path: a session.yaml as the :class:`~pipeline.io.session.Session` (a list of them for a
    list), parsed and validated once a job by :func:`pipeline.io.session.read_session`, the one
    reader of session.yaml after ingest. A bad file raises its input error here, inside the part."""
    read = {n: f.read_as for n, f in spec.inputs.items() if f.read_as and n in kwargs}
    if not read:
        return kwargs
    from ..io.session import read_session

    out = {k: v for k, v in kwargs.items() if k not in read}
    for name, keyword in read.items():
        paths = kwargs[name]
        out[keyword] = read_session(paths) if isinstance(paths, str) else [read_session(p) for p in paths]
    return out


def _kwargs(spec: Spec, files: Mapping, values: Mapping) -> dict:
    """The keyword arguments of a stage's ``run``: its named files, wildcards, params, threads."""
    kwargs = {**_select(spec.inputs, files), **_select(spec.outputs, files)}
    kwargs.update({k: values[k] for k in (*spec.wildcards, *spec.params) if k in values})
    if spec.takes_threads:
        kwargs["threads"] = max(1, int(values.get("threads", 1)))
    return kwargs


def run_stage(name: str, config: Mapping, files: Mapping, values: Mapping) -> None:
    """Run stage ``name`` (every part of a composite, in order) as a plain function call: an
    input error raises (the command line prints it as one line)."""
    for part in parts(name):
        for item, item_values in _items(part, files, values):
            stage(part.stage).run(config, **_read_inputs(part.spec, _kwargs(part.spec, item, item_values)))


def _run_part(name: str, config: Mapping, files: Mapping, values: Mapping, session: str | None, console) -> str | None:
    """Run stage ``name`` (not a composite) on the named ``files``; its input error in a job of
    one session refuses that session (see :func:`run_job`): the refusal's line, else None."""
    module = stage(name)
    spec = module.SPEC
    inputs, outputs = _select(spec.inputs, files), _select(spec.outputs, files)
    kwargs = _kwargs(spec, files, values)
    quarantine = session is not None and spec.per_session
    upstream = _own_refusal(session, inputs) if quarantine else None
    if upstream:
        print(f"{name}: session {session} refused upstream: {upstream}", file=sys.stderr)
        _refuse(name, outputs, upstream)
        return upstream
    try:
        module.run(config, **_read_inputs(spec, kwargs))
    except (*INPUT_ERRORS, OSError, MemoryError) as exc:
        reason = refusal(exc)
        if reason is None:
            raise
        refuse = quarantine and isinstance(exc, INPUT_ERRORS)
        tail = f" (session {session} refused, the others go on)" if refuse else ""
        line = bounded(f"{name}: {reason}", MAX_LINE - len(tail)) + tail
        print(line, file=sys.stderr)
        print(line, file=console)
        if not refuse:
            raise SystemExit(2) from None
        _refuse(name, outputs, line)
        return line
    except Exception as exc:  # a bug: in a session's job it quarantines that session only
        if not quarantine:
            raise
        traceback.print_exc(file=sys.stderr)  # the job's log
        tail = f" (session {session} refused, the others go on; the traceback in the job's log)"
        line = bounded(f"{name}: unexpected {type(exc).__name__}: {exc}", MAX_LINE - len(tail)) + tail
        print(line, file=sys.stderr)
        print(line, file=console)
        _refuse(name, outputs, line)
        return line
    return None


def run_job(name: str, config: Mapping, files: Mapping, values: Mapping, log: str) -> int:
    """Run the job of a workflow rule: stage ``name`` (every part of a composite, in order) on its
    named ``files``, with the rule's ``config`` subset and ``values`` (wildcards, params,
    ``threads``), its stderr to the job's ``log``; the exit status.

    An input error is one line on the console and in the log. In a job of one session (a stage
    whose ``SPEC.per_session`` is set) it *quarantines the session*: the stage writes refusals
    (:func:`pipeline.io.parquet.write_refusal`) for its outputs and the job succeeds, the
    session's later stages pass the refusal on without running, the sweep pools only the other
    sessions and the report lists the session with its reason. Elsewhere it fails the job, exit
    status 2. Anything else (a bug) quarantines the session the same way in a job of one session,
    and elsewhere fails the job; either way one line on the console, the traceback in the log.
    Once a session is refused, the job's later parts and runs of that session pass the refusal on
    without running: one line a session."""
    console = sys.stderr
    with open(log, "w") as out:
        sys.stderr = out
        try:
            refused = {}  # session: the line that refused it
            for part in parts(name):
                for item, item_values in _items(part, files, values):
                    session = item_values.get("session")
                    if session in refused:
                        _refuse(part.stage, _select(part.spec.outputs, item), refused[session])
                        continue
                    line = _run_part(part.stage, config, item, item_values, session, console)
                    if line is not None and session is not None:
                        refused[session] = line
        except SystemExit as exc:
            return int(exc.code or 0)
        except Exception as exc:  # a bug: the traceback goes to the log, one line to the console
            traceback.print_exc(file=out)
            line = bounded(f"{name}: unexpected {type(exc).__name__}: {exc}", MAX_LINE - 120)
            print(f"{line} (traceback in {shorten(log, 100)})", file=console)
            return 1
        finally:
            sys.stderr = console
    return 0

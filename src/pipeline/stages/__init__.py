"""One module per workflow rule: ``pipeline.stages.<rule>`` is rule ``<rule>`` and ``pipeline <rule>``.

Each module declares ``SPEC`` (:class:`~pipeline.stages._spec.Spec`: its files, the config paths
it reads, its wildcards) and ``run(config, **wildcards, **files)``, its file-to-file function: the
only code that reads or writes stage files. Every rule calls its stage the same way, its ``run:``
block ``run_rule(locals())`` (:mod:`pipeline.jobclient`, then :func:`run_job`); the CLI is
generated from the same declarations (:mod:`pipeline.cli`). Modules import their heavy
dependencies inside ``run``: the workflow imports this package when it parses, and a job starts in
a fraction of a second.
"""

from __future__ import annotations

import importlib
import os
import pkgutil
import sys
from pathlib import Path
from types import ModuleType

from ..errors import INPUT_ERRORS, MAX_LINE, bounded, refusal
from ..io import layout
from ._spec import File, Spec, config_subset, job_fields

__all__ = ["File", "Spec", "config_subset", "job_fields", "rule_config", "rules", "run_job", "stage"]


def rules() -> list[str]:
    """The workflow's rules: the stage modules of this folder."""
    return sorted(m.name for m in pkgutil.iter_modules(__path__) if not m.name.startswith("_"))


def stage(rule: str) -> ModuleType:
    """The stage module of ``rule``."""
    if rule not in rules():
        raise KeyError(f"no stage named {rule!r} (stages: {', '.join(rules())})")
    return importlib.import_module(f"{__name__}.{rule}")


def rule_config(rule: str, config: dict, wildcards) -> dict:
    """The config values a job of ``rule`` reads (its ``config`` param), for these wildcards."""
    session = dict(wildcards).get("session")
    session_yaml = layout.SESSION_YAML.format(session=session) if session else None
    spec = stage(rule).SPEC
    return config_subset(config, spec.config_paths(config, job_fields(config, wildcards, session_yaml)))


def _files(names: dict[str, File], values) -> dict:
    out = {}
    for name, f in names.items():
        value = getattr(values, name, []) if f.optional else getattr(values, name)
        out[name] = ([value] if isinstance(value, str) else [str(v) for v in value]) if f.many else str(value)
    return out


#: rules whose jobs belong to one session: an input error refuses the session, not the workflow
SESSION_RULES = ("ingest", "resample", "segment", "synchronise", "energy", "model", "identify", "validate")


def _paths(files: dict) -> list[str]:
    """Every path of a job's named files (a name holds one path or a list)."""
    return [p for value in files.values() for p in ([value] if isinstance(value, str) else value)]


def _own_refusal(session: str, inputs: dict) -> str | None:
    """The refusal among the job's inputs of its own session (data/*/{session}/...), if any."""
    from ..io.parquet import refusal_of

    for path in _paths(inputs):
        if path.endswith(".parquet") and session in Path(path).parts[1:3] and (reason := refusal_of(path)):
            return reason
    return None


def _refuse(rule: str, outputs: dict, reason: str) -> None:
    from ..io.parquet import write_refusal

    for path in _paths(outputs):
        write_refusal(path, rule, reason)


def use_threads(threads: int) -> None:
    """Hold the job's compiled kernels to its ``threads`` (numba's parallel loops take every core
    of the machine otherwise: two jobs of one thread each would run four threads on two cores,
    and a cluster job would take the whole node it shares)."""
    threads = max(1, int(threads))
    numba = sys.modules.get("numba")
    if numba is None:
        os.environ["NUMBA_NUM_THREADS"] = str(threads)
    else:  # imported already (a job server's child): its pool is sized, use part of it; the
        # environment stays as numba read it (a compile rereads it, and refuses a new pool size)
        numba.set_num_threads(min(threads, numba.config.NUMBA_NUM_THREADS))


def run_job(smk) -> None:
    """Run the stage of a Snakemake job (:func:`pipeline.jobclient.job_of`): its named files, its
    wildcards and its ``config`` param in, stderr to the job's log.

    An input error is one line on the console and in the log. In a job of one session
    (:data:`SESSION_RULES`) it *quarantines the session*: the job writes refusals
    (:func:`pipeline.io.parquet.write_refusal`) for its outputs and succeeds, the session's later
    jobs pass the refusal on without running, the sweep pools only the other sessions and the
    report lists the session with its reason. Elsewhere it fails the job, exit status 2."""
    use_threads(smk.threads)
    module = stage(smk.rule)
    spec = module.SPEC
    inputs, outputs = _files(spec.inputs, smk.input), _files(spec.outputs, smk.output)
    kwargs = {**inputs, **outputs}
    kwargs.update({w: str(smk.wildcards[w]) for w in spec.wildcards})
    kwargs.update({p: getattr(smk.params, p) for p in spec.params})
    if spec.threads:
        kwargs["threads"] = int(smk.threads)
    session = smk.wildcards.get("session") if smk.rule in SESSION_RULES else None
    console = sys.stderr
    with open(smk.log[0], "w") as log:
        sys.stderr = log
        try:
            upstream = _own_refusal(session, inputs) if session else None
            if upstream:
                print(f"{smk.rule}: session {session} refused upstream: {upstream}", file=log)
                _refuse(smk.rule, outputs, upstream)
                return
            module.run(smk.params.config, **kwargs)
        except (*INPUT_ERRORS, OSError, MemoryError) as exc:
            reason = refusal(exc)
            if reason is None:
                raise
            quarantine = bool(session) and isinstance(exc, INPUT_ERRORS)
            tail = f" (session {session} refused, the others go on)" if quarantine else ""
            line = bounded(f"{smk.rule}: {reason}", MAX_LINE - len(tail))
            print(line + tail, file=log)
            print(line + tail, file=console)
            if quarantine:
                _refuse(smk.rule, outputs, line)
                return
            raise SystemExit(2) from None
        finally:
            sys.stderr = console

"""One module per workflow rule: ``pipeline.stages.<rule>`` is rule ``<rule>`` and ``pipeline <rule>``.

Each module declares ``SPEC`` (:class:`~pipeline.stages._spec.Spec`: its files, the config paths
it reads, its wildcards) and ``run(config, **wildcards, **files)``, its file-to-file function: the
only code that reads or writes stage files. Every rule calls its stage the same way, through
``workflow/scripts/stage.py`` (:func:`run_job`); the CLI is generated from the same declarations
(:mod:`pipeline.cli`). Modules import their heavy dependencies inside ``run``: the workflow imports
this package when it parses, and a job starts in a fraction of a second.
"""

from __future__ import annotations

import importlib
import pkgutil
import sys
from types import ModuleType

from ..errors import INPUT_ERRORS, refusal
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


def run_job(smk) -> None:
    """Run the stage of a Snakemake job (``script:`` object ``snakemake``): its named files, its
    wildcards and its ``config`` param in, stderr to the job's log; an input error is one line on
    the console and in the log, exit status 2."""
    module = stage(smk.rule)
    spec = module.SPEC
    kwargs = {**_files(spec.inputs, smk.input), **_files(spec.outputs, smk.output)}
    kwargs.update({w: str(getattr(smk.wildcards, w)) for w in spec.wildcards})
    kwargs.update({p: getattr(smk.params, p) for p in spec.params})
    console = sys.stderr
    with open(smk.log[0], "w") as log:
        sys.stderr = log
        try:
            module.run(smk.params.config, **kwargs)
        except (*INPUT_ERRORS, OSError, MemoryError) as exc:
            reason = refusal(exc)
            if reason is None:
                raise
            line = f"{smk.rule}: {reason}"
            print(line, file=log)
            print(line, file=console)
            raise SystemExit(2) from None
        finally:
            sys.stderr = console

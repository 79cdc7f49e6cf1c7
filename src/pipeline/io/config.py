"""Loading and validating the configuration against ``workflow/schemas/config.schema.yaml``.

Validation fills the schema's defaults (as Snakemake's ``validate`` does) and refuses a bad
config with one :class:`ConfigError` line naming the file, the field and what is wrong.
"""

from __future__ import annotations

import copy
import functools
import math
import os
from collections.abc import Mapping
from pathlib import Path
from typing import Any

import yaml

from ..errors import ConfigError, bounded, shorten

__all__ = [
    "ConfigError",
    "DEFAULT_CONFIG",
    "REPO_ROOT",
    "check_config",
    "load_config",
    "load_schema",
    "validate_config",
]

REPO_ROOT = Path(__file__).resolve().parents[3]
SCHEMA_PATH = REPO_ROOT / "workflow" / "schemas" / "config.schema.yaml"
DEFAULT_CONFIG = REPO_ROOT / "config" / "config.yaml"


def _with_defaults(validator_class):
    """A validator class that also writes each property's ``default`` into the instance."""
    import jsonschema

    validate_properties = validator_class.VALIDATORS["properties"]

    def set_defaults(validator, properties, instance, schema):
        if isinstance(instance, dict):
            for name, sub in properties.items():
                if "default" in sub and name not in instance:  # a copy: the schema is read once a process
                    instance[name] = copy.deepcopy(sub["default"])
        yield from validate_properties(validator, properties, instance, schema)

    return jsonschema.validators.extend(validator_class, {"properties": set_defaults})


#: libyaml's safe loader where PyYAML has it (the same documents, a tenth of the time: the schema
#: is parsed by every workflow start), else the pure-Python one
SAFE_LOADER = getattr(yaml, "CSafeLoader", yaml.SafeLoader)


def load_schema(path: Path = SCHEMA_PATH) -> dict:
    """The JSON schema (YAML) at ``path``, read once per version of the file in a process (a job
    that validates a hundred session.yaml files reads their schema once). The same dict each
    time: do not modify it."""
    st = os.stat(path)
    return _schema(str(path), st.st_size, st.st_mtime_ns)


@functools.lru_cache(maxsize=8)
def _schema(path: str, size: int, mtime_ns: int) -> dict:
    with open(path, encoding="utf-8") as fh:
        return yaml.load(fh, Loader=SAFE_LOADER)  # noqa: S506 (a safe loader)


#: the top-level switches a user may give as ``snakemake --config key=false`` (Snakemake parses only
#: ``True``/``False`` as booleans and passes ``false`` on as text)
SWITCHES = ("simulate",)


def command_line_switches(config: dict) -> dict:
    """``config`` with each of :data:`SWITCHES` given as the text true/false/yes/no (any case)
    turned into its boolean; any other text is left for the schema to refuse."""
    words = {"true": True, "yes": True, "false": False, "no": False}
    for key in SWITCHES:
        value = config.get(key)
        if isinstance(value, str) and value.strip().lower() in words:
            config[key] = words[value.strip().lower()]
    return config


def validate_config(config: dict, source: str = "config", schema: dict | None = None) -> dict:
    """Validate ``config`` in place (defaults filled) and return it; :class:`ConfigError` if bad."""
    import jsonschema

    if values_beyond(config, MAX_VALUES) > MAX_VALUES:
        raise ConfigError(
            f"{source}: more than {MAX_VALUES} values (YAML aliases expanding, from a --configfile or --config?)"
        )
    schema = load_schema() if schema is None else schema
    cls = _with_defaults(jsonschema.validators.validator_for(schema))
    errors = sorted(cls(schema).iter_errors(config), key=lambda e: list(e.absolute_path))
    if errors:
        err = errors[0]
        field = ".".join(str(p) for p in err.absolute_path) or "(top level)"
        # the validator's message repeats the whole value: keep the line short whatever it holds
        raise ConfigError(bounded(f"{source}: field {shorten(field, 80)}: {shorten(err.message, 160)}"))
    bad = next(non_finite(config), None)  # a schema's "number" takes .nan and .inf
    if bad is not None:
        field, value = bad
        raise ConfigError(bounded(f"{source}: field {shorten(field, 80)}: {value!r} is not a finite number"))
    return config


#: the most values (mappings, lists, scalars) a config or session.yaml may hold: the documented
#: config holds a few hundred; counted before anything walks it, so that an alias bomb Snakemake
#: parsed itself (``--configfile``) stops here at once
MAX_VALUES = 100_000


def values_beyond(document, limit: int) -> int:
    """How many values ``document`` holds, counted up to ``limit + 1`` (no further)."""
    stack, count = [document], 0
    while stack and count <= limit:
        value = stack.pop()
        count += 1
        if isinstance(value, dict):
            stack.extend(value.values())
        elif isinstance(value, (list, tuple)):
            stack.extend(value)
    return count


def non_finite(value, field: str = ""):
    """Every (field, number) of a YAML document (mappings and lists, any depth) that is NaN or
    infinite, by its dotted field."""
    import math

    if isinstance(value, dict):
        for k, v in value.items():
            yield from non_finite(v, f"{field}.{k}" if field else str(k))
    elif isinstance(value, (list, tuple)):
        for i, v in enumerate(value):
            yield from non_finite(v, f"{field}.{i}" if field else str(i))
    elif isinstance(value, float) and not math.isfinite(value):
        yield field or "(top level)", value


def load_config(path: str | Path = DEFAULT_CONFIG) -> dict[str, Any]:
    """Read a YAML config file and validate it."""
    from ..errors import LogFormatError
    from .guard import MAX_CONFIG_YAML_BYTES, load_yaml

    path = Path(path)
    try:  # the guards of session.yaml: size, no anchors or aliases, no key twice
        config = load_yaml(path, MAX_CONFIG_YAML_BYTES)
    except LogFormatError as exc:
        raise ConfigError(str(exc)) from None
    if not isinstance(config, dict):
        raise ConfigError(f"{path}: the config must be a mapping of sections")
    return check_config(validate_config(config, str(path)))


def _resolve(schema: dict, node: dict) -> dict:
    """``node`` with its ``$ref`` (to ``#/definitions/...``) merged in; the node's own keys win."""
    if "$ref" not in node:
        return node
    target = schema
    for part in node["$ref"].lstrip("#/").split("/"):
        target = target[part]
    return {**_resolve(schema, target), **{k: v for k, v in node.items() if k != "$ref"}}


def _type(node: dict) -> str:
    if "enum" in node:
        return " \\| ".join(str(v) for v in node["enum"])
    kind = node.get("type", "")
    if kind == "array" and isinstance(node.get("items"), dict):
        item = node["items"].get("type", "")
        n = node.get("minItems")
        return f"{n} × {item}" if n and n == node.get("maxItems") and item else f"list of {item or 'values'}"
    return kind


def schema_keys(schema: dict | None = None) -> list[tuple[str, str, str, str]]:
    """Every key of the config schema, depth first: (dotted key, type, default, description);
    ``<name>`` stands for a key the user names (a trajectory, a simulated session)."""
    schema = load_schema() if schema is None else schema
    rows = []

    def walk(node: dict, prefix: str) -> None:
        node = _resolve(schema, node)
        children = dict(node.get("properties", {}))
        if isinstance(node.get("additionalProperties"), dict):
            children["<name>"] = node["additionalProperties"]
        for name, child in children.items():
            key = f"{prefix}{name}"
            child = _resolve(schema, child)
            default = "" if "default" not in child else json_text(child["default"])
            rows.append((key, _type(child), default, " ".join(str(child.get("description", "")).split())))
            walk(child, key + ".")

    walk(schema, "")
    return rows


def json_text(value) -> str:
    """A default value as it reads in YAML flow style."""
    return yaml.safe_dump(value, default_flow_style=True).strip().removesuffix("...").strip()


def config_readme(schema: dict | None = None) -> str:
    """The text of config/README.md: every config key with its type, default and description,
    generated from the schema (``pipeline config-doc > config/README.md``)."""
    schema = load_schema() if schema is None else schema
    lines = [
        "# Configuration",
        "",
        " ".join(schema["description"].split()),
        "",
        "`config/config.yaml` is the one config of the workflow (`.test/config/config.yaml` the small one the",
        "tests run); it is validated against `workflow/schemas/config.schema.yaml` before any job, which also",
        "fills the defaults below. This page is generated from that schema (`pipeline config-doc >",
        "config/README.md`; a test checks it is current). `<name>` stands for a name you choose.",
        "",
        "| key | type | default | description |",
        "|---|---|---|---|",
    ]
    for key, kind, default, text in schema_keys(schema):
        lines.append(f"| `{key}` | {kind} | {f'`{default}`' if default else ''} | {text} |")
    return "\n".join(lines) + "\n"


#: what a stage needs at least, and the most a job may be asked for (time and memory stay bounded)
LIMITS = {
    "sweep.grid": (2, 2000),  # points along each of alpha1, alpha2
    "sweep.grid_points": (4, 1_000_000),
    "sweep.cells": (1, 8),
    "sweep.de.popsize": (5, 200),
    "sweep.de.maxiter": (1, 10_000),
    "signal.resample_hz": (20.0, 5000.0),
    "trajectories.samples": (20, 100_000),
    "trajectories.cycle": (0.5, 3600.0),
    "rig.cycles_per_run": (1, 200),
    "rig.servo_steps": (1, 2_000_000),  # servo periods the rig integrates a run over
}


def _range(path: str, value, lo, hi) -> None:
    if not lo <= value <= hi:
        raise ConfigError(bounded(f"config: field {path}: {shorten(value)} outside [{lo}, {hi}]"))


def _ordered(path: str, pair, strict: bool = True) -> None:
    lo, hi = float(pair[0]), float(pair[1])
    if not (lo < hi if strict else lo <= hi):
        raise ConfigError(
            bounded(f"config: field {path}: [{lo:g}, {hi:g}] is not a range (the first must be below the second)")
        )


def degrees_problem(angle: float) -> str | None:
    """Why a torsion angle [rad] reads as one given in degrees (outside [-2π, 2π]), or None: the one
    check of a session.yaml's alpha and of the config's angles."""
    if abs(angle) > 2.0 * math.pi:
        return f"{angle:g} is outside [-2π, 2π]: radians expected; did you give degrees?"
    return None


def angles(config: Mapping):
    """(field, value) of every torsion angle the config gives [rad]: robot.alpha, the sweep's
    domain and comparison architectures, each trajectory's reference_alpha, each simulated
    session's alpha."""
    lists = [("robot.alpha", config.get("robot", {}).get("alpha", []))]
    sw = config.get("sweep", {})
    lists += [(f"sweep.{k}", sw.get(k, [])) for k in ("alpha1", "alpha2")]
    lists += [(f"sweep.compare.{i}", pair) for i, pair in enumerate(sw.get("compare", []))]
    for name, spec in config.get("trajectories", {}).items():
        lists.append((f"trajectories.{name}.reference_alpha", spec.get("reference_alpha", [])))
    for name, spec in config.get("rig", {}).get("sessions", {}).items():
        lists.append((f"rig.sessions.{name}.alpha", spec.get("alpha", [])))
    for field, values in lists:
        for k, value in enumerate(values):
            yield f"{field}.{k}", value


def check_config(config: dict) -> dict:
    """The rules across fields that a schema cannot state (after :func:`validate_config`): bounds
    ordered and the domain not empty, sizes at least what the stage needs and at most what keeps a
    job bounded in time and memory (:data:`LIMITS`), a joint program file that exists within its
    size, torsion angles in radians. :class:`ConfigError`, one line, if broken."""
    for field, value in angles(config):
        if isinstance(value, (int, float)) and (problem := degrees_problem(value)):
            raise ConfigError(f"config: field {field}: {problem}")
    sw = config.get("sweep", {})
    for key in ("alpha1", "alpha2"):
        if key in sw:
            _ordered(f"sweep.{key}", sw[key])
    if "grid" in sw:
        for n in sw["grid"]:
            _range("sweep.grid", n, *LIMITS["sweep.grid"])
        _range("sweep.grid (points)", sw["grid"][0] * sw["grid"][1], *LIMITS["sweep.grid_points"])
    if "cells" in sw:
        _range("sweep.cells", sw["cells"], *LIMITS["sweep.cells"])
    de = sw.get("de", {})
    for key in ("popsize", "maxiter"):
        if key in de:
            _range(f"sweep.de.{key}", de[key], *LIMITS[f"sweep.de.{key}"])
    if "mutation" in de:
        _ordered("sweep.de.mutation", de["mutation"], strict=False)
    sig = config.get("signal", {})
    if "resample_hz" in sig:
        _range("signal.resample_hz", sig["resample_hz"], *LIMITS["signal.resample_hz"])
    from .guard import name_problem

    for section in ("trajectories", "rig.sessions"):
        names = config.get("rig", {}).get("sessions", {}) if section == "rig.sessions" else config.get(section, {})
        for name in names:
            if problem := name_problem(name):
                raise ConfigError(bounded(f"config: field {section}: {problem}"))
    for name, spec in config.get("trajectories", {}).items():
        for key in ("samples", "cycle"):
            if key in spec:
                _range(f"trajectories.{name}.{key}", spec[key], *LIMITS[f"trajectories.{key}"])
        if spec.get("kind") == "joint_file" and "file" in spec:
            from ..errors import program_file_problem

            problem = program_file_problem(spec["file"])
            if problem:
                raise ConfigError(bounded(f"config: field trajectories.{name}.file: {problem}"))
        if spec.get("kind") == "joint_scurve" and "return_at" in spec and "cycle" in spec:
            if not 0.0 < spec["return_at"] < spec["cycle"]:
                raise ConfigError(f"config: field trajectories.{name}.return_at: must lie inside the cycle (0, cycle)")

    rig = config.get("rig", {})
    if "cycles_per_run" in rig:
        _range("rig.cycles_per_run", rig["cycles_per_run"], *LIMITS["rig.cycles_per_run"])
    logger = rig.get("logger", {})
    for key in ("interval_ms", "lead", "tail", "host_start_ms"):
        if key in logger:
            _ordered(f"rig.logger.{key}", logger[key], strict=False)
    _simulated_run_size(config)
    return config


def simulated_run_seconds(config: Mapping) -> float:
    """The longest a simulated run can last [s]: its rest, the log's longest lead, its cycles of
    the longest trajectory a simulated session runs (at the program's period), the longest tail;
    0 when nothing is simulated."""
    rig = config.get("rig", {})
    trajectories = config.get("trajectories", {})
    cycles = [float(trajectories[s["trajectory"]]["cycle"]) for s in rig.get("sessions", {}).values()
              if s.get("trajectory") in trajectories and "cycle" in trajectories[s["trajectory"]]]  # fmt: skip
    if not config.get("simulate", True) or not cycles:
        return 0.0
    logger = rig.get("logger", {})
    lead = max(float(logger.get("lead", [0.0, 0.0])[1]), 0.0)
    tail = max(float(logger.get("tail", [0.0, 0.0])[1]), 0.0)
    period = max(cycles) * float(rig.get("program", {}).get("period_scale", 1.0))
    return float(rig.get("settle", 0.5)) + lead + int(rig.get("cycles_per_run", 5)) * period + tail


def _simulated_run_size(config: Mapping) -> None:
    """A simulated run stays within the servo periods a job integrates (:data:`LIMITS`) and the
    records a log may hold (``signal.max_log_records``): a lead or a rate typed too large would
    make the rig's job run for hours and take all memory."""
    seconds = simulated_run_seconds(config)
    if not seconds:
        return
    rig = config.get("rig", {})
    steps = seconds * float(rig.get("servo_rate", 1000))
    hi = LIMITS["rig.servo_steps"][1]
    if steps > hi:
        raise ConfigError(
            f"config: field rig: a simulated run lasts up to {seconds:.4g} s, {steps:.3g} servo periods at "
            f"rig.servo_rate, more than {hi} (rig.settle, rig.logger.lead/tail, rig.cycles_per_run, the cycle)"
        )
    mean_ms = float(rig.get("logger", {}).get("mean_interval_ms", 30.0))
    records = seconds * 1000.0 / mean_ms
    limit = int(config.get("signal", {}).get("max_log_records", 200_000))
    if records > limit:
        raise ConfigError(
            f"config: field rig.logger: a simulated run of up to {seconds:.4g} s logs about {records:.3g} "
            f"records at rig.logger.mean_interval_ms, more than signal.max_log_records ({limit})"
        )

# Config validation, session discovery, the rules' params and the input functions of the workflow.
# Every path comes from pipeline.io.layout, the one layout the rules and the stages share.

import json
from pathlib import Path

from snakemake.logging import logger

from pipeline import _numba_cache
from pipeline.io import layout
from pipeline.errors import ConfigError, stop
from pipeline.io.config import check_config, command_line_switches, validate_config
from pipeline.io.discover import discover, objective_problem, refusal_line
from pipeline.motion.trajectory import check_plans
from pipeline.report.names import CATEGORIES as FIGURE_CATEGORIES
from pipeline.source_hash import IMPORTS_CACHE, stage_hashes
from pipeline.stages import command, job_fields, rule_config_json, shell_prefix
from pipeline.stages.landscape import reads_sessions

# a bad config stops everything before any job, in one line naming the field: the schema
# (workflow/schemas/config.schema.yaml, defaults filled), then the rules across fields, then
# whether each trajectory's moves can be planned inside its cycle. Validated once, by
# pipeline.io.config rather than snakemake.utils.validate on the same schema: its error is one
# line naming the field, it counts the values before it walks them (an alias bomb), refuses
# NaN and infinity, and reads the schema with libyaml (Snakemake's validate would be a second,
# slower pass over the same rules at every start, a no-op included)
try:
    check_plans(check_config(validate_config(command_line_switches(config), "config")))
except ConfigError as exc:
    stop(exc)

# every rule's shell: is `pipeline <stage> ...` (pipeline.stages.command), run by this Python
# environment's `pipeline`, activated or not (its scripts first on the jobs' PATH)
shell.prefix(shell_prefix())

# every rule's params carry the hash of the package source its stage runs: editing or upgrading
# the package reruns exactly the jobs whose code changed (each module's imports cached by digest)
CODE = stage_hashes(cache=IMPORTS_CACHE)
RUNS = [f"run{r:02d}" for r in range(1, len(config["rig"]["signal_sets"]) + 1)]
# simulate: false runs the measured sessions only (the rig's folders under data/raw are left alone)
SIMULATED = sorted(config["rig"]["sessions"]) if config["simulate"] else []
# the tasks the sweep designs for (a trajectory with sweep: false, an identification program, is
# only run by sessions)
TRAJECTORIES = [
    t for t, spec in config["trajectories"].items() if spec.get("sweep", True)
]
# the landscape's objective has losses: it pools every session's (else it reads none)
landscape_reads_sessions = reads_sessions(config)


#: the kernels the first jobs compile where the cache lacks them (rules simulate, landscape)
COMPILED = ("servo._servo_loop", "sweep_kernel._sweep_loop")


def compile_slot(kernel):
    """1 while the kernel cache lacks ``kernel`` (the run's first jobs compile it), else 0: the
    default profile allows one such job of a rule at a time (resources compile_rig and
    compile_sweep), so two jobs never compile the same kernels side by side while the other core
    could do something else (`pipeline bench workflow` measures the first report)."""
    return 0 if _numba_cache.holds(kernel) else 1


def sweep_threads():
    """The sweeps run side by side, each on its share of the cores (1 or 2: their DE's own
    bookkeeping caps what more threads give), 2 when the total is not known."""
    try:
        cores = int(workflow.cores)
    except (WorkflowError, TypeError, ValueError):
        return 2
    return max(1, min(2, cores // max(1, len(TRAJECTORIES))))


def stage_params(stage, **values):
    """A rule's params: the hash of its stage's code, as ``config`` (JSON) exactly the config values
    its stage reads for the job (pipeline.stages: each stage declares them), and ``values`` as
    JSON, the form the stage's command line takes them in."""
    return {
        "code": CODE[stage],
        "config": lambda wildcards: rule_config_json(stage, config, wildcards),
        **{k: json.dumps(v) for k, v in values.items()},
    }


def scaled(base, per_input_mb):
    """A resource that grows with the job's input: ``base`` + ``per_input_mb`` per MB of input
    (memory in MB, runtime in minutes), so that a large log is given, and held to, what it needs.
    """
    return lambda wildcards, input: int(base + per_input_mb * input.size_mb)


def program_files(wildcards):
    """Input function: the joint program file of the job's trajectory (kind joint_file), if any."""
    session = dict(wildcards).get("session")
    session_yaml = layout.SESSION_YAML.format(session=session) if session else None
    name = job_fields(config, wildcards, session_yaml).get("trajectory")
    spec = config["trajectories"].get(name) or {}
    return [spec["file"]] if spec.get("kind") == "joint_file" else []


def user_sessions():
    """The session folders a user dropped into data/raw, checked before any job runs
    (pipeline.io.discover): (accepted names, {refused folder: its one-line reason})."""
    accepted, refused = discover(layout.RAW, config)
    clash = sorted(set(refused) & set(SIMULATED))
    if clash:
        stop(refused[clash[0]])
    for name, reason in refused.items():
        logger.warning(
            refusal_line("r3energy:", name, f" (the others go on): {reason}")
        )
    return accepted, refused


USER, REFUSED = user_sessions()
if problem := objective_problem(config, layout.RAW, USER):
    stop(problem)
SESSIONS = SIMULATED + USER
if not SESSIONS:
    stop(
        "r3energy: no session to analyse: simulate is false and data/raw/ holds no measured session "
        "(a folder of session.yaml and run*.csv logs; see docs/usage.md)"
    )


unknown = sorted(set(config.get("excitation", {}).get("sessions", [])) - set(SESSIONS))
if unknown:
    stop(
        f"r3energy: config excitation.sessions: {unknown[0]!r} is not a session "
        f"(the sessions: {', '.join(SESSIONS)})"
    )
EXCITED = list(config.get("excitation", {}).get("sessions", []))


def run_names(session):
    """The runs of a session: simulated ones from the config, a user's from its logs."""
    if session in SIMULATED:
        return RUNS
    return sorted(p.stem for p in (Path(layout.RAW) / session).glob("run*.csv"))


def run_files(pattern):
    """Input function: ``pattern`` for every run of the job's session."""
    return lambda wc: [
        pattern.format(session=wc.session, run=r) for r in run_names(wc.session)
    ]


def every_run(pattern):
    """``pattern`` for every run of every session."""
    return [pattern.format(session=s, run=r) for s in SESSIONS for r in run_names(s)]


def every_session(pattern, sessions=None):
    """``pattern`` for every session (or the given ones)."""
    return [
        pattern.format(session=s) for s in (SESSIONS if sessions is None else sessions)
    ]


def every_trajectory(pattern):
    """``pattern`` for every trajectory of the config."""
    return [pattern.format(trajectory=t) for t in TRAJECTORIES]


def get_final_output():
    """The default target's inputs: the report, every session's tables, every sweep."""
    out = [layout.REPORT]
    out += every_session(layout.TRUTH, SIMULATED) + every_session(
        layout.TRUTH_CYCLES, SIMULATED
    )
    out += every_session(layout.ENERGY) + [layout.VALIDATIONS]
    out += every_trajectory(layout.LANDSCAPE) + every_trajectory(layout.DE)
    out += every_session(layout.EXCITATION_PROGRAM, EXCITED)
    return out

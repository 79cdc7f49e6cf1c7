"""The ``pipeline`` command: ``pipeline <rule>`` for every stage module of :mod:`pipeline.stages`
(arguments generated from its declared files, wildcards and config), plus ``bench``, ``compile``
and ``inspect``. Imports stay light until a command runs: a job starts in a fraction of a second."""

from __future__ import annotations

import argparse
import json
import sys

from . import __version__
from .errors import INPUT_ERRORS, refusal
from .io.config import DEFAULT_CONFIG


def _grid(text: str) -> tuple[int, int]:
    try:
        g1, g2 = (int(x) for x in text.lower().split("x"))
    except ValueError:
        raise argparse.ArgumentTypeError(f"grid must look like 100x100, got {text!r}") from None
    if g1 < 2 or g2 < 2:
        raise argparse.ArgumentTypeError("grid needs at least 2 points per axis")
    return g1, g2


def _add_stage(sub, name: str) -> None:
    from .stages import option, stage

    spec = stage(name).SPEC
    p = sub.add_parser(name, help=spec.help, description=f"stage {name}: {spec.help}")
    source = p.add_mutually_exclusive_group()
    source.add_argument("--config", default=str(DEFAULT_CONFIG), help="config file (default: %(default)s)")
    source.add_argument(
        "--job-config",
        type=json.loads,
        default=None,
        metavar="JSON",
        help="the config values the stage reads, as the workflow validated them (its rule's config param)",
    )
    p.add_argument(
        "--job-log",
        default=None,
        metavar="PATH",
        help="run as a workflow job: stderr to this log, a session's input error refuses the session",
    )
    for w in spec.wildcards:
        p.add_argument(option(w), required=True, help=f"the job's {w}")
    for param in spec.params:
        p.add_argument(option(param), dest=param, type=json.loads, default={}, help=f"the rule's {param} param (JSON)")
    if spec.takes_threads:
        p.add_argument("--threads", type=int, default=1, help="threads or worker processes (default: %(default)s)")
    for kind, files in (("input", spec.inputs), ("output", spec.outputs)):
        for file, f in files.items():
            p.add_argument(
                option(file),
                dest=file,
                required=not f.optional,
                default=[] if f.optional else None,
                nargs=("*" if f.optional else "+") if f.many else None,
                metavar="PATH",
                help=f"{kind}: {f.help}".replace("%", "%%"),  # argparse formats help with %: "95 %" is text
            )
    p.set_defaults(stage=name)


def run_stage(name: str, args: argparse.Namespace) -> int:
    """Run stage ``name`` as its rule does: with ``--job-config`` the values the workflow passed
    (validated when it parsed), else the config file's values at the stage's paths, nothing else;
    with ``--job-log`` as a workflow job (:func:`pipeline.stages.run_job`). The exit status."""
    from . import stages

    spec = stages.stage(name).SPEC
    wildcards = {w: getattr(args, w) for w in spec.wildcards}
    files = {f: getattr(args, f) for f in (*spec.inputs, *spec.outputs)}
    values = {**wildcards, **{p: getattr(args, p) for p in spec.params}}
    if spec.takes_threads:
        values["threads"] = max(1, args.threads)
    if args.job_config is not None:
        config = args.job_config
    else:
        from .io.config import load_config

        full = load_config(args.config)
        fields = stages.job_fields(full, wildcards, getattr(args, "session_yaml", None))
        config = stages.config_subset(full, spec.config_paths(full, fields))
    if args.job_log is not None:
        return stages.run_job(name, config, files, values, args.job_log)
    stages.run_stage(name, config, files, values)
    return 0


def _add_bench(sub) -> None:
    """``pipeline bench TARGET``'s parsers."""
    bench = sub.add_parser("bench", help="speed, memory and accuracy benchmarks")
    bench_sub = bench.add_subparsers(dest="target", required=True)
    bm = bench_sub.add_parser("model", help="sweep kernel against roboticstoolbox baselines")
    bm.add_argument("--config", default=str(DEFAULT_CONFIG), help="config file (default: %(default)s)")
    bm.add_argument("--grid", type=_grid, default=None, help="alpha grid, e.g. 100x100 (default: the config's)")
    bm.add_argument("--samples", type=int, default=300, help="samples of the cycle (default: %(default)s)")
    bm.add_argument("--trajectory", default="table_i", help="trajectory of the config (default: %(default)s)")
    bm.add_argument("--subset", type=int, default=4, help="architectures timed for baseline (a) (default: %(default)s)")
    bm.add_argument("--threads", type=int, default=2, help="threads of the sweep kernel (default: %(default)s)")
    br = bench_sub.add_parser("rig", help="time to simulate one session")
    br.add_argument("--config", default=str(DEFAULT_CONFIG), help="config file (default: %(default)s)")
    br.add_argument("--session", default="orthogonal", help="simulated session of the config (default: %(default)s)")
    bw = bench_sub.add_parser("workflow", help="cold and no-op workflow time, DE time, job memory")
    bn = bench_sub.add_parser("sessions", help="many sessions in one run: the n+1-st session's update, job memory")
    bn.add_argument(
        "--n", type=int, default=100, help="measured sessions beside the default ones (default: %(default)s)"
    )
    bs = bench_sub.add_parser("signal", help="signal stages against the rig's ground truth")
    bs.add_argument("--config", default=str(DEFAULT_CONFIG))
    bs.add_argument("--data", default="data", help="folder with raw/ and truth/ (default: %(default)s)")
    bs.add_argument(
        "--seeds",
        type=int,
        default=0,
        help="also simulate the rig's sessions with this many more seeds and pool their cycles",
    )
    bs.add_argument(
        "--program",
        action="store_true",
        help="simulate the rig's sessions with every program departure (rig.program) and compare",
    )
    bs.add_argument(
        "--lab-sensors",
        action="store_true",
        help="with --program: behind 8000-count encoders read per 2 ms and 0.1 %% current noise",
    )

    bd = bench_sub.add_parser(
        "drive", help="identified drive-train losses against the rig's, and the drive model's prediction"
    )
    bd.add_argument("--config", default=str(DEFAULT_CONFIG))
    bd.add_argument("--case", action="append", default=None, help="only this case (repeatable; default: all)")
    bd.add_argument(
        "--seeds", type=int, default=0, help="also run every case on this many more rig seeds and summarise them all"
    )
    be = bench_sub.add_parser(
        "excite",
        help="losses identified from a designed identification program against the task's, on the rig, and the "
        "drive optimum's saving interval each gives",
    )
    be.add_argument("--config", default=str(DEFAULT_CONFIG))
    be.add_argument("--session", action="append", default=None, help="only this rig session (repeatable)")
    be.add_argument("--losses", action="append", default=None, help="only this loss draw (repeatable; default: all)")
    bc = bench_sub.add_parser(
        "calibration", help="simulation-based calibration of the identified losses' intervals over random sessions"
    )
    bc.add_argument("--config", default=str(DEFAULT_CONFIG))
    bc.add_argument("--cases", type=int, default=200, help="random sessions (default: %(default)s)")
    bc.add_argument("--seed", type=int, default=None, help="the family's seed (default: the bench's own)")
    bc.add_argument("--jobs", type=int, default=2, help="cases run at once (default: %(default)s)")
    bc.add_argument("--rows", metavar="CSV", default=None, help="also write every case's rows (truth, interval) there")
    for p in (bm, br, bw, bn, bs, bd, bc, be):
        p.add_argument(
            "--markdown",
            metavar="FILE",
            default=None,
            help="also write the figures as a table into this Markdown file, in place of its block of this command",
        )

    bt = bench_sub.add_parser("tables", help="table values under a data folder, or which differ from another's")
    bt.add_argument("data", help="a data folder (e.g. data)")
    bt.add_argument("against", nargs="?", default=None, help="another data folder to compare with")


def _add_excite(sub) -> None:
    """``pipeline excite``'s parser."""
    ex = sub.add_parser(
        "excite",
        help="design an identification program (joint_file CSV) for a session's robot",
        description="One cycle of a joint program that makes the session robot's drive-train losses "
        "identifiable, within the config's excitation limits (docs/excitation.md); prints its criterion and "
        "predicted intervals against the session's task motion.",
    )
    ex.add_argument("--session-yaml", required=True, metavar="FILE", help="the robot's session.yaml (or its folder)")
    ex.add_argument("--out", required=True, metavar="FILE.csv", help="the program: t,q1,q2,q3 over one cycle")
    ex.add_argument("--cycle", type=float, default=None, metavar="SECONDS", help="the cycle (default: the config's)")
    ex.add_argument("--seed", type=int, default=None, help="the optimiser's seed (default: the config's)")
    ex.add_argument("--drive", metavar="FILE", default=None, help="a drive.parquet whose losses to design around")
    ex.add_argument("--config", default=str(DEFAULT_CONFIG), help="config file (default: %(default)s)")


def build_parser(only: str | None = None) -> argparse.ArgumentParser:
    """The argument parser of ``pipeline``; with ``only`` a stage's name, that stage's command alone
    (a workflow job parses its own command line, not every stage's)."""
    from .stages import stages

    parser = argparse.ArgumentParser(prog="pipeline", description="r3energy: energy of an adaptive 3R robot")
    parser.add_argument("--version", action="version", version=f"%(prog)s {__version__}")
    sub = parser.add_subparsers(dest="command", required=True)
    for name in stages():
        if only is None or name == only:
            _add_stage(sub, name)
    if only is not None:
        return parser

    _add_bench(sub)
    co = sub.add_parser("compile", help="compile and cache the numba kernels now (else the first run does in its jobs)")
    co.add_argument("--config", default=str(DEFAULT_CONFIG))
    sub.add_parser("config-doc", help="print config/README.md: every config key, generated from the schema")
    sub.add_parser("rules-doc", help="print docs/rules.md: per rule its files and the config keys that rerun it")
    _add_excite(sub)
    ins = sub.add_parser("inspect", help="check ACR-View logs and print what they hold")
    ins.add_argument("logs", nargs="+", help="log files or session folders")
    ins.add_argument(
        "--config", default=str(DEFAULT_CONFIG), help="the config a folder is checked against (default: %(default)s)"
    )
    return parser


def _bench(args: argparse.Namespace, argv: list[str]) -> int:
    """Run ``pipeline bench TARGET``; with ``--markdown FILE``, write its figures into that file as
    the block of this command (:mod:`pipeline.bench.markdown`), named by the target and its flags."""
    name, table = args.target, None
    if args.target == "model":
        from .bench import model

        figures = model.run(args.config, args.grid, args.samples, args.trajectory, args.subset, max(1, args.threads))
        table = model.markdown_table
    elif args.target == "rig":
        from .bench import rig

        figures, table = rig.run(args.config, args.session), rig.markdown_table
    elif args.target == "tables":
        from .bench.tables import run

        return 1 if run(args.data, args.against) else 0
    elif args.target == "workflow":
        from .bench import workflow

        figures, table = workflow.run(), workflow.markdown_table
    elif args.target == "sessions":
        from .bench import sessions

        figures, table = sessions.run(args.n), sessions.markdown_table
    elif args.target == "calibration":
        from .bench import calibration

        seed = calibration.SEED if args.seed is None else args.seed
        figures = calibration.run(args.config, args.cases, seed, args.jobs, args.rows)
        table = calibration.markdown_table
    elif args.target == "excite":
        from .bench import excite

        figures, table = excite.run(args.config, sessions=args.session, losses=args.losses), excite.markdown_table
    elif args.target == "drive":
        from .bench import drive

        figures, table = drive.run(args.config, cases=args.case, seeds=args.seeds), drive.markdown_table
    else:
        from .bench import signal

        if args.program:
            name += " program" + (" lab-sensors" if args.lab_sensors else "")
            figures = signal.run_program(args.config, args.seeds, lab_sensors=args.lab_sensors)
            table = signal.program_markdown_table
        else:
            figures, table = signal.run(args.config, args.data, args.seeds), signal.markdown_table
    if args.markdown:
        from .bench.markdown import block, command_line, write_block

        write_block(args.markdown, name, block(name, command_line(argv), table(figures)))
    return 0


def _excite(args: argparse.Namespace) -> int:
    """``pipeline excite``: design, print and write a session's identification program."""
    from .analysis.identification_program import design_for_session, drive_values, printout, write_program
    from .errors import ConfigError
    from .io.config import load_config
    from .io.session import read_session

    if args.cycle is not None and not 2.0 <= args.cycle <= 120.0:
        raise ConfigError(f"--cycle: {args.cycle:g} s is not within 2 to 120 s")
    if args.seed is not None and args.seed < 0:
        raise ConfigError(f"--seed: {args.seed} is below 0")
    config = load_config(args.config)
    session = read_session(args.session_yaml)
    result = design_for_session(
        config, session, drive_values(args.drive) if args.drive else None, args.cycle, args.seed
    )
    print(printout(result, config["excitation"]["measurement_s"]))
    write_program(result, args.out)
    print(f"written: {args.out} (a trajectory of kind joint_file, cycle {result.design.program.cycle:g} s)")
    return 0


def _run(args: argparse.Namespace, argv: list[str] = ()) -> int:
    if getattr(args, "stage", None):
        return run_stage(args.stage, args)
    if args.command == "bench":
        return _bench(args, argv)
    elif args.command == "compile":
        from .bench.compile import compile_all
        from .io.config import load_config

        compile_all(load_config(args.config))
    elif args.command == "excite":
        return _excite(args)
    elif args.command == "config-doc":
        from .io.config import config_readme

        sys.stdout.write(config_readme())
    elif args.command == "rules-doc":
        from .io.config import load_config
        from .rule_doc import rules_markdown

        sys.stdout.write(rules_markdown(load_config(DEFAULT_CONFIG)))
    else:
        from .io.config import load_config
        from .io.inspect import inspect

        return inspect(args.logs, sys.stdout, load_config(args.config))


def main(argv: list[str] | None = None) -> int:
    """Run ``pipeline``; an input error is one line on stderr and exit status 2."""
    from .stages import stages

    argv = sys.argv[1:] if argv is None else list(argv)
    only = argv[0] if argv and argv[0] in stages() else None
    args = build_parser(only).parse_args(argv)
    try:
        status = _run(args, argv)
    except (*INPUT_ERRORS, OSError, MemoryError) as exc:
        reason = refusal(exc)
        if reason is None:
            raise
        print(f"pipeline: {reason}", file=sys.stderr)
        return 2
    except KeyError as exc:
        print(f"pipeline: no such entry in the config: {exc.args[0]}", file=sys.stderr)
        return 2
    return status or 0


if __name__ == "__main__":  # pragma: no cover
    sys.exit(main())

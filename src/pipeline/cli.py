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


def _option(name: str) -> str:
    return "--" + name.replace("_", "-")


def _add_stage(sub, rule: str) -> None:
    from .stages import stage

    spec = stage(rule).SPEC
    p = sub.add_parser(rule, help=spec.help, description=f"rule {rule}: {spec.help}")
    p.add_argument("--config", default=str(DEFAULT_CONFIG), help="config file (default: %(default)s)")
    for w in spec.wildcards:
        p.add_argument(_option(w), required=True, help=f"the job's {w}")
    for name in spec.params:
        p.add_argument(_option(name), dest=name, type=json.loads, default={}, help=f"the rule's {name} param (JSON)")
    if spec.threads:
        p.add_argument("--threads", type=int, default=1, help="worker processes (default: %(default)s)")
    for kind, files in (("input", spec.inputs), ("output", spec.outputs)):
        for name, f in files.items():
            p.add_argument(
                _option(name),
                dest=name,
                required=not f.optional,
                default=[] if f.optional else None,
                nargs=("*" if f.optional else "+") if f.many else None,
                metavar="PATH",
                help=f"{kind}: {f.help}",
            )
    p.set_defaults(stage=rule)


def run_stage(rule: str, args: argparse.Namespace) -> None:
    """Run stage ``rule`` as its rule would: the config's values at the stage's paths, nothing else."""
    from .io.config import load_config
    from .stages import config_subset, job_fields, stage

    module = stage(rule)
    spec = module.SPEC
    config = load_config(args.config)
    wildcards = {w: getattr(args, w) for w in spec.wildcards}
    fields = job_fields(config, wildcards, getattr(args, "session_yaml", None))
    files = {name: getattr(args, name) for name in (*spec.inputs, *spec.outputs, *spec.params)}
    if spec.threads:
        files["threads"] = max(1, args.threads)
    module.run(config_subset(config, spec.config_paths(config, fields)), **wildcards, **files)


def build_parser() -> argparse.ArgumentParser:
    """The argument parser of ``pipeline``."""
    from .stages import rules

    parser = argparse.ArgumentParser(prog="pipeline", description="r3energy: energy of an adaptive 3R robot")
    parser.add_argument("--version", action="version", version=f"%(prog)s {__version__}")
    sub = parser.add_subparsers(dest="command", required=True)
    for rule in rules():
        _add_stage(sub, rule)

    bench = sub.add_parser("bench", help="speed, memory and accuracy benchmarks")
    bench_sub = bench.add_subparsers(dest="target", required=True)
    bm = bench_sub.add_parser("model", help="sweep kernel against roboticstoolbox baselines")
    bm.add_argument("--config", default=str(DEFAULT_CONFIG), help="config file (default: %(default)s)")
    bm.add_argument("--grid", type=_grid, default=None, help="alpha grid, e.g. 100x100 (default: the config's)")
    bm.add_argument("--samples", type=int, default=300, help="samples of the cycle (default: %(default)s)")
    bm.add_argument("--trajectory", default="table_i", help="trajectory of the config (default: %(default)s)")
    bm.add_argument("--subset", type=int, default=4, help="architectures timed for baseline (a) (default: %(default)s)")
    br = bench_sub.add_parser("rig", help="time to simulate one session")
    br.add_argument("--config", default=str(DEFAULT_CONFIG), help="config file (default: %(default)s)")
    br.add_argument("--session", default="orthogonal", help="simulated session of the config (default: %(default)s)")
    bench_sub.add_parser("workflow", help="cold and no-op workflow time, DE time, job memory")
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

    bd = bench_sub.add_parser(
        "drive", help="identified drive-train losses against the rig's, and the drive model's prediction"
    )
    bd.add_argument("--config", default=str(DEFAULT_CONFIG))
    bd.add_argument("--case", action="append", default=None, help="only this case (repeatable; default: all)")
    bd.add_argument(
        "--seeds", type=int, default=0, help="also run every case on this many more rig seeds and summarise them all"
    )

    bt = bench_sub.add_parser("tables", help="table values under a data folder, or which differ from another's")
    bt.add_argument("data", help="a data folder (e.g. data)")
    bt.add_argument("against", nargs="?", default=None, help="another data folder to compare with")

    co = sub.add_parser("compile", help="compile and cache the numba kernels now (else the first run does in its jobs)")
    co.add_argument("--config", default=str(DEFAULT_CONFIG))
    sub.add_parser("config-doc", help="print config/README.md: every config key, generated from the schema")
    ins = sub.add_parser("inspect", help="check ACR-View logs and print what they hold")
    ins.add_argument("logs", nargs="+", help="log files or session folders")
    return parser


def _run(args: argparse.Namespace) -> None:
    if getattr(args, "stage", None):
        run_stage(args.stage, args)
    elif args.command == "bench":
        if args.target == "model":
            from .bench.model import run

            run(args.config, args.grid, args.samples, args.trajectory, args.subset)
        elif args.target == "rig":
            from .bench.rig import run

            run(args.config, args.session)
        elif args.target == "tables":
            from .bench.tables import run

            if run(args.data, args.against):
                raise SystemExit(1)
        elif args.target == "workflow":
            from .bench.workflow import run

            run()
        elif args.target == "drive":
            from .bench.drive import run

            run(args.config, cases=args.case, seeds=args.seeds)
        else:
            from .bench.signal import run

            if args.program:
                from .bench.signal import run_program

                run_program(args.config, args.seeds)
            else:
                run(args.config, args.data, args.seeds)
    elif args.command == "compile":
        from .bench.compile import compile_all
        from .io.config import load_config

        compile_all(load_config(args.config))
    elif args.command == "config-doc":
        from .io.config import config_readme

        sys.stdout.write(config_readme())
    else:
        from .io.inspect import inspect

        inspect(args.logs, sys.stdout)


def main(argv: list[str] | None = None) -> int:
    """Run ``pipeline``; an input error is one line on stderr and exit status 2."""
    args = build_parser().parse_args(argv)
    try:
        _run(args)
    except (*INPUT_ERRORS, OSError, MemoryError) as exc:
        reason = refusal(exc)
        if reason is None:
            raise
        print(f"pipeline: {reason}", file=sys.stderr)
        return 2
    except KeyError as exc:
        print(f"pipeline: no such entry in the config: {exc.args[0]}", file=sys.stderr)
        return 2
    return 0


if __name__ == "__main__":  # pragma: no cover
    sys.exit(main())

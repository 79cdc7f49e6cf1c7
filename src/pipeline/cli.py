"""The ``pipeline`` command: one subcommand per stage (more arrive with later stages)."""

from __future__ import annotations

import argparse
import sys

from . import __version__
from .acrview import LogFormatError
from .config import DEFAULT_CONFIG, ConfigError


def _grid(text: str) -> tuple[int, int]:
    try:
        g1, g2 = (int(x) for x in text.lower().split("x"))
    except ValueError:
        raise argparse.ArgumentTypeError(f"grid must look like 100x100, got {text!r}") from None
    if g1 < 2 or g2 < 2:
        raise argparse.ArgumentTypeError("grid needs at least 2 points per axis")
    return g1, g2


def build_parser() -> argparse.ArgumentParser:
    parser = argparse.ArgumentParser(prog="pipeline", description="r3energy: energy of an adaptive 3R robot")
    parser.add_argument("--version", action="version", version=f"%(prog)s {__version__}")
    sub = parser.add_subparsers(dest="command", required=True)

    bench = sub.add_parser("bench", help="speed and memory benchmarks")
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

    sim = sub.add_parser("simulate", help="simulate one session of the rig: raw ACR-View logs + ground truth")
    sim.add_argument("--config", default=str(DEFAULT_CONFIG), help="config file (default: %(default)s)")
    sim.add_argument("--session", required=True, help="a session of the config's rig.sessions")
    sim.add_argument("--raw", required=True, help="output folder of the raw session (data/raw/{session})")
    sim.add_argument("--truth", required=True, help="output folder of the ground truth (data/truth/{session})")

    ins = sub.add_parser("inspect", help="check ACR-View logs and print what they hold")
    ins.add_argument("logs", nargs="+", help="log files or session folders")
    return parser


def main(argv: list[str] | None = None) -> int:
    args = build_parser().parse_args(argv)
    try:
        if args.command == "bench" and args.target == "model":
            from .bench.model import run

            run(args.config, args.grid, args.samples, args.trajectory, args.subset)
            return 0
        if args.command == "bench" and args.target == "rig":
            from .bench.rig import run as run_rig

            run_rig(args.config, args.session)
            return 0
        if args.command == "simulate":
            from .config import load_config
            from .rig.simulate import simulate_session

            simulate_session(load_config(args.config), args.session, args.raw, args.truth)
            return 0
        if args.command == "inspect":
            from .inspect_logs import inspect

            inspect(args.logs, sys.stdout)
            return 0
    except (ConfigError, LogFormatError, FileExistsError) as exc:
        print(f"pipeline: {exc}", file=sys.stderr)
        return 2
    except KeyError as exc:
        print(f"pipeline: no such entry in the config: {exc.args[0]}", file=sys.stderr)
        return 2
    return 1


if __name__ == "__main__":  # pragma: no cover
    sys.exit(main())

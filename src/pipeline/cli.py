"""The ``pipeline`` command: one subcommand per stage (more arrive with later stages)."""

from __future__ import annotations

import argparse
import sys

from . import __version__
from .config import DEFAULT_CONFIG, ConfigError
from .errors import LogFormatError, SegmentError, SyncError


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

    ing = sub.add_parser("ingest", help="one log -> joint-side SI samples (parsed.parquet)")
    ing.add_argument("--session-dir", required=True, help="the session folder (with session.yaml)")
    ing.add_argument("--log", required=True, help="the run's log, e.g. data/raw/S/run01.csv")
    ing.add_argument("--out", required=True)

    res = sub.add_parser("resample", help="parsed samples -> uniform grid (resampled.parquet)")
    res.add_argument("--config", default=str(DEFAULT_CONFIG))
    res.add_argument("--in", dest="inp", required=True)
    res.add_argument("--out", required=True)
    res.add_argument("--method", choices=["linear", "pchip", "cubic"], default=None, help="default: the config's")
    res.add_argument("--rate", type=float, default=None, help="grid rate [Hz] (default: the config's)")
    res.add_argument("--max-gap-ms", type=float, default=None, help="default: the config's")

    seg = sub.add_parser("segment", help="resampled run -> cycles (cycles.parquet + cycle_table.parquet)")
    seg.add_argument("--config", default=str(DEFAULT_CONFIG))
    seg.add_argument("--session-dir", required=True)
    seg.add_argument("--in", dest="inp", required=True)
    seg.add_argument("--out", required=True)
    seg.add_argument("--cycle-table", required=True)
    seg.add_argument("--min-quality", type=float, default=None, help="default: the config's")
    seg.add_argument("--config-json", default=None, help="robot/trajectories/path sections as JSON (rules pass it)")

    syn = sub.add_parser("synchronise", help="all runs of a session -> one cycle clock (synced.parquet)")
    syn.add_argument("--config", default=str(DEFAULT_CONFIG))
    syn.add_argument("--session-dir", required=True)
    syn.add_argument("--interim", required=True, help="data/interim/{session}")
    syn.add_argument("--out", required=True)
    syn.add_argument("--offsets", required=True)

    en = sub.add_parser("energy", help="experimental energy per axis and cycle (energy.parquet + power.parquet)")
    en.add_argument("--session-dir", required=True)
    en.add_argument("--interim", required=True)
    en.add_argument("--out", required=True)
    en.add_argument("--power", required=True)

    mo = sub.add_parser("model", help="analytic curves of a session's motion (model.parquet)")
    mo.add_argument("--config", default=str(DEFAULT_CONFIG))
    mo.add_argument("--session-dir", required=True)
    mo.add_argument("--out", required=True)

    va = sub.add_parser("validate", help="MSE between model and experiment (validation.parquet)")
    va.add_argument("--model", required=True)
    va.add_argument("--synced", required=True)
    va.add_argument("--power", required=True)
    va.add_argument("--out", required=True)

    sw = sub.add_parser("sweep", help="energy landscape and DE optimum over (alpha1, alpha2) for one trajectory")
    sw.add_argument("--config", default=str(DEFAULT_CONFIG))
    sw.add_argument("--trajectory", required=True)
    sw.add_argument("--landscape", required=True)
    sw.add_argument("--de", required=True)
    sw.add_argument("--timing", default=None, help="JSON file for the wall-clock times")

    rp = sub.add_parser("report", help="the HTML report (reports/index.html)")
    rp.add_argument("--config", default=str(DEFAULT_CONFIG))
    rp.add_argument("--data", default="data")
    rp.add_argument("--sessions", nargs="+", required=True)
    rp.add_argument("--out", default="reports/index.html")
    rp.add_argument("--figures", default="reports/figures")

    bench_sub.add_parser("workflow", help="cold and no-op workflow time, DE time, job memory")

    bs = bench_sub.add_parser("signal", help="signal stages against the rig's ground truth")
    bs.add_argument("--config", default=str(DEFAULT_CONFIG))
    bs.add_argument("--data", default="data", help="folder with raw/ and truth/ (default: %(default)s)")
    bs.add_argument("--seeds", type=int, default=0,
                    help="also simulate the rig's sessions with this many more seeds and pool their cycles")

    co = sub.add_parser("compile", help="compile and cache the numba kernels (run once after install)")
    co.add_argument("--config", default=str(DEFAULT_CONFIG))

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
        if args.command in ("ingest", "resample", "segment", "synchronise", "energy"):
            from .signals import stages

            if args.command == "ingest":
                stages.ingest_stage(args.session_dir, args.log, args.out)
                return 0
            from .config import load_config

            if args.command == "energy":
                stages.energy_stage(args.session_dir, args.interim, args.out, args.power)
                return 0
            if args.command == "resample":
                sig = {} if None not in (args.rate, args.method, args.max_gap_ms) else load_config(args.config)["signal"]
                stages.resample_stage(args.inp, args.out, args.rate or sig["resample_hz"], args.method or sig["interpolation"],
                                      args.max_gap_ms if args.max_gap_ms is not None else sig["max_gap_ms"])
            elif args.command == "segment":
                import json

                cfg = json.loads(args.config_json) if args.config_json else load_config(args.config)
                quality = args.min_quality if args.min_quality is not None else cfg["signal"]["min_quality"]
                stages.segment_stage(cfg, args.session_dir, args.inp, args.out, args.cycle_table, quality)
            else:
                cfg = load_config(args.config)
                stages.synchronise_stage(cfg, args.session_dir, args.interim, args.out, args.offsets,
                                         1.0 / cfg["signal"]["resample_hz"], cfg["signal"]["max_lag_s"])
            return 0
        if args.command in ("model", "validate", "sweep"):
            from . import stages
            from .config import load_config

            if args.command == "model":
                stages.model_stage(load_config(args.config), args.session_dir, args.out)
            elif args.command == "validate":
                stages.validate_stage(args.model, args.synced, args.power, args.out)
            else:
                stages.sweep_stage(load_config(args.config), args.trajectory, args.landscape, args.de, args.timing)
            return 0
        if args.command == "report":
            from .config import load_config
            from .report.stage import report_stage

            cfg = load_config(args.config)
            report_stage(cfg, args.sessions, list(cfg["trajectories"]), args.data, args.out, args.figures)
            return 0
        if args.command == "bench" and args.target == "workflow":
            from .bench.workflow import run as run_workflow

            run_workflow()
            return 0
        if args.command == "bench" and args.target == "signal":
            from .bench.signal import run as run_signal

            run_signal(args.config, args.data, args.seeds)
            return 0
        if args.command == "compile":
            from .compile_kernels import compile_all
            from .config import load_config

            compile_all(load_config(args.config))
            return 0
        if args.command == "inspect":
            from .inspect_logs import inspect

            inspect(args.logs, sys.stdout)
            return 0
    except (ConfigError, LogFormatError, FileExistsError, SegmentError, SyncError) as exc:
        print(f"pipeline: {exc}", file=sys.stderr)
        return 2
    except KeyError as exc:
        print(f"pipeline: no such entry in the config: {exc.args[0]}", file=sys.stderr)
        return 2
    return 1


if __name__ == "__main__":  # pragma: no cover
    sys.exit(main())

"""The signal stages as file-to-file functions (what ``pipeline <stage>`` and the rules call).

Paths follow DESIGN.md: ``data/interim/{session}/{run}/parsed.parquet``, ``resampled.parquet``,
``cycles.parquet`` (+ ``cycle_table.parquet``), ``data/interim/{session}/synced.parquet`` (+
``offsets.parquet``), ``data/processed/{session}/energy.parquet`` (+ ``power.parquet``).
"""

from __future__ import annotations

from pathlib import Path

import pandas as pd

from ..parquet import write_parquet
from ..session import read_session

# each stage imports what it needs when it runs: a job starts in a fraction of a second
UNITS = {"position": "rad", "velocity": "rad/s", "torque": "N m"}


def _units(frame: pd.DataFrame) -> dict:
    units = {"time_ms": "ms", "t": "s", "phase": "s"}
    for col in frame.columns:
        quantity = col.split("_")[0]
        if quantity in UNITS and col.rsplit("_", 1)[-1].isdigit():
            units[col] = UNITS[quantity]
    return {k: v for k, v in units.items() if k in frame.columns}


def ingest_stage(session_dir: str, log: str, out: str) -> None:
    from .ingest import ingest, reading_delays_ms, run_name

    session = read_session(session_dir)
    frame, units = ingest(session, log)
    delays = {col: {"delay_ms": repr(d)} for col, d in reading_delays_ms(session, frame.columns).items()}
    write_parquet(frame, out, "ingest", {"session": session.name, "run": run_name(log)}, units, delays)


def resample_stage(parsed: str, out: str, rate: float, method: str, max_gap_ms: float) -> None:
    from ..parquet import read_field_metadata
    from .resample import resample

    delays = {col: float(meta["delay_ms"]) for col, meta in read_field_metadata(parsed).items() if "delay_ms" in meta}
    frame = resample(pd.read_parquet(parsed), rate, method, max_gap_ms, delays)
    params = {"rate_hz": rate, "method": method, "max_gap_ms": max_gap_ms, "delays_ms": delays}
    write_parquet(frame, out, "resample", params, _units(frame))


def segment_stage(config: dict, session_dir: str, resampled: str, out: str, cycle_table: str, min_quality: float) -> None:
    from .segment import segment
    from .template import planned_joint_motion

    session = read_session(session_dir)
    session.check_trajectory(config)
    frame = pd.read_parquet(resampled)
    step = float(frame["time_ms"].diff().median()) / 1000.0
    _, qd, period = planned_joint_motion(config, session.robot_config(config["robot"]), session.trajectory, step)
    template = {j + 1: qd[:, j] for j in range(3)}
    samples, cycles = segment(frame, template, period, min_quality, source=str(resampled))
    params = {"session": session.name, "trajectory": session.trajectory, "min_quality": min_quality}
    write_parquet(cycles, cycle_table, "segment", params, {"start_ms": "ms", "end_ms": "ms", "period_s": "s"})
    write_parquet(samples, out, "segment", params, _units(samples))


def _run_dirs(interim: str) -> list[Path]:
    return sorted(p for p in Path(interim).iterdir() if p.is_dir() and (p / "cycles.parquet").exists())


def synchronise_stage(config: dict, session_dir: str, interim: str, out: str, offsets_out: str, step: float, max_lag: float) -> None:
    from .synchronise import synchronise

    session = read_session(session_dir)
    period = float(session.check_trajectory(config)["cycle"])
    runs = {d.name: (pd.read_parquet(d / "cycles.parquet"), pd.read_parquet(d / "cycle_table.parquet")) for d in _run_dirs(interim)}
    synced, offsets = synchronise(runs, period, step, max_lag, source=str(session_dir))
    params = {"session": session.name, "step_s": step, "max_lag_s": max_lag}
    write_parquet(offsets, offsets_out, "synchronise", params, {"offset_s": "s"})
    write_parquet(synced, out, "synchronise", params, {"phase": "s"})


def energy_stage(session_dir: str, interim: str, out: str, power_out: str) -> None:
    from .energy import run_energy

    session = read_session(session_dir)
    energies, powers = [], []
    for d in _run_dirs(interim):
        e, p = run_energy(d.name, pd.read_parquet(d / "parsed.parquet"), pd.read_parquet(d / "resampled.parquet"),
                          pd.read_parquet(d / "cycle_table.parquet"))
        energies.append(e)
        powers.append(p)
    energy = pd.concat(energies, ignore_index=True)
    power = pd.concat(powers, ignore_index=True)
    params = {"session": session.name}
    write_parquet(power, power_out, "energy", params, {"phase": "s", "power": "W", "energy": "J", "energy_abs": "J"})
    write_parquet(energy, out, "energy", params, {"energy": "J", "energy_abs": "J", "start_ms": "ms", "end_ms": "ms"})

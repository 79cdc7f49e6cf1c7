"""Accuracy of the signal stages against a simulated session's ground truth (tests, bench, report).

Only simulated sessions have a truth (``data/truth/{session}``); no stage reads it.
"""

from __future__ import annotations

from pathlib import Path

import numpy as np
import pandas as pd

from ..io.layout import run_of

# The signal chain (ingest to energy, scipy.interpolate with it) is imported by the functions that
# run it in memory (tests, bench): the report, which compares the stages' files with the truth,
# does not load it.


def process_session(config: dict, raw_dir: str | Path, method: str) -> dict:
    """Run ingest -> resample -> segment -> synchronise -> energy in memory for one session; its
    :class:`~pipeline.io.session.Session` (``session``) with the tables, read once."""
    from ..io.session import read_session
    from ..motion.planned import session_template
    from .energy import run_energy
    from .ingest import ingest, reading_delays_ms
    from .resample import resample
    from .segment import segment
    from .synchronise import synchronise

    session = read_session(raw_dir)
    sig = config["signal"]
    step = 1.0 / sig["resample_hz"]
    template, period = session_template(session, config, step)
    runs, energies, powers, records, parsed_runs = {}, [], [], {}, {}
    for log in session.runs:
        parsed, _ = ingest(session, log)
        records[run_of(log)] = parsed["time_ms"].to_numpy(float)
        parsed_runs[run_of(log)] = parsed
        delays = reading_delays_ms(session, parsed.columns)
        res = resample(parsed, sig["resample_hz"], method, sig["max_gap_ms"], delays)
        samples, cycles = segment(res, template, period, sig["min_quality"], str(log), parsed, delays)
        runs[run_of(log)] = (samples, cycles)
        energy, power = run_energy(run_of(log), parsed, res, cycles)
        energies.append(energy)
        powers.append(power)
    synced, offsets = synchronise(runs, period, step, sig["max_lag_s"])
    return {
        "runs": runs,
        "energy": pd.concat(energies, ignore_index=True),
        "power": pd.concat(powers, ignore_index=True),
        "offsets": offsets,
        "synced": synced,
        "record_ms": records,
        "parsed": parsed_runs,
        "session": session,
    }


def sampling_floor(result: dict, truth: str | Path, method: str, rate_hz: float) -> pd.DataFrame:
    """What the logs' sampling alone allows: each complete true cycle's |E| (Eq. 17) from the true
    torque and velocity read exactly at the log's own record times (no noise, no counts, no
    reading lag), interpolated by ``method`` onto a ``rate_hz`` grid and integrated between the
    true boundaries. Its relative error per (run, cycle, axis) against the truth is the floor
    under any per-cycle error of the stages, which see the same instants and less."""
    from .resample import interpolate

    truth = Path(truth)
    signals = pd.read_parquet(truth / "truth.parquet")
    cycles = pd.read_parquet(truth / "cycles.parquet")
    logged = result["energy"][["run", "axis"]].drop_duplicates()
    rows = []
    for run, axes in logged.groupby("run")["axis"]:
        number = int(run.removeprefix("run"))
        dense = signals[signals.run == number]
        host = dense.host_ms.to_numpy(float)
        t = result["record_ms"][run]
        for c in cycles[(cycles.run == number) & cycles.complete_in_log].itertuples():
            grid = np.arange(c.start_host_ms, c.end_host_ms, 1000.0 / rate_hz)
            for axis in axes:
                tau, qd = (interpolate(t, np.interp(t, host, dense[f"{q}{axis}"]), grid, method) for q in ("tau", "qd"))
                e = float(np.trapezoid(np.abs(tau * qd), grid / 1000.0))
                rows.append(
                    {
                        "run": run,
                        "cycle": int(c.cycle),
                        "axis": int(axis),
                        "rel_error_abs": e / getattr(c, f"energy_abs_{axis}") - 1.0,
                    }
                )
    return pd.DataFrame(rows, columns=["run", "cycle", "axis", "rel_error_abs"])


#: how close to the log's start or end a cycle's edge may lie and the cycle count either way [ms]
BORDER_MS = 300.0


def _match(cycles: pd.DataFrame, truth: pd.DataFrame) -> np.ndarray:
    """Index into ``truth`` of the truth cycle nearest each measured cycle (by the middles)."""
    mid = 0.5 * (cycles.start_ms.to_numpy() + cycles.end_ms.to_numpy())
    tmid = 0.5 * (truth.start_host_ms.to_numpy() + truth.end_host_ms.to_numpy())
    return np.argmin(np.abs(mid[:, None] - tmid[None, :]), axis=1)


def compare_with_truth(result: dict, truth: str | Path) -> dict:
    """Errors against the truth: energy per (run, cycle, axis, method); per cycle the start and
    end of motion against the physical motion of the joints the run logs; per run the period, the
    cycles counted against those the log holds whole, and the synchronisation."""
    truth = Path(truth)
    truth = pd.read_parquet(truth / "cycles.parquet" if truth.is_dir() else truth)
    truth["run_name"] = truth["run"].map(lambda r: f"run{r:02d}")
    starts, runs = [], []
    for name, (_, cycles) in result["runs"].items():
        tr = truth[truth.run_name == name].reset_index(drop=True)
        if cycles.empty:  # a run segmentation left out: every cycle its log holds whole is dropped
            whole = int(tr.complete_in_log.sum())
            runs.append(
                {"run": name, "period_error_ms": np.nan, "period_rel_error": np.nan, "counted": 0, "present": whole}
                | {"incomplete_counted": 0, "complete_dropped": whole, "borderline": 0}
            )
            continue
        match = _match(cycles, tr)
        counted = set(tr.cycle.iloc[match[cycles.complete.to_numpy()]])
        whole = set(tr.cycle[tr.complete_in_log])
        # a cycle whose rest the log cuts within BORDER_MS of its edge is either (the edges' own
        # uncertainty: a joint settling, a joint the run does not log)
        margin = np.minimum(
            np.abs(tr.start_host_ms - tr.log_start_host_ms), np.abs(tr.end_host_ms - tr.log_end_host_ms)
        )
        border = set(tr.cycle[margin < BORDER_MS]) if "log_end_host_ms" in tr else set()
        runs.append(
            {
                "run": name,
                "period_error_ms": 1000.0 * cycles.period_s.iloc[0] - tr.period_host_ms.iloc[0],
                "period_rel_error": 1000.0 * cycles.period_s.iloc[0] / tr.period_host_ms.iloc[0] - 1.0,
                "counted": len(counted),
                "present": len(whole),
                "incomplete_counted": len(counted - whole - border),
                "complete_dropped": len(whole - counted - border),
                "borderline": len(border),
            }
        )
        for c, i in zip(cycles.itertuples(), match):
            if not c.complete:
                continue
            t = tr.iloc[i]
            joints = [int(j) for j in str(c.joints).split(",") if j]
            begin = min(t[f"joint_start_host_ms_{j}"] for j in joints)
            end = max(t[f"joint_end_host_ms_{j}"] for j in joints)
            starts.append(
                {
                    "run": name,
                    "cycle": c.cycle,
                    "truth_cycle": int(t.cycle),
                    "start_error_ms": c.motion_start_ms - begin,
                    "end_error_ms": c.motion_end_ms - end,
                    "clock_error_ms": c.clock_ms - t.motion_clock_host_ms,
                }
            )
    starts = pd.DataFrame(
        starts, columns=["run", "cycle", "truth_cycle", "start_error_ms", "end_error_ms", "clock_error_ms"]
    )
    energy = result["energy"].merge(starts[["run", "cycle", "truth_cycle"]], on=["run", "cycle"])
    rows = []
    for e in energy.itertuples():
        t = truth[(truth.run_name == e.run) & (truth.cycle == e.truth_cycle)].iloc[0]
        rows.append(
            {
                "run": e.run,
                "cycle": e.cycle,
                "axis": e.axis,
                "method": e.method,
                "energy_abs": e.energy_abs,
                "truth_abs": t[f"energy_abs_{e.axis}"],
                "energy": e.energy,
                "truth": t[f"energy_{e.axis}"],
            }
        )
    energy = pd.DataFrame(rows)
    energy["rel_error_abs"] = energy.energy_abs / energy.truth_abs - 1.0
    # synchronisation: every run's cycle clock, moved by its offset, stands on one clock with where
    # the cycles' motions stand (the plan's clock moved by each cycle's delay and mean jitter): the
    # same bias for every run
    clock = starts.groupby("run").clock_error_ms.mean()
    off = result["offsets"].set_index("run").offset_s * 1000.0
    residual = clock + off.reindex(clock.index)
    return {"energy": energy, "starts": starts, "runs": pd.DataFrame(runs), "sync_error_ms": residual - residual.mean()}


def accuracy_from_outputs(
    cycle_tables: dict[str, pd.DataFrame], energy: pd.DataFrame, offsets: pd.DataFrame, truth_cycles: str | Path
) -> dict:
    """The report's accuracy figures from a session's stage outputs (per run its cycle table, the
    energy and offsets tables) and its truth (``data/truth/{session}/cycles.parquet``)."""
    result = {
        "runs": {run: (None, table) for run, table in sorted(cycle_tables.items())},
        "energy": energy,
        "offsets": offsets,
    }
    cmp = compare_with_truth(result, truth_cycles)
    e = cmp["energy"][cmp["energy"].method == "resampled"]
    return {
        "start_ms": float(cmp["starts"].start_error_ms.abs().max()),
        "end_ms": float(cmp["starts"].end_error_ms.abs().max()),
        "period_ms": float(cmp["runs"].period_error_ms.abs().max()),
        "counted": int(cmp["runs"].counted.sum()),
        "present": int(cmp["runs"].present.sum()),
        "sync_ms": float(cmp["sync_error_ms"].abs().max()),
        "max_rel": [float(e[e.axis == a].rel_error_abs.abs().max()) for a in (1, 2, 3)],
        "mean_rel": [float(e[e.axis == a].rel_error_abs.mean()) for a in (1, 2, 3)],
    }

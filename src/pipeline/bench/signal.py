"""``pipeline bench signal``: the signal stages against the simulated sessions' ground truth.

For every simulated session under ``{data}/raw`` with a truth under ``{data}/truth``: the
absolute energy error per axis and cycle for each interpolation method and for the paper's
Eq. 17 on the raw samples, the cycle-boundary errors and the synchronisation offset errors.
With ``seeds=K`` the rig's sessions are also simulated with K more seeds (config seed + 1 … + K,
in a temporary folder) and the energy errors of all those cycles are pooled: the per-cycle
error is sensor noise, so one realisation says little about how often a bound holds.
"""

from __future__ import annotations

import copy
import sys
import tempfile
from pathlib import Path

import pandas as pd

from ..errors import SegmentError, SyncError
from ..io.config import load_config
from ..rig.simulate import simulate_session
from ..signals.accuracy import compare_with_truth, process_session, sampling_floor
from ..signals.resample import METHODS


def evaluate(config: dict, data: Path, sessions: list[str]) -> tuple[dict, list[pd.DataFrame], dict]:
    """Energy errors per method (resampled), of Eq. 17 on the raw samples, and per session the
    cycle-start and synchronisation errors [ms]."""
    per_method = {m: [] for m in METHODS}
    raw, timing = [], {}
    for session in sessions:
        for method in METHODS:
            cmp = compare_with_truth(process_session(config, data / "raw" / session, method), data / "truth" / session)
            e = cmp["energy"]
            per_method[method].append(e[e.method == "resampled"].assign(session=session))
            if method == METHODS[0]:
                raw.append(e[e.method == "eq17_raw"].assign(session=session))
                timing[session] = (cmp["starts"], cmp["sync_error_ms"])
    return per_method, raw, timing


def _timing_maxima(timing: dict) -> tuple[list[float], list[float]]:
    """Per session the largest |cycle-start error| and |synchronisation offset error| [ms]."""
    return (
        [float(starts.start_error_ms.abs().max()) for starts, _ in timing.values()],
        [float(sync.abs().max()) for _, sync in timing.values()],
    )


def _table(w, title: str, per_method: dict, raw: list[pd.DataFrame]) -> dict:
    w(
        f"{title}: absolute energy per axis and cycle, relative error against the truth "
        "(max |error| / mean / standard deviation over the cycles), target <= 0.5 %:\n"
    )
    w(
        f"  {'method':12s}"
        + "".join(f"{'axis ' + str(a):>31s}" for a in (1, 2, 3))
        + f"{'all':>12s}{'cycles/axis':>13s}\n"
    )

    def line(name, frames):
        e = pd.concat(frames)
        cells = []
        for a in (1, 2, 3):
            x = e[e.axis == a].rel_error_abs
            cells.append(f"{100 * x.abs().max():9.3f}% / {100 * x.mean():+7.3f}% / {100 * x.std():6.3f}%")
        w(
            f"  {name:12s}" + "".join(f"{c:>31s}" for c in cells) + f"{100 * e.rel_error_abs.abs().max():11.3f}%"
            f"{e.groupby('axis').size().min():13d}\n"
        )
        return {
            "max": float(e.rel_error_abs.abs().max()),
            "mean_abs": float(e.rel_error_abs.abs().mean()),
            "max_per_axis": [float(e[e.axis == a].rel_error_abs.abs().max()) for a in (1, 2, 3)],
        }

    scores = {m: line(m, per_method[m]) for m in METHODS}
    return {"methods": scores, "eq17_raw": line("eq17_raw", raw)}


def run(config_path: str, data: str, seeds: int = 0, out=sys.stdout) -> dict:
    """Errors of the signal stages against the rig's truth per interpolation method, over seeds; print and return."""
    config = load_config(config_path)
    data = Path(data)
    sessions = [s for s in config["rig"]["sessions"] if (data / "raw" / s).exists() and (data / "truth" / s).exists()]
    if not sessions:
        raise SystemExit(
            f"pipeline bench signal: no simulated session with a truth under {data}; run `snakemake --cores 2` first"
        )
    w = out.write
    per_method, raw, timing = evaluate(config, data, sessions)
    summary = {}
    for session, (starts, sync) in timing.items():
        w(
            f"{session}: cycle starts vs truth: max |error| {starts.start_error_ms.abs().max():.2f} ms "
            f"(mean {starts.start_error_ms.mean():+.2f} ms, target <= 10 ms); synchronisation offsets vs truth: "
            f"max |error| {sync.abs().max():.2f} ms (target <= 2 ms)\n"
        )
        summary[session] = {
            "start_error_ms_max": float(starts.start_error_ms.abs().max()),
            "sync_error_ms_max": float(sync.abs().max()),
        }
    summary.update(_table(w, f"default sessions ({', '.join(sessions)})", per_method, raw))
    scores = summary["methods"]
    best = min(METHODS, key=lambda m: scores[m]["mean_abs"])
    w(
        f"least mean |error|: {best} ({100 * scores[best]['mean_abs']:.3f} %); "
        f"the config uses {config['signal']['interpolation']}\n"
    )
    summary["best"] = best
    if seeds:
        pooled = {m: list(per_method[m]) for m in METHODS}
        pooled_raw = list(raw)
        start_max, sync_max = _timing_maxima(timing)
        with tempfile.TemporaryDirectory(prefix="r3energy-bench-signal-") as tmp:
            for k in range(1, seeds + 1):
                cfg = copy.deepcopy(config)
                cfg["rig"]["seed"] = int(config["rig"]["seed"]) + k
                root = Path(tmp) / f"seed{k}"
                for session in config["rig"]["sessions"]:
                    simulate_session(cfg, session, root / "raw" / session, root / "truth" / session)
                pm, r, tm = evaluate(cfg, root, list(config["rig"]["sessions"]))
                starts_k, sync_k = _timing_maxima(tm)
                start_max += starts_k
                sync_max += sync_k
                for m in METHODS:
                    pooled[m].extend(pm[m])
                pooled_raw.extend(r)
        title = f"pooled over the default seed and {seeds} more (seed + 1 ... + {seeds})"
        w(
            f"{title}: {len(start_max)} sessions, cycle starts vs truth: max |error| {max(start_max):.2f} ms; "
            f"synchronisation offsets vs truth: max |error| {max(sync_max):.2f} ms\n"
        )
        summary["pooled"] = _table(w, title, pooled, pooled_raw)
        summary["pooled"].update(start_error_ms_max=float(max(start_max)), sync_error_ms_max=float(max(sync_max)))
    return summary


#: the departure kinds of ``pipeline bench signal --program`` (config ``rig.program``), and all at once
DEPARTURES = {
    "plan": {},
    "limits -20 %": {"limits_scale": 0.8},
    "limits +20 %": {"limits_scale": 1.2},
    "cosine blend": {"blend": "cosine"},
    "trapezoid blend": {"blend": "trapezoid"},
    "start delay 0.25 s": {"start_delay": 0.25},
    "period +1 %": {"period_scale": 1.01},
    "period -1 %": {"period_scale": 0.99},
    "clock +100 ppm": {"clock_drift_ppm": 100.0},
    "clock -100 ppm": {"clock_drift_ppm": -100.0},
    "polling gaps": {"gaps": 4},
    "cut mid-cycle": {"cut_mid_cycle": True},
    "all combined": {
        "limits_scale": 0.85,
        "blend": "cosine",
        "start_delay": 0.2,
        "period_scale": 1.008,
        "clock_drift_ppm": 80.0,
        "gaps": 3,
        "cut_mid_cycle": True,
    },
}


def departures(config: dict, kind: dict, seeds: int, root: Path) -> dict:
    """The signal stages' errors on the rig's sessions run with the program departure ``kind``,
    pooled over the default seed and ``seeds`` more."""
    energy, floor, starts, runs, sync, refused = [], [], [], [], [], []
    for k in range(seeds + 1):
        cfg = copy.deepcopy(config)
        cfg["rig"]["seed"] = int(config["rig"]["seed"]) + k
        cfg["rig"]["program"] = {**cfg["rig"].get("program", {}), **kind}
        for session in cfg["rig"]["sessions"]:
            base = root / f"seed{k}"
            simulate_session(cfg, session, base / "raw" / session, base / "truth" / session)
            try:
                result = process_session(cfg, base / "raw" / session, cfg["signal"]["interpolation"])
            except (SegmentError, SyncError) as exc:  # the stages refuse the session: say so, go on
                refused.append(f"{session} (seed + {k}): {str(exc).rsplit('/', 1)[-1]}")
                continue
            cmp = compare_with_truth(result, base / "truth" / session)
            energy.append(cmp["energy"][cmp["energy"].method == "resampled"])
            sig = cfg["signal"]
            floor.append(sampling_floor(result, base / "truth" / session, sig["interpolation"], sig["resample_hz"]))
            starts.append(cmp["starts"])
            runs.append(cmp["runs"])
            sync.append(cmp["sync_error_ms"])
    if not energy:
        return {"refused": refused}
    e, fl, st, rn = pd.concat(energy), pd.concat(floor), pd.concat(starts), pd.concat(runs)
    mean_cycle = e.groupby(["axis"]).rel_error_abs.mean()
    return {
        "max_per_axis": [float(e[e.axis == a].rel_error_abs.abs().max()) for a in (1, 2, 3)],
        "floor_max_per_axis": [float(fl[fl.axis == a].rel_error_abs.abs().max()) for a in (1, 2, 3)],
        "mean_per_axis": [float(mean_cycle.get(a, float("nan"))) for a in (1, 2, 3)],
        "start_ms": float(st.start_error_ms.abs().max()),
        "start_ms_p95": float(st.start_error_ms.abs().quantile(0.95)),
        "period_pct": float(100.0 * rn.period_rel_error.abs().max()),
        "period_bias_pct": float(100.0 * rn.period_rel_error.mean()),
        "sync_ms": float(pd.concat(sync).abs().max()),
        "counted": int(rn.counted.sum()),
        "present": int(rn.present.sum()),
        "incomplete_counted": int(rn.incomplete_counted.sum()),
        "complete_dropped": int(rn.complete_dropped.sum()),
        "refused": refused,
    }


def run_program(
    config_path: str, seeds: int = 0, out=sys.stdout, kinds: list[str] | None = None, lab_sensors: bool = False
) -> dict:
    """Every departure kind of :data:`DEPARTURES` on the rig's sessions: |E| error per axis (max
    over complete cycles and mean), start-of-motion, period and sync errors, cycles counted vs
    present; print a table and return it. ``lab_sensors``: behind the sensors labs have
    (:data:`pipeline.bench.drive.LAB_SENSORS`) instead of the config's."""
    config = load_config(config_path)
    if lab_sensors:
        from .drive import LAB_SENSORS, case_config

        config = case_config(config, {"rig": LAB_SENSORS})
    w = out.write
    sensors = " behind lab sensors (8000-count encoders per 2 ms, 0.1 % current noise)" if lab_sensors else ""
    w(
        f"program departures{sensors}, the rig's sessions ({', '.join(config['rig']['sessions'])}), "
        f"seeds: default + {seeds}; "
        "targets: |E| <= 0.5 % a cycle, <= 0.3 % mean; start <= 10 ms; sync <= 2 ms; period unbiased within 0.01 %\n"
        "  floor: the max |E| error per axis of the true torque and velocity read exactly at the logs' own record\n"
        "  times, interpolated and integrated between the true boundaries (what the sampling alone allows)\n"
    )
    w(
        f"  {'departure':20s} {'max |E| err % (axes 1-3)':>26s} {'floor %':>22s} {'mean E err %':>22s} "
        f"{'start ms':>9s} {'p95':>6s} "
        f"{'period %':>9s} {'bias %':>8s} {'sync ms':>8s} {'counted/present':>16s} {'bad':>5s}\n"
    )
    result = {}
    with tempfile.TemporaryDirectory(prefix="r3energy-bench-program-") as tmp:
        for name, kind in DEPARTURES.items():
            if kinds is not None and name not in kinds:
                continue
            r = departures(config, kind, seeds, Path(tmp) / name.replace(" ", "_"))
            result[name] = r
            if "max_per_axis" not in r:
                w(f"  {name:20s} every session refused: {'; '.join(r['refused'])}\n")
                continue
            mx = " ".join(f"{100 * x:7.3f}" for x in r["max_per_axis"])
            fl = " ".join(f"{100 * x:6.3f}" for x in r["floor_max_per_axis"])
            mn = " ".join(f"{100 * x:+6.3f}" for x in r["mean_per_axis"])
            bad = r["incomplete_counted"] + r["complete_dropped"]
            w(
                f"  {name:20s} {mx:>26s} {fl:>22s} {mn:>22s} {r['start_ms']:9.1f} {r['start_ms_p95']:6.1f} "
                f"{r['period_pct']:9.4f} {r['period_bias_pct']:+8.4f} {r['sync_ms']:8.2f} "
                f"{r['counted']:>7d}/{r['present']:<8d} {bad:5d}\n"
            )
            for line in r["refused"]:
                w(f"    refused: {line}\n")
    return result


def _percent(values, signed: bool = False) -> str:
    return " / ".join(f"{100 * x:+.2f}" if signed else f"{100 * x:.2f}" for x in values) + " %"


def markdown_table(summary: dict) -> str:
    """:func:`run`'s summary as Markdown: per session the start and synchronisation errors, per
    interpolation method (and Eq. 17 on the raw samples) the |E| errors a cycle; pooled over the
    seeds when there were more."""
    from .markdown import table

    sessions = [
        [s, f"{v['start_error_ms_max']:.2f}", f"{v['sync_error_ms_max']:.2f}"]
        for s, v in summary.items()
        if isinstance(v, dict) and "start_error_ms_max" in v and s != "pooled"
    ]
    timing = table(
        [
            "session",
            "start of motion, max |error| [ms] (≤ 10)",
            "synchronisation offset, max |error| [ms] (≤ 2)",
        ],
        sessions,
    )

    def energy(scores):
        rows = [[m, _percent(s["max_per_axis"]), f"{100 * s['mean_abs']:.3f} %"] for m, s in scores["methods"].items()]
        raw = scores["eq17_raw"]
        rows.append(["Eq. 17 on the raw samples", _percent(raw["max_per_axis"]), f"{100 * raw['mean_abs']:.3f} %"])
        return table(["interpolation", "|E| a cycle: max |error|, axes 1 / 2 / 3 (≤ 0.5 %)", "mean |error|"], rows)

    text = timing + "\n\nOn these sessions' cycles:\n\n" + energy(summary)
    if "pooled" in summary:
        p = summary["pooled"]
        text += (
            f"\n\nPooled over the default seed and the more: start of motion within {p['start_error_ms_max']:.2f} ms, "
            f"synchronisation within {p['sync_error_ms_max']:.2f} ms;\n\n" + energy(p)
        )
    return text


def program_markdown_table(result: dict) -> str:
    """:func:`run_program`'s result as Markdown: a row per departure kind."""
    from .markdown import table

    rows = []
    for name, r in result.items():
        if "max_per_axis" not in r:
            rows.append([name, "every session refused: " + "; ".join(r["refused"])] + [""] * 7)
            continue
        rows.append(
            [
                name,
                _percent(r["max_per_axis"]),
                _percent(r["floor_max_per_axis"]),
                _percent(r["mean_per_axis"], signed=True),
                f"{r['start_ms']:.1f} / {r['start_ms_p95']:.1f}",
                f"{r['period_pct']:.4f} / {r['period_bias_pct']:+.4f}",
                f"{r['sync_ms']:.2f}",
                f"{r['counted']} / {r['present']}",
                str(r["incomplete_counted"] + r["complete_dropped"] + len(r["refused"])),
            ]
        )
    header = [
        "departure",
        "|E| a cycle: max |error|, axes 1 / 2 / 3 (≤ 0.5 %)",
        "sampling floor",
        "mean error over the cycles (≤ 0.3 %)",
        "start of motion: max / p95 |error| [ms] (≤ 10)",
        "period: max |error| / bias [%]",
        "sync max |error| [ms] (≤ 2)",
        "cycles counted / complete in the logs",
        "miscounted cycles or refused sessions",
    ]
    return table(header, rows)

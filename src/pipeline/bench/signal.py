"""``pipeline bench signal``: the signal stages against the simulated sessions' ground truth.

For every simulated session under ``{data}/raw`` with a truth under ``{data}/truth``: the
absolute energy error per axis and cycle for each interpolation method and for the paper's
Eq. 17 on the raw samples, the cycle-boundary errors and the synchronisation offset errors.
"""

from __future__ import annotations

import sys
from pathlib import Path

import pandas as pd

from ..config import load_config
from ..signals.accuracy import compare_with_truth, process_session
from ..signals.resample import METHODS


def run(config_path: str, data: str, out=sys.stdout) -> dict:
    config = load_config(config_path)
    data = Path(data)
    sessions = [s for s in config["rig"]["sessions"] if (data / "raw" / s).exists() and (data / "truth" / s).exists()]
    if not sessions:
        raise SystemExit(f"pipeline bench signal: no simulated session with a truth under {data}; run `snakemake --cores 2` first")
    w = out.write
    summary = {}
    per_method = {m: [] for m in METHODS}
    raw_errors = []
    for session in sessions:
        for method in METHODS:
            res = process_session(config, data / "raw" / session, method)
            cmp = compare_with_truth(res, data / "truth" / session)
            e = cmp["energy"]
            per_method[method].append(e[e.method == "resampled"].assign(session=session))
            if method == METHODS[0]:
                raw_errors.append(e[e.method == "eq17_raw"].assign(session=session))
                starts, sync = cmp["starts"], cmp["sync_error_ms"]
                w(f"{session}: cycle starts vs truth: max |error| {starts.start_error_ms.abs().max():.2f} ms "
                  f"(mean {starts.start_error_ms.mean():+.2f} ms, target <= 10 ms); synchronisation offsets vs truth: "
                  f"max |error| {sync.abs().max():.2f} ms (target <= 2 ms)\n")
                summary[session] = {"start_error_ms_max": float(starts.start_error_ms.abs().max()),
                                    "sync_error_ms_max": float(sync.abs().max())}
    w("absolute energy per axis and cycle, relative error against the truth (max |error| / mean / standard deviation "
      "over the cycles), target <= 0.5 %:\n")
    w(f"  {'method':12s}" + "".join(f"{'axis ' + str(a):>31s}" for a in (1, 2, 3)) + f"{'all':>12s}\n")

    def line(name, frames):
        e = pd.concat(frames)
        cells = []
        for a in (1, 2, 3):
            x = e[e.axis == a].rel_error_abs
            cells.append(f"{100 * x.abs().max():9.3f}% / {100 * x.mean():+7.3f}% / {100 * x.std():6.3f}%")
        w(f"  {name:12s}" + "".join(f"{c:>31s}" for c in cells) + f"{100 * e.rel_error_abs.abs().max():11.3f}%\n")
        return float(e.rel_error_abs.abs().max()), float(e.rel_error_abs.abs().mean())

    scores = {m: line(m, per_method[m]) for m in METHODS}
    raw = line("eq17_raw", raw_errors)
    best = min(METHODS, key=lambda m: scores[m][1])
    w(f"least mean |error|: {best} ({100 * scores[best][1]:.3f} %); the config uses {config['signal']['interpolation']}\n")
    summary.update({"methods": scores, "eq17_raw": raw, "best": best})
    return summary

"""The identification program on a family of random robots of another generator (the figures of
docs/excitation.md): ``.venv/bin/python tests/excitation_family.py SEED ... [--drift D]
[--jitter S] [--spreads]`` prints one JSON line per robot
(:func:`test_excitation_other_generator.excitation_case`): whether the design kept its limits, the
motor torque's rms and peak under the robot's *true* losses in shares of N Kt I_cont, how many of
the 12 torque losses each motion identifies and holds, the program's interval width over the
task's, and each motion's interval widths over the design's predicted ones. ``--drift`` and
``--jitter`` set the generator's friction drift per cycle and its timing jitter [s] (defaults:
the generator's 0.03 and 0.004): what the ratios owe to them. ``--spreads``
adds, per loss (axis-major, the order of ``ratios``), which of identify's two spreads is the larger
for each motion: the cycles' scatter (the bootstrap) or the misfit every cycle shares (the block
sandwich), read by wrapping ``pipeline.analysis.identify._spread``: a diagnostic, not a contract."""

from __future__ import annotations

import argparse
import json
import sys
import tempfile
from pathlib import Path

import numpy as np

sys.path.insert(0, str(Path(__file__).parent))
from test_excitation_other_generator import excitation_case  # noqa: E402

from pipeline.io.config import load_config  # noqa: E402


def summary(r: dict) -> dict:
    """One robot's line."""
    p, t = r["program"], r["task"]
    axes = r["case"]["axes"]
    continuous = axes["gear_ratio"] * axes["torque_constant"] * axes["continuous_current"]
    both = p.identifiable & t.identifiable & (t.width > 0)
    table = r["design"].table.set_index(["axis", "parameter"])
    predicted = {  # the design's predicted width (twice the half-width) of each of identify's rows
        name: 2 * table.loc[list(zip(r[name].axis, r[name].parameter, strict=True)), f"half_width_{name}"].to_numpy()
        for name in ("program", "task")
    }
    ratio = (p.width / t.width)[both]
    return {
        "seed": r["case"]["seed"],
        "within_limits": bool(r["design"].design.feasible),
        "rms_share": np.round(np.sqrt(np.mean(r["tau"] ** 2, 0)) / continuous, 3).tolist(),
        "peak_ratio": np.round(np.abs(r["tau"]).max(0) / continuous, 3).tolist(),
        "program_identified": int(p.identifiable.sum()),
        "program_held": int(p.held.sum()),
        "task_identified": int(t.identifiable.sum()),
        "task_held": int(t.held.sum()),
        "ratio_median": float(np.median(ratio)) if len(ratio) else None,
        "ratio_at_most_a_third": int((ratio <= 1 / 3).sum()),
        "pairs": int(len(ratio)),
        "ratios": np.round((p.width / t.width).to_numpy(float), 3).tolist(),
        **{
            f"{name}_width_over_predicted": np.round(r[name].width.to_numpy(float) / predicted[name], 2).tolist()
            for name in ("program", "task")
        },
    }


class SpreadLog:
    """Wraps identify's spread of each fitted axis: per call whether the block sandwich's standard
    deviation exceeds the bootstrap's, for each of the four losses (the task's calls come first)."""

    def __init__(self):
        from pipeline.analysis import identify

        self.module, self.calls = identify, []
        self._spread = identify._spread
        identify._spread = self

    def __call__(self, moments, free, p, axis, phase, separable):
        draws, spread, t = self._spread(moments, free, p, axis, phase, separable)
        g = moments.cycles
        cycles = draws.std(axis=0, ddof=1) * np.sqrt(g / (g - 1))
        blocks, _ = self.module.block_spread(moments, p, free, phase)
        self.calls.append([bool(b > c) for b, c in zip(blocks, cycles, strict=True)])
        return draws, spread, t

    def take(self) -> dict:
        calls, self.calls = self.calls, []
        half = len(calls) // 2
        task, program = sum(calls[:half], []), sum(calls[half:], [])  # both motions fit every axis
        return {"task_shared_misfit_larger": task, "program_shared_misfit_larger": program}


def main(argv: list[str]) -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("seeds", nargs="+", type=int)
    parser.add_argument("--drift", type=float, help="the generator's friction drift per cycle (0.03)")
    parser.add_argument("--jitter", type=float, help="the generator's timing jitter of a cycle's joints [s] (0.004)")
    parser.add_argument("--spreads", action="store_true", help="which spread is the larger, per loss")
    args = parser.parse_args(argv)
    variation = {k: v for k, v in (("drift", args.drift), ("jitter_s", args.jitter)) if v is not None}
    log = SpreadLog() if args.spreads else None
    config = load_config()
    for seed in args.seeds:
        with tempfile.TemporaryDirectory() as tmp:
            line = summary(excitation_case(config, seed, Path(tmp), **variation))
        print(json.dumps(line | (log.take() if log else {})), flush=True)


if __name__ == "__main__":
    main(sys.argv[1:])

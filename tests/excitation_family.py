"""The identification program on a family of random robots of another generator (the figures of
docs/excitation.md): ``.venv/bin/python tests/excitation_family.py SEED ...`` prints one JSON line
per robot (:func:`test_excitation_other_generator.excitation_case`): whether the design kept its
limits, the motor torque's rms and peak under the robot's *true* losses in shares of N Kt I_cont,
how many of the 12 torque losses each motion identifies and holds, and the program's interval
width over the task's."""

from __future__ import annotations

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
    }


if __name__ == "__main__":
    config = load_config()
    for seed in (int(s) for s in sys.argv[1:]):
        with tempfile.TemporaryDirectory() as tmp:
            print(json.dumps(summary(excitation_case(config, seed, Path(tmp)))), flush=True)

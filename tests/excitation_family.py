"""The identification program on a family of random robots of another generator (the figures of
docs/excitation.md): ``.venv/bin/python tests/excitation_family.py SEED ... [--drift D]
[--jitter S] [--spreads] [--noise] [--keep DIR | --reuse DIR]`` prints one JSON line per robot
(:func:`test_excitation_other_generator.excitation_case`): whether the design kept its limits, the
motor torque's rms and peak under the robot's *true* losses in shares of N Kt I_cont, how many of
the 12 torque losses each motion identifies and holds, the program's interval width over the
task's, and each motion's interval widths over the design's predicted ones. ``--drift`` and
``--jitter`` set the generator's friction drift per cycle and its timing jitter [s] (defaults:
the generator's 0.03 and 0.004): what the ratios owe to them. ``--spreads``
adds, per loss (axis-major, the order of ``ratios``), which of identify's two spreads is the larger
for each motion: the cycles' scatter (the bootstrap) or the misfit every cycle shares (the block
sandwich). ``--noise`` adds, per motion and axis, the noise identify's regressors carry of the
velocity reading beside the design's model of it. Both read identify's fits by wrapping
``pipeline.analysis.identify._spread``: a diagnostic, not a contract.

``--keep DIR`` keeps each robot's sessions, program and design in ``DIR/SEED``; ``--reuse DIR``
identifies the kept sessions again with the tree's code instead of making them (the design and the
rig's runs are most of a robot's minutes): a change to ``identify`` compared on the same data."""

from __future__ import annotations

import argparse
import json
import pickle
import sys
import tempfile
from pathlib import Path

import numpy as np

sys.path.insert(0, str(Path(__file__).parent))
import program_generator as pg  # noqa: E402
from test_excitation_other_generator import both_identified, excitation_case  # noqa: E402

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


class FitLog:
    """Wraps identify's spread of each fitted axis, keeping what the fit saw and, with ``spreads``,
    whether the block sandwich's standard deviation exceeds the cycles' (the bootstrap's), for each
    of the four losses (the task's calls come first, then the program's: both fit every axis)."""

    def __init__(self, spreads: bool):
        from pipeline.analysis import identify

        self.module, self.spreads, self.calls = identify, spreads, []
        self._spread = identify._spread
        identify._spread = self

    def __call__(self, moments, free, p, axis, phase, separable):
        draws, spread, t = self._spread(moments, free, p, axis, phase, separable)
        larger = None
        if self.spreads:
            g = moments.cycles
            cycles = draws.std(axis=0, ddof=1) * np.sqrt(g / (g - 1))
            blocks, _ = self.module.block_spread(moments, p, free, phase)
            larger = [bool(b > c) for b, c in zip(blocks, cycles, strict=True)]
        self.calls.append((moments, larger))
        return draws, spread, t

    def take(self) -> list:
        calls, self.calls = self.calls, []
        return calls


def spreads(calls: list) -> dict:
    """The task's and the program's losses whose block sandwich is the larger spread."""
    larger = [c[1] for c in calls]
    half = len(larger) // 2
    return {"task_shared_misfit_larger": sum(larger[:half], []), "program_shared_misfit_larger": sum(larger[half:], [])}


def noise(r: dict, config: dict, calls: list) -> dict:
    """Per motion and axis, the noise identify's regressors carry (a cycle's measured theta'' and
    tau_rb against the other cycles' mean, its instruments, scaled to one cycle's) beside the
    design's model of it: ``Reading.acceleration_sd``, and M(q) times it on the motion's fast
    samples (:func:`pipeline.analysis.excitation.regressor_variance`'s inertia part)."""
    from pipeline.analysis.identification_program import reading_of
    from pipeline.analysis.iv_fit import MIN_SPEED_SHARE
    from pipeline.io.session import AxisSpec
    from pipeline.model import Robot
    from pipeline.model.dynamics import mass_matrix

    case, axes = r["case"], r["case"]["axes"]
    specs = [
        AxisSpec(
            float(axes["gear_ratio"][j]),
            int(axes["encoder_counts_per_rev"]),
            float(axes["torque_constant"][j]),
            float(axes["continuous_current"][j]),
        )
        for j in range(3)
    ]
    signal = config["signal"]
    sd = reading_of(config["excitation"], specs, signal["resample_hz"], signal["interpolation"]).acceleration_sd
    robot = Robot.from_config(pg.robot_config(config["robot"], case))
    t = np.linspace(0.0, pg.CYCLE, 901)
    motions = {"task": pg.task_like_motion(case["seed"], case)(t), "program": (r["q"][::10], r["qd"][::10])}
    out = {"model_qdd_sd": np.round(sd, 3).tolist()}
    for k, name in enumerate(("task", "program")):
        q, qd = motions[name][:2]
        inertia = np.sum((mass_matrix(robot, q) * sd) ** 2, axis=-1)  # (n, 3)
        fast = np.abs(qd) >= MIN_SPEED_SHARE * np.abs(qd).max(axis=0)  # identify's fast samples
        out[f"{name}_model_tau_rb_sd"] = [round(float(np.sqrt(inertia[fast[:, j], j].mean())), 3) for j in range(3)]
        measured_qdd, measured_tau = [], []
        for m, _ in calls[3 * k : 3 * k + 3]:
            scale = np.sqrt((m.cycles - 1) / m.cycles)  # the instruments' own noise: a mean of the other cycles
            if m.Z.shape[1] != 6:  # a column no other cycle fills: no instrument to compare with
                measured_qdd.append(None), measured_tau.append(None)
                continue
            d = m.X - m.Z
            measured_qdd.append(round(float(scale * np.sqrt(np.mean((d[:, 1] + d[:, 3]) ** 2))), 3))
            measured_tau.append(round(float(scale * np.sqrt(np.mean((d[:, 0] + d[:, 2]) ** 2))), 3))
        out[f"{name}_measured_qdd_sd"], out[f"{name}_measured_tau_rb_sd"] = measured_qdd, measured_tau
    return out


#: what --keep writes beside the sessions, and --reuse reads
KEPT = "case.pickle"


def keep(r: dict, root: Path) -> None:
    """Everything of a robot's case but the two identifications, beside its sessions in ``root``."""
    (root / KEPT).write_bytes(pickle.dumps({k: v for k, v in r.items() if k not in ("task", "program")}))


def identified_again(root: Path) -> dict:
    """The case kept in ``root`` (:func:`keep`), its two sessions identified again."""
    r = pickle.loads((root / KEPT).read_bytes())
    return r | both_identified(r["config"], root, r["truths"])


def main(argv: list[str]) -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("seeds", nargs="+", type=int)
    parser.add_argument("--drift", type=float, help="the generator's friction drift per cycle (0.03)")
    parser.add_argument("--jitter", type=float, help="the generator's timing jitter of a cycle's joints [s] (0.004)")
    parser.add_argument("--spreads", action="store_true", help="which spread is the larger, per loss")
    parser.add_argument("--noise", action="store_true", help="the regressors' noise, measured and modelled")
    kept = parser.add_mutually_exclusive_group()
    kept.add_argument("--keep", type=Path, metavar="DIR", help="keep each robot's sessions in DIR/SEED")
    kept.add_argument("--reuse", type=Path, metavar="DIR", help="identify the sessions kept in DIR/SEED again")
    args = parser.parse_args(argv)
    if args.reuse and (args.drift is not None or args.jitter is not None):
        parser.error("--drift and --jitter make sessions: --reuse identifies the kept ones as they are")
    for seed in args.seeds:  # a robot kept before is not overwritten; one not kept cannot be reused
        if args.keep and (args.keep / str(seed)).exists():
            parser.error(f"{args.keep / str(seed)} exists: keep robot {seed} in another folder")
        if args.reuse and not (args.reuse / str(seed) / KEPT).is_file():
            parser.error(f"{args.reuse / str(seed) / KEPT} is missing: keep robot {seed} first (--keep)")
    variation = {k: v for k, v in (("drift", args.drift), ("jitter_s", args.jitter)) if v is not None}
    log = FitLog(args.spreads) if args.spreads or args.noise else None
    config = load_config()
    for seed in args.seeds:
        if args.reuse:
            r = identified_again(args.reuse / str(seed))
        elif args.keep:
            (args.keep / str(seed)).mkdir(parents=True)
            r = excitation_case(config, seed, args.keep / str(seed), **variation)
            keep(r, args.keep / str(seed))
        else:
            with tempfile.TemporaryDirectory() as tmp:
                r = excitation_case(config, seed, Path(tmp), **variation)
        line, calls = summary(r), log.take() if log else []
        line |= spreads(calls) if args.spreads else {}
        line |= noise(r, config, calls) if args.noise else {}
        print(json.dumps(line), flush=True)


if __name__ == "__main__":
    main(sys.argv[1:])

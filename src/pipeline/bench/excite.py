"""``pipeline bench excite``: the losses identified from a designed identification program
against those from the task's own motion, on the rig behind the sensors labs have.

Per case (a rig session's architecture and task, and a draw of the rig's losses: factors on the
config's ``rig.axes``), behind :data:`pipeline.bench.drive.LAB_SENSORS` (8000-count encoders read
per 2 ms, 0.1 % current noise):

1. the rig runs the task (``rig.sessions``) and the session is identified
   (:func:`pipeline.bench.drive.session_result`);
2. ``pipeline excite``'s design (:func:`pipeline.analysis.identification_program.design_for_session`,
   around the prior losses, not the rig's, on the config's ``excitation`` section) is written as
   a ``joint_file`` trajectory; its runs hold as many of its cycles as fit in the task's runs, so
   that both have the same measurement time;
3. the rig runs that program on the same robot with the same losses, and it is identified the same way.

Compared with the truth (:func:`pipeline.bench.drive.true_values`): how many of the four torque
parameters per axis each motion identifies, how many intervals hold the truth, and the ratio of
the program's interval width to the task's where both identify it; and what each motion's losses
make of the drive measure's optimum on the task (:mod:`pipeline.bench.excite_saving`): its saving
against the session's architecture, the interval of that saving, and whether it holds the saving
the rig's true losses give the same two architectures.
"""

from __future__ import annotations

import sys
import tempfile
from pathlib import Path

import numpy as np
import pandas as pd

from ..analysis.identification_program import design_for_session
from ..io.config import load_config
from ..io.session import read_session
from ..model.drive import PARAMETERS
from ..rig.simulate import simulate_session
from .drive import LAB_SENSORS, against_truth, case_config, session_result, true_train, true_values
from .excite_saving import (
    drive_energy,
    link_optima,
    optimum_saving,
    saving_summary,
    true_savings,
    truth_optimum,
)

#: the rig's losses of the bench's cases: factors on the config's ``rig.axes`` (as bench drive's)
LOSSES = {
    "config": {},
    "changed": {"rotor_inertia": 2.0, "coulomb_friction": 1.6, "viscous_friction": 0.5, "gear_efficiency": 0.85},
    "light": {"rotor_inertia": 0.5, "coulomb_friction": 0.6, "viscous_friction": 2.0, "gear_efficiency": 0.95},
}
#: the target: every torque loss identified, intervals holding the truth, a third of the width
TARGET_COVERAGE = 0.9
TARGET_RATIO = 1.0 / 3.0


def _rows(motion: str, drive: pd.DataFrame, truth: dict) -> list[dict]:
    """The four torque losses of a drive table against the truth (:func:`pipeline.bench.drive.
    against_truth`), each with its interval's width."""
    torque = drive[drive.parameter.isin(PARAMETERS)]
    return [{"motion": motion, **r, "width": r["ci_high"] - r["ci_low"]} for r in against_truth(torque, truth)]


def run_case(config: dict, session: str, losses: dict, root: Path, seed: int | None = None) -> dict:
    """One rig session under one loss draw: ``rows``, the identified losses of each motion (task,
    program) against the truth, and ``savings``, each motion's drive optimum on the task
    (:func:`pipeline.bench.excite_saving.optimum_saving`)."""
    cfg = case_config(config, {**losses, "rig": LAB_SENSORS})
    simulate_session(cfg, session, root / "raw" / session, root / "truth" / session)
    task = session_result(cfg, root / "raw" / session, root / "truth" / session)
    spec = cfg["rig"]["sessions"][session]
    task_cycle = float(cfg["trajectories"][spec["trajectory"]]["cycle"])
    made = design_for_session(cfg, read_session(root / "raw" / session), seed=seed)
    cycle = made.design.program.cycle
    program_file = root / f"{session}_program.csv"
    program_file.write_text(made.design.program.table().to_csv(index=False, float_format="%.9f"))
    name = f"{session}_excitation"
    cfg["trajectories"][name] = {
        "kind": "joint_file",
        "file": str(program_file),
        "cycle": cycle,
        "reference_alpha": list(spec["alpha"]),
        "samples": 300,
    }
    cfg["rig"]["sessions"][name] = {"alpha": list(spec["alpha"]), "trajectory": name}
    # the same measurement time: as many of the program's cycles as fit in the task's
    task_cycles = int(cfg["rig"]["cycles_per_run"])
    cfg["rig"]["cycles_per_run"] = max(1, int(round(task_cycles * task_cycle / cycle)))
    simulate_session(cfg, name, root / "raw" / name, root / "truth" / name)
    program = session_result(cfg, root / "raw" / name, root / "truth" / name)
    rows, savings, truths = [], [], []
    speed, de_seed = cfg["drive"]["coulomb_speed"], int(cfg["sweep"]["de"]["seed"])
    for motion, result in (("task", task), ("program", program)):
        rows += _rows(motion, result["drive"], true_values(cfg["rig"]["axes"], result["scale"]))
        truths.append(true_train(cfg["rig"]["axes"], result["scale"], result["drive"], speed))
    measure = drive_energy(cfg, spec["trajectory"], truths[0])  # the task's path, planned once
    starts = link_optima(measure, cfg["sweep"])  # the drive searches' warm starts, as the sweep's
    for (motion, result), t in zip((("task", task), ("program", program)), truths, strict=True):
        saving = optimum_saving(measure, cfg, result["drive"], spec["alpha"], t, de_seed, starts)
        savings.append({"motion": motion, **saving})
    # the best the truth allows: the most that any optimum found (each motion's, the truth's own) saves
    candidates = [(s["alpha1"], s["alpha2"]) for s in savings]
    candidates += [truth_optimum(measure.with_drive(t), cfg["sweep"], de_seed, starts) for t in truths]
    for s, t in zip(savings, truths, strict=True):
        s["best_true_saving"] = float(np.nanmax(true_savings(measure.with_drive(t), spec["alpha"], candidates)))
    return {"rows": pd.DataFrame(rows).assign(feasible=made.design.feasible), "savings": pd.DataFrame(savings)}


def summary(rows: pd.DataFrame) -> dict:
    """Per motion: identified of all, intervals holding the truth of those identified, and the
    program's width over the task's where both identify a parameter (median, and how many at most
    :data:`TARGET_RATIO`)."""
    out = {}
    for motion, g in rows.groupby("motion"):
        ident = g[g.identifiable]
        out[motion] = {
            "values": len(g),
            "identified": len(ident),
            "hold": int(ident.inside.astype(bool).sum()),
            "zero_width": int((ident.width <= 0).sum()),
        }
    key = ["case", "axis", "parameter"]
    both = rows[rows.motion == "task"].merge(rows[rows.motion == "program"], on=key, suffixes=("_task", "_program"))
    both = both[both.identifiable_task & both.identifiable_program & (both.width_task > 0)]
    ratio = both.width_program / both.width_task
    out["ratio"] = {
        "pairs": len(ratio),
        "median": float(ratio.median()) if len(ratio) else float("nan"),
        "within_target": int((ratio <= TARGET_RATIO).sum()),
        "per_parameter": {p: float(r.median()) for p, r in ratio.groupby(both.parameter)},
    }
    return out


def run(config_path: str, out=sys.stdout, sessions: list[str] | None = None, losses: list[str] | None = None) -> dict:
    """Every rig session (or ``sessions``) under every loss draw of :data:`LOSSES` (or ``losses``):
    the rows, printed per case, and :func:`summary`."""
    config = load_config(config_path)
    sessions = list(config["rig"]["sessions"]) if sessions is None else sessions
    w = out.write
    frames, saving_frames = [], []
    with tempfile.TemporaryDirectory(prefix="r3energy-bench-excite-") as tmp:
        for loss in losses or list(LOSSES):
            for session in sessions:
                case = f"{session} / {loss}"
                made = run_case(config, session, LOSSES[loss], Path(tmp) / f"{session}-{loss}")
                rows, savings = made["rows"].assign(case=case), made["savings"].assign(case=case)
                frames.append(rows)
                saving_frames.append(savings)
                for (motion, g), s in zip(rows.groupby("motion", sort=False), savings.itertuples(), strict=True):
                    ident = g[g.identifiable]
                    w(
                        f"{case}: {motion}: {len(ident)} of {len(g)} identified, "
                        f"{int(ident.inside.astype(bool).sum())} hold the truth; drive optimum "
                        f"({s.alpha1:.3f}, {s.alpha2:.3f}) saves {s.saving:.2f} % [{s.saving_low:.2f}, "
                        f"{s.saving_high:.2f}], truly {s.true_saving:.2f} % (the best: {s.best_true_saving:.2f} %)\n"
                    )
    rows, savings = pd.concat(frames, ignore_index=True), pd.concat(saving_frames, ignore_index=True)
    return {"rows": rows, "savings": savings, "summary": {**summary(rows), "saving": saving_summary(savings)}}


def markdown_table(results: dict) -> str:
    """:func:`run`'s results as Markdown: per motion what is identified and held, and the width ratio."""
    from .markdown import table

    s = results["summary"]
    lines = []
    for motion in ("task", "program"):
        m = s[motion]
        hold = 100 * m["hold"] / max(m["identified"], 1)
        lines.append(
            [
                motion,
                f"{m['identified']} of {m['values']}",
                f"{m['hold']} of {m['identified']} ({hold:.0f} %)",
                str(m["zero_width"]),
            ]
        )
    head = ["motion", "torque losses identified", "intervals holding the truth", "zero-width intervals"]
    r = s["ratio"]
    per = ", ".join(f"{p} {v:.2f}" for p, v in r["per_parameter"].items())
    saving = s["saving"]
    saving_lines = [
        [
            motion,
            f"{saving[motion]['hold']} of {saving[motion]['cases']}",
            f"{saving[motion]['median_width']:.2f}",
            f"{saving[motion]['median_left']:.2f} / {saving[motion]['largest_left']:.2f}",
        ]
        for motion in ("task", "program")
    ]
    saving_head = [
        "motion",
        "saving intervals holding the true saving",
        "median width [points of %]",
        "true saving left to the best, median / largest [points]",
    ]
    return (
        table(head, lines)
        + f"\n\nWidth of the program's interval over the task's, where both identify the loss: median "
        f"{r['median']:.2f} over {r['pairs']} ({per}); at most 1/3 in {r['within_target']} of {r['pairs']} "
        f"(target: all, and every loss identified with >= {100 * TARGET_COVERAGE:.0f} % holding the truth)."
        + "\n\nThe drive measure's optimum on the task with each motion's losses: its saving against the "
        "session's architecture, its 95 % interval, and the saving the rig's true losses give the same two; "
        "the best is the most that any optimum found (either motion's, the true losses' own) truly saves:\n\n"
        + table(saving_head, saving_lines)
        + f"\n\nThe program's saving interval over the task's: median {saving['ratio']['median']:.2f} "
        f"over {saving['ratio']['cases']} cases."
    )

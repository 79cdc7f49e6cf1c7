"""File-to-file functions of the model, validate and sweep stages (what the CLI and rules call)."""

from __future__ import annotations

import json
import sys
import time
from pathlib import Path

import numpy as np
import pandas as pd

from .analytic import column_units, model_curves, planned_motion
from .model import Robot
from .parquet import write_parquet
from .session import read_session
from .sweep import ComputedEnergy, landscape, octant_cells, percentage_difference, search
from .trajectory import build_trajectory
from .validation import validate


def session_robot(config: dict, session_dir: str) -> tuple[Robot, object]:
    session = read_session(session_dir)
    return Robot.from_config(session.robot_config(config["robot"])), session


def model_stage(config: dict, session_dir: str, out: str) -> None:
    robot, session = session_robot(config, session_dir)
    session.check_trajectory(config)
    step = 1.0 / config["signal"]["resample_hz"]
    phase, q, qd, qdd = planned_motion(config, robot, session.trajectory, step)
    curves = model_curves(robot, phase, q, qd, qdd)
    write_parquet(curves, out, "model", {"session": session.name, "trajectory": session.trajectory,
                                         "alpha": list(session.alpha), "step_s": step}, column_units(curves))


def validate_stage(model: str, synced: str, power: str, out: str) -> None:
    table = validate(pd.read_parquet(model), pd.read_parquet(synced), pd.read_parquet(power))
    write_parquet(table, out, "validate", {}, {})


def sweep_stage(config: dict, trajectory: str, landscape_out: str, de_out: str, timing_out: str | None = None,
                log=sys.stderr) -> None:
    """Landscape, DE over the domain and from each cell, Table VI comparison for one trajectory."""
    sw = config["sweep"]
    robot = Robot.from_config(config["robot"])
    traj = build_trajectory(trajectory, config["trajectories"][trajectory], robot)
    energy = ComputedEnergy(robot, traj, sw["objective"], config["path"]["max_step"], config["path"]["min_condition"])
    t0 = time.perf_counter()
    a1, a2, ev = landscape(energy, sw["alpha1"], sw["alpha2"], tuple(sw["grid"]))
    grid_s = time.perf_counter() - t0
    A1, A2 = np.meshgrid(a1, a2, indexing="ij")
    land = pd.DataFrame({"alpha1": A1.ravel(), "alpha2": A2.ravel(), "energy": ev.energy.ravel(),
                         "branch": ev.branch.ravel(), "feasible": ev.feasible.ravel()})
    for i in range(3):
        land[f"energy_abs_{i + 1}"] = ev.per_axis[..., i].ravel()
    rng_root = np.random.SeedSequence(int(sw["de"]["seed"]))
    starts = [("domain", tuple(sw["alpha1"]), tuple(sw["alpha2"]))] + octant_cells(sw["alpha1"], sw["alpha2"], int(sw["cells"]))
    results = []

    def progress(msg):
        print(msg, file=log)

    for k, (name, b1, b2) in enumerate(starts):
        rng = np.random.default_rng(rng_root.spawn(len(starts))[k])
        res = search(energy, (b1, b2), sw["de"], rng, start=name, progress=progress)
        results.append(res)
        print(f"{name}: optimum alpha = ({res.alpha1:.5f}, {res.alpha2:.5f}), energy {res.energy:.6g} J, "
              f"branch {res.branch}, {res.generations} generations, {res.seconds:.3f} s", file=log)
    timing = {"grid_seconds": grid_s, "de_seconds": {r.start: r.seconds for r in results}}
    de = pd.DataFrame([{**{k: v for k, v in vars(r).items() if k not in ("bounds", "seconds")},
                        "alpha1_lo": r.bounds[0][0], "alpha1_hi": r.bounds[0][1],
                        "alpha2_lo": r.bounds[1][0], "alpha2_hi": r.bounds[1][1]} for r in results])
    # Table VI: two fixed architectures
    fixed = sw["compare"]
    ea = energy(*fixed[0])
    eb = energy(*fixed[1])
    meta = {"trajectory": trajectory, "objective": sw["objective"],
            "compare": {"alpha_a": fixed[0], "alpha_b": fixed[1], "energy_a": float(ea.energy), "energy_b": float(eb.energy),
                        "percent_difference": percentage_difference(float(ea.energy), float(eb.energy))}}
    print("Table VI: " + json.dumps(meta["compare"]), file=log)
    write_parquet(land, landscape_out, "sweep", meta, {"alpha1": "rad", "alpha2": "rad", "energy": "J"})
    write_parquet(de, de_out, "sweep", meta, {"alpha1": "rad", "alpha2": "rad", "energy": "J"})
    # wall-clock times vary from run to run: kept out of the Parquet files (same config, same bytes)
    if timing_out is not None:
        Path(timing_out).write_text(json.dumps(timing, indent=1, sort_keys=True) + "\n")

"""``pipeline bench drive``: the identified drive-train losses against the rig's true ones, and the
drive model's prediction of the measured energy, on the rig's sessions with its default losses and
with others (the result must follow the data, not the defaults).

Per case (:data:`CASES`: the rig's ``axes`` changed, or its sensors: :data:`LAB_SENSORS`) every
session of ``rig.sessions`` is simulated and run through the signal stages in memory
(:func:`pipeline.signals.accuracy.process_session`), identified
(:func:`pipeline.analysis.identify.identify`) and validated with the losses identified on the
*other* sessions (leave one session out). The true joint-side values are N^2 Jm, N Tc, N^2 B and
eta of the rig's config and the plant's Coulomb smoothing speed over N; the friction drifts from
cycle to cycle on the rig, so Tc and B are compared with their mean over the cycles the
identification used (the truth's ``friction_scale``).
"""

from __future__ import annotations

import copy
import sys
import tempfile
from pathlib import Path

import numpy as np
import pandas as pd

from ..analysis.curves import model_curves
from ..analysis.identify import identify
from ..analysis.measured_motion import measured_curves
from ..analysis.pooled_losses import drive_values, pooled
from ..analysis.validation import band_draws, experiment, validate
from ..io.config import load_config
from ..model import Robot
from ..model.drive import DriveTrain
from ..motion.planned import needs_robot, planned_motion
from ..rig.plant import COULOMB_SPEED as RIG_COULOMB_SPEED
from ..rig.simulate import simulate_session
from ..signals.accuracy import process_session

#: the sensors labs have: the SM motors' standard 2000-line encoders (8000 counts a revolution)
#: read as a count difference per 2 ms servo period (a joint velocity step of 2 pi / (8000 N
#: 0.002 s): 0.039 rad/s at N = 10), and a current reading with 0.1 % of the continuous current noise
LAB_SENSORS = {
    "axes": {"encoder_counts_per_rev": [8000, 8000, 8000]},
    "controller": {"velocity_window": 2},
    "noise": {"torque_percent": 0.1},
}

#: the rig's drive trains of the bench: its config's, none, and others (factors on the config's
#: ``rig.axes``), and the config's behind the sensors labs have (``rig`` settings replaced)
CASES = {
    "config": {},
    "zero losses": {"rotor_inertia": 0.0, "coulomb_friction": 0.0, "viscous_friction": 0.0, "gear_efficiency": None},
    "changed": {"rotor_inertia": 2.0, "coulomb_friction": 1.6, "viscous_friction": 0.5, "gear_efficiency": 0.85},
    # other gears: every joint-side loss and the friction's smoothing speed move with N
    "other gears": {"gear_ratio": 1.5},
    "lab sensors": {"rig": LAB_SENSORS},
}


#: the validation rows the bench keeps: the leave-one-out prediction on the plan and on the measured
#: motion, the session's own losses (a fit) and the floor (the true losses at the others' friction)
MODELS = ("drive", "drive_measured", "own_losses", "floor")


def rig_axes(config: dict, case: dict) -> dict:
    """The rig's ``axes`` of a case: each named loss times its factor; efficiency set (None: 1)."""
    axes = copy.deepcopy(config["rig"]["axes"])
    for key, factor in case.items():
        if key == "rig":
            continue
        if key == "gear_efficiency":
            axes[key] = [1.0 if factor is None else float(factor)] * 3
        else:
            axes[key] = [float(v) * factor for v in axes[key]]
    return axes


def case_config(config: dict, case: dict) -> dict:
    """The config of a case: its ``rig.axes`` (:func:`rig_axes`), then its ``rig`` settings in
    place of the config's (a section's named keys replaced, the others kept)."""
    cfg = copy.deepcopy(config)
    cfg["rig"]["axes"] = rig_axes(config, case)
    for section, values in case.get("rig", {}).items():
        cfg["rig"][section] = {**cfg["rig"][section], **copy.deepcopy(values)}
    return cfg


def true_values(axes: dict, friction: np.ndarray) -> dict[str, np.ndarray]:
    """Joint-side true parameters per axis; ``friction`` (3,) the mean friction scale per axis."""
    N = np.asarray(axes["gear_ratio"], float)
    coulomb = np.asarray(axes["coulomb_friction"], float)
    return {
        # the plant's tanh runs over the motor's speed; without Coulomb friction it shapes nothing
        "coulomb_speed": np.where(coulomb > 0.0, RIG_COULOMB_SPEED / N, np.nan),
        "rotor_inertia": N**2 * np.asarray(axes["rotor_inertia"], float),
        "coulomb": N * np.asarray(axes["coulomb_friction"], float) * friction,
        "viscous": N**2 * np.asarray(axes["viscous_friction"], float) * friction,
        "efficiency": np.asarray(axes["gear_efficiency"], float),
    }


def true_train(axes: dict, friction: np.ndarray, losses: pd.DataFrame, speed: float) -> DriveTrain:
    """The rig's true drive train at the friction scale ``friction`` (3,) (:func:`true_values`),
    with the servo's holding dither, which has no truth, of the identified ``losses``."""
    return DriveTrain.from_values({**drive_values(losses), **true_values(axes, friction)}, speed=speed)


def friction_scale(synced: pd.DataFrame, truth_cycles: pd.DataFrame) -> np.ndarray:
    """Per axis the rig's mean friction scale over the cycles that log theta' and tau of the axis
    (matched by run and by the cycle's place in the run)."""
    truth = truth_cycles.assign(run_name=truth_cycles.run.map(lambda r: f"run{r:02d}"))
    cyc = synced[synced.cycle > 0]
    out = []
    for axis in (1, 2, 3):
        keys = set()
        for sig in (f"torque_{axis}", f"velocity_{axis}"):
            k = set(map(tuple, cyc[cyc.signal == sig][["run", "cycle"]].drop_duplicates().to_numpy()))
            keys = k if not keys else keys & k
        scales = [
            truth[(truth.run_name == run)].friction_scale.to_numpy()[
                np.argmin(np.abs(truth[truth.run_name == run].cycle.to_numpy() - cycle))
            ]
            for run, cycle in keys
        ]
        out.append(float(np.mean(scales)) if scales else np.nan)
    return np.array(out)


def session_result(config: dict, raw: Path, truth: Path) -> dict:
    """Signal stages, model curves and identification of one simulated session."""
    result = process_session(config, raw, config["signal"]["interpolation"])
    session = result["session"]
    spec = session.check_trajectory(config)
    robot = Robot.from_config(session.robot_config(config["robot"]))
    step = 1.0 / config["signal"]["resample_hz"]
    path = config["path"] if needs_robot(spec) else None
    model = model_curves(robot, *planned_motion(session.trajectory, spec, step, robot, path))
    d = config.get("drive", {})
    drive = identify(
        result["synced"],
        model,
        robot,
        d.get("coulomb_speed", 0.01),
        d.get("max_vif", 200.0),
        list(result["parsed"].values()),
    )
    scale = friction_scale(result["synced"], pd.read_parquet(truth / "cycles.parquet"))
    return {"result": result, "model": model, "drive": drive, "scale": scale, "robot": robot}


def against_truth(drive: pd.DataFrame, truth: dict) -> list[dict]:
    """Each row of a drive table (axis, parameter, value, interval, identifiable) beside its true
    value (``truth``: :func:`true_values`; NaN for the dither, which has none) and whether its
    interval holds it (None where it is not identifiable or has no truth)."""
    rows = []
    for r in drive.itertuples():
        t = float(truth[r.parameter][r.axis - 1]) if r.parameter in truth else np.nan
        identifiable = bool(r.identifiable)
        rows.append(
            {
                "axis": r.axis,
                "parameter": r.parameter,
                "true": t,
                "value": r.value,
                "ci_low": r.ci_low,
                "ci_high": r.ci_high,
                "identifiable": identifiable,
                "inside": bool(r.ci_low <= t <= r.ci_high) if identifiable and np.isfinite(t) else None,
            }
        )
    return rows


def run_case(config: dict, case: dict, root: Path) -> dict:
    """Identification and leave-one-session-out validation of every rig session for one case."""
    cfg = case_config(config, case)
    sessions = {}
    for name in cfg["rig"]["sessions"]:
        simulate_session(cfg, name, root / "raw" / name, root / "truth" / name)
        sessions[name] = session_result(cfg, root / "raw" / name, root / "truth" / name)
    rows, checks = [], []
    for name, s in sessions.items():
        rows += [{"session": name, **r} for r in against_truth(s["drive"], true_values(cfg["rig"]["axes"], s["scale"]))]
        speed = cfg["drive"]["coulomb_speed"]
        others = pooled([o["drive"] for other, o in sessions.items() if other != name])
        train = DriveTrain.from_values(drive_values(others), speed=speed)
        draws = band_draws(others, name, speed=speed)  # as the validate stage draws them
        measured = measured_curves(s["result"]["synced"], s["model"], s["robot"])
        seen = experiment(s["result"]["synced"], s["result"]["power"], s["model"].phase)
        v = validate(s["model"], seen, train, measured, draws)
        # the same model with the session's own losses: a fit, what the model's form explains
        own = DriveTrain.from_values(drive_values(pooled([s["drive"]])), speed=speed)
        fit = validate(s["model"], seen, own, measured)
        fit = fit[fit.model == "drive_measured"].assign(model="own_losses")
        # the floor: the rig's true losses at the other sessions' friction level, what a perfect
        # identification on the others predicts (the dither, which has no truth, theirs)
        level = np.nanmean([o["scale"] for other, o in sessions.items() if other != name], axis=0)
        exact = true_train(cfg["rig"]["axes"], level, others, speed)
        floor = validate(s["model"], seen, exact, measured)
        floor = floor[floor.model == "drive_measured"].assign(model="floor")
        v = pd.concat([v, fit, floor], ignore_index=True)
        v = v[v.model.isin(MODELS) & v.quantity.isin(["energy", "energy_abs"])]
        for r in v.itertuples():
            checks.append(
                {
                    "session": name,
                    "axis": r.axis,
                    "quantity": r.quantity,
                    "model": r.model,
                    "rel_error": r.rel_error,
                    "error_share_abs": r.error_share_abs,
                    # the measured total's interval meets the prediction's band
                    "in_band": bool(r.model_low <= r.experiment_high and r.experiment_low <= r.model_high)
                    if np.isfinite(r.model_low)
                    else None,
                }
            )
    return {"parameters": pd.DataFrame(rows), "validation": pd.DataFrame(checks), "seed": int(config["rig"]["seed"])}


def coverage(p: pd.DataFrame) -> dict[str, int]:
    """Of the values with a truth: how many intervals hold it, exclude it, and how many are not
    identifiable."""
    known = p[np.isfinite(p["true"])]
    ident = known[known.identifiable.astype(bool)]
    held = int(ident.inside.astype(bool).sum())
    return {
        "values": len(known),
        "hold": held,
        "exclude": len(ident) - held,
        "not identifiable": len(known) - len(ident),
    }


def _coverage(p: pd.DataFrame) -> str:
    c = coverage(p)
    n = max(c["values"], 1)
    return (
        f"of {c['values']} values with a truth, {c['hold']} intervals hold it ({100 * c['hold'] / n:.0f} %), "
        f"{c['exclude']} exclude it ({100 * c['exclude'] / n:.0f} %), {c['not identifiable']} not identifiable"
    )


def _flags(d: pd.DataFrame) -> str:
    """Per axis whether the measured total's 95 % interval meets the prediction's band: + yes, - no."""
    return "".join("" if r.in_band is None else ("+" if r.in_band else "-") for r in d.itertuples())


def run(config_path: str, out=sys.stdout, cases: list[str] | None = None, seeds: int = 0) -> dict:
    """Every case of :data:`CASES`: print identified vs true and the prediction errors; with
    ``seeds``, the same again on that many more rig seeds and a summary over all of them; return
    the results per case (lists over the seeds: :func:`markdown_table`)."""
    config = load_config(config_path)
    w = out.write
    w(
        "drive-train identification on the rig's sessions "
        f"({', '.join(config['rig']['sessions'])}); targets: every identified parameter's 95 % interval "
        "holds the true value; the drive model (losses of the other sessions) predicts |E| within 1 % "
        "per axis and E within 5 %\n"
    )
    results = {}
    with tempfile.TemporaryDirectory(prefix="r3energy-bench-drive-") as tmp:
        for name, case in CASES.items():
            if cases is not None and name not in cases:
                continue
            r = run_case(config, case, Path(tmp) / name.replace(" ", "_"))
            results[name] = [r]
            _print_case(w, name, r)
        for k in range(1, seeds + 1):
            cfg = copy.deepcopy(config)
            cfg["rig"]["seed"] = int(config["rig"]["seed"]) + k
            for name in results:
                results[name].append(run_case(cfg, CASES[name], Path(tmp) / f"{name.replace(' ', '_')}-{k}"))
    if seeds:
        _print_summary(w, results, int(config["rig"]["seed"]))
    return results


def markdown_table(results: dict[str, list[dict]]) -> str:
    """:func:`run`'s results as Markdown, per case over every seed: the values holding the truth,
    excluding it and not identifiable; the range a calibrated 95 % interval gives; the
    leave-one-out |E| error on the measured motion, its floor and the session's own losses' (a
    fit), per axis."""
    from scipy.stats import binom

    from .markdown import table

    def errors(v, model):
        e = v[v.model == model].groupby("axis").rel_error.agg(lambda x: (np.abs(x).max(), np.abs(x).mean()))
        return ", ".join(f"{100 * a:.2f} / {100 * b:.2f}" for a, b in e) + " %"

    rows = []
    for name, runs in results.items():
        p = pd.concat([r["parameters"] for r in runs], ignore_index=True)
        c = coverage(p)
        identified = c["hold"] + c["exclude"]
        lo, hi = binom.ppf([0.025, 0.975], identified, 0.95).astype(int)
        v = pd.concat([r["validation"] for r in runs], ignore_index=True)
        v = v[v.quantity == "energy_abs"]
        rows.append(
            [
                name,
                f"{c['hold']} / {c['exclude']} / {c['not identifiable']} of {c['values']}",
                f"{lo}..{hi} of {identified}",
                errors(v, "drive_measured"),
                errors(v, "floor"),
                errors(v, "own_losses"),
            ]
        )
    first = next(iter(results.values()))
    n, seed = len(first), first[0]["seed"]
    header = [
        f"rig case ({n} seed{'s' if n > 1 else ''} from {seed}, 3 sessions each)",
        "values: hold / exclude / not identifiable",
        "calibrated 95 % holds",
        "leave-one-out |E| error, max / mean, axes 1, 2, 3",
        "floor: the true losses at the others' friction",
        "the session's own losses (a fit)",
    ]
    return table(header, rows)


def _print_case(w, name: str, r: dict) -> None:
    p, v = r["parameters"], r["validation"]
    w(f"\n{name}: {_coverage(p)}\n")
    w(f"  {'parameter':14s} {'axis':>4s} {'true':>11s}" + "".join(f"{s:>34s}" for s in p.session.unique()) + "\n")
    for (param, axis), d in p.groupby(["parameter", "axis"], sort=False):
        cells = "".join(
            f"{'not identifiable':>34s}"
            if not r.identifiable
            else f"{r.value:11.5g} [{r.ci_low:9.4g},{r.ci_high:9.4g}]{' !' if r.inside is False else '':2s}"
            for r in d.itertuples()
        )
        w(f"  {param:14s} {axis:4d} {d['true'].iloc[0]:11.5g}{cells}\n")
    w(
        "  drive model vs measured, leave one session out (relative error of the cycle total, %, axes 1-3;"
        " then the error as a share of the axis' |E|; then per axis + where the measured total's 95 % interval"
        " meets the prediction's band; drive: on the plan, drive_measured: on the measured motion; own_losses: the"
        " session's own identified losses, a fit; floor: the rig's true losses at the other sessions' friction level,"
        " what a perfect identification on them predicts):\n"
    )
    for (session, model, quantity), d in v.groupby(["session", "model", "quantity"]):
        w(
            f"    {session:12s} {model:15s} {quantity:10s} "
            + " ".join(f"{100 * x:+9.2f}" for x in d.rel_error)
            + "   of |E|: "
            + " ".join(f"{100 * x:+6.2f}" for x in d.error_share_abs)
            + f"   {_flags(d)}\n"
        )


def _print_summary(w, results: dict[str, list[dict]], seed: int) -> None:
    """Over every seed of every case: interval coverage against the range a calibrated 95 %
    interval gives, and the |E| prediction's errors and band per axis."""
    from scipy.stats import binom

    n_seeds = len(next(iter(results.values())))
    w(f"\nover {n_seeds} rig seeds ({seed}..{seed + n_seeds - 1}), the three sessions each:\n")
    w(
        f"  {'case':12s} {'intervals hold':>15s} {'calibrated 95 %':>16s}   |E| error, %, axes 1-3 (max |.| over"
        " sessions and seeds / mean |.|): leave one out (measured motion) | own losses | floor (true losses at the"
        " others' friction) | in the 95 % band | signed E, max |relative error| %: leave one out | floor\n"
    )
    for name, runs in results.items():
        p = pd.concat([r["parameters"] for r in runs], ignore_index=True)
        ident = p[p.identifiable & np.isfinite(p["true"])]
        n, held = len(ident), int(ident.inside.sum())
        lo, hi = binom.ppf([0.025, 0.975], n, 0.95).astype(int)
        every = pd.concat([r["validation"] for r in runs], ignore_index=True)
        v = every[every.quantity == "energy_abs"]
        signed = every[every.quantity == "energy"]
        signed = " | ".join(
            " ".join(f"{100 * x:.1f}" for x in d.groupby("axis").rel_error.agg(lambda x: np.abs(x).max()))
            for d in (signed[signed.model == m] for m in ("drive_measured", "floor"))
        )
        cells = []
        for model in ("drive_measured", "own_losses", "floor"):
            e = v[v.model == model].groupby("axis").rel_error.agg(lambda x: (np.abs(x).max(), np.abs(x).mean()))
            cells.append(" ".join(f"{100 * a:.2f}/{100 * b:.2f}" for a, b in e))
        band = v[v.model == "drive_measured"].groupby("axis").in_band.agg(lambda x: f"{int(x.sum())}/{len(x)}")
        w(
            f"  {name:12s} {f'{held}/{n}':>15s} {f'{lo}..{hi}':>16s}   {' | '.join(cells)} | "
            + " ".join(band)
            + f" | {signed}\n"
        )
    for name, runs in results.items():
        w(f"  {name}: {_coverage(pd.concat([r['parameters'] for r in runs], ignore_index=True))}\n")

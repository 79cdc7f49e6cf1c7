"""``pipeline simulate``: one session of the simulated rig, written as a real rig's export.

A session is one architecture (alpha1, alpha2) on one joint-space trajectory, logged in
``len(signal_sets)`` runs of ``cycles_per_run`` cycles each. Each run is simulated on its own:
the robot rests at home, then repeats the cycle (move starts jittered, friction drifting from
cycle to cycle) under the servo loops; the host polls the drive at uneven intervals from an
arbitrary start. Output:

* ``data/raw/{session}/session.yaml`` and ``run{NN}.csv`` (the ACR-View format);
* ``data/truth/{session}/truth.parquet`` (servo-rate true q, q', q'', joint torque N tau_m, host
  time) and ``cycles.parquet`` (per run and cycle: planned start/end in host time, the jitter of
  its two move starts, whether the log holds it whole, true signed and absolute energy per axis;
  per run the host time of the log start and of the first cycle), for tests and the report only.

Randomness: one ``numpy.random.Generator`` per run, seeded from (seed, session name, run).
"""

from __future__ import annotations

import shutil
import tempfile
import zlib
from collections.abc import Callable
from dataclasses import dataclass
from pathlib import Path

import numpy as np
import pandas as pd

from ..io.acrview import Channel, format_log
from ..io.atomic import write_text_atomic
from ..io.discover import SIMULATED_ROBOT  # the robot_id of every session the rig writes
from ..io.layout import SIMULATED_MARKER
from ..io.parquet import write_parquet
from ..io.session import write_session
from ..model import Robot, mass_matrix
from . import program as programs
from .servo import ServoResult, simulate_servo

STAGE = "simulate"


@dataclass(frozen=True)
class RunPlan:
    """The random draws of one run."""

    lead: float  # s the log starts before the first cycle (negative: after)
    tail: float  # s the log ends after the last cycle
    host_start_ms: int
    move_jitter: np.ndarray  # (cycles, 2) s
    friction_scale: np.ndarray  # (cycles,)
    intervals_ms: np.ndarray  # polling intervals
    torque_noise: np.ndarray  # (n_log, n_channels) standard normal draws


def run_generator(seed: int, session: str, run: int, stream: int | None = None) -> np.random.Generator:
    """The seeded generator of one run (independent streams per session and run; ``stream`` 1 draws
    the program's departures, apart from the plan's draws so that switching them on keeps those)."""
    key = (zlib.crc32(session.encode()), run) + (() if stream is None else (stream,))
    return np.random.default_rng(np.random.SeedSequence(seed, spawn_key=key))


def logger_departures(prog: dict, rng: np.random.Generator, plan: RunPlan, period: float) -> RunPlan:
    """The plan's logger with the program's departures: polling gaps of 100-200 ms, and a log that
    starts and ends inside a cycle (a quarter to a half period in)."""
    intervals = plan.intervals_ms.copy()
    if int(prog["gaps"]):
        at = rng.choice(np.arange(10, intervals.size - 10), size=int(prog["gaps"]), replace=False)
        intervals[at] = rng.integers(100, 201, size=at.size)
    lead, tail = plan.lead, plan.tail
    if prog["cut_mid_cycle"]:
        lead, tail = -rng.uniform(0.25, 0.5) * period, -rng.uniform(0.25, 0.5) * period
    return RunPlan(lead, tail, plan.host_start_ms, plan.move_jitter, plan.friction_scale, intervals, plan.torque_noise)


def polling_intervals(rng: np.random.Generator, n: int, lo: int, hi: int, mean: float) -> np.ndarray:
    """Integer host polling intervals in [lo, hi] ms with the given mean (a scaled Beta law)."""
    frac = (mean - lo) / (hi - lo)
    if not 0.0 < frac < 1.0:
        raise ValueError(f"mean interval {mean} ms must lie inside ({lo}, {hi}) ms")
    conc = 4.0
    x = rng.beta(conc * frac, conc * (1.0 - frac), n)
    return np.clip(np.rint(lo + x * (hi - lo)), lo, hi).astype(np.int64)


def _plan(rig: dict, rng: np.random.Generator, cycles: int, duration: float, n_channels: int) -> RunPlan:
    lg = rig["logger"]
    var = rig["variation"]
    lead = rng.uniform(*lg["lead"])
    tail = rng.uniform(*lg["tail"])
    host = int(rng.integers(int(lg["host_start_ms"][0]), int(lg["host_start_ms"][1])))
    jitter = np.clip(
        rng.normal(0.0, var["start_jitter"], (cycles, 2)), -3 * var["start_jitter"], 3 * var["start_jitter"]
    )
    walk = np.cumsum(rng.normal(0.0, var["friction_drift"], cycles))
    friction = np.clip(1.0 + walk, 0.2, None)
    n_int = int(duration * 1000.0 / lg["interval_ms"][0]) + 2
    intervals = polling_intervals(rng, n_int, lg["interval_ms"][0], lg["interval_ms"][1], lg["mean_interval_ms"])
    noise = rng.standard_normal((n_int + 1, n_channels))
    return RunPlan(lead, tail, host, jitter, friction, intervals, noise)


def _controller(
    rig: dict, robot: Robot, home: np.ndarray, path: np.ndarray, drive: np.ndarray
) -> tuple[np.ndarray, np.ndarray]:
    """PID gains (3 rows: Kp, Ki, Kd) and acceleration feed-forward inertia, joint side.

    The feed-forward uses the nominal inertia at home, diag M(home) + N^2 Jm. The feedback is
    tuned, as an integrator would for a robust loop, at the lightest joint inertia met on the
    path (joint angles ``path``): a loop tuned at home runs its velocity loop up to the drive's
    filter corners where the arm is lighter (the base inertia halves on Table I), a poorly
    damped mode that turns encoder quantisation into torque ripple.
    """
    c = rig["controller"]
    reflected = drive[0] ** 2 * drive[1]
    nominal = np.diag(mass_matrix(robot, home)) + reflected
    lightest = np.diagonal(mass_matrix(robot, path), axis1=-2, axis2=-1).min(axis=0) + reflected
    w = 2.0 * np.pi * c["bandwidth_hz"]
    kp = lightest * w**2
    kd = 2.0 * c["damping"] * lightest * w
    ki = kp * 2.0 * np.pi * c["integral_hz"]
    return np.stack([kp, ki, kd]), nominal


def _drive_constants(ax: dict) -> tuple[np.ndarray, np.ndarray, np.ndarray, np.ndarray]:
    """The drive's per-axis constants: the drive rows (gear ratio, rotor inertia, Coulomb and
    viscous friction, gear efficiency), the encoder counts per revolution, the rated torque
    kt I_cont and the torque limit [N m, motor side]."""
    drive = np.array(
        [ax["gear_ratio"], ax["rotor_inertia"], ax["coulomb_friction"], ax["viscous_friction"], ax["gear_efficiency"]],
        float,
    )
    cpr = np.asarray(ax["encoder_counts_per_rev"], float)
    kt = np.asarray(ax["torque_constant"], float)
    icont = np.asarray(ax["continuous_current"], float)
    tau_limit = np.asarray(ax["torque_limit"], float) / 100.0 * kt * icont
    return drive, cpr, kt * icont, tau_limit


def _poll_times(plan: RunPlan, drift: float, t_end: float) -> tuple[np.ndarray, np.ndarray]:
    """The host logger's polls: their true times [s] and host clock readings [ms]. The logger polls
    from the log start at uneven integer-ms intervals of its own (drifting) clock, up to ``t_end``."""
    offsets = np.concatenate([[0], np.cumsum(plan.intervals_ms)])
    log_t = -plan.lead + offsets / 1000.0 / drift
    log_t = log_t[log_t <= t_end]
    return log_t, plan.host_start_ms + offsets[: log_t.size]


def _logged_values(
    channels: list[Channel],
    servo: ServoResult,
    tick: np.ndarray,
    cpr: np.ndarray,
    rated: np.ndarray,
    noise: np.ndarray,
    quantize: bool,
) -> np.ndarray:
    """The logged value of each channel at the servo ticks ``tick`` (polls x channels): encoder
    counts, speed [rpm], or torque [% of rated] plus ``noise``; rounded as the export prints them
    when ``quantize``."""
    values = np.empty((tick.size, len(channels)))
    for k, ch in enumerate(channels):
        i = ch.axis
        if ch.quantity == "position":
            values[:, k] = servo.counts[tick, i]
        elif ch.quantity == "velocity":
            values[:, k] = servo.velocity_counts[tick, i] * 60.0 / cpr[i]
        else:
            values[:, k] = 100.0 * servo.tau_motor[tick, i] / rated[i] + noise[:, k]
        if quantize:
            values[:, k] = np.round(
                values[:, k], 0 if ch.quantity == "position" else (2 if ch.quantity == "torque" else 3)
            )
    return values


def _truth_table(run: int, t: np.ndarray, host_ms: np.ndarray, servo: ServoResult, gear: np.ndarray) -> pd.DataFrame:
    """The servo-rate truth of one run: time, host time, and per joint q, q', q'' and the joint
    torque N tau_m."""
    per_joint = {"q": servo.q, "qd": servo.qd, "qdd": servo.qdd, "tau": gear * servo.tau_motor}
    return pd.DataFrame(
        {"run": np.full(t.size, run, np.int16), "t": t, "host_ms": host_ms}
        | {f"{name}{i + 1}": col[:, i] for i in range(3) for name, col in per_joint.items()}
    )


def _cycle_table(
    run: int,
    t: np.ndarray,
    edges: np.ndarray,
    log_t: np.ndarray,
    servo: ServoResult,
    ref: programs.Reference,
    plan: RunPlan,
    period: float,
    drift: float,
    host_of: Callable[[np.ndarray], np.ndarray],
) -> pd.DataFrame:
    """Per cycle of one run (between its ``edges``): its window, motion, plan and joint starts and ends
    in host time, its draws, whether the log (polls at ``log_t``) holds it whole, and per axis the
    true signed and absolute motor work."""
    starts = host_of(programs.joint_starts(t, servo.qd, ref.motion))  # physical
    ends = host_of(ref.joints[..., 1])  # the program's
    rows = []
    for c in range(edges.size - 1):
        lo, hi = edges[c], edges[c + 1]
        inside = (t >= lo - 1e-12) & (t < hi - 1e-12)
        w = servo.work[inside]
        begin, end = ref.motion[c]
        row = {
            "run": run,
            "cycle": c + 1,
            "start_host_ms": host_of(lo),
            "end_host_ms": host_of(hi),
            "motion_start_host_ms": host_of(begin),
            "motion_end_host_ms": host_of(end),
            "plan_start_host_ms": host_of(c * period),
            "motion_clock_host_ms": host_of(ref.clock[c]),
            "period_host_ms": 1000.0 * period * drift,
            "complete_in_log": bool(lo >= log_t[0] and hi <= log_t[-1]),  # motion and rests around it
            "friction_scale": plan.friction_scale[c],
            "jitter_out_ms": 1000.0 * plan.move_jitter[c, 0],
            "jitter_back_ms": 1000.0 * plan.move_jitter[c, 1],
        }
        for i in range(3):
            row[f"joint_start_host_ms_{i + 1}"] = starts[c, i]
            row[f"joint_end_host_ms_{i + 1}"] = ends[c, i]
        # column by column: numpy's pairwise sum of each column (a sum over axis 0 adds row by row)
        for i in range(3):
            row[f"energy_{i + 1}"] = float(w[:, i].sum())
            row[f"energy_abs_{i + 1}"] = float(np.abs(w[:, i]).sum())
        rows.append(row)
    return pd.DataFrame(rows)


def simulate_run(config: dict, session: str, run: int, quantize: bool | None = None) -> dict:
    """Simulate one run; returns the log columns and the truth tables (nothing written)."""
    rig = config["rig"]
    spec_s = rig["sessions"][session]
    traj = config["trajectories"][spec_s["trajectory"]]
    robot = Robot.from_config(config["robot"]).with_alpha(*spec_s["alpha"])
    drive, cpr, rated, tau_limit = _drive_constants(rig["axes"])
    channels = [Channel.parse(s) for s in rig["signal_sets"][run - 1]]
    cycles = int(rig["cycles_per_run"])
    prog = programs.settings(rig)
    period = float(traj["cycle"]) * float(prog["period_scale"])
    rng = run_generator(int(rig["seed"]), session, run)
    plan = _plan(rig, rng, cycles, cycles * period + 10.0, len(channels))
    plan = logger_departures(prog, run_generator(int(rig["seed"]), session, run, stream=1), plan, period)
    quantize = rig["logger"]["quantize"] if quantize is None else quantize
    drift = 1.0 + 1e-6 * float(prog["clock_drift_ppm"])  # host ms per true ms

    dt = 1.0 / float(rig.get("servo_rate", 1000))
    t_start = min(-plan.lead, 0.0) - float(rig.get("settle", 0.5))
    t_end = cycles * period + plan.tail
    ticks = int(np.ceil((t_end - t_start) / dt)) + 1
    t = t_start + dt * np.arange(ticks)
    ref = programs.reference(config, spec_s, prog, t, plan.move_jitter)
    edges = programs.cycle_edges(ref.motion, period)
    cycle_of_tick = np.clip(np.searchsorted(edges, t, side="right") - 1, 0, cycles - 1)
    home = ref.q[0]
    gains, ff = _controller(rig, robot, home, ref.q[:: max(1, int(0.01 / dt))], drive)
    ctl = rig["controller"]
    friction = plan.friction_scale[cycle_of_tick]
    servo = simulate_servo(
        robot.packed(), drive, cpr, (ref.q, ref.qd, ref.qdd), gains, ff, tau_limit, friction, dt, ctl, quantize
    )

    log_t, host_ms = _poll_times(plan, drift, t_end)
    tick = np.clip(np.floor((log_t - t_start) / dt + 1e-9).astype(int), 0, ticks - 1)
    sigma = rig["noise"]["torque_percent"] if quantize else 0.0
    values = _logged_values(channels, servo, tick, cpr, rated, sigma * plan.torque_noise[: log_t.size], quantize)

    log_t0 = -plan.lead
    host_of = lambda ts: plan.host_start_ms + (ts - log_t0) * 1000.0 * drift  # noqa: E731
    header = {
        "controller": "ACR9640 (simulated)",
        "session": session,
        "run": str(run),
        "started": f"host clock {plan.host_start_ms} ms",
    }
    return {
        "channels": channels,
        "host_ms": host_ms,
        "values": values,
        "header": header,
        "truth": _truth_table(run, t, host_of(t), servo, drive[0]),
        "cycles": _cycle_table(run, t, edges, log_t, servo, ref, plan, period, drift, host_of),
        "log_start_host_ms": int(plan.host_start_ms),
        "first_cycle_host_ms": float(host_of(0.0)),
    }


def velocity_delay_ms(rig: dict) -> float:
    """How far the logged velocity lags the torque logged at the same poll [ms].

    The torque read at a servo tick is held over the next tick (centred half a tick ahead); the
    drive's velocity is the encoder difference over the ``velocity_window`` ticks ending at the
    tick (centred window / 2 ticks back); an ideal logger reads the state's velocity at the tick.
    """
    period_ms = 1000.0 / float(rig.get("servo_rate", 1000))
    window = int(rig["controller"]["velocity_window"]) if rig["logger"]["quantize"] else 0
    return (window + 1) * period_ms / 2.0


def session_yaml(config: dict, session: str) -> dict:
    """The session.yaml of a simulated session: its architecture, trajectory and the rig's drive data."""
    rig = config["rig"]
    ax = rig["axes"]
    spec = rig["sessions"][session]
    delay = velocity_delay_ms(rig)
    return {
        "trajectory": spec["trajectory"],
        "alpha": [float(a) for a in spec["alpha"]],
        "robot_id": SIMULATED_ROBOT,
        "robot": {},
        "axes": [
            {
                "gear_ratio": float(ax["gear_ratio"][i]),
                "encoder_counts_per_rev": int(ax["encoder_counts_per_rev"][i]),
                "torque_constant": float(ax["torque_constant"][i]),
                "continuous_current": float(ax["continuous_current"][i]),
                "velocity_delay_ms": delay,
                **(
                    {"winding_resistance": float(ax["winding_resistance"][i])}
                    if ax.get("winding_resistance") is not None
                    else {}
                ),
            }
            for i in range(3)
        ],
    }


def simulate_session(config: dict, session: str, raw_dir: str | Path, truth_dir: str | Path) -> None:
    """Simulate every run of ``session`` and write the raw and truth folders (atomically: the
    folders appear whole or not at all)."""
    if session not in config["rig"]["sessions"]:
        raise KeyError(f"rig.sessions.{session}")
    raw_dir, truth_dir = Path(raw_dir), Path(truth_dir)
    if raw_dir.exists() and any(raw_dir.iterdir()) and not (raw_dir / SIMULATED_MARKER).exists():
        raise FileExistsError(f"{raw_dir}: holds a session the simulator did not write; refusing to replace raw data")
    raw_dir.parent.mkdir(parents=True, exist_ok=True)
    truth_dir.parent.mkdir(parents=True, exist_ok=True)
    n_runs = len(config["rig"]["signal_sets"])
    with (
        tempfile.TemporaryDirectory(dir=raw_dir.parent, prefix=f".{raw_dir.name}.") as tmp_raw,
        tempfile.TemporaryDirectory(dir=truth_dir.parent, prefix=f".{truth_dir.name}.") as tmp_truth,
    ):
        tmp_raw, tmp_truth = Path(tmp_raw), Path(tmp_truth)
        write_session(tmp_raw, session_yaml(config, session))
        (tmp_raw / SIMULATED_MARKER).write_text(f"written by pipeline simulate (seed {config['rig']['seed']})\n")
        truths, cycles, starts = [], [], []
        for run in range(1, n_runs + 1):
            out = simulate_run(config, session, run)
            text = format_log(out["host_ms"], out["channels"], out["values"], out["header"])
            write_text_atomic(tmp_raw / f"run{run:02d}.csv", text)
            truths.append(out["truth"])
            cycles.append(out["cycles"])
            starts.append(
                {
                    "run": run,
                    "log_start_host_ms": out["log_start_host_ms"],
                    "log_end_host_ms": int(out["host_ms"][-1]),
                    "first_cycle_host_ms": out["first_cycle_host_ms"],
                }
            )
        params = {"session": session, "seed": int(config["rig"]["seed"])}
        cyc = pd.concat(cycles, ignore_index=True).merge(pd.DataFrame(starts), on="run")
        write_parquet(pd.concat(truths, ignore_index=True), tmp_truth / "truth.parquet", STAGE, params)
        write_parquet(cyc, tmp_truth / "cycles.parquet", STAGE, params)
        for final, tmp in ((raw_dir, tmp_raw), (truth_dir, tmp_truth)):
            tmp.chmod(0o755)
            if final.exists():
                shutil.rmtree(final)
            tmp.rename(final)
            tmp.mkdir()  # TemporaryDirectory cleans up a folder of its own name

"""Signal stages against the rig's ground truth, the ideal-rig identity, and refusals of bad input."""

from __future__ import annotations

import copy
import shutil
import subprocess
import sys

import numpy as np
import pandas as pd
import pytest

from pipeline.acrview import LogFormatError
from pipeline.io.session import read_session
from pipeline.model import Robot, inverse_dynamics
from pipeline.model.energy import energy as analytic_energy
from pipeline.motion.trajectory import joint_program
from pipeline.rig.simulate import simulate_session
from pipeline.signals.accuracy import compare_with_truth, process_session
from pipeline.signals.ingest import ingest
from pipeline.signals.resample import resample
from pipeline.signals.segment import SegmentError, segment
from pipeline.signals.synchronise import SyncError, synchronise


@pytest.fixture(scope="module")
def data(tmp_path_factory, config):
    root = tmp_path_factory.mktemp("data")
    for session in config["rig"]["sessions"]:
        simulate_session(config, session, root / "raw" / session, root / "truth" / session)
    return root


@pytest.fixture(scope="module")
def results(config, data):
    out = {}
    for session in config["rig"]["sessions"]:
        res = process_session(config, data / "raw" / session, config["signal"]["interpolation"])
        out[session] = (res, compare_with_truth(res, data / "truth" / session))
    return out


def _starts_hold(starts: pd.DataFrame) -> bool:
    """Every start of motion within 10 ms of the logged joints' physical start: each is
    placed on the samples of all the run's cycles (pipeline.signals.motion_events.align_events)."""
    return bool(starts.start_error_ms.abs().max() <= 10.0)


def test_cycles_are_found_whole_and_placed_on_the_motion(results):
    for session, (_, cmp) in results.items():
        runs = cmp["runs"]
        # the complete cycles are exactly those the log holds whole (motion and the rests around it)
        assert runs.incomplete_counted.sum() == 0 and runs.complete_dropped.sum() == 0, (session, runs)
        assert (runs.counted == runs.present).all()
        assert _starts_hold(cmp["starts"]), (session, cmp["starts"].start_error_ms.describe())
        # every run: the complete cycles the log holds are found, none twice
        assert cmp["starts"].groupby("run").truth_cycle.apply(lambda s: s.is_unique).all()
        assert len(cmp["starts"]) >= 20
        # the period through every start and end of motion: the mean over the runs within 0.02 %
        # each run's own within 0.1 % (five cycles of 4 ms move jitter)
        period = 1000.0 * 9.0
        assert abs(runs.period_error_ms.mean()) / period <= 2e-4, (session, runs.period_error_ms.to_list())
        assert (runs.period_error_ms.abs() / period).max() <= 1e-3


def test_synchronisation_offsets_within_2_ms_of_the_truth(results):
    for session, (res, cmp) in results.items():
        assert cmp["sync_error_ms"].abs().max() <= 2.0, session
        synced = res["synced"]
        assert {"velocity_1", "velocity_2", "velocity_3", "torque_1", "torque_2", "torque_3"} <= set(synced.signal)
        mean = synced[synced.cycle == 0]
        assert mean.spread.notna().all() and (mean.groupby("signal").size() == mean.phase.nunique()).all()


def test_absolute_energy_per_axis_and_cycle_against_the_truth(results):
    """Issue 4's bound on the default sessions: |E| of every axis in every complete cycle within
    0.5 % of the rig's truth. The per-cycle error of the base (about 2 J a cycle) and the elbow
    (0.3 J) is the sensor noise of the 33 records/s log (standard deviation about 0.15 % a cycle
    with the config's sensors, `pipeline bench signal --seeds 8`)."""
    for session, (_, cmp) in results.items():
        e = cmp["energy"]
        resampled = e[e.method == "resampled"]
        assert set(resampled.axis) == {1, 2, 3} and len(resampled) >= 3 * 8, session
        worst = resampled.groupby("axis").rel_error_abs.apply(lambda x: x.abs().max())
        assert (worst <= 0.005).all(), (session, worst.to_dict())
        # no bias: the mean error of every axis is well inside the bound
        assert resampled.groupby("axis").rel_error_abs.mean().abs().max() <= 0.002
        assert set(e.method) == {"eq17_raw", "resampled"}


def test_bounds_are_not_one_lucky_realisation(config, tmp_path):
    """Issue 4's bounds on two more seeds of the rig (other noise, jitter, friction drift)."""
    for k in (1, 2):
        cfg = copy.deepcopy(config)
        cfg["rig"]["seed"] = int(config["rig"]["seed"]) + k
        for session in cfg["rig"]["sessions"]:
            simulate_session(cfg, session, tmp_path / f"s{k}" / "raw" / session, tmp_path / f"s{k}" / "truth" / session)
            res = process_session(cfg, tmp_path / f"s{k}" / "raw" / session, cfg["signal"]["interpolation"])
            cmp = compare_with_truth(res, tmp_path / f"s{k}" / "truth" / session)
            e = cmp["energy"]
            worst = e[e.method == "resampled"].rel_error_abs.abs().max()
            assert worst <= 0.005, (k, session, worst)
            assert cmp["sync_error_ms"].abs().max() <= 2.0, (k, session)
            assert _starts_hold(cmp["starts"]), (k, session)
            assert cmp["runs"].incomplete_counted.sum() == 0 and cmp["runs"].complete_dropped.sum() == 0


def test_default_interpolation_has_the_least_energy_error(config, data):
    scores = {}
    for method in ("linear", "pchip", "cubic"):
        errs = []
        for session in config["rig"]["sessions"]:
            cmp = compare_with_truth(process_session(config, data / "raw" / session, method), data / "truth" / session)
            e = cmp["energy"]
            errs.append(e[e.method == "resampled"].rel_error_abs.abs())
        scores[method] = float(pd.concat(errs).mean())
    assert min(scores, key=scores.get) == config["signal"]["interpolation"]


def test_ideal_rig_energy_equals_the_analytic_model(config, tmp_path):
    """No friction, rotor inertia, losses or noise, an ideal logger: the experimental absolute
    energy per axis and cycle equals Eq. 16 of the analytic model on the motion the rig made."""
    cfg = copy.deepcopy(config)
    ax = cfg["rig"]["axes"]
    ax.update(
        rotor_inertia=[0.0] * 3, coulomb_friction=[0.0] * 3, viscous_friction=[0.0] * 3, gear_efficiency=[1.0] * 3
    )
    cfg["rig"]["noise"]["torque_percent"] = 0.0
    cfg["rig"]["logger"]["quantize"] = False
    for session in ("orthogonal", "arbitrary"):
        simulate_session(cfg, session, tmp_path / "raw" / session, tmp_path / "truth" / session)
        res = process_session(cfg, tmp_path / "raw" / session, cfg["signal"]["interpolation"])
        starts = compare_with_truth(res, tmp_path / "truth" / session)["starts"]
        truth = pd.read_parquet(tmp_path / "truth" / session / "truth.parquet")
        cycles = pd.read_parquet(tmp_path / "truth" / session / "cycles.parquet")
        robot = Robot.from_config(cfg["robot"]).with_alpha(*cfg["rig"]["sessions"][session]["alpha"])
        e = res["energy"][res["energy"].method == "resampled"].merge(starts, on=["run", "cycle"])
        assert len(e) >= 20
        for row in e.itertuples():
            run = int(row.run[3:])
            c = cycles[(cycles.run == run) & (cycles.cycle == row.truth_cycle)].iloc[0]
            w = truth[(truth.run == run) & (truth.host_ms >= c.start_host_ms) & (truth.host_ms < c.end_host_ms)]
            q, qd, qdd = (w[[f"{k}{i}" for i in (1, 2, 3)]].to_numpy() for k in ("q", "qd", "qdd"))
            model = analytic_energy(w.t.to_numpy(), inverse_dynamics(robot, q, qd, qdd), qd).absolute[row.axis - 1]
            assert row.energy_abs == pytest.approx(model, rel=0.005), (session, row.run, row.cycle, row.axis)


def _copy_session(data, tmp_path, name="orthogonal"):
    dst = tmp_path / name
    shutil.copytree(data / "raw" / "orthogonal", dst)
    return dst


def test_ingest_refuses_a_log_of_another_session(data, tmp_path):
    dst = _copy_session(data, tmp_path, "mine")
    with pytest.raises(LogFormatError, match="header names session 'orthogonal'"):
        ingest(read_session(dst), dst / "run01.csv")
    proc = _cli(
        "ingest", "--session-yaml", dst / "session.yaml", "--log", dst / "run01.csv", "--parsed", tmp_path / "p.parquet"
    )
    assert proc.returncode == 2 and proc.stderr.count("\n") == 1 and "run01.csv:3:" in proc.stderr
    assert not (tmp_path / "p.parquet").exists()


def test_segment_refuses_a_run_with_no_cycle(config, data, tmp_path):
    dst = _copy_session(data, tmp_path)
    session = read_session(dst)
    parsed, _ = ingest(session, dst / "run01.csv")
    still = parsed.copy()
    for col in still.columns:
        if col.startswith("velocity"):
            still[col] = 0.01 * np.sin(np.arange(len(still)))  # the robot did not run its cycle
    res = resample(still, 200.0, "cubic", 100.0)
    qd = joint_program(config["trajectories"]["table_i"]).evaluate(np.arange(1800) * 0.005)[1]
    with pytest.raises(SegmentError, match="no cycle found"):
        segment(res, {j + 1: qd[:, j] for j in range(3)}, 9.0, source="run01")


def test_a_slower_logger_is_told_to_raise_max_gap_ms_and_then_segments(config, data):
    """A log of every fourth record (about 8 records/s): with the default 100 ms gap limit most of
    its grid is gaps, and the refusal says which setting to change; with 400 ms the cycles are found."""
    parsed, _ = ingest(read_session(data / "raw" / "orthogonal"), data / "raw" / "orthogonal" / "run01.csv")
    slow = parsed.iloc[::4].reset_index(drop=True)
    qd = joint_program(config["trajectories"]["table_i"]).evaluate(np.arange(1800) * 0.005)[1]
    template = {j + 1: qd[:, j] for j in range(3)}
    with pytest.raises(SegmentError, match=r"% of the log lies in polling gaps longer than signal.max_gap_ms"):
        segment(resample(slow, 200.0, "cubic", 100.0), template, 9.0, source="run01")
    _, cycles = segment(resample(slow, 200.0, "cubic", 400.0), template, 9.0, source="run01", parsed=slow)
    assert cycles.complete.sum() >= 3


def test_synchronise_refuses_runs_that_share_no_signal(config, data, tmp_path):
    dst = _copy_session(data, tmp_path)
    session = read_session(dst)
    qd = joint_program(config["trajectories"]["table_i"]).evaluate(np.arange(1800) * 0.005)[1]
    runs = {}
    for name, keep in (("run01", ["velocity_1"]), ("run02", ["velocity_2", "torque_2"])):
        parsed, _ = ingest(session, dst / f"{name}.csv")
        parsed = parsed[["time_ms", "t"] + keep]
        samples, cycles = segment(resample(parsed, 200.0, "cubic", 100.0), {j + 1: qd[:, j] for j in range(3)}, 9.0)
        runs[name] = (samples, cycles)
    with pytest.raises(SyncError, match="run02 shares no signal"):
        synchronise(runs, 9.0, 0.005, 0.5)


def test_a_run_without_a_complete_cycle_is_left_out_of_the_synchronisation(config, data):
    """An aborted run (no complete cycle) no longer refuses its session: it is left out, its offset
    NaN with the reason; only when no run has a complete cycle is the session refused."""
    session = read_session(data / "raw" / "orthogonal")
    qd = joint_program(config["trajectories"]["table_i"]).evaluate(np.arange(1800) * 0.005)[1]
    runs = {}
    for name in ("run01", "run02", "run03"):
        parsed, _ = ingest(session, data / "raw" / "orthogonal" / f"{name}.csv")
        res = resample(parsed, 200.0, "cubic", 100.0)
        runs[name] = segment(res, {j + 1: qd[:, j] for j in range(3)}, 9.0, parsed=parsed)
    whole, whole_offsets = synchronise(runs, 9.0, 0.005, 0.5)
    samples, cycles = runs["run02"]
    runs["run02"] = (samples, cycles.assign(complete=False))
    synced, offsets = synchronise(runs, 9.0, 0.005, 0.5)
    assert "run02" not in set(synced.run) and {"run01", "run03"} <= set(synced.run)
    row = offsets.set_index("run").loc["run02"]
    assert np.isnan(row.offset_s) and "no complete cycle" in row.aligned_on
    # the others keep their offsets relative to each other
    before = whole_offsets.set_index("run").offset_s
    after = offsets.set_index("run").offset_s
    assert abs((after["run03"] - after["run01"]) - (before["run03"] - before["run01"])) < 1e-3
    for name in runs:
        samples, cycles = runs[name]
        runs[name] = (samples, cycles.assign(complete=False))
    with pytest.raises(SyncError, match="no run has a complete cycle"):
        synchronise(runs, 9.0, 0.005, 0.5)


def test_velocity_delay_compensation_puts_the_channels_on_one_instant():
    """A channel whose reading lags its stamp by d is read at grid + d: the resampled value is the
    signal at the grid time; without the compensation it is the signal d earlier."""
    rng = np.random.default_rng(5)
    t_ms = np.cumsum(rng.integers(16, 43, 400)).astype(float)
    d = 2.5
    f = lambda ms: np.sin(2 * np.pi * 0.7 * ms / 1000.0)  # noqa: E731
    parsed = pd.DataFrame(
        {"time_ms": t_ms, "t": (t_ms - t_ms[0]) / 1000.0, "velocity_1": f(t_ms - d), "torque_1": f(t_ms)}
    )
    on = resample(parsed, 200.0, "cubic", 100.0, {"velocity_1": d})
    off = resample(parsed, 200.0, "cubic", 100.0)
    ok = ~on.gap
    g = on.time_ms[ok].to_numpy()
    assert np.abs(on.velocity_1[ok] - f(g)).max() < 1e-5
    assert np.abs(off.velocity_1[ok] - f(g - d)).max() < 1e-5
    assert np.abs(on.torque_1[ok] - off.torque_1[ok]).max() == 0.0
    # the grid's last points would need readings past the log's end: flagged, not extrapolated
    assert on.gap.iloc[-1] and np.isnan(on.velocity_1.iloc[-1]) and not off.gap.iloc[-1]


def test_the_rig_velocity_lags_as_its_session_yaml_says(config, data):
    """The logged velocity is the drive's encoder difference over its window: against the true
    joint velocity it lags by window / 2 servo ticks (fitted by least squares over lags); the
    torque read at a tick is held over the next, so session.yaml gives (window + 1) / 2 ticks."""
    from pipeline.rig.simulate import velocity_delay_ms

    session = read_session(data / "raw" / "orthogonal")
    parsed, _ = ingest(session, data / "raw" / "orthogonal" / "run01.csv")
    truth = pd.read_parquet(data / "truth" / "orthogonal" / "truth.parquet")
    truth = truth[truth.run == 1]
    lags = np.arange(0.0, 5.01, 0.25)
    t_log = parsed.time_ms.to_numpy(float)
    sse = [np.sum((parsed.velocity_1 - np.interp(t_log - lag, truth.host_ms, truth.qd1)) ** 2) for lag in lags]
    window, tick_ms = config["rig"]["controller"]["velocity_window"], 1000.0 / config["rig"]["servo_rate"]
    assert lags[int(np.argmin(sse))] == pytest.approx(window * tick_ms / 2.0, abs=0.25)
    assert session.axes[0].velocity_delay_ms == velocity_delay_ms(config["rig"]) == (window + 1) * tick_ms / 2.0


def test_ingest_records_the_delay_and_resample_applies_it(data, tmp_path):
    from pipeline.io.parquet import read_field_metadata, read_metadata
    from pipeline.stages import ingest as ingest_stage
    from pipeline.stages import resample as resample_stage

    raw = data / "raw" / "orthogonal"
    ingest_stage.run(
        {"signal": {"max_log_records": 200_000}},
        log=str(raw / "run01.csv"),
        session=read_session(raw),
        parsed=str(tmp_path / "parsed.parquet"),
    )
    fields = read_field_metadata(tmp_path / "parsed.parquet")
    delay = read_session(raw).axes[0].velocity_delay_ms
    assert {c: float(m["delay_ms"]) for c, m in fields.items() if "delay_ms" in m} == {
        f"velocity_{j}": delay for j in (1, 2, 3)
    }
    assert fields["velocity_1"]["unit"] == "rad/s" and "delay_ms" not in fields["torque_1"]
    signal = {"resample_hz": 200.0, "interpolation": "cubic", "max_gap_ms": 100.0}
    resample_stage.run(
        {"signal": signal}, parsed=str(tmp_path / "parsed.parquet"), resampled=str(tmp_path / "res.parquet")
    )
    assert read_metadata(tmp_path / "res.parquet")["params"]["delays_ms"]["velocity_2"] == delay
    parsed = pd.read_parquet(tmp_path / "parsed.parquet")
    expected = resample(parsed, 200.0, "cubic", 100.0, {f"velocity_{j}": delay for j in (1, 2, 3)})
    pd.testing.assert_frame_equal(pd.read_parquet(tmp_path / "res.parquet"), expected)


def _cli(*args):
    return subprocess.run([sys.executable, "-m", "pipeline.cli", *map(str, args)], capture_output=True, text=True)


def test_segment_leaves_a_run_out_and_synchronise_refuses_with_one_line(config, data, tmp_path):
    """The commands the rules run. A run in which segment finds no cycle is left out (one line
    naming the file, a cycle table of no cycle whose metadata says why, exit 0: the session's
    other runs go on); synchronise refuses runs it cannot put on one clock: exit status 2, one
    line naming the run, no output left."""
    from pipeline.io.parquet import read_metadata, write_parquet

    dst = _copy_session(data, tmp_path)
    parsed, _ = ingest(read_session(dst), dst / "run01.csv")
    still = parsed.copy()
    for col in [c for c in still.columns if c.startswith("velocity")]:
        still[col] = 0.01 * np.sin(np.arange(len(still)))
    write_parquet(resample(still, 200.0, "cubic", 100.0), tmp_path / "still.parquet", "resample", {})
    write_parquet(still, tmp_path / "still_parsed.parquet", "ingest", {})
    out, table = tmp_path / "cycles.parquet", tmp_path / "cycle_table.parquet"
    proc = _cli(
        "segment",
        "--session-yaml",
        dst / "session.yaml",
        "--parsed",
        tmp_path / "still_parsed.parquet",
        "--resampled",
        tmp_path / "still.parquet",
        "--cycles",
        out,
        "--cycle-table",
        table,
    )
    assert proc.returncode == 0 and proc.stderr.count("\n") == 1, proc.stderr
    assert "run left out" in proc.stderr and "still.parquet: no cycle found" in proc.stderr
    assert pd.read_parquet(table).empty and (pd.read_parquet(out).cycle == 0).all()
    assert read_metadata(table)["params"]["left_out"].startswith("no cycle found (best correlation")

    qd = joint_program(config["trajectories"]["table_i"]).evaluate(np.arange(1800) * 0.005)[1]
    interim = tmp_path / "interim"
    for name, keep in (("run01", ["velocity_1"]), ("run02", ["velocity_2", "torque_2"])):
        p, _ = ingest(read_session(dst), dst / f"{name}.csv")
        samples, cycles = segment(
            resample(p[["time_ms", "t"] + keep], 200.0, "cubic", 100.0), {j + 1: qd[:, j] for j in range(3)}, 9.0
        )
        (interim / name).mkdir(parents=True)
        write_parquet(samples, interim / name / "cycles.parquet", "segment", {})
        write_parquet(cycles, interim / name / "cycle_table.parquet", "segment", {})
    synced, offsets = tmp_path / "synced.parquet", tmp_path / "offsets.parquet"
    proc = _cli(
        "synchronise",
        "--session-yaml",
        dst / "session.yaml",
        "--cycles",
        *(interim / r / "cycles.parquet" for r in ("run01", "run02")),
        "--cycle-tables",
        *(interim / r / "cycle_table.parquet" for r in ("run01", "run02")),
        "--synced",
        synced,
        "--offsets",
        offsets,
    )
    assert proc.returncode == 2 and proc.stderr.count("\n") == 1, proc.stderr
    assert "run02 shares no signal" in proc.stderr and not synced.exists() and not offsets.exists()


def test_synchronise_aligns_on_torques_only_when_no_motion_signal_is_shared(config, data, results):
    """The default sessions' runs all share velocities: the offsets come from those alone. Two runs
    that share nothing but a torque are still aligned, on it, to the offset the velocities give."""
    for session, (res, _) in results.items():
        assert set(res["offsets"].aligned_on) == {"kinematic"}, session
    session = read_session(data / "raw" / "orthogonal")
    qd = joint_program(config["trajectories"]["table_i"]).evaluate(np.arange(1800) * 0.005)[1]
    template = {j + 1: qd[:, j] for j in range(3)}

    def run(name, keep):
        parsed, _ = ingest(session, data / "raw" / "orthogonal" / f"{name}.csv")
        return segment(resample(parsed[["time_ms", "t"] + keep], 200.0, "cubic", 100.0), template, 9.0)

    # base and shoulder torques shared (the elbow's 0.3 N m torque alone aligns 7.5 ms off)
    torque_only = {
        "run04": run("run04", ["velocity_1", "torque_1", "torque_2"]),
        "run05": run("run05", ["velocity_2", "torque_1", "torque_2"]),
    }
    _, off = synchronise(torque_only, 9.0, 0.005, 0.5)
    assert set(off.aligned_on) == {"all"}
    full = results["orthogonal"][0]["offsets"].set_index("run").offset_s
    expected = full["run05"] - full["run04"]
    assert off.set_index("run").offset_s.diff().iloc[-1] == pytest.approx(expected, abs=2e-3)


def test_gaps_are_flagged_not_bridged(data, tmp_path):
    dst = _copy_session(data, tmp_path)
    parsed, _ = ingest(read_session(dst), dst / "run02.csv")
    holed = parsed.drop(index=range(300, 320)).reset_index(drop=True)
    res = resample(holed, 200.0, "cubic", 100.0)
    assert res.gap.sum() > 0
    assert res.loc[res.gap, "velocity_2"].isna().all() and res.loc[~res.gap, "velocity_2"].notna().all()


def test_windows_that_reach_into_a_neighbour_are_told():
    from pipeline.signals.segment import overlapping

    start = np.array([0.0, 9.0, 18.0, 27.0])
    end = np.array([9.0, 19.5, 27.0, 36.0])  # the second reaches into the third
    assert overlapping(start, end).tolist() == [False, True, True, False]
    assert not overlapping(start, start + 9.0).any()

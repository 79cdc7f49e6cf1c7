"""The bench's family of random test sessions (pipeline.bench.family): the same (seed, index) gives
the same bytes, every motion family is periodic and at rest at both ends of its cycle, the logs pass
the strict reader, torques stay within 20-150 % of continuous, the truth lies in its declared ranges."""

from __future__ import annotations

import numpy as np
import pandas as pd
import pytest

from pipeline.bench import family as fam
from pipeline.io.acrview import Channel, read_log
from pipeline.io.session import joint_conversion, read_session
from pipeline.model import Robot, inverse_dynamics

SEED = 20240607
#: the declared range of each truth parameter, besides a lossless axis' 0 (efficiency 1)
RANGES = {"rotor_inertia": (1e-4, 1e-2), "coulomb": (5e-3, 0.5), "viscous": (1e-3, 0.1)}
RANGES |= {"efficiency": (0.6, 0.99), "coulomb_speed": (5e-3, 0.2)}


@pytest.fixture(scope="module")
def written(tmp_path_factory, config):
    """One case of every motion family, written."""
    out = {}
    for index in range(len(fam.FAMILIES)):
        case = fam.draw_case(SEED, index)
        root = tmp_path_factory.mktemp(case.name)
        out[case.motion] = (case, root, fam.write_case(case, root, config))
    return out


def _files(root) -> dict[str, bytes]:
    return {p.relative_to(root).as_posix(): p.read_bytes() for p in sorted(root.rglob("*")) if p.is_file()}


def test_the_same_seed_and_index_give_the_same_bytes(written, tmp_path, config):
    for motion in ("joint_scurve", "cartesian_scurve", "fourier"):
        case, root, made = written[motion]
        again = fam.write_case(fam.draw_case(SEED, case.index), tmp_path / motion, config)
        assert _files(root) == _files(tmp_path / motion)
        assert len(_files(root)) == 8  # program.csv, session.yaml, six runs
        for key, value in made["truth"].items():
            np.testing.assert_array_equal(value, again["truth"][key])
    fam.write_case(fam.draw_case(SEED + 1, 0), tmp_path / "other", config)
    assert _files(tmp_path / "other") != _files(written["joint_scurve"][1])


def test_every_family_is_periodic_and_at_rest_at_both_ends(written, config):
    assert set(written) == set(fam.FAMILIES)
    for motion, (case, root, made) in written.items():
        program = pd.read_csv(root / "program.csv")
        t, q = program.t.to_numpy(), program[["q1", "q2", "q3"]].to_numpy()
        assert t[0] == 0.0 and t[-1] == pytest.approx(case.cycle) and np.allclose(np.diff(t), 0.01)
        np.testing.assert_allclose(q[-1], q[0], atol=1e-9, err_msg=motion)
        rest = (t <= 0.25) | (t >= case.cycle - 0.25)  # every family rests 0.3 s or more at each end
        np.testing.assert_allclose(q[rest], np.broadcast_to(q[0], q[rest].shape), atol=1e-9, err_msg=motion)
        robot = Robot.from_config(config["robot"]).with_alpha(*case.alpha)
        ends = np.array([[0.0] * 3, [case.cycle] * 3])
        _, qd, qdd = fam._motion(case.program, robot, ends)
        assert np.abs(qd).max() < 1e-9 and np.abs(qdd).max() < 1e-9, motion
        assert (made["peak_speed"] <= 3.0 * 1.01).all() and (made["peak_acceleration"] <= 15.0 * 1.01).all()
        moved = np.ptp(q, axis=0)
        if motion == "still_joint":
            assert sorted(moved)[0] <= 0.05 and sorted(moved)[1] >= 0.1, moved
        elif motion != "cartesian_scurve":
            assert (moved >= 0.1).all() and (made["peak_speed"] >= 0.1).all(), (motion, moved)


def test_the_logs_parse_and_the_torque_is_the_declared_form_at_rest_within_its_range(written, config):
    for motion, (case, root, _) in written.items():
        session = read_session(root / "raw" / case.name)
        assert session.trajectory == "program" and len(session.runs) == 6
        robot = Robot.from_config(config["robot"]).with_alpha(*case.alpha)
        # at rest at home before the first cycle: tau = G(home) / eta (k = 1/eta, no friction at q' = 0)
        at_rest = inverse_dynamics(robot, case.program["home"], np.zeros(3), np.zeros(3)) / case.truth["efficiency"]
        peak = np.zeros(3)
        for run, log in enumerate(session.runs):
            raw = read_log(log)
            assert raw.channels == tuple(Channel.parse(s) for s in fam.SETS[run])
            gaps = np.diff(raw.time_ms)
            assert gaps.min() >= 16 and gaps.max() <= 42
            assert 28 <= 1000.0 * raw.time_ms.size / np.ptp(raw.time_ms) <= 38
            lead = raw.time_ms - raw.time_ms[0] < 400.0  # the lead-in lasts 0.5 s or more
            for c, channel in enumerate(raw.channels):
                if channel.quantity == "torque":
                    assert np.abs(raw.values[:, c]).max() <= 150.0, (motion, log.name)
                    peak[channel.axis] = max(peak[channel.axis], np.abs(raw.values[:, c]).max())
                    factor = joint_conversion(session.axes, "torque", channel.axis)
                    mean = raw.values[lead, c].mean() * factor
                    # 4 standard errors of the noise, plus the log's 0.01 % resolution
                    noise = factor * (4 * fam.SENSORS[case.sensor]["noise_percent"] / np.sqrt(lead.sum()) + 0.005)
                    assert mean == pytest.approx(at_rest[channel.axis], abs=noise), (motion, log.name)
                else:
                    assert np.abs(raw.values[lead, c]).max() == 0.0  # no count changes at rest
        assert (peak >= 19.0).all(), (motion, peak)


def test_the_truth_lies_in_its_declared_ranges(written):
    for case, _, made in written.values():
        level = made["truth"]["coulomb"] / np.where(case.truth["coulomb"] > 0, case.truth["coulomb"], np.nan)
        viscous = made["truth"]["viscous"] / np.where(case.truth["viscous"] > 0, case.truth["viscous"], np.nan)
        np.testing.assert_allclose(level, viscous)  # Tc and B at one friction level per axis
        assert np.nanmax(np.abs(level - 1.0)) < 0.3
    cases = [fam.draw_case(SEED, i) for i in range(36)]
    for case in cases:
        lossless = (case.truth["rotor_inertia"] == 0) & (case.truth["efficiency"] == 1)
        assert lossless.sum() == (case.losses == "lossless_axis")
        for key, (lo, hi) in RANGES.items():
            value = case.truth[key][~lossless] if key != "coulomb_speed" else case.truth[key]
            assert ((value >= lo) & (value <= hi)).all(), (case.name, key, value)
        if case.losses == "friction_dominant":
            assert (case.truth["coulomb"] >= 0.1).all() and (case.truth["rotor_inertia"] <= 1e-3).all()
        if case.losses == "inertia_dominant":
            assert (case.truth["rotor_inertia"] >= 2e-3).all() and (case.truth["coulomb"] <= 0.03).all()
        assert ((case.gear >= 5) & (case.gear <= 100)).all() and np.all(np.abs(case.alpha) <= np.pi)
        assert 6.0 <= case.cycle <= 12.0 and case.name == f"case{case.index:03d}"
    assert [c.motion for c in cases] == [fam.FAMILIES[i % len(fam.FAMILIES)] for i in range(36)]
    assert {c.sensor for c in cases} == set(fam.SENSORS) and {c.losses for c in cases} == set(fam.LOSS_CLASSES)

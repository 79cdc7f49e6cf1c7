"""Forward/inverse kinematics and Jacobians: Pinocchio, finite differences, a slow numeric IK."""

from __future__ import annotations

import numpy as np
import pinocchio as pin
import pytest
from conftest import random_robot
from pinocchio_reference import build_model

from pipeline.model import Robot, forward_kinematics, inverse_kinematics, jacobian, jacobian_dot


def test_forward_kinematics_equals_pinocchio(rng):
    for _ in range(20):
        robot = random_robot(rng)
        model = build_model(robot)
        data = model.createData()
        tool = model.getFrameId("tool")
        q = rng.uniform(-np.pi, np.pi, (10, 3))
        ours = forward_kinematics(robot, q)
        for qi, pi in zip(q, ours):
            pin.framesForwardKinematics(model, data, qi)
            np.testing.assert_allclose(pi, data.oMf[tool].translation, atol=1e-12)


def test_forward_kinematics_matches_eq7_of_the_paper(rng):
    """The paper's closed-form f_x, f_y, f_z (Eq. 7) for a random geometry."""
    robot = random_robot(rng)
    (a1, a2, a3), (d1, d2, d3) = robot.a, robot.d
    l1, l2 = np.cos(robot.alpha[:2])
    m1, m2 = np.sin(robot.alpha[:2])
    q = rng.uniform(-np.pi, np.pi, (30, 3))
    s1, s2, s3 = np.sin(q).T
    c1, c2, c3 = np.cos(q).T
    fx = (
        (s1 * m1 * m2 - c1 * s2 * l2 - s1 * l1 * c2 * l2) * a3 * s3
        + (c1 * c2 - s1 * l1 * s2) * a3 * c3
        + (c1 * s2 * m2 + s1 * l1 * c2 * m2 + s1 * m1 * l2) * d3
        + c1 * a2 * c2
        - s1 * l1 * a2 * s2
        + s1 * m1 * d2
        + a1 * c1
    )
    fy = (
        (c1 * l1 * c2 * l2 - s1 * s2 * l2 - c1 * m1 * m2) * a3 * s3
        + (s1 * s2 * m2 - c1 * l1 * c2 * m2 - c1 * m1 * l2) * d3
        + (s1 * c2 + c1 * l1 * s2) * a3 * c3
        + s1 * a2 * c2
        + c1 * l1 * a2 * s2
        - c1 * m1 * d2
        + a1 * s1
    )
    fz = (
        (m1 * c2 * l2 + l1 * m2) * a3 * s3
        + m1 * s2 * a3 * c3
        + d1
        + (l1 * l2 - m1 * c2 * m2) * d3
        + m1 * a2 * s2
        + l1 * d2
    )
    np.testing.assert_allclose(forward_kinematics(robot, q), np.stack([fx, fy, fz], -1), atol=1e-12)


def test_jacobian_and_its_derivative_against_finite_differences(rng):
    h = 1e-6
    for _ in range(10):
        robot = random_robot(rng)
        q, qd = rng.uniform(-np.pi, np.pi, (2, 8, 3))
        J = jacobian(robot, q)
        eye = np.eye(3)
        fd = np.stack(
            [
                (forward_kinematics(robot, q + h * eye[i]) - forward_kinematics(robot, q - h * eye[i])) / (2 * h)
                for i in range(3)
            ],
            axis=-1,
        )
        np.testing.assert_allclose(J, fd, atol=1e-8)
        Jd = jacobian_dot(robot, q, qd)
        fd_dot = (jacobian(robot, q + h * qd) - jacobian(robot, q - h * qd)) / (2 * h)
        np.testing.assert_allclose(Jd, fd_dot, atol=1e-7)


def _numeric_ik_count(robot: Robot, target: np.ndarray, rng: np.random.Generator, starts: int = 150) -> int:
    """Slow reference, on forward kinematics alone: Levenberg-Marquardt from many random starts
    (all at once, the Jacobian by central differences), distinct solutions counted."""
    scale = robot.length_scale
    q = rng.uniform(-np.pi, np.pi, (starts, 3))
    damping = np.full(starts, 1e-3)
    h, eye = 1e-6, np.eye(3)

    def residual(q):
        return forward_kinematics(robot, q) - target

    r = residual(q)
    for _ in range(200):
        J = np.stack([(residual(q + h * eye[i]) - residual(q - h * eye[i])) / (2 * h) for i in range(3)], axis=-1)
        JtJ = np.einsum("ski,skj->sij", J, J)
        step = np.linalg.solve(JtJ + damping[:, None, None] * eye, -np.einsum("ski,sk->si", J, r)[..., None])[..., 0]
        trial = residual(q + step)
        better = np.linalg.norm(trial, axis=-1) < np.linalg.norm(r, axis=-1)
        q = np.where(better[:, None], q + step, q)
        r = np.where(better[:, None], trial, r)
        damping = np.where(better, damping / 3.0, damping * 4.0).clip(1e-12, 1e8)
        if np.all((np.linalg.norm(r, axis=-1) <= 1e-13 * scale) | (damping >= 1e8)):
            break  # every start converged or stuck
    found: list[np.ndarray] = []
    for qi in np.angle(np.exp(1j * q[np.linalg.norm(r, axis=-1) <= 1e-10 * scale])):
        if not any(np.max(np.abs(np.angle(np.exp(1j * (qi - f))))) < 1e-5 for f in found):
            found.append(qi)
    return len(found)


def test_inverse_kinematics_round_trip_and_branch_count(rng):
    checked = 0
    counts = []
    for _ in range(25):
        robot = random_robot(rng, base_inertia=False)
        target = forward_kinematics(robot, rng.uniform(-np.pi, np.pi, 3))
        Q = inverse_kinematics(robot, target)
        valid = ~np.isnan(Q[:, 0])
        assert valid.any(), "a reachable target must have a solution"
        np.testing.assert_allclose(
            forward_kinematics(robot, Q[valid]), np.broadcast_to(target, (valid.sum(), 3)), atol=1e-9
        )
        n_ref = _numeric_ik_count(robot, target, rng)
        counts.append(valid.sum())
        assert valid.sum() == n_ref, f"closed form found {valid.sum()} branches, numeric reference {n_ref}"
        checked += 1
    assert checked == 25 and 4 in counts and 2 in counts


def test_inverse_kinematics_of_unreachable_point_is_all_nan(default_robot):
    far = np.array([5.0, 0.0, 0.3])
    assert np.isnan(inverse_kinematics(default_robot, far)).all()


def _assert_round_trip(robot: Robot, q: np.ndarray, start_among_branches: bool) -> None:
    """IK of FK(q) returns branches that all reach the target (1e-9 m), optionally q among them."""
    target = forward_kinematics(robot, q)
    Q = inverse_kinematics(robot, target)
    valid = ~np.isnan(Q[:, 0])
    assert valid.any()
    np.testing.assert_allclose(
        forward_kinematics(robot, Q[valid]), np.broadcast_to(target, (valid.sum(), 3)), atol=1e-9
    )
    if start_among_branches:
        assert np.any(np.max(np.abs(np.angle(np.exp(1j * (Q[valid] - q)))), axis=1) < 1e-6)


@pytest.mark.parametrize("alpha1", [0.0, np.pi, -np.pi])
def test_inverse_kinematics_degenerate_mu1_is_finite_and_exact(rng, alpha1):
    """mu1 = 0: axes 1 and 2 parallel; the quartic degenerates and no division by zero occurs."""
    robot = Robot(
        a=[0.3, 0.25, 0.2],
        d=[0.1, 0.05, 0.02],
        alpha=[alpha1, 0.7, 0.0],
        link_masses=np.ones(3),
        origin_masses=np.ones(3),
    )
    with np.errstate(all="raise"):
        for q in rng.uniform(-np.pi, np.pi, (20, 3)):
            _assert_round_trip(robot, q, start_among_branches=True)


def test_inverse_kinematics_degenerate_a1_is_finite_and_exact(rng):
    robot = Robot(
        a=[0.0, 0.25, 0.2],
        d=[0.3, 0.05, 0.02],
        alpha=[-np.pi / 2, 2.5, 0.0],
        link_masses=np.ones(3),
        origin_masses=np.ones(3),
    )
    for q in rng.uniform(-np.pi, np.pi, (20, 3)):
        _assert_round_trip(robot, q, start_among_branches=False)


def test_inverse_kinematics_vectorises_over_architectures(default_robot, rng):
    batch = default_robot.with_alpha(np.linspace(-2.5, -1.0, 6)[:, None], np.linspace(2.0, 4.0, 3))
    q = rng.uniform(-1, 1, (6, 3, 11, 3))
    p = forward_kinematics(batch, q)
    Q = inverse_kinematics(batch, p)
    assert Q.shape == (6, 3, 11, 4, 3)
    err = np.abs(forward_kinematics(batch, Q) - p[..., None, :])
    assert np.nanmax(err) < 1e-9
    # the original joint vector is one of the branches at every sample
    dist = np.max(np.abs(np.angle(np.exp(1j * (Q - q[..., None, :])))), axis=-1)
    assert np.all(np.nanmin(dist, axis=-1) < 1e-6)


def test_a_branch_that_misses_the_target_is_no_solution(default_robot, monkeypatch):
    """Where two roots of the quartic nearly merge, a machine's rounding can polish one branch to
    a point millimetres off the target (hypothesis found one on a CI machine, a = 0.3125 thrice,
    d2 = 0.375, alpha = (1, 1, 0), q = (0, pi, 0)): such a branch is NaN, like one with no real root."""
    from pipeline.model import kinematics

    q = np.array([0.3, -0.4, 1.1])
    p = forward_kinematics(default_robot, q)
    exact = inverse_kinematics(default_robot, p)
    solve = kinematics._ik_loop

    def off_by_a_millimetre(P, pf, Q):
        solve(P, pf, Q)
        Q[..., 3, :] = Q[..., 2, :] + 0.01  # one branch polished off the target

    monkeypatch.setattr(kinematics, "_ik_loop", off_by_a_millimetre)
    Q = inverse_kinematics(default_robot, p)
    assert np.isnan(Q[3]).all() and np.array_equal(Q[:3], exact[:3], equal_nan=True)

"""The same DH robot built in Pinocchio, as the independent reference of the tests."""

from __future__ import annotations

import numpy as np
import pinocchio as pin


def dh_placement(a: float, d: float, alpha: float) -> pin.SE3:
    """Tz(d) Tx(a) Rx(alpha): the fixed part of a distal DH transform after Rz(theta)."""
    ca, sa = np.cos(alpha), np.sin(alpha)
    rot = np.array([[1.0, 0.0, 0.0], [0.0, ca, -sa], [0.0, sa, ca]])
    return pin.SE3(rot, np.array([a, 0.0, d]))


def build_model(robot) -> pin.Model:
    """Joint i turns about z of its parent frame; masses are point masses in DH frames 1..3."""
    model = pin.Model()
    model.gravity = pin.Motion(np.array([0, 0, -robot.gravity]), np.zeros(3))
    parent = 0
    placement = pin.SE3.Identity()
    for i in range(3):
        joint = model.addJoint(parent, pin.JointModelRZ(), placement, f"joint{i + 1}")
        to_frame = dh_placement(robot.a[i], robot.d[i], robot.alpha[i])  # joint body -> DH frame i+1
        inertia = pin.Inertia.Zero()
        for mass, local in (
            (robot.link_masses[i], np.array([-robot.a[i] / 2.0, 0.0, 0.0])),
            (robot.origin_masses[i], np.zeros(3)),
        ):
            inertia += pin.Inertia(float(mass), to_frame.act(local), np.zeros((3, 3)))
        if i == 0 and robot.base_inertia > 0:
            inertia += pin.Inertia(0.0, np.zeros(3), np.diag([0.0, 0.0, float(robot.base_inertia)]))
        model.appendBodyToJoint(joint, inertia, pin.SE3.Identity())
        parent = joint
        placement = to_frame
    model.addFrame(pin.Frame("tool", parent, 0, placement, pin.FrameType.OP_FRAME))
    return model

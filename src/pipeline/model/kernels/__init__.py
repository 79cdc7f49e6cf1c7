"""Compiled per-sample kernels of the 3R model (numba, compiled once and cached to disk).

The public name of the kernels for the model's batched functions and the rig's plant. Every
kernel works on *one* architecture and *one* sample; the public modules loop them over batches of
architectures and samples. ``P`` is the packed parameter vector of
:meth:`pipeline.model.robot.Robot.packed`:

    a = P[0:3], d = P[3:6], lambda = P[6:9], mu = P[9:12], mE = P[12:15], m_origin = P[15:18],
    base inertia = P[18], g = P[19]

3-vectors are tuples; a frame set is ``(X, Z, O)``, each a 4-tuple of vectors: the x axis,
z axis and origin of DH frames 0..3 (Eq. 1) in base coordinates. Motion sets ``(W, WD, VO, AO)``
hold angular velocity, angular acceleration, origin velocity and origin acceleration per frame.

Topics: :mod:`.vector` (3-tuple algebra), :mod:`.frames` (DH frames, Jacobian, solve),
:mod:`.rnea` (motion recursion, J', Newton-Euler torques), :mod:`.ik` (closed-form inverse
kinematics), :mod:`.tracking` (path following along a branch).

Nothing is inlined at numba's level (``inline="always"``): LLVM inlines what pays. Inlining the
larger helpers too, or the 3-tuple algebra of :mod:`.vector`, made the compilation markedly longer
for the same sweep-kernel speed (``pipeline bench compile``).
"""

from .frames import frames, frames_cs, inverse_condition, jacobian, solve3
from .ik import angles_from_cs, inverse_kinematics_cs, quartic_real_roots
from .rnea import jacobian_dot, motion, rnea, rnea_from
from .tracking import (
    STATUS_BRANCH_JUMP,
    STATUS_NOT_FOLLOWED,
    STATUS_OK,
    STATUS_SINGULAR,
    STATUS_UNREACHABLE,
    follow_path,
    track_branch,
)
from .vector import NAN, ZERO3, add, cross, dot, norm, scale, sub

__all__ = [
    "NAN",
    "ZERO3",
    "add",
    "cross",
    "dot",
    "norm",
    "scale",
    "sub",
    "frames",
    "frames_cs",
    "inverse_condition",
    "jacobian",
    "solve3",
    "jacobian_dot",
    "motion",
    "rnea",
    "rnea_from",
    "angles_from_cs",
    "inverse_kinematics_cs",
    "quartic_real_roots",
    "STATUS_BRANCH_JUMP",
    "STATUS_NOT_FOLLOWED",
    "STATUS_OK",
    "STATUS_SINGULAR",
    "STATUS_UNREACHABLE",
    "follow_path",
    "track_branch",
]

"""The analytic model of the 3R robot of general geometry (paper Sections 5-7).

Arrays in, arrays out; every function broadcasts over a batch of architectures
(:meth:`Robot.with_alpha`) and over samples.

The names below are resolved when first used (PEP 562), so that a job importing a light module of
this package (``quadrature``, ``robot``) does not load numba and the compiled kernels with it. The
imports under ``TYPE_CHECKING`` say which module each name comes from, for type checkers and for
the stages' code hash (:mod:`pipeline.source_hash`), which reads them as this package's imports.
"""

from __future__ import annotations

import importlib
from typing import TYPE_CHECKING

if TYPE_CHECKING:
    from .dynamics import coriolis_centrifugal, gravity, inverse_dynamics, mass_matrix
    from .kinematics import forward_kinematics, inverse_kinematics, jacobian, jacobian_dot
    from .robot import Robot

#: each public name and the module of this package that defines it
_SOURCES = {
    "Robot": "robot",
    "forward_kinematics": "kinematics",
    "inverse_kinematics": "kinematics",
    "jacobian": "kinematics",
    "jacobian_dot": "kinematics",
    "inverse_dynamics": "dynamics",
    "mass_matrix": "dynamics",
    "coriolis_centrifugal": "dynamics",
    "gravity": "dynamics",
}

__all__ = [
    "Robot",
    "forward_kinematics",
    "inverse_kinematics",
    "jacobian",
    "jacobian_dot",
    "inverse_dynamics",
    "mass_matrix",
    "coriolis_centrifugal",
    "gravity",
]


def __getattr__(name: str):
    if name in _SOURCES:
        value = getattr(importlib.import_module(f".{_SOURCES[name]}", __name__), name)
        globals()[name] = value  # resolved once
        return value
    raise AttributeError(f"module {__name__!r} has no attribute {name!r}")


def __dir__() -> list[str]:
    return sorted({*globals(), *_SOURCES})

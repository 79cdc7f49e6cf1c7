"""The 3R robot of general geometry: distal DH parameters (Eq. 1) and the point-mass model (Sec. 8.1).

Conventions (docs/method.md, "What the paper means, stated exactly"):

* Distal DH: ``A_i = Rz(theta_i) Tz(d_i) Tx(a_i) Rx(alpha_i)``, lambda_i = cos alpha_i,
  mu_i = sin alpha_i. Frame 0 is the base, z0 points up, gravity is ``-g`` along z0.
* Point masses, each fixed in one DH frame j (j = 1, 2, 3): the link mass ``mE_j`` at the middle
  of the link's a-segment, ``(-a_j/2, 0, 0)`` in frame j, and an origin mass at ``(0, 0, 0)`` in
  frame j: ``m1`` (servo + reducer of joint 2), ``m2`` (servo + reducer of joint 3) and the load
  ``mC``. An optional rotational inertia ``base_inertia`` of the rotating base about z0.

A :class:`Robot` may be a *batch* of architectures: every parameter carries leading batch axes
``robot.shape``. Kernels broadcast those axes against the *leading* axes of their joint or
Cartesian arguments, so a robot of shape ``(A1, A2)`` and ``q`` of shape ``(A1, A2, T, 3)`` (or
``(1, 1, T, 3)``) give results of shape ``(A1, A2, T, ...)``.
"""

from __future__ import annotations

from dataclasses import dataclass, field, replace

import numpy as np

#: Names of the six point masses, in the order of :attr:`Robot.link_masses`/:attr:`Robot.origin_masses`.
LINK_MASS_NAMES = ("mE1", "mE2", "mE3")
ORIGIN_MASS_NAMES = ("m1", "m2", "mC")

#: Length of the packed parameter vector handed to the compiled kernels (see :meth:`Robot.packed`).
N_PARAMS = 20
STANDARD_GRAVITY = 9.81


@dataclass(frozen=True)
class Robot:
    """DH geometry and mass model of one architecture or a batch of them (arrays ``(*shape, 3)``)."""

    a: np.ndarray
    d: np.ndarray
    alpha: np.ndarray
    link_masses: np.ndarray  # (..., 3): mE1, mE2, mE3
    origin_masses: np.ndarray  # (..., 3): m1, m2, mC
    base_inertia: np.ndarray = field(default_factory=lambda: np.zeros(()))
    gravity: float = STANDARD_GRAVITY

    def __post_init__(self) -> None:
        arrays = {
            name: np.asarray(getattr(self, name), dtype=float)
            for name in ("a", "d", "alpha", "link_masses", "origin_masses", "base_inertia")
        }
        for name in ("a", "d", "alpha", "link_masses", "origin_masses"):
            if arrays[name].shape[-1:] != (3,):
                raise ValueError(f"robot field {name!r} must end in an axis of length 3, got {arrays[name].shape}")
        shape = np.broadcast_shapes(
            *(arrays[n].shape[:-1] for n in ("a", "d", "alpha", "link_masses", "origin_masses")),
            arrays["base_inertia"].shape,
        )
        for name, value in arrays.items():
            target = shape if name == "base_inertia" else shape + (3,)
            object.__setattr__(self, name, np.broadcast_to(value, target))
        if np.any(arrays["link_masses"] < 0) or np.any(arrays["origin_masses"] < 0):
            raise ValueError("robot masses must be non-negative")
        if np.any(arrays["base_inertia"] < 0):
            raise ValueError("robot base_inertia must be non-negative")

    # ------------------------------------------------------------------ construction
    @classmethod
    def from_config(cls, robot: dict) -> Robot:
        """Build from the config's robot section: ``{a, d, alpha, masses: {mE1, m1, ...}, base_inertia?}``."""
        try:
            masses = robot["masses"]
            link = [float(masses[n]) for n in LINK_MASS_NAMES]
            origin = [float(masses[n]) for n in ORIGIN_MASS_NAMES]
            return cls(
                a=np.asarray(robot["a"], dtype=float),
                d=np.asarray(robot["d"], dtype=float),
                alpha=np.asarray(robot["alpha"], dtype=float),
                link_masses=np.asarray(link),
                origin_masses=np.asarray(origin),
                base_inertia=np.asarray(float(robot.get("base_inertia", 0.0))),
                gravity=float(robot.get("gravity", STANDARD_GRAVITY)),
            )
        except KeyError as exc:
            raise ValueError(f"robot config lacks field {exc.args[0]!r}") from None

    def with_alpha(self, alpha1, alpha2) -> Robot:
        """The same robot with torsion angles alpha1, alpha2 replaced; arrays give a batch.

        The batch shape is ``broadcast(alpha1, alpha2)`` broadcast with the robot's own shape;
        alpha3 (which does not affect the position of the end point) is kept.
        """
        a1, a2 = np.broadcast_arrays(np.asarray(alpha1, float), np.asarray(alpha2, float))
        shape = np.broadcast_shapes(a1.shape, self.shape)
        alpha = np.empty(shape + (3,))
        alpha[..., 0] = a1
        alpha[..., 1] = a2
        alpha[..., 2] = self.alpha[..., 2]
        return replace(self, alpha=alpha)

    # ------------------------------------------------------------------ views
    @property
    def shape(self) -> tuple[int, ...]:
        """Batch shape (``()`` for one architecture)."""
        return self.a.shape[:-1]

    @property
    def length_scale(self) -> np.ndarray:
        """A characteristic length, ``sum |a| + |d|``, for relative tolerances."""
        return np.sum(np.abs(self.a) + np.abs(self.d), axis=-1)

    def packed(self) -> np.ndarray:
        """Parameters packed for the compiled kernels, shape ``(*shape, N_PARAMS)``.

        Layout: a(0:3), d(3:6), cos alpha(6:9), sin alpha(9:12), link masses(12:15),
        origin masses(15:18), base inertia(18), gravity(19).
        """
        out = np.empty(self.shape + (N_PARAMS,))
        out[..., 0:3] = self.a
        out[..., 3:6] = self.d
        out[..., 6:9] = np.cos(self.alpha)
        out[..., 9:12] = np.sin(self.alpha)
        out[..., 12:15] = self.link_masses
        out[..., 15:18] = self.origin_masses
        out[..., 18] = self.base_inertia
        out[..., 19] = self.gravity
        return out

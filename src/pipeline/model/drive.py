"""The drive train between motor and link, joint side (docs/formats.md, drive.parquet; Sec. 8.1's friction).

The rigid-body torque tau_rb of Eq. 13 is what the link needs. The motor, seen through its gear
(every quantity joint side: torque times N, inertia times N^2), delivers

    tau_m = k (tau_rb + N^2 Jm theta'') + N Tc s(theta') + N^2 B theta'',    s = tanh(theta' / speed)

with k = 1 / eta while the motor drives the link ((tau_rb + N^2 Jm theta'') theta' >= 0) and
k = eta while the link drives the motor. Power balance, per axis and sample:

    tau_m theta' = tau_rb theta' + rotor + gear + friction,
    rotor = N^2 Jm theta'' theta' (stored, zero over a cycle), gear = (k - 1)(tau_rb + N^2 Jm theta'') theta' >= 0,
    friction = N Tc s theta' + N^2 B theta'^2 >= 0,

and, when a winding resistance is given, the copper loss R i^2 = copper tau_m^2 with
copper = R / (Kt N)^2 [W / (N m)^2]. Energies (Eq. 15-16 with these powers): ``mechanical`` is
the link's absolute energy (the paper's), ``drive`` what the motor shaft delivers, ``electrical``
that plus the copper loss; with ``regenerative`` the energy fed back is counted (signed
integral), without it it is dissipated (only the motoring part counts).

s rises from -1 to 1 over a speed ``coulomb_speed`` that a drive's friction sets (identified from
the slow samples of the logs, :func:`pipeline.analysis.coulomb_transition.coulomb_smoothing`; the config's
``drive.coulomb_speed`` where it is not identified). A servo holding a joint at rest dithers about
it: the logged |tau theta'| there is |tau| times the dither's mean speed (:func:`logged_abs_power`),
energy no model of the planned motion has.

Arrays broadcast over leading axes: parameters (3,) or (..., 3), signals (..., T, 3).
"""

from __future__ import annotations

from dataclasses import dataclass, field

import numpy as np

from .quadrature import trapezoid

#: the parameters of the torque model, joint side, in the order of drive.parquet
PARAMETERS = ("rotor_inertia", "coulomb", "viscous", "efficiency")
#: the joint speed over which the Coulomb friction's sign is smoothed (tanh) [rad/s]
SMOOTHING = "coulomb_speed"
#: and the servo's velocity dither while it holds the joint at rest [rad/s]
DITHER = "dither_speed"
ALL_PARAMETERS = (*PARAMETERS, SMOOTHING, DITHER)
UNITS = {
    "rotor_inertia": "kg m^2",
    "coulomb": "N m",
    "viscous": "N m s/rad",
    "efficiency": "1",
    SMOOTHING: "rad/s",
    DITHER: "rad/s",
}
#: the default Coulomb smoothing speed [rad/s] (the config's ``drive.coulomb_speed`` replaces it)
COULOMB_SPEED = 0.01
#: the value of each parameter of a loss-free drive (the smoothing: the default speed)
NEUTRAL = {
    "rotor_inertia": 0.0,
    "coulomb": 0.0,
    "viscous": 0.0,
    "efficiency": 1.0,
    SMOOTHING: COULOMB_SPEED,
    DITHER: 0.0,
}
OBJECTIVES = ("mechanical", "drive", "electrical")


@dataclass(frozen=True)
class DriveTrain:
    """Joint-side drive parameters per axis (3,): N^2 Jm, N Tc, N^2 B, eta; optional copper
    coefficient R / (Kt N)^2 (None: no resistance given, no electrical energy)."""

    rotor_inertia: np.ndarray = field(default_factory=lambda: np.zeros(3))
    coulomb: np.ndarray = field(default_factory=lambda: np.zeros(3))
    viscous: np.ndarray = field(default_factory=lambda: np.zeros(3))
    efficiency: np.ndarray = field(default_factory=lambda: np.ones(3))
    copper: np.ndarray | None = None
    dither_speed: np.ndarray = field(default_factory=lambda: np.zeros(3))
    coulomb_speed: float | np.ndarray = COULOMB_SPEED  # per axis or one for all

    def __post_init__(self) -> None:
        for name in ALL_PARAMETERS:
            object.__setattr__(self, name, np.asarray(getattr(self, name), float))
        if self.copper is not None:
            object.__setattr__(self, "copper", np.asarray(self.copper, float))
        if np.any(self.efficiency <= 0.0) or np.any(self.efficiency > 1.0):
            raise ValueError(f"gear efficiency must lie in (0, 1], got {self.efficiency.tolist()}")
        if np.any(self.coulomb_speed <= 0.0):
            raise ValueError(f"the Coulomb smoothing speed must be above zero, got {self.coulomb_speed.tolist()}")

    @classmethod
    def from_values(cls, values: dict, copper=None, speed: float = COULOMB_SPEED) -> DriveTrain:
        """From ``{parameter: (3,) values}``; a missing or NaN value is the neutral one (the
        smoothing speed's: ``speed``), and an estimate outside the physical range (a loss below
        zero, an efficiency above one: the scatter of a loss-free axis) is held at its bound."""
        neutral = {**NEUTRAL, SMOOTHING: speed}
        out = {}
        for name in ALL_PARAMETERS:
            v = np.asarray(values.get(name, np.full(3, neutral[name])), float)
            v = np.where(np.isfinite(v) & ((v > 0.0) if name == SMOOTHING else True), v, neutral[name])
            out[name] = np.minimum(v, 1.0) if name == "efficiency" else np.maximum(v, 0.0)
        return cls(**out, copper=copper)

    def values(self) -> dict[str, np.ndarray]:
        """Every parameter's (3,) values, and ``copper`` when given."""
        out = {name: getattr(self, name) for name in ALL_PARAMETERS}
        if self.copper is not None:
            out["copper"] = self.copper
        return out

    def packed(self) -> np.ndarray:
        """(5, 3) rows N^2 Jm, N Tc, N^2 B, eta, copper (0 when none): for compiled kernels."""
        copper = np.zeros(3) if self.copper is None else self.copper
        return np.ascontiguousarray(
            np.stack([self.rotor_inertia, self.coulomb, self.viscous, self.efficiency, copper]), dtype=float
        )


def smooth_sign(qd, speed=COULOMB_SPEED) -> np.ndarray:
    """The Coulomb friction's sign, smoothed over ``speed``: tanh(theta' / speed)."""
    return np.tanh(np.asarray(qd, float) / speed)


def drive_ratio(drive: DriveTrain, load, qd) -> np.ndarray:
    """k = 1 / eta where ``load`` (tau_rb + N^2 Jm theta'') times theta' >= 0, else eta."""
    return np.where(np.asarray(load) * np.asarray(qd) >= 0.0, 1.0 / drive.efficiency, drive.efficiency)


def _torque(drive: DriveTrain, tau_rb, qd, qdd) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """(load tau_rb + N^2 Jm theta'', its ratio k, the motor torque tau_m)."""
    load = tau_rb + drive.rotor_inertia * qdd
    k = drive_ratio(drive, load, qd)
    return load, k, k * load + drive.coulomb * smooth_sign(qd, drive.coulomb_speed) + drive.viscous * qd


def motor_torque(drive: DriveTrain, tau_rb, qd, qdd) -> np.ndarray:
    """Joint-side motor torque tau_m (..., T, 3) for the link's rigid-body torque ``tau_rb``."""
    return _torque(drive, *(np.asarray(x, float) for x in (tau_rb, qd, qdd)))[2]


def power_flow(drive: DriveTrain, tau_rb, qd, qdd) -> dict[str, np.ndarray]:
    """Per sample and axis [W]: ``link`` (tau_rb theta'), ``rotor``, ``gear``, ``friction``,
    ``motor`` (their sum, tau_m theta'), ``copper`` (zero without a resistance) and ``electrical``."""
    tau_rb, qd, qdd = (np.asarray(x, float) for x in (tau_rb, qd, qdd))
    load, k, tau_m = _torque(drive, tau_rb, qd, qdd)
    copper = (drive.copper if drive.copper is not None else 0.0) * tau_m**2
    flow = {
        "link": tau_rb * qd,
        "rotor": drive.rotor_inertia * qdd * qd,
        "gear": (k - 1.0) * load * qd,
        "friction": (tau_m - k * load) * qd,
        "motor": tau_m * qd,
        "copper": copper,
    }
    flow["electrical"] = flow["motor"] + copper
    return flow


def logged_abs_power(drive: DriveTrain, tau_m, qd) -> np.ndarray:
    """The |P| = |tau theta'| a logger integrates: its velocity reading is theta' plus a dither n
    about it (encoder quantisation, the loop hunting while the servo holds the joint) of mean
    speed E|n| = ``dither_speed``, so |P| = |tau| E|theta' + n|, for a normal n (sigma = dither
    sqrt(pi/2)) the folded normal's mean sigma sqrt(2/pi) exp(-theta'^2 / 2 sigma^2) +
    |theta'| erf(|theta'| / sigma sqrt(2)): |tau| dither at rest, |tau theta'| once the joint
    moves a few dithers fast."""
    from scipy.special import erf

    tau_m, qd = np.asarray(tau_m, float), np.abs(np.asarray(qd, float))
    sigma = np.asarray(drive.dither_speed, float) * np.sqrt(np.pi / 2.0)
    safe = np.where(sigma > 0.0, sigma, 1.0)
    folded = safe * np.sqrt(2.0 / np.pi) * np.exp(-0.5 * (qd / safe) ** 2) + qd * erf(qd / (safe * np.sqrt(2.0)))
    return np.abs(tau_m) * np.where(sigma > 0.0, folded, qd)


def cycle_energy(power, t, regenerative: bool) -> np.ndarray:
    """Energy over the samples t (T,) of a power (..., T, 3): signed with ``regenerative``
    (energy fed back counts), else the motoring part only (fed-back energy is dissipated)."""
    power = np.asarray(power, float)
    return trapezoid(power if regenerative else np.maximum(power, 0.0), np.asarray(t, float), axis=-2)


def objective_energies(drive: DriveTrain, t, tau_rb, qd, qdd, regenerative: bool = False) -> dict[str, np.ndarray]:
    """Per axis (..., 3) the energy of each objective: ``mechanical`` (integral of |tau_rb theta'|,
    Eq. 16's absolute), ``drive`` and, with a copper coefficient, ``electrical`` [J]."""
    flow = power_flow(drive, tau_rb, qd, qdd)
    out = {"mechanical": trapezoid(np.abs(flow["link"]), np.asarray(t, float), axis=-2)}
    out["drive"] = cycle_energy(flow["motor"], t, regenerative)
    if drive.copper is not None:
        out["electrical"] = cycle_energy(flow["electrical"], t, regenerative)
    return out

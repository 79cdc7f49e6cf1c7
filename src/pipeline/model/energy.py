"""Mechanical power and energy of a motion (Eq. 14-16; Table V's |POWER| and |ENERGY|).

Per axis i: P_i = tau_i theta'_i. Over a cycle, the signed energy is the integral of P_i, the
absolute energy the integral of |P_i|, and the motoring energy the integral of max(P_i, 0) (what
the drives spend when nothing is regenerated). Totals sum the axes. Integrals use the trapezoid
rule on the given (possibly uneven) sample times.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from .quadrature import cumulative_trapezoid, trapezoid


@dataclass(frozen=True)
class Energy:
    """Per-axis energies (..., 3) [J] and their totals (...)."""

    signed: np.ndarray
    absolute: np.ndarray
    motoring: np.ndarray

    @property
    def total_signed(self) -> np.ndarray:
        return self.signed.sum(-1)

    @property
    def total_absolute(self) -> np.ndarray:
        return self.absolute.sum(-1)

    @property
    def total_motoring(self) -> np.ndarray:
        return self.motoring.sum(-1)


def power(tau, qd) -> np.ndarray:
    """Axis power P_i = tau_i theta'_i (Eq. 14, per axis): (..., T, 3)."""
    return np.asarray(tau, float) * np.asarray(qd, float)


def energy(t, tau, qd) -> Energy:
    """Energy over the samples t (T,) of torques and velocities (..., T, 3) (Eq. 16)."""
    P = power(tau, qd)
    t = np.asarray(t, float)
    return Energy(
        signed=trapezoid(P, t, axis=-2),
        absolute=trapezoid(np.abs(P), t, axis=-2),
        motoring=trapezoid(np.maximum(P, 0.0), t, axis=-2),
    )


def cumulative_energy(t, tau, qd, absolute: bool = False) -> np.ndarray:
    """E_i(t) from the start of the samples (Eq. 15 as an integral), (..., T, 3), E(t0) = 0."""
    P = power(tau, qd)
    if absolute:
        P = np.abs(P)
    return cumulative_trapezoid(P, np.asarray(t, float), axis=-2, initial=0.0)

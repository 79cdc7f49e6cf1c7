"""Jerk-limited point-to-point moves (ACR-style VEL/ACC/DEC/JRK S-curves, Table I).

A move of signed distance ``D`` from rest to rest has seven segments of constant jerk:
jerk up, constant acceleration, jerk down, cruise, jerk down, constant deceleration, jerk up.
The peak velocity is the VEL limit when the move is long enough, otherwise the largest one that
fits (found with :func:`scipy.optimize.brentq`). Moves are vectorised over any number of axes.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np


@dataclass(frozen=True)
class Limits:
    """Common motion limits (positive): velocity, acceleration, deceleration, jerk."""

    velocity: float
    acceleration: float
    deceleration: float
    jerk: float

    def __post_init__(self) -> None:
        for name in ("velocity", "acceleration", "deceleration", "jerk"):
            if not getattr(self, name) > 0:
                raise ValueError(f"S-curve limit {name!r} must be positive, got {getattr(self, name)!r}")

    @classmethod
    def from_config(cls, cfg: dict) -> Limits:
        return cls(float(cfg["velocity"]), float(cfg["acceleration"]), float(cfg["deceleration"]), float(cfg["jerk"]))


def _ramp(v: float, acc: float, jerk: float) -> tuple[float, float]:
    """(jerk time, constant-acceleration time) to go from rest to speed v."""
    if v * jerk >= acc * acc:
        return acc / jerk, v / acc - acc / jerk
    return float(np.sqrt(v / jerk)), 0.0


def _ramp_distance(v: float, acc: float, jerk: float) -> float:
    tj, tc = _ramp(v, acc, jerk)
    return v * (2 * tj + tc) / 2.0  # the velocity ramp is point-symmetric: mean speed v/2


def move_segments(distance: float, limits: Limits) -> tuple[np.ndarray, np.ndarray]:
    """Durations (7,) and jerks (7,) of a rest-to-rest move of signed ``distance``."""
    dist = abs(float(distance))
    if dist == 0.0:
        return np.zeros(7), np.zeros(7)
    L = limits

    def travelled(v: float) -> float:
        return _ramp_distance(v, L.acceleration, L.jerk) + _ramp_distance(v, L.deceleration, L.jerk)

    if travelled(L.velocity) <= dist:
        v = L.velocity
        cruise = (dist - travelled(v)) / v
    else:
        from scipy.optimize import brentq  # only a short move needs it: a job without one skips the import

        v = brentq(lambda s: travelled(s) - dist, 1e-12 * L.velocity, L.velocity, xtol=1e-15, rtol=1e-15)
        cruise = 0.0
    tja, tca = _ramp(v, L.acceleration, L.jerk)
    tjd, tcd = _ramp(v, L.deceleration, L.jerk)
    durations = np.array([tja, tca, tja, cruise, tjd, tcd, tjd])
    sign = np.sign(distance)
    jerks = sign * L.jerk * np.array([1.0, 0.0, -1.0, 0.0, -1.0, 0.0, 1.0])
    return durations, jerks


@dataclass(frozen=True)
class MoveProgram:
    """Rest-to-rest moves of several axes: ``starts`` (n_axes, n_moves) times, ``distances``."""

    home: np.ndarray  # (n_axes,)
    starts: np.ndarray  # (n_axes, n_moves)
    distances: np.ndarray  # (n_axes, n_moves)
    limits: Limits

    def __post_init__(self) -> None:
        segs = [[move_segments(dd, self.limits) for dd in row] for row in self.distances]
        durations = np.array([[s[0] for s in row] for row in segs])  # (axes, moves, 7)
        jerks = np.array([[s[1] for s in row] for row in segs])
        object.__setattr__(self, "durations", durations)
        object.__setattr__(self, "jerks", jerks)
        ends = self.starts + durations.sum(-1)
        overlap = ends[:, :-1] > self.starts[:, 1:] + 1e-12
        if overlap.any():
            axis, move = np.argwhere(overlap)[0]
            raise ValueError(
                f"move {move + 1} of axis {axis + 1} lasts {durations[axis, move].sum():.3f} s and "
                f"overlaps the next move at {self.starts[axis, move + 1]:.3f} s: raise the limits"
            )

    @property
    def move_durations(self) -> np.ndarray:
        """Duration of every move, (n_axes, n_moves)."""
        return self.durations.sum(-1)

    def evaluate(self, t) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
        """Position, velocity, acceleration of every axis at times t: each (*t.shape, n_axes).

        The moves are laid out as one sequence of constant-jerk segments per axis (a rest
        segment before, between and after the moves), the exact state is integrated from knot
        to knot, and each sample is evaluated on its segment's cubic.
        """
        t = np.asarray(t, dtype=float)
        n_axes, n_moves, _ = self.durations.shape
        rest = np.zeros((n_axes, n_moves, 1))
        seg_dur = np.concatenate([self.durations, rest], axis=-1).reshape(n_axes, -1)  # move + rest
        seg_jerk = np.concatenate([self.jerks, rest], axis=-1).reshape(n_axes, -1)
        seg_start = np.concatenate(
            [self.starts[..., None], self.starts[..., None] + np.cumsum(self.durations, -1)], axis=-1
        ).reshape(n_axes, -1)
        is_rest = np.tile(np.r_[np.zeros(7, bool), True], n_moves)
        # a rest segment before the first move
        seg_start = np.concatenate([np.full((n_axes, 1), -1e6), seg_start], axis=1)
        seg_jerk = np.concatenate([np.zeros((n_axes, 1)), seg_jerk], axis=1)
        seg_dur = np.concatenate([np.zeros((n_axes, 1)), seg_dur], axis=1)
        is_rest = np.r_[True, is_rest]
        n_seg = seg_start.shape[1]
        sp, sv, sa = (np.zeros((n_axes, n_seg)) for _ in range(3))
        sp[:, 0] = self.home
        for k in range(1, n_seg):
            h = seg_dur[:, k - 1] if not is_rest[k - 1] else 0.0
            j = seg_jerk[:, k - 1]
            pk, vk, ak = sp[:, k - 1], sv[:, k - 1], sa[:, k - 1]
            sp[:, k] = pk + vk * h + ak * h**2 / 2 + j * h**3 / 6
            if not is_rest[k]:
                sv[:, k] = vk + ak * h + j * h**2 / 2
                sa[:, k] = ak + j * h
        idx = np.sum(t[..., None, None] >= seg_start, axis=-1) - 1  # (*t, axes)
        idx = np.maximum(idx, 0)
        ax = np.arange(n_axes)
        h = t[..., None] - seg_start[ax, idx]
        pk, vk, ak, j = sp[ax, idx], sv[ax, idx], sa[ax, idx], seg_jerk[ax, idx]
        pos = pk + vk * h + ak * h**2 / 2 + j * h**3 / 6
        vel = vk + ak * h + j * h**2 / 2
        acc = ak + j * h
        return pos, vel, acc

"""Vector algebra on 3-tuples (LLVM inlines them into every compiled kernel).

Kernels work on *one* architecture and *one* sample (conventions: :mod:`pipeline.model.kernels`).
"""

from __future__ import annotations

import math

import numpy as np
from numba import njit

NAN = np.nan
ZERO3 = (0.0, 0.0, 0.0)


@njit(cache=True)
def add(u, v):
    """u + v."""
    return (u[0] + v[0], u[1] + v[1], u[2] + v[2])


@njit(cache=True)
def sub(u, v):
    """u - v."""
    return (u[0] - v[0], u[1] - v[1], u[2] - v[2])


@njit(cache=True)
def scale(k, u):
    """k u."""
    return (k * u[0], k * u[1], k * u[2])


@njit(cache=True)
def cross(u, v):
    """u x v."""
    return (u[1] * v[2] - u[2] * v[1], u[2] * v[0] - u[0] * v[2], u[0] * v[1] - u[1] * v[0])


@njit(cache=True)
def dot(u, v):
    """u . v."""
    return u[0] * v[0] + u[1] * v[1] + u[2] * v[2]


@njit(cache=True)
def norm(u):
    """|u|."""
    return math.sqrt(dot(u, u))

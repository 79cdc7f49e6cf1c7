"""Broadcasting of a robot batch against the leading axes of per-sample arrays.

The compiled loops see a flat architecture axis (NP) and a flat sample axis (NQ); this module
maps the public shapes onto them and back.
"""

from __future__ import annotations

import numpy as np

from .robot import N_PARAMS, Robot


def flatten(robot: Robot, arrays, core_ndims):
    """Broadcast ``arrays`` (each with ``core_ndims[i]`` trailing core axes) against the robot.

    Returns ``(P, flat, batch_shape, n_robot_axes)`` where ``P`` has shape (NP, N_PARAMS), each
    ``flat[i]`` has shape (NP, NQ, *core_i) and ``batch_shape`` is the full broadcast batch shape
    (robot axes first). The robot's axes are aligned with the leading axes of the arrays.
    """
    arrays = [np.asarray(x, dtype=float) for x in arrays]
    nr = len(robot.shape)
    batch_parts = []
    for x, nc in zip(arrays, core_ndims):
        bshape = x.shape[: x.ndim - nc]
        if len(bshape) < nr:
            raise ValueError(f"argument of shape {x.shape} has fewer batch axes than the robot batch {robot.shape}")
        batch_parts.append(bshape)
    lead = np.broadcast_shapes(robot.shape, *(b[:nr] for b in batch_parts))
    rest = np.broadcast_shapes(*(b[nr:] for b in batch_parts))
    batch = lead + rest
    n_p = int(np.prod(lead, dtype=np.int64))
    n_q = int(np.prod(rest, dtype=np.int64))
    P = kernel_argument(np.broadcast_to(robot.packed(), lead + (N_PARAMS,)).reshape(n_p, N_PARAMS))
    flat = []
    for x, nc in zip(arrays, core_ndims):
        core = x.shape[x.ndim - nc :]
        flat.append(kernel_argument(np.broadcast_to(x, batch + core).reshape((n_p, n_q) + core)))
    return P, flat, batch, nr


def kernel_argument(x: np.ndarray) -> np.ndarray:
    """``x`` C-contiguous and read-only, however it was broadcast: numba compiles a kernel for each
    layout and writability it is called with, so one form means one compiled specialisation per
    kernel (the one ``pipeline compile`` caches), not one per call pattern."""
    x = np.ascontiguousarray(x)
    if x.flags.writeable:
        x = x.view()
        x.flags.writeable = False
    return x


def unflatten(out: np.ndarray, batch_shape) -> np.ndarray:
    """Inverse of :func:`flatten` for one result of shape (NP, NQ, *core)."""
    return out.reshape(tuple(batch_shape) + out.shape[2:])

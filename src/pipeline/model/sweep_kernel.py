"""The fused sweep kernel: IK + path following + dynamics + energy for a batch of architectures.

For every architecture and every start branch it computes, without storing the trajectories,
the per-axis signed, absolute and motoring energy of one cycle of a task path (Algorithm 3's
COMPUTED_ENERGY). It is the same computation as :func:`~pipeline.model.path.follow_path`,
:func:`~pipeline.model.dynamics.inverse_dynamics` and :func:`~pipeline.model.energy.energy`
(tested to agree), in one compiled pass that runs in parallel over architectures: the loop
releases the GIL, and each of the ``threads`` Python threads its caller gives runs it on a share of
them (numba's ``parallel=True`` did the same at a compile cost of about 1 s more, for the same
speed, and would bring numba's threading layer). The caller's ``threads`` is the only source of the
thread count: a job passes its rule's ``threads``.
"""

from __future__ import annotations

from concurrent.futures import ThreadPoolExecutor
from dataclasses import dataclass

import numpy as np
from numba import njit

from . import kernels as K
from ._batching import kernel_argument
from .drive import DriveTrain
from .energy import Energy
from .path import DEFAULT_MAX_STEP, DEFAULT_MIN_CONDITION, Status
from .robot import Robot

#: the energies the kernel integrates per axis, in the order of its output's measure axis
MEASURES = (
    "signed",
    "absolute",
    "motoring",
    "drive_motoring",
    "drive_signed",
    "electrical_motoring",
    "electrical_signed",
)


@njit(cache=True, nogil=True)
def _sweep_loop(P, order, t, p, v, a, max_step, min_condition, D, speed, E, status):
    n_t = t.shape[0]
    n_d = D.shape[0]  # drive trains (loss draws): each architecture's path is followed once for all
    n_m = E.shape[3]  # 3: the link's energies only; 7: also through the drive trains D; 0: feasibility only
    # one thread's scratch, overwritten for every architecture
    CALL = np.empty((n_t, 4, 6))
    T = np.empty(8)
    q = np.empty((n_t, 3))
    qd = np.empty((n_t, 3))
    qdd = np.empty((n_t, 3))
    tau = np.empty((n_t, 3))
    prev = np.empty((n_m, 3))  # every measure's power at the previous sample
    cur = np.empty((n_m, 3))
    solved = np.zeros(1, dtype=np.int64)
    for k in range(order.shape[0]):
        i = order[k]  # a fixed shuffle spreads the feasible (costly) architectures over threads
        solved[0] = 0  # a new architecture: no sample's IK solved yet
        followed = False
        for b in range(4):
            if n_m == 0 and followed:  # feasibility only: one branch that follows the path settles it
                status[i, b] = K.STATUS_NOT_FOLLOWED
                continue
            st = K.follow_path(P[i], CALL, solved, p, T, t, v, a, b, max_step, min_condition, q, qd, qdd, tau, n_m > 0)
            status[i, b] = st
            followed = st == K.STATUS_OK
            for d in range(n_d):
                for m in range(n_m):
                    for j in range(3):
                        E[i, d, b, m, j] = 0.0 if st == K.STATUS_OK else np.nan
            if st != K.STATUS_OK or n_m == 0:
                continue
            if n_m == 3:  # the link's energies only: the lean loop
                for n in range(1, n_t):
                    h = 0.5 * (t[n] - t[n - 1])
                    for j in range(3):
                        p1 = tau[n, j] * qd[n, j]
                        p0 = tau[n - 1, j] * qd[n - 1, j]
                        E[i, 0, b, 0, j] += h * (p1 + p0)
                        E[i, 0, b, 1, j] += h * (abs(p1) + abs(p0))
                        E[i, 0, b, 2, j] += h * (max(p1, 0.0) + max(p0, 0.0))
                for d in range(1, n_d):
                    for m in range(3):
                        for j in range(3):
                            E[i, d, b, m, j] = E[i, 0, b, m, j]
                continue
            for d in range(n_d):
                for n in range(n_t):
                    for j in range(3):
                        link = tau[n, j] * qd[n, j]
                        cur[0, j] = link
                        cur[1, j] = abs(link)
                        cur[2, j] = max(link, 0.0)
                        # the drive train (pipeline.model.drive.motor_torque), joint side
                        load = tau[n, j] + D[d, 0, j] * qdd[n, j]
                        ratio = 1.0 / D[d, 3, j] if load * qd[n, j] >= 0.0 else D[d, 3, j]
                        tm = ratio * load + D[d, 1, j] * np.tanh(qd[n, j] / speed[d, j]) + D[d, 2, j] * qd[n, j]
                        motor = tm * qd[n, j]
                        elec = motor + D[d, 4, j] * tm * tm
                        cur[3, j] = max(motor, 0.0)
                        cur[4, j] = motor
                        cur[5, j] = max(elec, 0.0)
                        cur[6, j] = elec
                    if n > 0:
                        h = 0.5 * (t[n] - t[n - 1])
                        for m in range(n_m):
                            for j in range(3):
                                E[i, d, b, m, j] += h * (cur[m, j] + prev[m, j])
                    for m in range(n_m):
                        for j in range(3):
                            prev[m, j] = cur[m, j]


def _run_loop(P: np.ndarray, order: np.ndarray, *rest, threads: int = 1) -> None:
    """:func:`_sweep_loop` over the architectures ``order``, split over ``threads`` threads (one:
    in the calling thread)."""
    shares = np.array_split(order, max(1, min(int(threads), order.size)))
    if len(shares) == 1:
        _sweep_loop(P, order, *rest)
        return
    with ThreadPoolExecutor(len(shares), thread_name_prefix="r3energy-sweep") as pool:
        for f in [pool.submit(_sweep_loop, P, share, *rest) for share in shares]:
            f.result()


def _run(robot: Robot, t, p, v, a, max_step, min_condition, trains, E: np.ndarray, threads: int) -> np.ndarray:
    """:func:`_sweep_loop` over every architecture of ``robot`` through the drive ``trains``, its
    energies into ``E`` (architectures, trains, 4, measures, 3; no measure: feasibility only); the
    status (architectures, 4)."""
    # read-only, as the model's public functions pass them: the IK, path and RNEA helpers the
    # two share compile once (numba specialises on writability)
    P = kernel_argument(robot.packed().reshape(-1, robot.packed().shape[-1]))
    t, p, v, a = (kernel_argument(np.asarray(x, dtype=float)) for x in (t, p, v, a))
    status = np.empty((P.shape[0], 4), dtype=np.int64)
    D = np.ascontiguousarray(np.stack([d.packed() for d in trains]), dtype=float)  # (drives, 5, 3)
    # writable (drives, 3) whether a drive gives one speed or three: one specialisation
    speed = np.array([np.broadcast_to(np.asarray(d.coulomb_speed, float), (3,)) for d in trains], dtype=float)
    args = (t, p, v, a, float(max_step), float(min_condition), D, speed, E, status)
    _run_loop(P, np.random.default_rng(0).permutation(P.shape[0]), *args, threads=threads)
    return status


@dataclass(frozen=True)
class SweepResult:
    """Energies per architecture and start branch (*shape, 4, 3) and the status (*shape, 4);
    ``measures`` holds every one of :data:`MEASURES` (*shape, 4, 3)."""

    energy: Energy
    status: np.ndarray
    measures: dict

    @property
    def feasible(self) -> np.ndarray:
        return self.status == Status.OK


def sweep_energy(
    robot: Robot,
    t,
    p,
    v,
    a,
    max_step: float = DEFAULT_MAX_STEP,
    min_condition: float = DEFAULT_MIN_CONDITION,
    drive: DriveTrain | None = None,
    threads: int = 1,
    drives: list[DriveTrain] | None = None,
) -> SweepResult:
    """Cycle energy of the path (t (T,), p, v, a (T, 3)) for every architecture of ``robot``: the
    link's (signed, absolute, motoring) and, with a ``drive``, the motors' and the electrical
    energy too (every one of :data:`MEASURES`; without a drive only the first three), on
    ``threads`` threads (the same bits on any number).

    ``drives`` instead of ``drive``: several drive trains (the draws of the losses' uncertainty),
    each architecture's path followed once for all of them; every measure then has a leading
    axis of the drive trains (drives, *shape, 4, 3)."""
    trains = drives if drives is not None else [DriveTrain() if drive is None else drive]
    measures_out = MEASURES if drives is not None or drive is not None else MEASURES[:3]
    n, n_d = int(np.prod(robot.shape)), len(trains)
    E = np.empty((n, n_d, 4, len(measures_out), 3))
    status = _run(robot, t, p, v, a, max_step, min_condition, trains, E, threads)
    shape = robot.shape
    E = np.moveaxis(E, 1, 0).reshape((n_d,) + shape + (4, len(measures_out), 3))
    if drives is None:
        E = E[0]
    measures = {m: E[..., k, :] for k, m in enumerate(measures_out)}
    return SweepResult(
        energy=Energy(signed=measures["signed"], absolute=measures["absolute"], motoring=measures["motoring"]),
        status=status.reshape(shape + (4,)),
        measures=measures,
    )


def sweep_feasible(
    robot: Robot,
    t,
    p,
    v,
    a,
    max_step: float = DEFAULT_MAX_STEP,
    min_condition: float = DEFAULT_MIN_CONDITION,
    threads: int = 1,
) -> np.ndarray:
    """Whether each architecture of ``robot`` can follow the path (t (T,), p, v, a (T, 3)) on some
    IK branch (``robot.shape``): the same answer as ``sweep_energy(...).feasible.any(-1)``, from the
    same kernel without the dynamics and the energies, stopping at the first branch that follows
    the path (the margins to infeasibility ask nothing else)."""
    E = np.empty((int(np.prod(robot.shape)), 1, 4, 0, 3))  # no measure: feasibility only
    status = _run(robot, t, p, v, a, max_step, min_condition, [DriveTrain()], E, threads)
    return (status == Status.OK).any(axis=-1).reshape(robot.shape)

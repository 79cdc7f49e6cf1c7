"""The paper's own figures (González-Barbosa et al., Robotica 2022), and what they become here.

* :data:`OPTIMA`: the optimum (α1, α2) the paper gives for each of its two trajectories (Sec. 8.3)
  and its DE time; :data:`MSE`: its validation MSE (Sec. 8.2.1); :data:`TABLE_VI_PERCENT`: the
  difference it gives between Table VI's two architectures (Sec. 8.2.2).
* :func:`architecture_curves`: the analytic curves (Eq. 7-16) of an architecture on a task's path,
  Fig. 14-16's, in one long table.
* :func:`table_vi_differences`: Table VI's difference under this project's definition (the ratio
  of the cycle totals) and under the paper's ("calculated using the mean squared error equation",
  read here as the root mean square of the two Fig. 16 curves' difference over the cycle, in % of
  the first architecture's cycle total), each named.

The paper's geometry (Table III) is an image its text does not give: a, d, the masses and the
S-curve limits here are this project's choices (config ``robot``, ``trajectories``), so its
optima need not be optima of this model, nor feasible in it.
"""

from __future__ import annotations

import numpy as np
import pandas as pd

#: the paper's optimum per trajectory (Sec. 8.3) [rad] and its DE time [s]
OPTIMA = {
    "table_i": {"alpha1": -1.3925, "alpha2": 3.0287, "seconds": 7741.8},
    "pick_and_place": {"alpha1": -1.4302, "alpha2": 3.3581, "seconds": 14134.1},
}
#: the paper's validation MSE (Sec. 8.2.1): θ̇2, θ̇3 [rad²/s²], the axis-2 energy [J²]
MSE = {"velocity_2": 0.34, "velocity_3": 0.1, "energy_2": 1e-5}
#: the paper's difference between Table VI's two architectures [%] ("the mean squared error equation")
TABLE_VI_PERCENT = 7.5


def architecture_curves(robot, traj, alphas, max_step: float, min_condition: float, energy) -> pd.DataFrame:
    """Fig. 14-16's curves: per architecture of ``alphas`` ((α1, α2) pairs) that can follow
    ``traj``'s path, the model's curves (:func:`pipeline.analysis.curves.model_curves`) on the IK
    branch ``energy`` (a :class:`~pipeline.analysis.sweep.ComputedEnergy`) finds best, with
    ``architecture`` (its index in ``alphas``), ``alpha1``, ``alpha2``; none that can: no rows."""
    from ..model.path import follow_path
    from .curves import model_curves

    tables = []
    for k, (a1, a2) in enumerate(alphas):
        ev = energy(a1, a2)
        if not bool(ev.feasible):
            continue
        arch = robot.with_alpha(a1, a2)
        res = follow_path(
            arch,
            traj.p,
            traj.v,
            traj.a,
            branch=int(ev.branch),
            max_step=max_step,
            t=traj.t,
            min_condition=min_condition,
        )
        c = model_curves(arch, traj.t, res.q, res.qd, res.qdd)
        tables.append(c.assign(architecture=k, alpha1=float(a1), alpha2=float(a2)))
    return (
        pd.concat(tables, ignore_index=True) if tables else pd.DataFrame(columns=["architecture", "alpha1", "alpha2"])
    )


def total_abs(curves: pd.DataFrame) -> np.ndarray:
    """Fig. 16's curve: the cumulative |E| of the three axes over the cycle."""
    return curves[["energy_abs_1", "energy_abs_2", "energy_abs_3"]].sum(axis=1).to_numpy()


def table_vi_differences(curves: pd.DataFrame) -> dict[str, float]:
    """Table VI's difference between architecture 0 and 1 of :func:`architecture_curves`' table
    (NaN where either cannot follow the path): ``ratio``, 100 (E1 − E0) / E0 of the cycle totals
    |E| (positive: the second spends more), and ``rms``, 100 sqrt(mean((E1(t) − E0(t))²)) / E0 of
    the two Fig. 16 curves (unsigned: the paper's reading)."""
    parts = {k: g.sort_values("phase") for k, g in curves.groupby("architecture")} if len(curves) else {}
    if not {0, 1} <= set(parts):
        return {"ratio": np.nan, "rms": np.nan}
    e0, e1 = total_abs(parts[0]), total_abs(parts[1])
    return {
        "ratio": float(100.0 * (e1[-1] - e0[-1]) / e0[-1]),
        "rms": float(100.0 * np.sqrt(np.mean((e1 - e0) ** 2)) / e0[-1]),
    }

"""How far an architecture is from failing its task, and the optimum a build tolerance can stand.

An architecture (α1, α2) that cannot follow the task's path (an unreachable point, a branch jump,
a singularity: :class:`pipeline.analysis.sweep.ComputedEnergy` gives NaN) is infeasible. An
optimum that minimises the energy often sits on the edge of that region, where the arms that
spend least stretch furthest: a torsion angle built a few degrees off then cannot do the task.

* :func:`margins`: the distance [deg] from an architecture to the nearest infeasible one, along
  α1 alone, along α2 alone and in any of :data:`RAYS` directions of the (α1, α2) plane.
* :func:`robust_optimum`: the least-energy architecture whose whole square neighbourhood of
  ±``tolerance_deg`` is feasible and stays within ``band`` of its own energy (differential
  evolution, :func:`scipy.optimize.differential_evolution`, on that energy with a penalty
  elsewhere; the neighbourhood checked on a :data:`PROBES` × :data:`PROBES` grid in the search,
  then on a :data:`CHECK` × :data:`CHECK` grid for the result).
"""

from __future__ import annotations

from collections.abc import Callable, Mapping

import numpy as np
from scipy.optimize import differential_evolution

#: how far [deg] a margin is looked for, in what coarse steps, and to what resolution
REACH_DEG, COARSE_DEG, STEP_DEG = 45.0, 0.5, 0.05
#: the directions of the plane a margin in any direction is looked for along
RAYS = 32
#: the neighbourhood's grid per angle in the search, and for the result's check
PROBES, CHECK = 5, 21


def _first_failure(energy: Callable, alpha, directions: np.ndarray) -> np.ndarray:
    """Per direction (K, 2), unit vectors in degrees) the distance [deg] of the last feasible
    architecture before the first infeasible one, to :data:`STEP_DEG` (a scan every
    :data:`COARSE_DEG` to :data:`REACH_DEG`, then every :data:`STEP_DEG` inside the step where it
    fails); inf where none fails within reach; 0 where ``alpha`` itself is infeasible."""
    a = np.asarray(alpha, float)
    if not np.isfinite(float(np.asarray(energy(a[0], a[1])))):
        return np.zeros(len(directions))

    def feasible(offsets):  # (K, n) [deg] along each direction -> (K, n) bool, one call
        probe = a + np.deg2rad(offsets[..., None] * directions[:, None, :])
        return np.isfinite(np.asarray(energy(probe[..., 0], probe[..., 1]), float))

    def first_bad(ok, offsets):
        bad = ~ok
        return np.where(bad.any(axis=1), np.take_along_axis(offsets, bad.argmax(axis=1)[:, None], 1)[:, 0], np.inf)

    coarse = np.tile(np.arange(1, int(round(REACH_DEG / COARSE_DEG)) + 1) * COARSE_DEG, (len(directions), 1))
    hit = first_bad(feasible(coarse), coarse)
    start = np.where(np.isfinite(hit), hit - COARSE_DEG, 0.0)
    fine = start[:, None] + np.arange(1, int(round(COARSE_DEG / STEP_DEG)) + 1) * STEP_DEG
    found = np.minimum(first_bad(feasible(fine), fine), hit)
    return np.where(np.isfinite(found), np.maximum(found - STEP_DEG, 0.0), np.inf)


def margins(energy: Callable, alpha) -> dict[str, float]:
    """How far [deg] ``alpha`` is from the nearest architecture that cannot follow the path
    (``energy``: a vectorised (α1, α2) → energy, NaN where infeasible): along α1 and along α2 (the
    other held, the nearer of the two sides) and in any direction (the nearest over :data:`RAYS`
    directions); inf where none fails within :data:`REACH_DEG`."""
    phi = np.linspace(0.0, 2 * np.pi, RAYS, endpoint=False)  # 0, π/2, π, 3π/2 among them: the axes
    directions = np.stack([np.cos(phi), np.sin(phi)], axis=1)
    d = _first_failure(energy, alpha, directions)
    axis1 = np.isclose(np.abs(directions[:, 0]), 1.0)
    axis2 = np.isclose(np.abs(directions[:, 1]), 1.0)
    return {
        "margin_alpha1_deg": float(d[axis1].min()),
        "margin_alpha2_deg": float(d[axis2].min()),
        "margin_deg": float(d.min()),
    }


def neighbourhood(tolerance_deg: float, n: int) -> np.ndarray:
    """The (n², 2) offsets [rad] of an n × n grid over the square ±``tolerance_deg``, its centre
    among them when n is odd."""
    s = np.deg2rad(np.linspace(-tolerance_deg, tolerance_deg, n))
    return np.stack(np.meshgrid(s, s, indexing="ij"), axis=-1).reshape(-1, 2)


def robust_energy(energy: Callable, a1, a2, tolerance_deg: float, band: float, n: int = PROBES) -> np.ndarray:
    """The energy at (a1, a2) (any shape) where its ±``tolerance_deg`` neighbourhood (an n × n grid)
    is feasible and nowhere over (1 + ``band``) times it; NaN elsewhere."""
    a1, a2 = np.broadcast_arrays(np.asarray(a1, float), np.asarray(a2, float))
    off = neighbourhood(tolerance_deg, n)
    e = np.asarray(energy(a1[..., None] + off[:, 0], a2[..., None] + off[:, 1]), float)  # (..., n²)
    centre = np.asarray(energy(a1, a2), float)
    ok = (
        np.isfinite(e).all(axis=-1)
        & np.isfinite(centre)
        & (np.nanmax(np.where(np.isfinite(e), e, -np.inf), axis=-1) <= (1.0 + band) * centre)
    )
    return np.where(ok, centre, np.nan)


def robust_optimum(
    energy: Callable,
    bounds,
    tolerance_deg: float,
    band: float,
    settings: Mapping,
    rng: np.random.Generator,
    start=None,
) -> dict:
    """The least-energy architecture of ``bounds`` ((lo1, hi1), (lo2, hi2)) whose ±``tolerance_deg``
    neighbourhood is feasible and within ``band`` of its energy (:func:`robust_energy`), by
    differential evolution with ``settings`` (the config's ``sweep.de``), then checked on the
    finer :data:`CHECK` grid; ``start`` (the plain optimum) joins the first population, so that
    the search looks beside it too (a narrow region by the domain's seam is easily missed).
    Returns alpha1, alpha2, energy (NaN: no such architecture found), ``checked`` (the finer grid
    agrees) and the worst energy of the neighbourhood as a share over the centre's."""
    penalty = float(settings.get("penalty", 1e6))

    def objective(x):
        e = robust_energy(energy, x[0], x[1], tolerance_deg, band)
        return np.where(np.isfinite(e), e, penalty)

    res = differential_evolution(
        objective,
        bounds=[tuple(b) for b in bounds],
        strategy=settings.get("strategy", "best1bin"),
        maxiter=int(settings["maxiter"]),
        popsize=int(settings["popsize"]),
        tol=float(settings["tol"]),
        mutation=tuple(settings["mutation"]),
        recombination=float(settings["recombination"]),
        rng=rng,
        polish=False,
        vectorized=True,
        updating="deferred",
        x0=None if start is None else np.clip(np.asarray(start, float), [b[0] for b in bounds], [b[1] for b in bounds]),
    )
    a1, a2 = (float(v) for v in res.x)
    e0 = float(np.asarray(energy(a1, a2)))
    found = bool(res.fun < penalty) and np.isfinite(e0)
    off = neighbourhood(tolerance_deg, CHECK)
    e = np.asarray(energy(a1 + off[:, 0], a2 + off[:, 1]), float)
    checked = bool(found and np.isfinite(e).all() and e.max() <= (1.0 + band) * e0)
    worst = float(e.max() / e0 - 1.0) if found and np.isfinite(e).all() else np.nan
    return {"alpha1": a1, "alpha2": a2, "energy": e0 if found else np.nan, "checked": checked, "worst_share": worst}

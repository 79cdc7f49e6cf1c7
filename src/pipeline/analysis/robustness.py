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

from collections.abc import Callable, Mapping, Sequence

import numpy as np
from scipy.optimize import differential_evolution

from .designs import wrap
from .sweep import de_options

#: how far over its own energy a robust optimum's neighbourhood may spend (the sweep's band)
ROBUST_BAND = 0.05
#: comparison.parquet's margins to infeasibility [deg]: along alpha1, along alpha2, any direction
MARGINS = ("margin_alpha1_deg", "margin_alpha2_deg", "margin_deg")
#: how far [deg] a margin is looked for, in what coarse steps, and to what resolution
REACH_DEG, COARSE_DEG, STEP_DEG = 45.0, 1.0, 0.05
#: the coarse steps evaluated in one call, per direction still without a failure
CHUNK = 5
#: the directions of the plane a margin in any direction is looked for along (the axes and the
#: diagonals among them)
RAYS = 16
#: the neighbourhood's grid per angle in the search (its corners, edges' middles and centre), and
#: for the result's check
PROBES, CHECK = 3, 21
#: the robust search's differential evolution: the config's ``sweep.de`` with a smaller population
#: and a looser tolerance (it starts beside the plain optimum, which is most often robust itself)
SEARCH = {"popsize": 10, "maxiter": 100, "tol": 1e-3}  # at most, at most, at least


def _first_failure(energy: Callable, alpha, directions: np.ndarray) -> np.ndarray:
    """Per direction (K, 2), unit vectors in degrees) the distance [deg] of the last feasible
    architecture before the first infeasible one, to :data:`STEP_DEG` (a scan every
    :data:`COARSE_DEG` to :data:`REACH_DEG`, then every :data:`STEP_DEG` inside the step where it
    fails); inf where none fails within reach; 0 where ``alpha`` itself is infeasible.

    The coarse scan goes out :data:`CHUNK` steps at a time and stops on each direction at its
    first failure: the same first failures as a scan of every step, without the steps beyond."""
    a = np.asarray(alpha, float)
    if not np.isfinite(float(np.asarray(energy(a[0], a[1])))):
        return np.zeros(len(directions))

    def feasible(rays, offsets):  # (k, n) [deg] along the directions `rays` -> (k, n) bool, one call
        probe = a + np.deg2rad(offsets[..., None] * directions[rays][:, None, :])
        return np.isfinite(np.asarray(energy(probe[..., 0], probe[..., 1]), float))

    def first_bad(ok, offsets):
        bad = ~ok
        return np.where(bad.any(axis=1), np.take_along_axis(offsets, bad.argmax(axis=1)[:, None], 1)[:, 0], np.inf)

    steps = np.arange(1, int(round(REACH_DEG / COARSE_DEG)) + 1) * COARSE_DEG
    hit = np.full(len(directions), np.inf)
    for chunk in np.array_split(steps, -(-steps.size // CHUNK)):
        going = np.flatnonzero(~np.isfinite(hit))  # the directions with no failure yet
        if going.size == 0:
            break
        offsets = np.tile(chunk, (going.size, 1))
        hit[going] = first_bad(feasible(going, offsets), offsets)
    start = np.where(np.isfinite(hit), hit - COARSE_DEG, 0.0)
    fine = start[:, None] + np.arange(1, int(round(COARSE_DEG / STEP_DEG)) + 1) * STEP_DEG
    found = np.minimum(first_bad(feasible(np.arange(len(directions)), fine), fine), hit)
    return np.where(np.isfinite(found), np.maximum(found - STEP_DEG, 0.0), np.inf)


def path_feasibility(energy) -> Callable:
    """(α1, α2) -> 0 where the path of ``energy`` (a :class:`~pipeline.analysis.sweep.ComputedEnergy`)
    can be followed, NaN where not: what :func:`margins` asks, without computing an energy
    (:meth:`~pipeline.analysis.sweep.ComputedEnergy.feasible`)."""
    return lambda a1, a2: np.where(energy.feasible(a1, a2), 0.0, np.nan)


def margins_of(energy: Callable, architectures) -> list[dict]:
    """:func:`margins` of each (α1, α2) of ``architectures``, with its ``alpha1`` and ``alpha2``
    (the form :func:`with_margins` takes as ``known``)."""
    return [{"alpha1": float(a1), "alpha2": float(a2), **margins(energy, (a1, a2))} for a1, a2 in architectures]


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


def _checked(energy: Callable, a1: float, a2: float, tolerance_deg: float, band: float) -> tuple[bool, float]:
    """Whether (a1, a2)'s neighbourhood holds on the finer :data:`CHECK` grid, and its worst energy
    as a share over the centre's (NaN where some of it is infeasible)."""
    e0 = float(np.asarray(energy(a1, a2)))
    off = neighbourhood(tolerance_deg, CHECK)
    e = np.asarray(energy(a1 + off[:, 0], a2 + off[:, 1]), float)
    if not (np.isfinite(e0) and np.isfinite(e).all()):
        return False, np.nan
    return bool(e.max() <= (1.0 + band) * e0), float(e.max() / e0 - 1.0)


def _search(energy, bounds, tolerance_deg, band, settings, rng, start) -> tuple[float, float, float]:
    """Differential evolution on the robust energy (the penalty where it is not robust) over
    ``bounds``, ``start`` in its first population: (α1, α2, robust energy; inf: none found)."""
    penalty = float(settings.get("penalty", 1e6))

    def objective(x):
        e = robust_energy(energy, x[0], x[1], tolerance_deg, band)
        return np.where(np.isfinite(e), e, penalty)

    lo, hi = np.array([b[0] for b in bounds], float), np.array([b[1] for b in bounds], float)
    options = de_options(settings)
    options.update(  # lightened: at most SEARCH's generations and population, at least its tolerance
        maxiter=min(options["maxiter"], SEARCH["maxiter"]),
        popsize=min(options["popsize"], SEARCH["popsize"]),
        tol=max(options["tol"], SEARCH["tol"]),
    )
    x0 = None if start is None else np.clip(np.asarray(start, float), lo, hi)
    res = differential_evolution(objective, bounds=list(zip(lo, hi, strict=True)), rng=rng, x0=x0, **options)
    return float(res.x[0]), float(res.x[1]), float(res.fun) if res.fun < penalty else np.inf


#: how far [deg] about the plain optimum the robust one is looked for first
LOCAL_DEG = 10.0


def robust_optimum(
    energy: Callable,
    bounds,
    tolerance_deg: float,
    band: float,
    settings: Mapping,
    rng: np.random.Generator,
    start=None,
    rivals=(),
) -> dict:
    """The least-energy architecture of ``bounds`` ((lo1, hi1), (lo2, hi2)) whose ±``tolerance_deg``
    neighbourhood is feasible and within ``band`` of its energy (:func:`robust_energy`).

    A robust energy is never below the plain one, so where ``start`` (the plain optimum) is robust
    itself (checked on the :data:`CHECK` grid) it is the answer. Else it is looked for by
    differential evolution (the config's ``sweep.de``, lightened by :data:`SEARCH`) within
    :data:`LOCAL_DEG` of ``start`` first, then over ``bounds`` (``start`` in the first population)
    where nothing robust is found there or where one of ``rivals`` ((α1, α2, energy): other local
    optima, the cells') farther away spends less than what was found: only a basin whose plain
    energy is lower could hold a lower robust one. Returns alpha1, alpha2, energy (NaN: none
    found), ``checked`` (the finer grid agrees), ``worst_share`` (the neighbourhood's largest
    energy over the centre's, minus 1) and ``searched`` (none, local, domain)."""
    if start is not None:
        ok, worst = _checked(energy, float(start[0]), float(start[1]), tolerance_deg, band)
        if ok:
            e0 = float(np.asarray(energy(*start)))
            return {"alpha1": float(start[0]), "alpha2": float(start[1]), "energy": e0, "checked": True,
                    "worst_share": worst, "searched": "none"}  # fmt: skip
    best, searched = (np.nan, np.nan, np.inf), "domain"
    if start is not None:
        reach = np.deg2rad(LOCAL_DEG)
        box = [(float(start[0]) - reach, float(start[0]) + reach), (float(start[1]) - reach, float(start[1]) + reach)]
        best, searched = _search(energy, box, tolerance_deg, band, settings, rng, start), "local"
    far = [
        r for r in rivals if np.any(np.rad2deg(np.abs(wrap(np.subtract(r[:2], start)))) > LOCAL_DEG) and r[2] < best[2]
    ] if start is not None else []  # fmt: skip
    if not np.isfinite(best[2]) or far:
        found = _search(energy, bounds, tolerance_deg, band, settings, rng, start)
        best, searched = min(best, found, key=lambda x: x[2]), "domain"
    a1, a2 = float(wrap(best[0])), float(wrap(best[1]))
    if not np.isfinite(best[2]):
        return {"alpha1": a1, "alpha2": a2, "energy": np.nan, "checked": False, "worst_share": np.nan,
                "searched": searched}  # fmt: skip
    ok, worst = _checked(energy, a1, a2, tolerance_deg, band)
    return {"alpha1": a1, "alpha2": a2, "energy": float(np.asarray(energy(a1, a2))), "checked": ok,
            "worst_share": worst, "searched": searched}  # fmt: skip


def with_margins(table, rows, energy: Callable, known: Sequence[Mapping] = ()):
    """A comparison table with each architecture's :func:`margins` (:data:`MARGINS`; ``rows``: its
    (name, α1, α2), ``energy``: vectorised, NaN where infeasible), computed once per architecture:
    those of an architecture in ``known`` (``alpha1``, ``alpha2`` and the margins: computed before
    on the same path, e.g. by the landscape job) taken from it."""
    given = {(float(m["alpha1"]), float(m["alpha2"])): {k: float(m[k]) for k in MARGINS} for m in known}
    found = {name: given.get((float(a1), float(a2))) or margins(energy, (a1, a2)) for name, a1, a2 in rows}
    return table.assign(**{k: table.architecture.map(lambda n, k=k: found[n][k]) for k in MARGINS})


def robust_optima(
    measures: Mapping,
    table,
    optima: Mapping,
    bounds,
    tolerance_deg: float,
    band: float,
    settings: Mapping,
    progress=None,
) -> dict:
    """Per objective of ``measures`` (its :class:`~pipeline.analysis.sweep.ComputedEnergy`) its
    :func:`robust_optimum`, started from its plain optimum (``optima``), the rivals the other
    designs' local optima of de.parquet's ``table`` (annotated with its designs: a twin of the
    optimum under a symmetry of the energy has the same robust optimum, mapped), each on that
    objective's measure; seeded by ``settings``' seed and the objective's place."""
    out = {}
    for k, (o, ce) in enumerate(measures.items()):
        rng = np.random.default_rng(np.random.SeedSequence([int(settings["seed"]), 4, k]))
        mine = table[(table.objective == o) & (table.start == "domain")].design
        other = table[(table.start != "domain") & table.feasible & ~table.design.isin(mine)]
        spent = ce(other.alpha1.to_numpy(), other.alpha2.to_numpy()).energy if len(other) else []
        rivals = list(zip(other.alpha1, other.alpha2, spent, strict=True))
        out[o] = robust_optimum(
            lambda a, b, ce=ce: ce(a, b).energy, bounds, tolerance_deg, band, settings, rng, optima.get(o), rivals
        )
        if progress is not None:
            progress(f"objective {o}: robust optimum (+-{tolerance_deg:g} deg) {out[o]}")
    return out

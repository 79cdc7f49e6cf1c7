"""The architecture sweep (Sec. 7, 8.3, Algorithm 3): the energy landscape over (alpha1, alpha2)
and the architecture that spends the least on a trajectory, by differential evolution.

COMPUTED_ENERGY(alpha1, alpha2) is the cycle energy of the task path for that architecture with
its best IK branch (the objective: absolute, signed or motoring energy); architectures that cannot
follow the path (unreachable point, branch jump, singularity) are infeasible: masked in the
landscape and given a penalty in the search. :func:`scipy.optimize.differential_evolution` runs
with ``vectorized=True``, each generation one call of the compiled sweep kernel, over the whole
domain and from each of the 4 x 4 cells of it (Fig. 18's sixteen starting regions).
"""

from __future__ import annotations

import time
from collections.abc import Callable, Mapping
from dataclasses import dataclass
from functools import partial

import numpy as np
import pandas as pd
from scipy.optimize import differential_evolution

from ..model import Robot
from ..model.drive import DriveTrain
from ..model.sweep_kernel import sweep_energy, sweep_feasible
from ..motion.trajectory import TaskTrajectory
from .lockstep import run_in_lockstep

OBJECTIVES = ("absolute", "signed", "motoring", "mechanical", "drive", "electrical")


def measure(objective: str, regenerative: bool) -> str:
    """The sweep kernel's measure (:data:`pipeline.model.sweep_kernel.MEASURES`) an objective minimises:
    ``mechanical`` is the link's absolute energy; ``drive`` and ``electrical`` count the energy fed
    back only when ``regenerative``."""
    if objective in ("drive", "electrical"):
        return f"{objective}_{'signed' if regenerative else 'motoring'}"
    return "absolute" if objective == "mechanical" else objective


@dataclass(frozen=True)
class Evaluation:
    """Best-branch energy (NaN if infeasible), that branch, and every branch's total."""

    energy: np.ndarray
    branch: np.ndarray
    feasible: np.ndarray
    per_axis: np.ndarray  # (..., 3) absolute energy per axis of the best branch


class ComputedEnergy:
    """COMPUTED_ENERGY of Algorithm 3 for one trajectory, vectorised over architectures."""

    def __init__(
        self,
        robot: Robot,
        traj: TaskTrajectory,
        objective: str = "absolute",
        max_step: float = 0.25,
        min_condition: float = 1e-3,
        drive: DriveTrain | None = None,
        regenerative: bool = False,
        threads: int = 1,
    ):
        if objective not in OBJECTIVES:
            raise ValueError(f"objective must be one of {OBJECTIVES}, got {objective!r}")
        if objective == "electrical" and (drive is None or drive.copper is None):
            raise ValueError("the electrical objective needs a winding resistance per axis (drive.copper)")
        self.robot, self.traj, self.objective = robot, traj, objective
        self.measure, self.regenerative = measure(objective, regenerative), regenerative
        self.max_step, self.min_condition, self.drive = max_step, min_condition, drive
        self.threads = max(1, int(threads))  # the sweep kernel's threads: the job's
        self.evaluations = 0

    def with_drive(self, drive: DriveTrain) -> ComputedEnergy:
        """The same objective on the same trajectory through another drive train."""
        return ComputedEnergy(
            self.robot,
            self.traj,
            self.objective,
            self.max_step,
            self.min_condition,
            drive,
            self.regenerative,
            self.threads,
        )

    def _swept(self, alpha1, alpha2, drives: list[DriveTrain] | None = None):
        a1, a2 = np.broadcast_arrays(np.asarray(alpha1, float), np.asarray(alpha2, float))
        res = sweep_energy(
            self.robot.with_alpha(a1, a2),
            self.traj.t,
            self.traj.p,
            self.traj.v,
            self.traj.a,
            self.max_step,
            self.min_condition,
            self.drive if self.measure.startswith(("drive", "electrical")) else None,  # the link's: no drive pass
            threads=self.threads,
            drives=drives,
        )
        self.evaluations += a1.size
        return res

    def __call__(self, alpha1, alpha2) -> Evaluation:
        return _best_branch(self._swept(alpha1, alpha2), self.measure)

    @property
    def needs_drive(self) -> bool:
        """Whether the measure runs through the drive train (else the kernel's link pass does)."""
        return self.measure.startswith(("drive", "electrical"))

    def same_pass(self, other: ComputedEnergy) -> bool:
        """Whether one kernel pass gives ``other``'s measure too: the same robot, path, limits,
        threads and (where either needs one) drive train."""
        same = (self.robot, self.traj, self.max_step, self.min_condition, self.threads) == (
            other.robot, other.traj, other.max_step, other.min_condition, other.threads
        )  # fmt: skip
        return same and (self.drive is other.drive or not (self.needs_drive and other.needs_drive))

    def feasible(self, alpha1, alpha2) -> np.ndarray:
        """Whether each architecture can follow the path on some branch: where ``self(alpha1,
        alpha2).energy`` is not NaN, without computing it (:func:`~pipeline.model.sweep_kernel.sweep_feasible`)."""
        a1, a2 = np.broadcast_arrays(np.asarray(alpha1, float), np.asarray(alpha2, float))
        t = self.traj
        return sweep_feasible(
            self.robot.with_alpha(a1, a2), t.t, t.p, t.v, t.a, self.max_step, self.min_condition, threads=self.threads
        )

    def under_drives(self, drives: list[DriveTrain], alpha1, alpha2) -> np.ndarray:
        """The energy (NaN where infeasible) of every architecture through each drive train of
        ``drives`` (drives, ...): the same numbers as ``self.with_drive(d)(alpha1, alpha2).energy``
        for each, every architecture's path followed once for all of them."""
        if not self.measure.startswith(("drive", "electrical")):  # the link's measure: no drive in it
            return np.broadcast_to(self(alpha1, alpha2).energy, (len(drives), *np.shape(alpha1))).copy()
        res = self._swept(alpha1, alpha2, drives)
        per_branch = res.measures[self.measure].sum(-1)  # (drives, ..., 4)
        best = np.where(res.feasible, per_branch, np.inf).min(axis=-1)
        return np.where(np.isfinite(best), best, np.nan)


def _best_branch(res, measure: str) -> Evaluation:
    """Each architecture's best feasible branch under ``measure`` of a kernel result."""
    per_branch = res.measures[measure].sum(-1)  # (..., 4)
    masked = np.where(res.feasible, per_branch, np.inf)
    branch = np.argmin(masked, axis=-1)
    best = np.take_along_axis(masked, branch[..., None], -1)[..., 0]
    feasible = np.isfinite(best)
    per_axis = np.take_along_axis(res.energy.absolute, branch[..., None, None], -2)[..., 0, :]
    return Evaluation(np.where(feasible, best, np.nan), np.where(feasible, branch, -1), feasible, per_axis)


def energies_together(measures, alpha1, alpha2) -> np.ndarray:
    """The energy (NaN where infeasible) of every one of ``measures`` (ComputedEnergy each) at the
    architectures, (measures, ...): one kernel pass for all where they share it
    (:meth:`ComputedEnergy.same_pass`; the kernel integrates every measure in it), the same
    numbers as each one's own call; else one call each."""
    measures = list(measures)
    if not all(measures[0].same_pass(m) for m in measures[1:]):
        return np.stack([m(alpha1, alpha2).energy for m in measures])
    res = next((m for m in measures if m.needs_drive), measures[0])._swept(alpha1, alpha2)
    return np.stack([_best_branch(res, m.measure).energy for m in measures])


def landscape(energy: ComputedEnergy, alpha1: tuple[float, float], alpha2: tuple[float, float], grid: tuple[int, int]):
    """The energy over a grid of the domain (Fig. 17): (a1 (G1,), a2 (G2,), Evaluation (G1, G2))."""
    a1 = np.linspace(*alpha1, grid[0])
    a2 = np.linspace(*alpha2, grid[1])
    A1, A2 = np.meshgrid(a1, a2, indexing="ij")
    return a1, a2, energy(A1, A2)


def octant_cells(alpha1, alpha2, n: int = 4) -> list[tuple[str, tuple[float, float], tuple[float, float]]]:
    """The n x n cells of the domain (Fig. 18's sixteen combinations for n = 4)."""
    e1 = np.linspace(*alpha1, n + 1)
    e2 = np.linspace(*alpha2, n + 1)
    return [(f"cell {i + 1},{j + 1}", (e1[i], e1[i + 1]), (e2[j], e2[j + 1])) for i in range(n) for j in range(n)]


@dataclass(frozen=True)
class SearchResult:
    start: str
    alpha1: float
    alpha2: float
    energy: float
    branch: int
    feasible: bool
    generations: int
    evaluations: int
    seconds: float
    bounds: tuple[tuple[float, float], tuple[float, float]]


def de_options(settings: Mapping) -> dict:
    """:func:`scipy.optimize.differential_evolution`'s options of the config's ``sweep.de``: its
    strategy, generations, population, tolerance, mutation and recombination; one call per
    generation (vectorised, deferred updating), no polish."""
    return {
        "strategy": settings.get("strategy", "best1bin"),
        "maxiter": int(settings["maxiter"]),
        "popsize": int(settings["popsize"]),
        "tol": float(settings["tol"]),
        "mutation": tuple(settings["mutation"]),
        "recombination": float(settings["recombination"]),
        "polish": False,
        "vectorized": True,
        "updating": "deferred",
    }


def _evolve(objective, bounds, settings: Mapping, rng: np.random.Generator, start: str, progress, x0=None):
    """One differential evolution over ``bounds`` on the vectorised ``objective`` ((2, S) -> the
    energies, NaN where infeasible), ``x0`` (if given) in place of its first member: its optimum,
    generations, evaluations and seconds."""
    penalty = float(settings.get("penalty", 1e6))
    evaluated, generation = [0], [0]

    def penalised(x):
        x = np.asarray(x, float)
        columns = x.reshape(len(x), -1)  # (2, S); a single vector as one column
        evaluated[0] += columns.shape[1]
        e = np.asarray(objective(columns)).reshape(x.shape[1:])
        return np.where(np.isfinite(e), e, penalty)

    def callback(intermediate_result):
        generation[0] += 1
        if progress is not None:
            progress(
                f"{start}: generation {generation[0]}, best energy {intermediate_result.fun:.6g} J at "
                f"alpha = ({intermediate_result.x[0]:.5f}, {intermediate_result.x[1]:.5f})"
            )

    t0 = time.perf_counter()
    options = de_options(settings) | ({} if x0 is None else {"x0": np.asarray(x0, float)})
    res = differential_evolution(penalised, bounds=list(bounds), rng=rng, callback=callback, **options)
    return res.x, generation[0], evaluated[0], time.perf_counter() - t0


def _results(energy: ComputedEnergy, starts, evolved) -> list[SearchResult]:
    """The search results of ``evolved`` ((x, generations, evaluations, seconds) of each start
    (name, bounds1, bounds2)), their optima evaluated in one call."""
    x = np.array([e[0] for e in evolved], float).reshape(-1, 2)
    final = energy(x[:, 0], x[:, 1])
    return [
        SearchResult(
            name,
            float(x[k, 0]),
            float(x[k, 1]),
            float(final.energy[k]),
            int(final.branch[k]),
            bool(final.feasible[k]),
            generations,
            evaluations + 1,  # and the optimum's own
            seconds,
            (tuple(b1), tuple(b2)),
        )
        for k, ((name, b1, b2), (_, generations, evaluations, seconds)) in enumerate(zip(starts, evolved, strict=True))
    ]


def _energies(energy: ComputedEnergy):
    return lambda x: energy(x[0], x[1]).energy


def search(
    energy: ComputedEnergy,
    bounds,
    settings: dict,
    rng: np.random.Generator,
    start: str = "domain",
    progress: Callable[[str], None] | None = None,
    x0: tuple[float, float] | None = None,
) -> SearchResult:
    """Differential evolution over ``bounds`` ((lo1, hi1), (lo2, hi2)), vectorised; ``x0`` an
    architecture that replaces the first member of its first population (a warm start)."""
    evolved = _evolve(_energies(energy), bounds, settings, rng, start, progress, x0)
    return _results(energy, [(start, *bounds)], [evolved])[0]


def searches_in_lockstep(
    energy: ComputedEnergy,
    starts: list[tuple[str, tuple[float, float], tuple[float, float]]],
    settings: Mapping,
    rngs: list[np.random.Generator],
    progress: Callable[[str], None] | None = None,
) -> list[SearchResult]:
    """:func:`search` from each of ``starts`` (name, bounds1, bounds2), with its own generator,
    every generation of all of them evaluated in one kernel call (:mod:`pipeline.analysis.lockstep`):
    the results of the searches run one after another, each one's seconds its own wall time."""
    tasks = [
        partial(_evolve, bounds=b, settings=settings, rng=r, start=n, progress=progress)
        for (n, *b), r in zip(starts, rngs, strict=True)
    ]
    evolved, _ = run_in_lockstep(_energies(energy), tasks)
    return _results(energy, starts, evolved)


def domain_of(results: list[SearchResult]) -> tuple[tuple[float, float], tuple[float, float]]:
    """The domain the searches of a sweep covered: the bounds of its search from the whole domain
    (the landscape's, so that what a later job adds is searched over the same domain)."""
    return next(r.bounds for r in results if r.start == "domain")


def percentage_difference(e_a: float, e_b: float) -> float:
    """Table VI: how much more architecture b spends than a, in % of a."""
    return 100.0 * (e_b - e_a) / e_a


def domain_and_cells(
    energy: ComputedEnergy, settings: Mapping, progress: Callable[[str], None] | None = None
) -> list[SearchResult]:
    """DE on ``energy`` over the whole domain of ``settings`` (the config's ``sweep``), then from
    each of its ``cells`` × ``cells`` parts in lockstep: the domain's result first."""
    sw = settings
    rng_root = np.random.SeedSequence(int(sw["de"]["seed"]))
    starts = [("domain", tuple(sw["alpha1"]), tuple(sw["alpha2"]))] + octant_cells(
        sw["alpha1"], sw["alpha2"], int(sw["cells"])
    )
    # the k-th start's generator: the k-th child of the k-th spawn, as the searches always had it
    rngs = [np.random.default_rng(rng_root.spawn(len(starts))[k]) for k in range(len(starts))]
    results = [search(energy, starts[0][1:], sw["de"], rngs[0], start="domain", progress=progress)]
    return results + searches_in_lockstep(energy, starts[1:], sw["de"], rngs[1:], progress)  # the cells


def primary_sweep(energy: ComputedEnergy, settings: Mapping, progress: Callable[[str], None] = lambda msg: None):
    """The part of a trajectory's sweep on ``energy``'s own objective (``settings``: the config's
    ``sweep`` section): the landscape table, DE over the whole domain and from each of its cells,
    and Table VI's two fixed architectures. Returns (landscape, searches, compare, timing)."""
    sw = settings
    t0 = time.perf_counter()
    a1, a2, ev = landscape(energy, sw["alpha1"], sw["alpha2"], tuple(sw["grid"]))
    grid_s = time.perf_counter() - t0
    A1, A2 = np.meshgrid(a1, a2, indexing="ij")
    land = pd.DataFrame(
        {
            "alpha1": A1.ravel(),
            "alpha2": A2.ravel(),
            "energy": ev.energy.ravel(),
            "branch": ev.branch.ravel(),
            "feasible": ev.feasible.ravel(),
        }
    )
    for i in range(3):
        land[f"energy_abs_{i + 1}"] = ev.per_axis[..., i].ravel()
    t0 = time.perf_counter()
    results = domain_and_cells(energy, sw, progress)
    de_all = time.perf_counter() - t0
    for res in results:
        progress(
            f"{res.start}: optimum alpha = ({res.alpha1:.5f}, {res.alpha2:.5f}), energy {res.energy:.6g} J, "
            f"branch {res.branch}, {res.generations} generations, {res.seconds:.3f} s"
        )
    fixed = [list(sw["compare"][0]), list(sw["compare"][1])]
    ea, eb = float(energy(*fixed[0]).energy), float(energy(*fixed[1]).energy)
    compare = {
        "alpha_a": fixed[0],
        "alpha_b": fixed[1],
        "energy_a": ea,
        "energy_b": eb,
        "percent_difference": percentage_difference(ea, eb),
    }
    timing = {
        "grid_seconds": grid_s,
        "de_seconds": {r.start: r.seconds for r in results},  # each search's wall time; the cells' overlap
        "de_all_seconds": de_all,
    }
    return land, results, compare, timing


def warm_start(energy: ComputedEnergy, candidates) -> tuple[float, float] | None:
    """Of ``candidates`` ((α1, α2) each), the one ``energy`` puts lowest (None: none feasible)."""
    x = np.asarray(candidates, float).reshape(-1, 2)
    if not len(x):
        return None
    e = energy(x[:, 0], x[:, 1]).energy
    if not np.isfinite(e).any():
        return None
    a1, a2 = x[np.nanargmin(e)]
    return float(a1), float(a2)


def objective_searches(
    others: Mapping[str, ComputedEnergy],
    settings: Mapping,
    progress: Callable[[str], None] = lambda msg: None,
    domain: tuple | None = None,
    candidates=(),
) -> list[tuple[str, SearchResult]]:
    """DE over the whole ``domain`` (by default the settings') on each objective of ``others``:
    (objective, result) in order. Each search starts from the best of ``candidates`` under its
    objective (:func:`warm_start`: the optima of ``sweep.objective``'s searches from the domain and
    its cells), so that a search over a landscape of several basins keeps the best basin those
    searches found (one search alone landed in one that saves 5 points less on pick_and_place)."""
    sw = settings
    domain = (tuple(sw["alpha1"]), tuple(sw["alpha2"])) if domain is None else domain
    out = []
    for k, (name, other) in enumerate(others.items()):
        rng = np.random.default_rng(np.random.SeedSequence([int(sw["de"]["seed"]), 1, k]))
        x0 = warm_start(other, candidates)
        res = search(other, domain, sw["de"], rng, start="domain", progress=progress, x0=x0)
        out.append((name, res))
        progress(f"objective {name}: optimum alpha = ({res.alpha1:.5f}, {res.alpha2:.5f}), energy {res.energy:.6g} J")
    return out


def de_table(rows: list[tuple[str, SearchResult]]) -> pd.DataFrame:
    """de.parquet's rows: (objective, search result) each."""
    return pd.DataFrame(
        [
            {
                "objective": o,
                **{k: v for k, v in vars(r).items() if k not in ("bounds", "seconds")},
                "alpha1_lo": r.bounds[0][0],
                "alpha1_hi": r.bounds[0][1],
                "alpha2_lo": r.bounds[1][0],
                "alpha2_hi": r.bounds[1][1],
            }
            for o, r in rows
        ]
    )


def sweep(
    energy: ComputedEnergy,
    settings: Mapping,
    progress: Callable[[str], None] = lambda msg: None,
    others: Mapping[str, ComputedEnergy] | None = None,
    primary: tuple | None = None,
):
    """One trajectory's sweep (``settings``: the config's ``sweep`` section): :func:`primary_sweep`
    on ``energy``'s objective (or ``primary``, its result computed before) and
    :func:`objective_searches` on each objective of ``others`` (de rows with their ``objective``).

    Returns (landscape, de, compare, timing): two tables, Table VI's figures and the wall-clock
    times (kept apart: same config, same table bytes)."""
    land, results, compare, timing = primary if primary is not None else primary_sweep(energy, settings, progress)
    timing = {**timing, "de_seconds": dict(timing["de_seconds"])}
    found = [(r.alpha1, r.alpha2) for r in results if r.feasible]
    rows = [(energy.objective, r) for r in results] + objective_searches(
        others or {}, settings, progress, domain_of(results), found
    )
    timing["de_seconds"].update({f"{o}: {r.start}": r.seconds for o, r in rows[len(results) :]})
    return land, de_table(rows), compare, timing

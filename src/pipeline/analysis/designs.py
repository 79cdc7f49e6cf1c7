"""Designs, not points: the symmetries of the robot's model that leave a trajectory's energy
unchanged, the optima grouped into designs by them, and how precisely a design's torsion angles
must be set (its tolerance region).

A symmetry is not assumed: each candidate map of (α1, α2) (a sign flip or a half turn of either
angle, and their compositions) is tested on the model at random architectures of the domain and
kept where the energy agrees at every one that is feasible (exact: to :data:`RTOL`; near: within
:data:`NEAR`, with its largest difference), and the feasibility agrees too. Angles are periodic
(2π), so two optima across the ±π seam are one design without any symmetry.
"""

from __future__ import annotations

import itertools
from collections.abc import Callable

import numpy as np

#: relative agreement of the energy for a candidate to be an exact symmetry, and a near one
RTOL, NEAR = 1e-6, 0.01
#: random architectures a candidate is tested on
PROBES = 64
#: the energy bands of the tolerance region, as a share of the optimum's energy
BANDS = (0.01, 0.05)
#: how far from the optimum the tolerance region is looked for [deg], in what coarse steps, and to
#: what resolution
REACH_DEG, COARSE_DEG, STEP_DEG = 45.0, 0.5, 0.05


def wrap(angle):
    """An angle [rad] into [−π, π)."""
    return (np.asarray(angle, float) + np.pi) % (2 * np.pi) - np.pi


def _candidate(flip1: bool, flip2: bool, turn1: bool, turn2: bool):
    def apply(a1, a2):
        b1 = (-1.0 if flip1 else 1.0) * np.asarray(a1, float) + (np.pi if turn1 else 0.0)
        b2 = (-1.0 if flip2 else 1.0) * np.asarray(a2, float) + (np.pi if turn2 else 0.0)
        return wrap(b1), wrap(b2)

    parts = [
        ("−α1" if flip1 else "α1") + (" + π" if turn1 else ""),
        ("−α2" if flip2 else "α2") + (" + π" if turn2 else ""),
    ]
    return f"({parts[0]}, {parts[1]})", apply


#: every candidate map but the identity: (name, map)
CANDIDATES = [_candidate(*bits) for bits in itertools.product((False, True), repeat=4) if any(bits)]


def symmetries(energy: Callable, domain, rng: np.random.Generator, probes: int = PROBES) -> dict[str, tuple]:
    """The candidates under which ``energy`` (a vectorised (α1, α2) → energy [J], NaN infeasible;
    or → (measures, ...) energies, each of which must keep it) keeps its value at ``probes``
    random architectures of ``domain`` ((lo1, hi1), (lo2, hi2)):
    ``{name: (map, largest relative difference)}``, exact where that is within :data:`RTOL`, near
    where within :data:`NEAR`. Feasibility must agree too, and at least a quarter of the probes be
    feasible (else nothing shows the candidate)."""
    (lo1, hi1), (lo2, hi2) = domain
    a1, a2 = rng.uniform(lo1, hi1, probes), rng.uniform(lo2, hi2, probes)
    mapped = [np.broadcast_arrays(*apply(a1, a2)) for _, apply in CANDIDATES]
    every1 = np.concatenate([a1, *(m[0] for m in mapped)])  # the probes and every image: one call
    every2 = np.concatenate([a2, *(m[1] for m in mapped)])
    values = np.asarray(energy(every1, every2), float).reshape(-1, len(CANDIDATES) + 1, probes)
    found = {}
    for k, (name, apply) in enumerate(CANDIDATES):
        worst = 0.0
        for base, other in zip(values[:, 0], values[:, k + 1], strict=True):  # every measure must keep it
            both = np.isfinite(base) & np.isfinite(other)
            if both.sum() < probes // 4 or not np.array_equal(np.isfinite(base), np.isfinite(other)):
                worst = np.inf
                break
            worst = max(worst, float(np.max(np.abs(other[both] - base[both]) / np.abs(base[both]))))
        if worst <= NEAR:
            found[name] = (apply, worst)
    return found


def tolerance(energy: Callable, alpha, bands=BANDS) -> np.ndarray:
    """The tolerance region about ``alpha``: per band (a share of the energy there) and angle, the
    half-width [deg] over which ``energy`` stays within that band, the other angle held; the lesser
    of the two directions' first departure, to :data:`STEP_DEG` (a scan every :data:`COARSE_DEG` up
    to :data:`REACH_DEG`, then every :data:`STEP_DEG` inside the step where it departs; inf: it never
    departs that far). An infeasible architecture counts as a departure. Shape (bands, 2)."""
    a = np.asarray(alpha, float)
    e0 = float(np.asarray(energy(a[0], a[1])))
    directions = list(itertools.product((0, 1), (-1.0, 1.0)))  # (angle, sign)

    def evaluate(offsets_deg):  # (direction, k) offsets [deg] -> energies, one call
        probe = np.repeat(a[None, None, :], len(directions), axis=0).repeat(offsets_deg.shape[1], axis=1)
        for d, (axis, sign) in enumerate(directions):
            probe[d, :, axis] += sign * np.deg2rad(offsets_deg[d])
        return np.asarray(energy(probe[..., 0], probe[..., 1]), float)

    def first_out(e, offsets_deg, band):  # per direction the first offset departing the band (inf)
        out = ~np.isfinite(e) | (e > (1.0 + band) * e0)
        return np.where(out.any(axis=1), np.take_along_axis(offsets_deg, out.argmax(axis=1)[:, None], 1)[:, 0], np.inf)

    coarse = np.tile(np.arange(1, int(round(REACH_DEG / COARSE_DEG)) + 1) * COARSE_DEG, (len(directions), 1))
    e_coarse = evaluate(coarse)
    widths = np.full((len(bands), 2), np.inf)
    for b, band in enumerate(bands):
        hit = first_out(e_coarse, coarse, band)  # the coarse step where each direction departs
        start = np.where(np.isfinite(hit), hit - COARSE_DEG, 0.0)
        fine = start[:, None] + np.arange(1, int(round(COARSE_DEG / STEP_DEG)) + 1) * STEP_DEG
        found = np.minimum(first_out(evaluate(fine), fine, band), hit)  # the fine step inside it
        widths[b] = np.where(np.isfinite(found), found - STEP_DEG, np.inf).reshape(2, 2).min(axis=1)
    return widths


def design_of(alpha, representatives, maps: dict[str, tuple], within_deg) -> tuple[int, str] | None:
    """Which of ``representatives`` (a list of (α1, α2)) ``alpha`` is the same design as, and how:
    the index and the map's name ("same" where no map is needed, across the seam too), if some
    map of ``maps`` (:func:`symmetries`) puts ``alpha`` within ``within_deg`` (per angle, per
    representative) of that representative; else None."""
    a = np.asarray(alpha, float)
    for k, rep in enumerate(representatives):
        r = np.asarray(rep, float)
        for name, apply in [("same", lambda x, y: (wrap(x), wrap(y))), *((n, m[0]) for n, m in maps.items())]:
            b = np.asarray(apply(a[0], a[1]), float)
            if np.all(np.rad2deg(np.abs(wrap(b - r))) <= np.asarray(within_deg[k], float)):
                return k, name
    return None


#: how near [deg] two optima must lie (after a symmetry) to be one design: the first's 1 %
#: tolerance half-width, within these bounds (a flat optimum would swallow the domain)
WITHIN_DEG = (0.5, 5.0)


def group(alphas, widths, maps: dict[str, tuple]) -> list[tuple[int, str]]:
    """Designs of ``alphas`` (a list of (α1, α2), the best first): per one, its design's number
    (1, 2, … in order of first appearance) and how it relates to that design's first member
    ("same", or a symmetry's name of ``maps``). ``widths``: per one, its 1 % tolerance half-widths
    [deg] (NaN: not measured, the lower bound used), clipped to :data:`WITHIN_DEG`."""
    reps, within, out = [], [], []
    for alpha, width in zip(alphas, widths, strict=True):
        found = design_of(alpha, reps, maps, within)
        if found is None:
            reps.append(alpha)
            w = np.asarray(width, float)
            within.append(np.clip(np.where(np.isfinite(w) | np.isinf(w), w, WITHIN_DEG[0]), *WITHIN_DEG))
            out.append((len(reps), "same"))
        else:
            out.append((found[0] + 1, found[1]))
    return out


#: de.parquet's columns of the tolerance region: half-widths [deg] per band and angle
TOLERANCE_COLUMNS = tuple(f"tol{round(100 * b)}_alpha{i}_deg" for b in BANDS for i in (1, 2))


def annotate(table, measures: dict, domain, rng: np.random.Generator):
    """de.parquet's designs: ``table`` (its rows: objective, start, alpha1, alpha2, energy,
    feasible) with ``design`` (0: infeasible), ``relation`` and, for the optima over the whole
    domain, their tolerance region (:data:`TOLERANCE_COLUMNS`, on their own objective's measure);
    ``measures`` maps each objective to its :class:`~pipeline.analysis.sweep.ComputedEnergy`. The
    symmetries are those every measure keeps (:func:`symmetries`; the largest difference over the
    measures). Returns (table, {symmetry: largest relative difference})."""
    from .sweep import energies_together

    found = symmetries(lambda a, b: energies_together(measures.values(), a, b), domain, rng)
    widths = np.full((len(table), len(BANDS), 2), np.nan)
    for i, r in enumerate(table.itertuples()):
        if r.start == "domain" and r.feasible:
            ce = measures[r.objective]
            widths[i] = tolerance(lambda a, b, ce=ce: ce(a, b).energy, (r.alpha1, r.alpha2))
    feasible = table.feasible.to_numpy(bool)
    # the domain optima in the table's order (their energies are each its own measure's), then the
    # cells' by energy (all on the first objective's measure)
    cell = (table.start != "domain").to_numpy()
    order = sorted(np.flatnonzero(feasible), key=lambda i: (cell[i], table.energy.iloc[i] if cell[i] else i))
    groups = group([(table.alpha1.iloc[i], table.alpha2.iloc[i]) for i in order], [widths[i, 0] for i in order], found)
    design, relation = np.zeros(len(table), int), np.full(len(table), "", object)
    for i, (d, how) in zip(order, groups, strict=True):
        design[i], relation[i] = d, how
    out = table.assign(design=design, relation=relation.astype(str))
    for k, name in enumerate(TOLERANCE_COLUMNS):
        out[name] = widths[:, k // 2, k % 2]
    return out, {n: w for n, (_, w) in found.items()}

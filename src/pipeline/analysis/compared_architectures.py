"""Every architecture a trajectory's sweep compares (the optima of each measure, their robust
optima, the orthogonal arm, the paper's, the sessions'), each under every measure with its
interval and its margins to infeasibility: what the sweep job decides once its searches are done.

The designs come first (:func:`pipeline.analysis.designs.annotate`): the robust search's rivals
are the other designs' local optima, and a twin of an optimum under a symmetry of the energy has
the same robust optimum, mapped.
"""

from __future__ import annotations

from collections.abc import Callable, Mapping, Sequence

import numpy as np
import pandas as pd

from .comparison import architectures, comparison_table
from .designs import annotate
from .robustness import robust_optima, with_margins

#: the orthogonal architecture (alpha1, alpha2) [rad], the reference the optima are set against
ORTHOGONAL = (-1.5707963268, 3.1415926536)


def fixed_references(trajectory: str, compare) -> list[tuple[str, float, float]]:
    """The architectures every optimum of ``trajectory`` is set against that no session and no
    loss decides, (name, α1, α2) each: the orthogonal arm, the paper's optimum of this trajectory
    (where it gives one) and Table VI's two (``compare``, the config's ``sweep.compare``)."""
    from . import paper

    out = [("the orthogonal arm", *ORTHOGONAL)]
    if trajectory in paper.OPTIMA:
        out.append(("the paper's optimum", paper.OPTIMA[trajectory]["alpha1"], paper.OPTIMA[trajectory]["alpha2"]))
    return out + [(f"Table VI architecture {i + 1}", *map(float, a)) for i, a in enumerate(compare)]


def references(trajectory: str, compare, robots: Mapping[str, str | None], sessions: Sequence) -> list[tuple]:
    """The architectures every optimum is set against on ``trajectory``, (name, α1, α2) each:
    :func:`fixed_references` and each analysed session's of this trajectory (``robots``: each
    session's robot, None for a refused one, which is no reference; ``sessions``: their
    :class:`~pipeline.io.session.Session`)."""
    out = fixed_references(trajectory, compare)
    analysed = {s for s, r in robots.items() if r is not None}
    for session in sessions:
        if session.trajectory == trajectory and session.name in analysed:
            out.append((f"session {session.name}", *(float(a) for a in session.alpha)))
    return out


def compare_architectures(
    measures: Mapping[str, object],
    searches: pd.DataFrame,
    optima: Mapping[str, tuple[float, float]],
    bounds,
    references: Sequence[tuple[str, float, float]],
    draws: Sequence[object],
    tolerance_deg: float,
    band: float,
    de_settings: Mapping,
    feasibility: Callable,
    progress: Callable[[str], None] = lambda msg: None,
    known_margins: Sequence[Mapping] = (),
) -> tuple[pd.DataFrame, dict, dict, pd.DataFrame]:
    """(searches with their designs, the symmetries found, the robust optima, the comparison
    table with margins). ``measures``: objective -> ComputedEnergy; ``optima``: each objective's
    domain optimum; ``references``: (name, α1, α2) besides the optima; ``draws``: the paired drive
    trains of the losses; ``feasibility``: (α1, α2) -> any number, NaN where the path cannot be followed
    (the margins are the path's, whatever the measure); ``known_margins``: margins computed before
    on the same path (:func:`pipeline.analysis.robustness.with_margins`)."""
    rng = np.random.default_rng(np.random.SeedSequence([int(de_settings["seed"]), 3]))
    searches, symmetries = annotate(searches, measures, bounds, rng)
    robust = robust_optima(measures, searches, optima, bounds, tolerance_deg, band, de_settings, progress)
    found = [
        (f"robust optimum of {o}", r["alpha1"], r["alpha2"]) for o, r in robust.items() if np.isfinite(r["energy"])
    ]
    rows = architectures([(f"optimum of {o}", *a) for o, a in optima.items()] + found + list(references))
    compared = with_margins(comparison_table(measures, rows, optima, draws), rows, feasibility, known_margins)
    return searches, symmetries, robust, compared

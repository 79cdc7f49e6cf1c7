"""The report's headline: per task and measure every optimum and comparison architecture with its
energy, what the optimum saves against it and its margin to infeasibility; the designs and
their tolerance regions; the paper's architectures in this model."""

from __future__ import annotations

import pandas as pd

#: the headline's tables, one per measure, the energy the motors draw first
MEASURE_TITLES = {
    "drive": "Energy the motors draw a cycle, through the identified drive train",
    "electrical": "Energy drawn from the supply a cycle, the windings' copper loss included",
    "mechanical": "The links' mechanical energy Σ∫|τθ̇| a cycle: the paper's measure, without the drive train",
    "absolute": "The links' absolute energy Σ∫|τθ̇| a cycle (Eq. 16)",
    "signed": "The links' signed energy Σ∫τθ̇ a cycle (Eq. 16)",
    "motoring": "The links' motoring energy Σ∫(τθ̇)⁺ a cycle",
}


#: what each measure counts, in one sentence beside its table
MEASURE_WORDS = {
    "mechanical": "|E| = Σ∫|τθ̇| dt over the links: every joule the motors exchange with the links counts as "
    "spent, the work the links give back while they brake too; no drive train in it.",
    "absolute": "|E| = Σ∫|τθ̇| dt over the links: braking work counts as spent.",
    "signed": "E = Σ∫τθ̇ dt over the links: braking work counts as recovered.",
    "motoring": "Σ∫(τθ̇)⁺ dt over the links: only the work the motors put into the links.",
    "drive": "what the motors draw, Σ∫(τ_m θ̇)⁺ dt with τ_m through the drive train's losses (rotor inertia, "
    "friction, gear efficiency): while a link brakes, the motor draws nothing and what it is fed back is "
    "dissipated, so this can be less than the links' |E|.",
    "electrical": "what the drives draw from the supply: the motors' draw plus the windings' copper loss R i².",
}

#: the rows of the headline's tables (the optima, the robust optima, the orthogonal arm, the
#: sessions' arms) and of the paper's table (the paper's optimum, Table VI's two, the orthogonal arm)
HEADLINE_KINDS = ("optimum of", "robust optimum of", "the orthogonal arm", "session ")
PAPER_KINDS = ("the paper's optimum", "Table VI architecture", "the orthogonal arm")


def kinds(name: str, prefixes) -> bool:
    """Whether a comparison row (its names joined by " = ") is of one of ``prefixes``."""
    return any(part.startswith(prefixes) for part in name.split(" = "))


def ordered_measures(comparison: pd.DataFrame) -> list[str]:
    """The comparison's measures, the energy the motors draw first."""
    return sorted(
        comparison.measure.unique(), key=lambda m: list(MEASURE_TITLES).index(m) if m in MEASURE_TITLES else 99
    )


def ran_other_motion(session_alpha, trajectory_spec: dict) -> bool:
    """Whether a session of a joint-space task (``kind`` joint_*) ran it on another arm than the
    task's reference arm: the same joint angles, another end-effector path than the task's."""
    import numpy as np

    from ..analysis.comparison import same_architecture

    if not str(trajectory_spec.get("kind", "")).startswith("joint"):
        return False
    reference = trajectory_spec.get("reference_alpha")
    return reference is not None and not same_architecture(np.asarray(session_alpha, float), np.asarray(reference))


def headline(
    trajectory: str,
    de: pd.DataFrame,
    meta: dict,
    comparison: pd.DataFrame,
    misses: list[dict],
    comparison_meta: dict | None = None,
    spec: dict | None = None,
    sessions: dict | None = None,
) -> dict:
    """One task's headline: per measure (the energy the motors draw first) every optimum, its
    robust optimum and the comparison architectures with the energy, what that measure's optimum
    saves against each and each one's margin to infeasibility, each with its interval
    (comparison.parquet); how far each model misses the task's sessions; the designs the optima
    form, with their tolerance regions (where one reaches the margin: infeasible beyond), and the
    symmetries found. ``sessions``: per session of the task its (α1, α2), to say which ran another
    motion than the task's path on its arm (``spec``: the task's config)."""
    cmeta = comparison_meta or {}
    tables = [
        {
            "measure": m,
            "title": MEASURE_TITLES.get(m, m),
            "words": MEASURE_WORDS.get(m, ""),
            "rows": [
                r
                for r in comparison[comparison.measure == m].to_dict("records")
                if kinds(r["architecture"], HEADLINE_KINDS)
            ],
        }
        for m in ordered_measures(comparison)
    ]
    margin = {(round(r.alpha1, 9), round(r.alpha2, 9)): r for r in comparison.itertuples()}
    domain = de[de.start == "domain"]
    designs = []
    for d in sorted(set(domain.design) - {0}):
        members = de[de.design == d]
        optima = []
        for o in domain[domain.design == d].to_dict("records"):
            m = margin.get((round(o["alpha1"], 9), round(o["alpha2"], 9)))
            for band in (1, 5):
                for i in (1, 2):
                    width, reach = o[f"tol{band}_alpha{i}_deg"], getattr(m, f"margin_alpha{i}_deg", float("nan"))
                    o[f"tol{band}_alpha{i}_infeasible"] = bool(width == width and reach == reach and width >= reach)
            optima.append(o)
        designs.append({"design": int(d), "optima": optima, "members": members.to_dict("records")})
    answer = first_answer(tables)
    ran_other = {s: alpha for s, alpha in sorted((sessions or {}).items()) if ran_other_motion(alpha, spec or {})}
    measured = {m["session"]: m for m in misses}
    others = sorted(set(de.design) - set(domain.design) - {0})
    return {
        "trajectory": trajectory,
        "tables": tables,
        "misses": misses,
        "designs": designs,
        "other_designs": len(others),
        "symmetries": meta.get("symmetries", {}),
        "skipped": meta.get("skipped", {}),
        "drive": meta.get("drive", {}),
        "robot_id": meta.get("robot_id", ""),
        "loss_sessions": meta.get("loss_sessions", []),
        "answer": answer,
        "robust": cmeta.get("robust", {}),
        "table_vi": cmeta.get("table_vi", {}),
        "ran_other": [
            {
                "session": s,
                "alpha": alpha,
                "measured": measured.get(s, {}).get("measured", float("nan")),
                "own_model": own_model(measured.get(s)),
            }
            for s, alpha in ran_other.items()
        ],
    }


def own_model(miss: dict | None) -> float:
    """The mechanical model's |E| a cycle of the motion a session ran, from its measured |E| and the
    model's relative error (measured − model) / model; none: NaN."""
    if not miss or not miss.get("rigid") == miss.get("rigid"):
        return float("nan")
    return miss["measured"] / (1.0 + miss["rigid"])


def paper_tables(comparisons: dict[str, pd.DataFrame]) -> list[dict]:
    """The paper's architectures in this model: per measure, over every task (``comparisons``: per
    task its comparison.parquet), the paper's optimum, Table VI's two architectures, the orthogonal
    arm and this measure's optimum, each with its energy, what the optimum saves against it and its
    margin to infeasibility (NaN energy: it cannot follow the task's path)."""
    measures = []
    for c in comparisons.values():
        measures += [m for m in ordered_measures(c) if m not in measures]
    out = []
    for m in measures:
        rows = []
        for t, c in comparisons.items():
            for r in c[c.measure == m].to_dict("records"):
                if kinds(r["architecture"], PAPER_KINDS) or kinds(r["architecture"], (f"optimum of {m}",)):
                    rows.append({"trajectory": t, **r})
        out.append({"measure": m, "title": MEASURE_TITLES.get(m, m), "words": MEASURE_WORDS.get(m, ""), "rows": rows})
    return out


def paper_claims(comparisons: dict[str, pd.DataFrame], measure: str = "mechanical") -> list[dict]:
    """Per task with a paper's optimum: its energy under ``measure`` (the paper's), the orthogonal
    arm's and this model's optimum's (NaN: that one cannot follow the path)."""
    out = []
    for t, c in comparisons.items():
        c = c[c.measure == measure]

        def energy(prefix, c=c):
            hit = [r.energy for r in c.itertuples() if kinds(r.architecture, (prefix,))]
            return float(hit[0]) if hit else float("nan")

        if any(kinds(a, ("the paper's optimum",)) for a in c.architecture):
            out.append(
                {
                    "trajectory": t,
                    "paper": energy("the paper's optimum"),
                    "orthogonal": energy("the orthogonal arm"),
                    "ours": energy(f"optimum of {measure}"),
                }
            )
    return out


def first_answer(tables: list[dict]) -> dict | None:
    """The headline's answer, from its first table (the energy the motors draw where there is one):
    that measure's optimum row, its robust optimum's row and the orthogonal arm's (None: none)."""
    if not tables:
        return None
    t = tables[0]
    m = t["measure"]

    def row(prefix):
        return next((r for r in t["rows"] if kinds(r["architecture"], (prefix,))), None)

    best = row(f"optimum of {m}")
    if best is None or best["energy"] != best["energy"]:
        return None
    return {
        "measure": m,
        "title": t["title"],
        "best": best,
        "robust": row(f"robust optimum of {m}"),
        "orthogonal": row("the orthogonal arm"),
    }

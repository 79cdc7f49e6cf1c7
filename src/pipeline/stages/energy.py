"""Stage ``energy`` (a part of rule ``analyse_session``): the experimental energy per axis and cycle,
Eq. 17 and resampled (energy.parquet, power.parquet)."""

from __future__ import annotations

from typing import TYPE_CHECKING

from ..io import layout
from ._spec import SESSION_YAML, File, Spec, per_run

if TYPE_CHECKING:
    from ..io.session import Session

SPEC = Spec(
    help="experimental energy per axis and cycle (energy.parquet + power.parquet)",
    inputs={
        **per_run(parsed="parsed.parquet", resampled="resampled.parquet", cycle_tables="cycle_table.parquet"),
        **SESSION_YAML,
    },
    outputs={
        "energy": File("energy.parquet: per run, cycle, axis and method"),
        "power": File("power.parquet: power and cumulative energy curves per cycle"),
        "summary": File("energy_summary.parquet: per axis and method the mean |E| with its 95 % interval"),
    },
    per_session=True,
)


def run(
    config,
    *,
    parsed: list[str],
    resampled: list[str],
    cycle_tables: list[str],
    session: Session,
    energy: str,
    power: str,
    summary: str,
) -> None:
    """Energy of every complete cycle of every run (:func:`pipeline.signals.energy.run_energy`)."""
    import pandas as pd

    from ..errors import LogFormatError
    from ..io.parquet import write_parquet
    from ..signals.energy import axes_with_power, energy_summary, run_energy

    by_run = {
        kind: {layout.run_of(p): p for p in paths}
        for kind, paths in (("parsed", parsed), ("resampled", resampled), ("cycle_table", cycle_tables))
    }
    energies, powers = [], []
    for run_name in sorted(by_run["parsed"]):
        e, p = run_energy(
            run_name, *(pd.read_parquet(by_run[kind][run_name]) for kind in ("parsed", "resampled", "cycle_table"))
        )
        energies.append(e)
        powers.append(p)
    if all(e.empty for e in energies):  # a session with no energy to measure is refused, not shown empty
        paired = any(axes_with_power(pd.read_parquet(p)) for p in parsed)
        raise LogFormatError(
            session.folder,
            None,
            "no run that logs an axis' velocity and torque together has a complete cycle"
            if paired
            else "no run logs an axis' velocity and torque together: there is no energy to measure",
        )
    params = {"session": session.name, "trajectory": session.trajectory, "alpha": list(session.alpha)}
    curves_units = {"phase": "s", "power": "W", "energy": "J", "energy_abs": "J"}
    table_units = {"energy": "J", "energy_abs": "J", "start_ms": "ms", "end_ms": "ms"}
    for frames, out, units in ((powers, power, curves_units), (energies, energy, table_units)):
        write_parquet(pd.concat(frames, ignore_index=True), out, "energy", params, units)
    stats = energy_summary(pd.concat(energies, ignore_index=True))
    write_parquet(stats, summary, "energy", params, {c: "J" for c in ("mean", "std", "ci_low", "ci_high")})

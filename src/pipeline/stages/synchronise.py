"""Stage ``synchronise`` (a part of rule ``analyse_session``): every run of a session -> one cycle
clock (synced.parquet, offsets.parquet)."""

from __future__ import annotations

from typing import TYPE_CHECKING

from ..io import layout
from ._spec import SESSION_YAML, File, Spec, per_run

if TYPE_CHECKING:
    from ..io.session import Session

SPEC = Spec(
    help="all runs of a session -> one cycle clock (synced.parquet + offsets.parquet)",
    inputs={**per_run(cycles="cycles.parquet", cycle_tables="cycle_table.parquet (any order)"), **SESSION_YAML},
    outputs={
        "synced": File("synced.parquet: every signal of every cycle on the cycle clock, and the mean"),
        "offsets": File("offsets.parquet: each run's clock offset"),
    },
    config=("trajectories.{trajectory}.cycle", "signal.resample_hz", "signal.max_lag_s"),
    per_session=True,
)


def run(config, *, cycles: list[str], cycle_tables: list[str], session: Session, synced: str, offsets: str) -> None:
    """Align the runs on their shared signals (:func:`pipeline.signals.synchronise.synchronise`)."""
    import sys

    import pandas as pd

    from ..io.parquet import read_metadata, write_parquet
    from ..signals.synchronise import NO_COMPLETE_CYCLE, synchronise

    period = float(session.check_trajectory(config)["cycle"])
    step, max_lag = 1.0 / config["signal"]["resample_hz"], config["signal"]["max_lag_s"]
    tables = {layout.run_of(p): p for p in cycle_tables}
    runs = {
        layout.run_of(p): (pd.read_parquet(p), pd.read_parquet(tables[layout.run_of(p)]))
        for p in sorted(cycles, key=layout.run_of)
    }
    reasons = {run: read_metadata(p).get("params", {}).get("left_out") for run, p in tables.items()}
    reasons = {run: why for run, why in reasons.items() if why}
    frame, offsets_table = synchronise(runs, period, step, max_lag, source=str(session.folder), reasons=reasons)
    for r in offsets_table[offsets_table.aligned_on == NO_COMPLETE_CYCLE].itertuples():
        print(f"synchronise: {session.name}/{r.run}: no complete cycle, left out", file=sys.stderr)  # the job log
    params = {"session": session.name, "step_s": step, "max_lag_s": max_lag}
    write_parquet(offsets_table, offsets, "synchronise", params, {"offset_s": "s"})
    write_parquet(frame, synced, "synchronise", params, {"phase": "s"})

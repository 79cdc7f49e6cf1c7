"""Stage ``ingest`` (a part of rule ``analyse_session``): one ACR-View log and its session.yaml ->
joint-side SI samples (parsed.parquet)."""

from __future__ import annotations

from typing import TYPE_CHECKING

from ..io import layout
from ._spec import SESSION_YAML, File, Spec

if TYPE_CHECKING:
    from ..io.session import Session

SPEC = Spec(
    help="one log -> joint-side SI samples (parsed.parquet)",
    inputs={
        "log": File("the run's log, data/raw/{session}/{run}.csv"),
        **SESSION_YAML,
    },
    outputs={"parsed": File("parsed.parquet: host time and the channels in rad, rad/s, N m")},
    config=("signal.max_log_records",),
    per_session=True,
)


def run(config, *, log: str, session: Session, parsed: str) -> None:
    """Convert one run's log (:func:`pipeline.signals.ingest.ingest`); velocity delays as field metadata."""
    from ..errors import LogFormatError
    from ..io.parquet import write_parquet
    from ..signals.ingest import CUT_OFF, ingest, reading_delays_ms
    from . import notice

    limit = int(config["signal"]["max_log_records"])
    frame, units = ingest(session, log)
    if len(frame) > limit:
        raise LogFormatError(log, None, f"{len(frame)} records, more than signal.max_log_records ({limit})")
    delays = {col: {"delay_ms": repr(d)} for col, d in reading_delays_ms(session, frame.columns).items()}
    params = {"session": session.name, "run": layout.run_of(log)}
    if CUT_OFF in frame.attrs:  # the run goes on with its complete records; the report names it
        params[CUT_OFF] = frame.attrs[CUT_OFF]
        notice(f"ingest: {session.name}/{layout.run_of(log)}: {frame.attrs[CUT_OFF]}")
    write_parquet(frame, parsed, "ingest", params, units, delays)

"""Stage ``resample`` (a part of rule ``analyse_session``): parsed samples -> a uniform grid, velocity
delays compensated (resampled.parquet)."""

from __future__ import annotations

from ._spec import File, Spec

SPEC = Spec(
    help="parsed samples -> uniform grid (resampled.parquet)",
    inputs={"parsed": File("the run's parsed.parquet")},
    outputs={"resampled": File("resampled.parquet: the channels on a uniform grid, gaps flagged")},
    config=("signal.resample_hz", "signal.interpolation", "signal.max_gap_ms"),
    per_session=True,
)


def run(config, *, parsed: str, resampled: str) -> None:
    """Resample one run (:func:`pipeline.signals.resample.resample`) at ``signal.resample_hz``."""
    import pandas as pd

    from ..io.parquet import read_field_metadata, write_parquet
    from ..signals.ingest import column_units
    from ..signals.resample import resample

    sig = config["signal"]
    rate, method, max_gap_ms = sig["resample_hz"], sig["interpolation"], sig["max_gap_ms"]
    delays = {col: float(meta["delay_ms"]) for col, meta in read_field_metadata(parsed).items() if "delay_ms" in meta}
    frame = resample(pd.read_parquet(parsed), rate, method, max_gap_ms, delays)
    params = {"rate_hz": rate, "method": method, "max_gap_ms": max_gap_ms, "delays_ms": delays}
    write_parquet(frame, resampled, "resample", params, column_units(frame))

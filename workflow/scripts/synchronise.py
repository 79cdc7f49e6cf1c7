"""Snakemake wrapper of `pipeline synchronise`."""

import sys
from pathlib import Path

from pipeline.signals.stages import synchronise_stage

sys.stderr = open(snakemake.log[0], "w")  # noqa: F821
sig = snakemake.params.signal  # noqa: F821
synchronise_stage(
    dict(snakemake.config),  # noqa: F821
    str(Path(snakemake.input.session).parent),  # noqa: F821
    str(Path(snakemake.output.synced).parent),  # noqa: F821
    snakemake.output.synced,  # noqa: F821
    snakemake.output.offsets,  # noqa: F821
    1.0 / sig["resample_hz"],
    sig["max_lag_s"],
)

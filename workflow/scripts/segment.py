"""Snakemake wrapper of `pipeline segment`."""

import sys
from pathlib import Path

from pipeline.signals.stages import segment_stage

sys.stderr = open(snakemake.log[0], "w")  # noqa: F821
segment_stage(
    dict(snakemake.config),  # noqa: F821
    str(Path(snakemake.input.session).parent),  # noqa: F821
    snakemake.input.resampled,  # noqa: F821
    snakemake.output.samples,  # noqa: F821
    snakemake.output.table,  # noqa: F821
    snakemake.params.min_quality,  # noqa: F821
)

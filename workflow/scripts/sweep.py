"""Snakemake wrapper of `pipeline sweep`: DE progress goes to the job log."""

import sys

from pipeline.stages import sweep_stage

log = open(snakemake.log[0], "w")  # noqa: F821
sys.stderr = log
sweep_stage(
    dict(snakemake.config),  # noqa: F821
    snakemake.wildcards.trajectory,  # noqa: F821
    snakemake.output.landscape,  # noqa: F821
    snakemake.output.de,  # noqa: F821
    snakemake.output.timing,  # noqa: F821
    log=log,
)

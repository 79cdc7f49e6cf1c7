"""Snakemake wrapper of `pipeline sweep`: DE progress goes to the job log."""

import sys

from pipeline.stages import sweep_stage

log = open(snakemake.log[0], "w")  # noqa: F821
sys.stderr = log
sweep_stage(dict(snakemake.config), snakemake.wildcards.trajectory, snakemake.output.landscape, snakemake.output.de, log=log)  # noqa: F821

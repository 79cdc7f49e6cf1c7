"""Snakemake wrapper of `pipeline report`."""

import sys
from pathlib import Path

from pipeline.report.stage import report_stage

sys.stderr = open(snakemake.log[0], "w")  # noqa: F821
report_stage(
    dict(snakemake.config),  # noqa: F821
    list(snakemake.params.sessions),  # noqa: F821
    list(snakemake.config["trajectories"]),  # noqa: F821
    "data",
    snakemake.output.html,  # noqa: F821
    str(Path(snakemake.output.figures[0]).parent),  # noqa: F821
)

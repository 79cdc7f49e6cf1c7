"""Snakemake wrapper of `pipeline model`."""

import sys
from pathlib import Path

from pipeline.stages import model_stage

sys.stderr = open(snakemake.log[0], "w")  # noqa: F821
model_stage(dict(snakemake.config), str(Path(snakemake.input.session).parent), snakemake.output[0])  # noqa: F821

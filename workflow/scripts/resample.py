"""Snakemake wrapper of `pipeline resample`."""

import sys

from pipeline.signals.stages import resample_stage

sys.stderr = open(snakemake.log[0], "w")  # noqa: F821
sig = snakemake.params.signal  # noqa: F821
resample_stage(snakemake.input[0], snakemake.output[0], sig["resample_hz"], sig["interpolation"], sig["max_gap_ms"])  # noqa: F821

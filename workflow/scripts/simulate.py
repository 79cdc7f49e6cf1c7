"""Snakemake wrapper of `pipeline simulate`: unpack the rule, call the package."""

import sys
from pathlib import Path

from pipeline.rig.simulate import simulate_session

sys.stderr = open(snakemake.log[0], "w")  # noqa: F821 (snakemake is injected)
session = snakemake.wildcards.session  # noqa: F821
simulate_session(
    dict(snakemake.config),  # noqa: F821
    session,
    Path(snakemake.output.session).parent,  # noqa: F821
    Path(snakemake.output.truth).parent,  # noqa: F821
)
print(f"simulated session {session}", file=sys.stderr)

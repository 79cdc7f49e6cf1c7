"""The script of every rule: run the rule's stage (``pipeline.stages.<rule>``) with the job's files,
wildcards and ``config`` param (in a warm child of the local run's job server, or in this process);
stderr goes to the job's log, an input error is one line."""

from pipeline.jobclient import run

run(snakemake)  # noqa: F821 (Snakemake injects `snakemake`)

# Run the workflow on a SLURM cluster: `snakemake --workflow-profile workflow/profiles/slurm`
# (needs `pip install -e '.[cluster]'`, the snakemake-executor-plugin-slurm). Every rule declares
# threads, mem_mb and runtime; give your account and partition on the command line, e.g.
#   snakemake --workflow-profile workflow/profiles/slurm \
#             --default-resources slurm_account=<account> slurm_partition=<partition>
executor: slurm
jobs: 100                # jobs in the queue at once
latency-wait: 60         # [s] for outputs to appear on the shared file system
rerun-incomplete: true
printshellcmds: true
# the per-run stages (ingest, resample, segment) of a session's six runs go in one cluster job:
# each is a second or two, not worth a queue slot of its own
group-components:
  - runs=6

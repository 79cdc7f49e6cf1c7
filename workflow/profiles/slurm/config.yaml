# Run the workflow on a SLURM cluster: `snakemake --workflow-profile workflow/profiles/slurm`
# (needs `pip install -e '.[cluster]'`, the snakemake-executor-plugin-slurm). Every rule declares
# threads, mem_mb and runtime; give your account and partition on the command line, e.g.
#   snakemake --workflow-profile workflow/profiles/slurm \
#             --default-resources slurm_account=<account> slurm_partition=<partition>
executor: slurm
jobs: 100                # jobs in the queue at once
latency-wait: 60         # [s] for outputs to appear on the shared file system
rerun-incomplete: true
# a job is a session's whole analysis (analyse_session), a trajectory's landscape or sweep, or every
# session's validation: each worth a queue slot; the report and publish run where snakemake runs

cores: 2
printshellcmds: true
rerun-incomplete: true
# the rules' run: blocks (pipeline.jobclient.run_rule) run in threads of the snakemake process and
# hand the stage to the job server (or a process of its own): no interpreter a job. Without this
# Snakemake starts a snakemake process per job (the same results, ~1.5 s a job slower).
force-use-threads: true
# while the kernel cache lacks them, one job at a time compiles the rig's and the sweep's kernels
# (workflow/rules/common.smk, compile_slot); 0 once cached
resources:
  - compile_rig=1
  - compile_sweep=1

cores: 2
rerun-incomplete: true
# while the kernel cache lacks them, one job at a time compiles the rig's and the sweep's kernels
# (workflow/rules/common.smk, compile_slot); 0 once cached
resources:
  - compile_rig=1
  - compile_sweep=1

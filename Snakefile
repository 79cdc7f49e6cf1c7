# r3energy workflow: raw ACR-View logs -> ... -> reports/index.html (stages arrive issue by issue).
# Run with `snakemake` (the default profile sets --cores 2).

from snakemake.utils import min_version

min_version("9.0")


configfile: "config/config.yaml"


envvars:
    "PATH",


include: "workflow/rules/common.smk"
include: "workflow/rules/simulate.smk"
include: "workflow/rules/signals.smk"
include: "workflow/rules/analysis.smk"
include: "workflow/rules/report.smk"


rule all:
    input:
        get_final_output(),
    default_target: True

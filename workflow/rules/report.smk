# The self-contained HTML report, and its figures for `snakemake --report`.


rule report:
    input:
        energy=every_session(layout.ENERGY),
        power=every_session(layout.POWER),
        model=every_session(layout.MODEL),
        validations=layout.VALIDATIONS,
        synced=every_session(layout.SYNCED),
        offsets=every_session(layout.OFFSETS),
        drive=every_session(layout.DRIVE),
        energy_summary=every_session(layout.ENERGY_SUMMARY),
        runs=every_session(layout.RUNS),
        landscape=every_trajectory(layout.LANDSCAPE),
        de=every_trajectory(layout.DE),
        comparison=every_trajectory(layout.COMPARISON),
        curves=every_trajectory(layout.ARCHITECTURE_CURVES),
        timing=every_trajectory(layout.TIMING),
        truth_cycles=every_session(layout.TRUTH_CYCLES, SIMULATED),
    output:
        html=layout.REPORT_BUILD,
        # a folder per figure kind, whose files are each session's or task's figure of it: a
        # fixed number of outputs, since Snakemake records each output with every input's checksum
        figures=[
            report(
                directory(layout.FIGURE_FOLDER.format(kind=kind)),
                patterns=["{of}.png"],
                caption=f"../../src/pipeline/report/captions/{kind}.rst",
                category=category,
                subcategory="{of}",
                labels={"figure": kind, "of": "{of}"},
            )
            for kind, category in FIGURE_CATEGORIES.items()
        ],
    log:
        "logs/report.log",
    benchmark:
        "benchmarks/report.tsv"
    conda:
        "../envs/r3energy.yaml"
    threads: 2
    resources:
        mem_mb=1000,
        runtime=5,
    params:
        **stage_params("report", refused=REFUSED, cache=layout.FIGURE_CACHE),
        # every run's files, inside the sessions' folders (input runs)
        parsed=every_run(layout.PARSED),
        resampled=every_run(layout.RESAMPLED),
        cycle_tables=every_run(layout.CYCLE_TABLE),
        # every session's validation, inside the folder input validations
        validation=every_session(layout.VALIDATION),
    shell:
        command(
            "report", from_params=("parsed", "resampled", "cycle_tables", "validation")
        )


# The report job writes reports/.build/index.html; publish copies it over reports/index.html
# atomically. A report job that fails so leaves the previous report in place (Snakemake deletes
# a job's outputs when it starts). On a cluster both run where snakemake runs: a few seconds,
# not worth a queue slot.
localrules:
    report,
    publish,


rule publish:
    input:
        built=layout.REPORT_BUILD,
    output:
        html=layout.REPORT,
    log:
        "logs/publish.log",
    conda:
        "../envs/r3energy.yaml"
    params:
        **stage_params("publish"),
    shell:
        command("publish")

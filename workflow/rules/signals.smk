# The signal stages and what else a session's own files give, in one job per session
# (analyse_session: every run through ingest, resample, segment; then synchronise, energy, model,
# identify). Each part is its own stage, module and `pipeline` command.


rule analyse_session:
    input:
        logs=run_files(layout.RUN_LOG),
        session_yaml=layout.SESSION_YAML,
        programs=program_files,
    output:
        runs=directory(layout.RUNS),
        synced=layout.SYNCED,
        offsets=layout.OFFSETS,
        energy=layout.ENERGY,
        power=layout.POWER,
        summary=layout.ENERGY_SUMMARY,
        model=layout.MODEL,
        drive=layout.DRIVE,
        experiment=layout.EXPERIMENT,
        measured_model=layout.MEASURED_MODEL,
    log:
        "logs/analyse_session/{session}.log",
    benchmark:
        "benchmarks/analyse_session/{session}.tsv"
    # on the way to the report (validate, sweep): before the landscape, which only the sweep reads
    priority: 1
    conda:
        "../envs/r3energy.yaml"
    threads: 1
    resources:
        mem_mb=scaled(1000, 60),
        runtime=scaled(5, 2),
    params:
        **stage_params("analyse_session"),
        # every run's files, inside the folder output runs (their number is the session's)
        parsed=run_files(layout.PARSED),
        resampled=run_files(layout.RESAMPLED),
        cycles=run_files(layout.CYCLES),
        cycle_tables=run_files(layout.CYCLE_TABLE),
    shell:
        command(
            "analyse_session",
            from_params=("parsed", "resampled", "cycles", "cycle_tables"),
        )

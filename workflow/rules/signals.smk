# Signal stages: per run ingest -> resample -> segment (group "runs": one cluster job per run, or
# per session with --group-components runs=6), then per session synchronise and energy.


rule ingest:
    input:
        log=layout.RUN_LOG,
        session_yaml=layout.SESSION_YAML,
    output:
        parsed=layout.PARSED,
    log:
        "logs/ingest/{session}/{run}.log",
    benchmark:
        "benchmarks/ingest/{session}/{run}.tsv"
    group:
        "runs"
    conda:
        "../envs/r3energy.yaml"
    threads: 1
    resources:
        mem_mb=scaled(500, 40),
        runtime=scaled(2, 0.5),
    params:
        **stage_params("ingest"),
    run:
        run_rule(locals())


rule resample:
    input:
        parsed=layout.PARSED,
    output:
        resampled=layout.RESAMPLED,
    log:
        "logs/resample/{session}/{run}.log",
    benchmark:
        "benchmarks/resample/{session}/{run}.tsv"
    group:
        "runs"
    conda:
        "../envs/r3energy.yaml"
    threads: 1
    resources:
        mem_mb=scaled(500, 60),
        runtime=scaled(2, 0.5),
    params:
        **stage_params("resample"),
    run:
        run_rule(locals())


rule segment:
    input:
        parsed=layout.PARSED,
        programs=program_files,
        resampled=layout.RESAMPLED,
        session_yaml=layout.SESSION_YAML,
    output:
        cycles=layout.CYCLES,
        cycle_table=layout.CYCLE_TABLE,
    log:
        "logs/segment/{session}/{run}.log",
    benchmark:
        "benchmarks/segment/{session}/{run}.tsv"
    group:
        "runs"
    conda:
        "../envs/r3energy.yaml"
    threads: 1
    resources:
        mem_mb=scaled(500, 60),
        runtime=scaled(2, 1),
    params:
        **stage_params("segment"),
    run:
        run_rule(locals())


rule synchronise:
    input:
        cycles=run_files(layout.CYCLES),
        cycle_tables=run_files(layout.CYCLE_TABLE),
        session_yaml=layout.SESSION_YAML,
    output:
        synced=layout.SYNCED,
        offsets=layout.OFFSETS,
    log:
        "logs/synchronise/{session}.log",
    benchmark:
        "benchmarks/synchronise/{session}.tsv"
    conda:
        "../envs/r3energy.yaml"
    threads: 1
    resources:
        mem_mb=1000,
        runtime=5,
    params:
        **stage_params("synchronise"),
    run:
        run_rule(locals())


rule energy:
    input:
        parsed=run_files(layout.PARSED),
        resampled=run_files(layout.RESAMPLED),
        cycle_tables=run_files(layout.CYCLE_TABLE),
        session_yaml=layout.SESSION_YAML,
    output:
        energy=layout.ENERGY,
        power=layout.POWER,
        summary=layout.ENERGY_SUMMARY,
    log:
        "logs/energy/{session}.log",
    benchmark:
        "benchmarks/energy/{session}.tsv"
    conda:
        "../envs/r3energy.yaml"
    threads: 1
    resources:
        mem_mb=1000,
        runtime=5,
    params:
        **stage_params("energy"),
    run:
        run_rule(locals())

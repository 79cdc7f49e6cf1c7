# Analytic model, validation and the architecture sweep.


rule model:
    input:
        programs=program_files,
        session_yaml=layout.SESSION_YAML,
    output:
        model=layout.MODEL,
    log:
        "logs/model/{session}.log",
    benchmark:
        "benchmarks/model/{session}.tsv"
    conda:
        "../envs/r3energy.yaml"
    threads: 1
    resources:
        mem_mb=500,
        runtime=2,
    params:
        **stage_params("model"),
    run:
        run_rule(locals())


rule identify:
    input:
        synced=layout.SYNCED,
        model=layout.MODEL,
        session_yaml=layout.SESSION_YAML,
    output:
        drive=layout.DRIVE,
    log:
        "logs/identify/{session}.log",
    benchmark:
        "benchmarks/identify/{session}.tsv"
    conda:
        "../envs/r3energy.yaml"
    threads: 1
    resources:
        mem_mb=1000,
        runtime=2,
    params:
        **stage_params("identify"),
    run:
        run_rule(locals())


rule validate:
    input:
        model=layout.MODEL,
        synced=layout.SYNCED,
        power=layout.POWER,
        drives=every_session(layout.DRIVE),
        session_yaml=layout.SESSION_YAML,
    output:
        validation=layout.VALIDATION,
    log:
        "logs/validate/{session}.log",
    benchmark:
        "benchmarks/validate/{session}.tsv"
    conda:
        "../envs/r3energy.yaml"
    threads: 1
    resources:
        mem_mb=500,
        runtime=2,
    params:
        **stage_params("validate"),
    run:
        run_rule(locals())


# The sweep on sweep.objective (the landscape, the DE from the domain and the cells, Table VI):
# on a mechanical objective it reads no session, so it starts with the first jobs, beside the
# simulations, and a new session leaves it alone. (priority -1 made it wait for the signal stages
# and run in the tail: a cold run 33.0 s against 28.5-29.7 s with none, 2026-12-15.)
rule landscape:
    input:
        programs=program_files,
        drives=every_session(layout.DRIVE) if landscape_reads_sessions else [],
        session_yamls=(
            every_session(layout.SESSION_YAML) if landscape_reads_sessions else []
        ),
    output:
        landscape=layout.LANDSCAPE,
        landscape_timing=layout.LANDSCAPE_TIMING,
    log:
        "logs/landscape/{trajectory}.log",
    benchmark:
        "benchmarks/landscape/{trajectory}.tsv"
    wildcard_constraints:
        trajectory="|".join(TRAJECTORIES),
    conda:
        "../envs/r3energy.yaml"
    threads: sweep_threads()
    resources:
        mem_mb=1000,
        runtime=10,
        compile_sweep=compile_slot("sweep_kernel._sweep_loop"),
    params:
        **stage_params("landscape"),
    run:
        run_rule(locals())


rule sweep:
    input:
        programs=program_files,
        landscape=layout.LANDSCAPE,
        landscape_timing=layout.LANDSCAPE_TIMING,
        drives=every_session(layout.DRIVE),
        session_yamls=every_session(layout.SESSION_YAML),
    output:
        de=layout.DE,
        timing=layout.TIMING,
    log:
        "logs/sweep/{trajectory}.log",
    benchmark:
        "benchmarks/sweep/{trajectory}.tsv"
    wildcard_constraints:
        trajectory="|".join(TRAJECTORIES),
    conda:
        "../envs/r3energy.yaml"
    threads: sweep_threads()
    resources:
        mem_mb=1000,
        runtime=10,
    params:
        **stage_params("sweep"),
    run:
        run_rule(locals())

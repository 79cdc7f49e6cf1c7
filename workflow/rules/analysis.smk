# Validation (the losses of the other sessions of each one) and the architecture sweep.


# every session's validation in one job: each is predicted by the other sessions' losses, so any
# new or changed session reruns them all anyway. One folder output (its files the params'
# validations): Snakemake records each output with every input's checksum, so that a file per
# session would make that record grow with the square of the sessions
rule validate_sessions:
    input:
        models=every_session(layout.MODEL),
        measured_models=every_session(layout.MEASURED_MODEL),
        experiments=every_session(layout.EXPERIMENT),
        drives=every_session(layout.DRIVE),
    output:
        folder=directory(layout.VALIDATIONS),
    log:
        "logs/validate_sessions.log",
    benchmark:
        "benchmarks/validate_sessions.tsv"
    conda:
        "../envs/r3energy.yaml"
    threads: 1
    resources:
        mem_mb=1000,
        runtime=lambda wildcards: 2 + len(SESSIONS),
    params:
        **stage_params("validate_sessions", sessions=SESSIONS),
        validations=every_session(layout.VALIDATION),
    shell:
        command("validate_sessions", from_params=("validations",))


# The sweep on sweep.objective (the landscape, the DE from the domain and the cells, Table VI):
# on a mechanical objective it reads no session, so it starts with the first jobs, beside the
# simulations and the session jobs (which go first, priority 1: their chain to the report through
# validate is the longer), and a new session leaves it alone.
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
    shell:
        command("landscape")


rule sweep:
    input:
        programs=program_files,
        landscape=layout.LANDSCAPE,
        landscape_timing=layout.LANDSCAPE_TIMING,
        drives=every_session(layout.DRIVE),
        session_yamls=every_session(layout.SESSION_YAML),
    output:
        de=layout.DE,
        comparison=layout.COMPARISON,
        curves=layout.ARCHITECTURE_CURVES,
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
    shell:
        command("sweep")


# The identification program of each session of excitation.sessions (pipeline excite's design,
# around the losses the session's logs gave): run it on the robot, log it, drop the logs in data/raw.
rule excitation:
    input:
        session_yaml=layout.SESSION_YAML,
        programs=program_files,
        drive=layout.DRIVE,
    output:
        program=layout.EXCITATION_PROGRAM,
        assessment=layout.EXCITATION_ASSESSMENT,
    log:
        "logs/excitation/{session}.log",
    benchmark:
        "benchmarks/excitation/{session}.tsv"
    wildcard_constraints:
        session="|".join(EXCITED) if EXCITED else "(?!)",
    conda:
        "../envs/r3energy.yaml"
    threads: 1
    resources:
        mem_mb=1000,
        runtime=10,
    params:
        **stage_params("excitation"),
    shell:
        command("excitation")

# The simulated rig: one job per simulated session of the config.


rule simulate:
    input:
        programs=program_files,
    output:
        session_yaml=layout.SESSION_YAML,
        runs=[layout.RUN_LOG.replace("{run}", run) for run in RUNS],
        truth=layout.TRUTH,
        truth_cycles=layout.TRUTH_CYCLES,
    log:
        "logs/simulate/{session}.log",
    benchmark:
        "benchmarks/simulate/{session}.tsv"
    wildcard_constraints:
        session="|".join(SIMULATED) if SIMULATED else "(?!)",
    # the signal stages' first input: before the landscape, which nothing waits for until the end
    priority: 1
    conda:
        "../envs/r3energy.yaml"
    threads: 1
    resources:
        mem_mb=1000,
        runtime=5,
        compile_rig=compile_slot("servo._servo_loop"),
    params:
        **stage_params("simulate"),
    shell:
        command("simulate")

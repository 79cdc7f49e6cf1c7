# The simulated rig: one job per simulated session of the config.


rule simulate:
    output:
        session="data/raw/{session}/session.yaml",
        runs=expand("data/raw/{{session}}/run{run:02d}.csv", run=RUNS),
        truth="data/truth/{session}/truth.parquet",
        cycles="data/truth/{session}/cycles.parquet",
    wildcard_constraints:
        session="|".join(SIMULATED) if SIMULATED else "(?!)",
    params:
        code=CODE["simulate"],  # the package source it runs (pipeline.source_hash)
        # what the simulation depends on, so that editing it reruns the job
        rig=lambda wc: {k: v for k, v in config["rig"].items() if k != "sessions"} | {"session": config["rig"]["sessions"][wc.session]},
        robot=config["robot"],
        trajectory=lambda wc: config["trajectories"][config["rig"]["sessions"][wc.session]["trajectory"]],
    conda:
        "../envs/r3energy.yaml"
    log:
        "logs/simulate/{session}.log",
    benchmark:
        "benchmarks/simulate/{session}.tsv"
    threads: 1
    resources:
        mem_mb=1000,
        runtime=5,
    script:
        "../scripts/simulate.py"

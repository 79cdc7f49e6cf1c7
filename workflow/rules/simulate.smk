# The simulated rig: one job per simulated session of the config.


rule simulate:
    output:
        session="data/raw/{session}/session.yaml",
        runs=expand("data/raw/{{session}}/run{run:02d}.csv", run=RUNS),
        truth="data/truth/{session}/truth.parquet",
        cycles="data/truth/{session}/cycles.parquet",
    wildcard_constraints:
        session="|".join(SIMULATED) if SIMULATED else "(?!)",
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

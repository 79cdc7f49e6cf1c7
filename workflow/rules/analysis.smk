# Analytic model, validation and the architecture sweep.


rule model:
    input:
        session="data/raw/{session}/session.yaml",
    output:
        "data/processed/{session}/model.parquet",
    params:
        code=CODE["model"],  # the package source it runs (pipeline.source_hash)
        robot=config["robot"],
        trajectories=config["trajectories"],
        signal=config["signal"],
    conda:
        "../envs/r3energy.yaml"
    log:
        "logs/model/{session}.log",
    benchmark:
        "benchmarks/model/{session}.tsv"
    threads: 1
    resources:
        mem_mb=500,
        runtime=2,
    script:
        "../scripts/model.py"


rule validate:
    input:
        model="data/processed/{session}/model.parquet",
        synced="data/interim/{session}/synced.parquet",
        power="data/processed/{session}/power.parquet",
    output:
        "data/processed/{session}/validation.parquet",
    params:
        code=CODE["validate"],  # the package source it runs (pipeline.source_hash)
    conda:
        "../envs/r3energy.yaml"
    log:
        "logs/validate/{session}.log",
    benchmark:
        "benchmarks/validate/{session}.tsv"
    threads: 1
    resources:
        mem_mb=500,
        runtime=2,
    shell:
        "pipeline validate --model {input.model} --synced {input.synced} --power {input.power} --out {output} 2> {log}"


rule sweep:
    output:
        landscape="data/processed/sweep/{trajectory}/landscape.parquet",
        de="data/processed/sweep/{trajectory}/de.parquet",
        timing="data/processed/sweep/{trajectory}/timing.json",
    params:
        code=CODE["sweep"],  # the package source it runs (pipeline.source_hash)
        robot=config["robot"],
        trajectory=lambda wc: config["trajectories"][wc.trajectory],
        sweep=config["sweep"],
        path=config["path"],
    wildcard_constraints:
        trajectory="|".join(config["trajectories"]),
    conda:
        "../envs/r3energy.yaml"
    log:
        "logs/sweep/{trajectory}.log",
    benchmark:
        "benchmarks/sweep/{trajectory}.tsv"
    threads: 2
    resources:
        mem_mb=1000,
        runtime=10,
    script:
        "../scripts/sweep.py"

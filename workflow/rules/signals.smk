# Signal stages: per run ingest -> resample -> segment (group "runs": one cluster job per run, or
# per session with --group-components runs=6), then per session
# synchronise and energy.


rule ingest:
    input:
        log="data/raw/{session}/{run}.csv",
        session="data/raw/{session}/session.yaml",
    output:
        "data/interim/{session}/{run}/parsed.parquet",
    params:
        code=CODE["ingest"],  # the package source it runs (pipeline.source_hash)
    conda:
        "../envs/r3energy.yaml"
    log:
        "logs/ingest/{session}/{run}.log",
    benchmark:
        "benchmarks/ingest/{session}/{run}.tsv"
    group:
        "runs"
    threads: 1
    resources:
        mem_mb=500,
        runtime=2,
    shell:
        "pipeline ingest --session-dir data/raw/{wildcards.session} --log {input.log} --out {output} 2> {log}"


rule resample:
    input:
        "data/interim/{session}/{run}/parsed.parquet",
    output:
        "data/interim/{session}/{run}/resampled.parquet",
    params:
        code=CODE["resample"],  # the package source it runs (pipeline.source_hash)
        rate=config["signal"]["resample_hz"],
        method=config["signal"]["interpolation"],
        max_gap=config["signal"]["max_gap_ms"],
    conda:
        "../envs/r3energy.yaml"
    log:
        "logs/resample/{session}/{run}.log",
    benchmark:
        "benchmarks/resample/{session}/{run}.tsv"
    group:
        "runs"
    threads: 1
    resources:
        mem_mb=500,
        runtime=2,
    shell:
        "pipeline resample --in {input} --out {output} --rate {params.rate} --method {params.method} "
        "--max-gap-ms {params.max_gap} 2> {log}"


rule segment:
    input:
        resampled="data/interim/{session}/{run}/resampled.parquet",
        session="data/raw/{session}/session.yaml",
    output:
        samples="data/interim/{session}/{run}/cycles.parquet",
        table="data/interim/{session}/{run}/cycle_table.parquet",
    params:
        code=CODE["segment"],  # the package source it runs (pipeline.source_hash)
        min_quality=config["signal"]["min_quality"],
        # the sections the cycle template depends on, handed to the command as JSON
        sections=json.dumps({k: config[k] for k in ("robot", "trajectories", "path", "signal")}, sort_keys=True),
    conda:
        "../envs/r3energy.yaml"
    log:
        "logs/segment/{session}/{run}.log",
    benchmark:
        "benchmarks/segment/{session}/{run}.tsv"
    group:
        "runs"
    threads: 1
    resources:
        mem_mb=500,
        runtime=2,
    shell:
        "pipeline segment --session-dir data/raw/{wildcards.session} --in {input.resampled} --out {output.samples} "
        "--cycle-table {output.table} --min-quality {params.min_quality} --config-json '{params.sections}' 2> {log}"


rule synchronise:
    input:
        cycles=lambda wc: run_outputs(wc.session, "cycles.parquet") + run_outputs(wc.session, "cycle_table.parquet"),
        session="data/raw/{session}/session.yaml",
    output:
        synced="data/interim/{session}/synced.parquet",
        offsets="data/interim/{session}/offsets.parquet",
    params:
        code=CODE["synchronise"],  # the package source it runs (pipeline.source_hash)
        signal=config["signal"],
    conda:
        "../envs/r3energy.yaml"
    log:
        "logs/synchronise/{session}.log",
    benchmark:
        "benchmarks/synchronise/{session}.tsv"
    threads: 1
    resources:
        mem_mb=1000,
        runtime=5,
    script:
        "../scripts/synchronise.py"


rule energy:
    input:
        runs=lambda wc: run_outputs(wc.session, "parsed.parquet") + run_outputs(wc.session, "resampled.parquet")
        + run_outputs(wc.session, "cycle_table.parquet"),
        session="data/raw/{session}/session.yaml",
    output:
        energy="data/processed/{session}/energy.parquet",
        power="data/processed/{session}/power.parquet",
    params:
        code=CODE["energy"],  # the package source it runs (pipeline.source_hash)
    conda:
        "../envs/r3energy.yaml"
    log:
        "logs/energy/{session}.log",
    benchmark:
        "benchmarks/energy/{session}.tsv"
    threads: 1
    resources:
        mem_mb=1000,
        runtime=5,
    shell:
        "pipeline energy --session-dir data/raw/{wildcards.session} --interim data/interim/{wildcards.session} "
        "--out {output.energy} --power {output.power} 2> {log}"

# The self-contained HTML report, and its figures for `snakemake --report`.


rule report:
    input:
        processed=lambda wc: [f"data/processed/{s}/{f}.parquet" for s in SESSIONS for f in ("energy", "power", "model", "validation")],
        synced=expand("data/interim/{session}/{f}.parquet", session=SESSIONS, f=("synced", "offsets")),
        runs=lambda wc: [path for s in SESSIONS for f in ("parsed", "resampled", "cycle_table") for path in run_outputs(s, f"{f}.parquet")],
        sweep=expand("data/processed/sweep/{trajectory}/{f}", trajectory=list(config["trajectories"]), f=("landscape.parquet", "de.parquet", "timing.json")),
        truth=expand("data/truth/{session}/cycles.parquet", session=SIMULATED),
    output:
        html="reports/index.html",
        figures=[
            report(f"reports/figures/{name}", caption="../report/figure.rst", category="Figures")
            for name in REPORT_FIGURES
        ],
    params:
        code=CODE["report"],  # the package source it runs (pipeline.source_hash)
        sessions=SESSIONS,
    conda:
        "../envs/r3energy.yaml"
    log:
        "logs/report.log",
    benchmark:
        "benchmarks/report.tsv"
    threads: 1
    resources:
        mem_mb=1000,
        runtime=5,
    script:
        "../scripts/report.py"

"""The path of every file of the workflow (docs/layout.md), one layout for the rules and
the stages.

Each constant is a Snakemake pattern relative to the working directory (the rules use them as
they are, the stages and tests fill them with :meth:`str.format`); :func:`run_of`,
:func:`session_of`, :func:`session_of_run` and :func:`trajectory_of` recover the wildcards from a path of the layout.
"""

from __future__ import annotations

from pathlib import Path

RAW = "data/raw"
SESSION_YAML = "data/raw/{session}/session.yaml"
RUN_LOG = "data/raw/{session}/{run}.csv"
#: marker file in a raw session folder written by the simulator (a user's folder has none)
SIMULATED_MARKER = ".simulated"
TRUTH = "data/truth/{session}/truth.parquet"
TRUTH_CYCLES = "data/truth/{session}/cycles.parquet"
#: a session's per-run files, every run's in a folder of its own (the session job's one folder output)
RUNS = "data/interim/{session}/runs"
PARSED = "data/interim/{session}/runs/{run}/parsed.parquet"
RESAMPLED = "data/interim/{session}/runs/{run}/resampled.parquet"
CYCLES = "data/interim/{session}/runs/{run}/cycles.parquet"
CYCLE_TABLE = "data/interim/{session}/runs/{run}/cycle_table.parquet"
SYNCED = "data/interim/{session}/synced.parquet"
OFFSETS = "data/interim/{session}/offsets.parquet"
ENERGY = "data/processed/{session}/energy.parquet"
POWER = "data/processed/{session}/power.parquet"
MODEL = "data/processed/{session}/model.parquet"
#: every session's validation, in one folder: the one output of rule validate_sessions, whose job
#: writes them all (Snakemake records an output with a checksum of each input: one folder, not a
#: file per session, keeps that record linear in the sessions). Outside data/processed/, where a
#: session's own folder could take its name.
VALIDATIONS = "data/validation"
VALIDATION = "data/validation/{session}/validation.parquet"
#: the identification program of a session's robot (rule excitation, config excitation.sessions)
#: and its predicted intervals against the task's; outside data/processed/ for the same reason
EXCITATION_PROGRAM = "data/excitation/{session}/program.csv"
EXCITATION_ASSESSMENT = "data/excitation/{session}/assessment.parquet"
#: what validate compares, per session once (stage validation_basis)
EXPERIMENT = "data/processed/{session}/experiment.parquet"
MEASURED_MODEL = "data/processed/{session}/measured_model.parquet"
DRIVE = "data/processed/{session}/drive.parquet"
ENERGY_SUMMARY = "data/processed/{session}/energy_summary.parquet"
LANDSCAPE = "data/processed/sweep/{trajectory}/landscape.parquet"
LANDSCAPE_TIMING = "data/processed/sweep/{trajectory}/landscape_timing.json"
DE = "data/processed/sweep/{trajectory}/de.parquet"
COMPARISON = "data/processed/sweep/{trajectory}/comparison.parquet"
ARCHITECTURE_CURVES = "data/processed/sweep/{trajectory}/architecture_curves.parquet"
#: where the report keeps each figure between runs (pipeline.report.figure_cache)
FIGURE_CACHE = ".snakemake/r3energy/figures"
TIMING = "data/processed/sweep/{trajectory}/timing.json"
REPORT = "reports/index.html"
REPORT_BUILD = "reports/.build/index.html"  # the report job writes here; publish replaces REPORT with it
#: the report's figures of one kind (pipeline.report.names.figure_file)
FIGURE_FOLDER = "reports/figures/{kind}"


def run_of(path: str | Path) -> str:
    """The run a per-run file belongs to: ``run03`` of ``.../run03.csv`` or ``.../run03/x.parquet``."""
    path = Path(path)
    return path.stem if path.suffix == ".csv" else path.parent.name


def session_of(path: str | Path) -> str:
    """The session of a per-session file (``data/{raw,interim,processed,validation}/{session}/x``)."""
    return Path(path).parent.name


def session_of_run(path: str | Path) -> str:
    """The session of a per-run file (``data/interim/{session}/runs/{run}/x.parquet``)."""
    return Path(path).parents[2].name


def trajectory_of(path: str | Path) -> str:
    """The trajectory of a sweep file (``data/processed/sweep/{trajectory}/...``)."""
    return Path(path).parent.name

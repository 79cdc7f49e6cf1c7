# Config validation, session discovery and the input functions of the workflow.

import json
import os
import sys
from pathlib import Path

from snakemake.utils import validate

validate(config, schema="../schemas/config.schema.yaml")

# shell rules call `pipeline`, installed beside the Python that runs Snakemake (a venv need not
# be activated): that folder goes first on the PATH the jobs inherit
os.environ.update(PATH=os.pathsep.join([os.path.dirname(sys.executable), os.environ.get("PATH", "")]))

# every rule's params carry the hash of the package source its stage runs: editing or upgrading
# the package reruns exactly the jobs whose code changed
from pipeline.source_hash import stage_hashes

CODE = stage_hashes()

RAW = Path("data/raw")
TRUTH = Path("data/truth")
SIMULATED_MARKER = ".simulated"
RUNS = list(range(1, len(config["rig"]["signal_sets"]) + 1))
SIMULATED = sorted(config["rig"]["sessions"])


def user_sessions():
    """Session folders a user dropped into data/raw (a session.yaml, no simulator marker)."""
    found = []
    for yaml_file in sorted(RAW.glob("*/session.yaml")):
        folder = yaml_file.parent
        if not (folder / SIMULATED_MARKER).exists():
            found.append(folder.name)
    clash = sorted(set(found) & set(SIMULATED))
    if clash:
        raise WorkflowError(
            f"data/raw/{clash[0]} is a user session with the name of a simulated session of "
            f"config rig.sessions; rename the folder or the simulated session"
        )
    return found


USER = user_sessions()
SESSIONS = SIMULATED + USER


def report_figures():
    from pipeline.report.names import figure_names

    return figure_names(SESSIONS, list(config["trajectories"]))


REPORT_FIGURES = report_figures()


def raw_files(session):
    return [f"data/raw/{session}/session.yaml"] + [f"data/raw/{session}/run{r:02d}.csv" for r in RUNS]


def run_names(session):
    """The runs of a session: simulated ones from the config, a user's from the folder."""
    if session in SIMULATED:
        return [f"run{r:02d}" for r in RUNS]
    return sorted(p.stem for p in (RAW / session).glob("run*.csv"))


def run_outputs(session, name):
    return [f"data/interim/{session}/{run}/{name}" for run in run_names(session)]


def get_final_output():
    out = ["reports/index.html"]
    for session in SIMULATED:
        out += [f"data/truth/{session}/truth.parquet", f"data/truth/{session}/cycles.parquet"]
    for session in SESSIONS:
        out += [f"data/processed/{session}/energy.parquet", f"data/processed/{session}/validation.parquet"]
    for trajectory in config["trajectories"]:
        out += [f"data/processed/sweep/{trajectory}/landscape.parquet", f"data/processed/sweep/{trajectory}/de.parquet"]
    return out

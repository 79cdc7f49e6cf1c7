"""The report's input files, grouped: per session (its tables, its runs' files), per trajectory
(its sweep's files), the sessions a job refused or could not model set apart, and each simulated
session's accuracy against its truth. The report rule passes every file by name (no globs); this
module decides what each one belongs to."""

from __future__ import annotations

from collections.abc import Mapping

from ..errors import unexpected
from ..io import layout

# pandas and pyarrow are imported where the files are read: the workflow imports the report
# stage's contract (these names) when it parses, every no-op included

#: a session's measured tables: they stand when only its model is refused
MEASURED = ("energy", "energy_summary", "synced")
PER_SESSION = ("energy", "power", "model", "validation", "synced", "offsets", "drive", "energy_summary")
PER_RUN = {"parsed": "parsed", "resampled": "resampled", "cycle_tables": "cycle_table"}
PER_TRAJECTORY = ("landscape", "de", "comparison", "curves", "timing")


def grouped(files: Mapping[str, list[str]], refused: Mapping[str, str] | None = None) -> tuple[dict, dict, dict, dict]:
    """(sessions, sweeps, refused, unmodelled): ``sessions`` {session: {kind: path, "runs": {run:
    {name: path}}}} of the sessions that stand; ``sweeps`` {trajectory: {kind: path}}; ``refused``
    {session: reason} (those given, and each session a job refused); ``unmodelled`` {session:
    {"reason", measured kind: path}}: a session whose energy stands but whose model was refused
    (its robot ran another motion than its trajectory)."""
    from ..io.parquet import refusal_of

    refused = dict(refused or {})
    sessions = {layout.session_of(p): {} for p in files["energy"]}
    for kind in PER_SESSION:
        for p in files[kind]:
            sessions[layout.session_of(p)][kind] = p
    for kind, name in PER_RUN.items():
        for p in files[kind]:
            sessions[layout.session_of_run(p)].setdefault("runs", {}).setdefault(layout.run_of(p), {})[name] = p
    unmodelled = {}
    for s in list(sessions):
        reason = next((r for k in PER_SESSION if (r := refusal_of(sessions[s][k]))), None)
        if reason and not any(refusal_of(sessions[s][k]) for k in MEASURED):
            unmodelled[s] = {"reason": reason, **{k: sessions[s][k] for k in MEASURED}}
            del sessions[s]
        elif reason:
            refused[s] = reason
            del sessions[s]
    sweeps = {layout.trajectory_of(p): {} for p in files["landscape"]}
    for kind in PER_TRAJECTORY:
        for p in files[kind]:
            sweeps[layout.trajectory_of(p)][kind] = p
    return sessions, sweeps, refused, unmodelled


def truth_accuracy(sessions: dict, truth_cycles: list[str], refused: dict) -> tuple[dict, set[str]]:
    """({session: accuracy} of each simulated session against its truth (its cycles.parquet), the
    sessions that have a truth). A bug in one session's comparison refuses that session (moved
    from ``sessions`` to ``refused`` with the reason) and the report goes on."""
    import pandas as pd

    from ..signals.accuracy import accuracy_from_outputs

    accuracy, truths = {}, {layout.session_of(p): p for p in truth_cycles}
    for s in [s for s in sessions if s in truths]:
        tables = {run: pd.read_parquet(f["cycle_table"]) for run, f in sessions[s]["runs"].items()}
        try:
            accuracy[s] = accuracy_from_outputs(
                tables, pd.read_parquet(sessions[s]["energy"]), pd.read_parquet(sessions[s]["offsets"]), truths[s]
            )
        except Exception as exc:  # a bug in one session's part of the report: the report goes on without it
            refused[s] = unexpected("report", exc, f"session {s}")
            del sessions[s]
    return accuracy, set(truths)

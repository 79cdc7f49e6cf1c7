"""Rule ``analyse_session``: everything a session's own files give, in one job: every run through
ingest, resample and segment, then synchronise, energy, model, identify and what validate compares (validation_basis).

Each part is still its own stage (module, function and ``pipeline`` command) writing its own
files, the per-run ones per run (parsed, resampled, cycles, cycle_table); the rule runs them in
one process because each alone is mostly interpreter start-up (importing pandas, pyarrow, scipy
and the numba kernels takes longer than a run's ingest, resample and segment together: `pipeline
bench workflow` times both). A part's input error refuses what that part and the parts reading it
write, as their own jobs would: a session whose robot ran another motion than its trajectory keeps
its energy, its model and the losses are refused (:func:`pipeline.stages.run_job`,
:func:`pipeline.analysis.departure.check_motion`).
"""

from __future__ import annotations

from . import energy, identify, ingest, model, resample, segment, synchronise, validation_basis
from ._spec import Part, composite

#: a run's own file names and the job's lists of them (one file per run, in the same order)
RUN_FILES = (
    ("log", "logs"),
    ("parsed", "parsed"),
    ("resampled", "resampled"),
    ("cycles", "cycles"),
    ("cycle_table", "cycle_tables"),
)

SPEC = composite(
    "one session's logs -> per run parsed, resampled, cycles; synced, energy, model, drive, validation basis",
    Part("ingest", ingest.SPEC, RUN_FILES),
    Part("resample", resample.SPEC, RUN_FILES),
    Part("segment", segment.SPEC, RUN_FILES),
    Part("synchronise", synchronise.SPEC),
    Part("energy", energy.SPEC),
    Part("model", model.SPEC),
    Part("identify", identify.SPEC),
    Part("validation_basis", validation_basis.SPEC),
    wildcards=("session",),  # the session an input error refuses
)

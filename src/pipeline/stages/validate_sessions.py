"""Rule ``validate_sessions``: :mod:`.validate` of every session, in one job.

Each session's validation is predicted by the losses of the *other* sessions, so a new or changed
session changes every session's validation: one job for them all loses no rerun, and saves each
session a process whose time would be mostly interpreter start-up. Each session's validation is
still its own stage call (``pipeline validate``), and a session refused upstream is refused here
alone (:func:`pipeline.stages.run_job`).
"""

from __future__ import annotations

from . import validate
from ._spec import Part, composite

#: a session's own names (validate's) and the job's lists of them, one item per session
SESSION_ITEMS = (
    ("session", "sessions"),
    ("model", "models"),
    ("measured_model", "measured_models"),
    ("experiment", "experiments"),
    ("validation", "validations"),
)

SPEC = composite(
    "every session's validation (validate, each against the others' losses)",
    Part("validate", validate.SPEC, SESSION_ITEMS),
)

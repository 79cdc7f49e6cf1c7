"""Rule ``publish``: the report just built replaces reports/index.html, atomically.

The report job writes ``reports/.build/index.html``. Snakemake deletes a job's outputs when the job
starts, so a report job that fails would otherwise leave no report at all; with this step the
previous report stays in place until a new one is whole.
"""

from __future__ import annotations

from ._spec import File, Spec

SPEC = Spec(
    help="copy the report just built over reports/index.html (atomically)",
    inputs={"built": File("reports/.build/index.html")},
    outputs={"html": File("reports/index.html")},
)


def run(config, *, built: str, html: str) -> None:
    """Copy ``built`` to ``html`` through a temporary file and a rename."""
    from pathlib import Path

    from ..io.atomic import write_text_atomic

    write_text_atomic(html, Path(built).read_text(encoding="utf-8"))

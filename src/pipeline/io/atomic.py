"""The one atomic write of the package: a file appears whole or not at all (docs/workflow.md: a failed
job leaves no partial output).

:func:`atomic_path` yields a temporary path beside the target; on success it is renamed over the
target (``os.replace``, atomic on one file system), on an error it is removed.
"""

from __future__ import annotations

import os
from contextlib import contextmanager
from pathlib import Path


@contextmanager
def atomic_path(path: str | Path):
    """A temporary path to write instead of ``path``; renamed to ``path`` when the block succeeds."""
    path = Path(path)
    path.parent.mkdir(parents=True, exist_ok=True)  # a run's folder inside a session's folder output
    tmp = path.with_name(f".{path.name}.tmp{os.getpid()}")
    try:
        yield tmp
        os.replace(tmp, path)
    except OSError as exc:  # a full disk names no file (a failed write or flush): name the target
        if exc.filename is None or str(exc.filename) == str(tmp):
            code = exc.errno if exc.errno is not None else _errno_of(exc)
            raise OSError(code, exc.strerror or str(exc), str(path)) from exc
        raise
    finally:
        if tmp.exists():
            tmp.unlink()


def write_text_atomic(path: str | Path, text: str) -> None:
    """Write ``text`` (UTF-8, line ends as given) to ``path`` atomically."""
    with atomic_path(path) as tmp:
        with open(tmp, "w", encoding="utf-8", newline="") as fh:
            fh.write(text)


def _errno_of(exc: OSError) -> int | None:
    """The errno an OSError's message states (pyarrow's IO errors carry the text only)."""
    import errno

    text = str(exc).lower()
    if "no space left" in text:
        return errno.ENOSPC
    if "quota" in text:
        return errno.EDQUOT
    if "permission denied" in text:
        return errno.EACCES
    return None

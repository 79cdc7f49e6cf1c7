"""What the report keeps between runs: each figure's PNG under the digest of what draws it.

The report is one job, and any session's new data reruns it whole; but a figure reads only its
own data (a session's figures that session's files, Fig. 17 a trajectory's landscape), so a new
session would redraw every other figure for the same bytes (drawing is most of the job). Each
figure is kept in one slot, named by a digest of its kind and file name (a session's name never becomes a
path), holding the digest of its drawing function, its arguments, the code that
draws it and the plotting libraries' versions (:func:`key`), then the PNG. A figure whose key
matches its slot's is copied from it (the same bytes the drawing gives: figures carry no
timestamp); any other is drawn and replaces the slot, so the store holds one file per figure name.

A session's figures are keyed on the files they read instead of their arguments
(:func:`files_key`: the files' bytes, the values besides and the code that reads them,
:mod:`pipeline.report.figure_inputs`): a figure the slot holds is then copied without its tables
being read at all.
"""

from __future__ import annotations

import functools
import hashlib
import os
import pickle
from pathlib import Path

from ..io.atomic import atomic_path

_PACKAGE = Path(__file__).parents[1]
#: the code a figure's pixels depend on, besides its arguments: the drawing, and what builds a
#: session's figure's arguments from its files (figure_inputs; Fig. 13's drive train and curves)
_CODE = tuple(
    _PACKAGE / n
    for n in (
        "report/figures.py",
        "report/render.py",
        "report/figure_inputs.py",
        "report/session_tables.py",
        "analysis/validation.py",
        "analysis/pooled_losses.py",
        "model/drive.py",
        "model/quadrature.py",
    )
)


@functools.cache
def _code_digest() -> bytes:
    """The digest of the drawing code and the plotting libraries' versions (once a process: a
    job's figures share it; the versions from the installed distributions, so that the job that
    only copies figures never imports matplotlib)."""
    from importlib.metadata import version

    h = hashlib.sha256()
    for p in _CODE:
        h.update(p.read_bytes())
    h.update(" ".join(version(d) for d in ("matplotlib", "numpy", "pandas")).encode())
    return h.digest()


def key(name: str, args: tuple) -> str:
    """The digest of figure ``name`` of :mod:`pipeline.report.figures` drawn from ``args``."""
    h = hashlib.sha256(_code_digest())
    h.update(pickle.dumps((name, args), protocol=4))
    return h.hexdigest()


def file_digest(path: str | Path) -> str:
    """The SHA-256 of a file's bytes, computed once per version of the file in a process (its
    size, mtime and inode: :func:`_file_digest`)."""
    st = os.stat(path)
    return _file_digest(str(path), st.st_size, st.st_mtime_ns, st.st_ino)


@functools.lru_cache(maxsize=4096)
def _file_digest(path: str, size: int, mtime_ns: int, inode: int) -> str:
    with open(path, "rb") as f:
        return hashlib.file_digest(f, "sha256").hexdigest()


def files_key(name: str, reader: str, files: tuple, values: tuple) -> str:
    """The digest of figure ``name`` drawn from the arguments that ``reader`` (a function of
    :mod:`pipeline.report.figure_inputs`) builds from ``files`` (their bytes, not their paths)
    and ``values``."""
    return key(name, (reader, tuple(file_digest(f) for f in files), values))


def slot(cache_dir: str | Path, path: str | Path) -> Path:
    """The slot of the figure written to ``path`` (by its kind's folder and its name)."""
    name = "/".join(Path(path).parts[-2:])
    return Path(cache_dir) / f"figure-{hashlib.sha256(name.encode()).hexdigest()[:16]}.bin"


def load(cache_dir: str | Path, path: str | Path, digest: str) -> bytes | None:
    """The PNG kept for ``path`` under ``digest``, or None (none kept, another key, unreadable)."""
    try:
        data = slot(cache_dir, path).read_bytes()
    except OSError:
        return None
    head, sep, png = data.partition(b"\n")
    whole = png.startswith(b"\x89PNG\r\n\x1a\n") and png.endswith(b"IEND\xaeB`\x82")  # a PNG's first and last bytes
    return png if sep and head == digest.encode() and whole else None


def store(cache_dir: str | Path, path: str | Path, digest: str) -> None:
    """Keep the PNG at ``path`` under ``digest`` (atomically, over the slot's older one)."""
    target = slot(cache_dir, path)
    target.parent.mkdir(parents=True, exist_ok=True)
    data = digest.encode() + b"\n" + Path(path).read_bytes()
    with atomic_path(target) as tmp:
        tmp.write_bytes(data)

"""What the report keeps between runs: each figure's PNG under the digest of what draws it.

The report is one job, and any session's new data reruns it whole; but a figure reads only its
own data (a session's figures that session's files, Fig. 17 a trajectory's landscape), so a new
session would redraw every other figure for the same bytes (drawing is most of the job). Each
figure is kept in one slot, named by a digest of its kind and file name (a session's name never becomes a
path), holding the digest of its drawing function, its arguments, the code that
draws it and the plotting libraries' versions (:func:`key`), then the PNG. A figure whose key
matches its slot's is copied from it (the same bytes the drawing gives: figures carry no
timestamp); any other is drawn and replaces the slot, so the store holds one file per figure name.
"""

from __future__ import annotations

import functools
import hashlib
import pickle
from pathlib import Path

from ..io.atomic import atomic_path

#: the code a figure's pixels depend on, besides its arguments
_CODE = tuple(Path(__file__).with_name(n) for n in ("figures.py", "render.py"))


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

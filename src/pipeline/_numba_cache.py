"""Where numba caches the compiled kernels: a folder keyed by the package's source.

Numba's on-disk cache is invalidated only by changes to the file that defines a function, not to
the functions it calls in other files, so an edited kernel could keep running its old machine
code. Keying the cache folder by a hash of the source files that hold compiled kernels (the
``model`` and ``rig`` subpackages) makes any edit of a kernel start a fresh cache, while editing
the rest of the package keeps it. The hash also holds numba's own version file: numba ignores an
index another version wrote and compiles again, so an environment of another numba (an upgrade,
CI's lowest versions beside its newest) gets its own folder, and :func:`holds` answers for the
numba that will run. ``NUMBA_CACHE_DIR`` set by the user wins.
"""

from __future__ import annotations

import hashlib
import os
import sys
from pathlib import Path


def configure() -> None:
    if os.environ.get("NUMBA_CACHE_DIR"):
        return
    folder = keyed_folder(Path(os.environ.get("XDG_CACHE_HOME", Path.home() / ".cache")) / "r3energy" / "numba")
    if "numba" in sys.modules:  # numba read its settings already
        sys.modules["numba"].config.CACHE_DIR = folder
    else:
        os.environ["NUMBA_CACHE_DIR"] = folder


def keyed_folder(base: Path) -> str:
    """The cache folder under ``base`` for these kernels' sources and the installed numba."""
    root = Path(__file__).resolve().parent
    digest = hashlib.sha256()
    for path in sorted(p for sub in ("model", "rig") for p in (root / sub).rglob("*.py")):
        digest.update(path.relative_to(root).as_posix().encode())
        digest.update(path.read_bytes())
    digest.update(_numba_version_file())
    return str(base / digest.hexdigest()[:16])


def _numba_version_file() -> bytes:
    """The bytes of the installed numba's version file (its ``_version.py``), found without
    importing numba (which reads ``NUMBA_CACHE_DIR`` once, on import); empty if there is none."""
    import importlib.util

    spec = importlib.util.find_spec("numba")
    if spec is None or spec.origin is None:
        return b""
    path = Path(spec.origin).parent / "_version.py"
    return path.read_bytes() if path.is_file() else b""


def folder() -> Path:
    """The kernel cache folder of this process (``NUMBA_CACHE_DIR`` after :func:`configure`)."""
    if "numba" in sys.modules:
        return Path(sys.modules["numba"].config.CACHE_DIR)
    return Path(os.environ.get("NUMBA_CACHE_DIR", ""))


def holds(kernel: str) -> bool:
    """Whether the cache folder holds compiled code of ``kernel`` ("module.function", the module's
    last name: ``"servo._servo_loop"``): numba's index file and one machine-code file of it."""
    root = folder()
    if not str(root) or not root.is_dir():
        return False
    return any(root.glob(f"*/{kernel}-*.nbi")) and any(root.glob(f"*/{kernel}-*.nbc"))

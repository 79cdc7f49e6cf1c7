"""Where numba caches the compiled kernels: a folder keyed by the package's source.

Numba's on-disk cache is invalidated only by changes to the file that defines a function, not to
the functions it calls in other files, so an edited kernel could keep running its old machine
code. Keying the cache folder by a hash of every source file of the package makes any edit start
a fresh cache. ``NUMBA_CACHE_DIR`` set by the user wins.
"""

from __future__ import annotations

import hashlib
import os
from pathlib import Path


def configure() -> None:
    if os.environ.get("NUMBA_CACHE_DIR"):
        return
    import numba

    root = Path(__file__).resolve().parent
    digest = hashlib.sha256()
    for path in sorted(root.rglob("*.py")):
        digest.update(path.relative_to(root).as_posix().encode())
        digest.update(path.read_bytes())
    base = Path(os.environ.get("XDG_CACHE_HOME", Path.home() / ".cache")) / "r3energy" / "numba"
    numba.config.CACHE_DIR = str(base / digest.hexdigest()[:16])

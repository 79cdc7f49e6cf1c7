"""r3energy: energy of an adaptive 3R serial robot, measured (ACR-View logs) and modelled.

Layout by concept (docs/layout.md): :mod:`pipeline.io` (file contracts), :mod:`pipeline.motion`
(trajectories, the planned motion), :mod:`pipeline.model` (the analytic model), :mod:`pipeline.rig`,
:mod:`pipeline.signals`, :mod:`pipeline.analysis`, :mod:`pipeline.stages` (one module per workflow
rule), :mod:`pipeline.report`, :mod:`pipeline.bench`.
"""

from importlib.metadata import PackageNotFoundError, version

try:
    __version__ = version("r3energy")
except PackageNotFoundError:  # pragma: no cover - running from a source tree without install
    __version__ = "0.0.0+unknown"

from . import _numba_cache

_numba_cache.configure()

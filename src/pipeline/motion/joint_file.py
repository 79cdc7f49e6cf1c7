"""A joint program from a file (trajectory ``kind: joint_file``): what a lab with a real robot
program hands the workflow, so that the template, the model and the sweep follow what the robot
actually ran.

The file (CSV with a header, or Parquet) holds columns ``t, q1, q2, q3`` [s, rad] over one cycle,
t from 0 to the trajectory's ``cycle``. Each joint is smoothed by a spline
(:func:`scipy.interpolate.make_smoothing_spline`, its smoothing chosen by generalised
cross-validation), whose derivatives give theta' and theta''. A file that is not one cycle, is
not strictly increasing in t, or holds a NaN is refused in one line naming the file and the line.
"""

from __future__ import annotations

from collections.abc import Mapping
from dataclasses import dataclass
from pathlib import Path

import numpy as np

from ..errors import LogFormatError, program_file_problem

COLUMNS = ("t", "q1", "q2", "q3")
MIN_ROWS = 10
#: the most rows a joint program file may hold (a 9 s cycle at 1 kHz is 9,000); its bytes:
#: pipeline.errors.MAX_PROGRAM_BYTES
MAX_ROWS = 100_000


def read_joint_file(path: str | Path, cycle: float) -> tuple[np.ndarray, np.ndarray]:
    """(t (n,), q (n, 3)) of a joint program file, checked: one cycle, increasing t, no NaN."""
    import pandas as pd

    path = Path(path)
    problem = program_file_problem(path)
    if problem:
        raise LogFormatError(path, None, problem.removeprefix(f"{path}: "))
    try:
        if path.suffix.lower() == ".parquet":
            frame = pd.read_parquet(path)
        else:
            frame = pd.read_csv(path, nrows=MAX_ROWS + 1)  # no more than a bounded read
    except FileNotFoundError:
        raise LogFormatError(path, None, "no such joint program file") from None
    except (OSError, ValueError, pd.errors.ParserError) as exc:
        raise LogFormatError(path, None, f"not a CSV or Parquet table ({str(exc).splitlines()[0][:120]})") from None
    frame.columns = [str(c).strip() for c in frame.columns]
    missing = [c for c in COLUMNS if c not in frame.columns]
    if missing:
        raise LogFormatError(path, 1, f"columns must include {', '.join(COLUMNS)}; missing {', '.join(missing)}")
    csv = path.suffix.lower() != ".parquet"

    def line(i: int) -> int | None:
        return i + 2 if csv else None  # the header is line 1

    values = frame[list(COLUMNS)].apply(pd.to_numeric, errors="coerce").to_numpy(float)
    bad = np.flatnonzero(~np.isfinite(values).all(axis=1))
    if bad.size:
        raise LogFormatError(path, line(int(bad[0])), "not a finite number (NaN, empty or text) in t, q1, q2 or q3")
    if len(values) < MIN_ROWS:
        raise LogFormatError(path, None, f"{len(values)} rows: a cycle needs at least {MIN_ROWS}")
    if len(values) > MAX_ROWS:
        raise LogFormatError(path, None, f"more than {MAX_ROWS} rows: a joint program of one cycle needs far fewer")
    t, q = values[:, 0], values[:, 1:]
    back = np.flatnonzero(np.diff(t) <= 0)
    if back.size:
        i = int(back[0]) + 1
        raise LogFormatError(path, line(i), f"t = {t[i]:g} s is not after {t[i - 1]:g} s")
    tol = max(1e-3, 0.5 * float(np.median(np.diff(t))))
    if abs(t[0]) > tol or abs(t[-1] - cycle) > tol:
        raise LogFormatError(path, None, f"t spans {t[0]:g} to {t[-1]:g} s; one cycle is 0 to {cycle:g} s")
    return t, q


@dataclass(frozen=True)
class JointFileProgram:
    """The smoothed joint program: ``evaluate(t)`` -> q, q', q'' (each (*t.shape, 3)), t clipped to the cycle."""

    splines: tuple
    cycle: float

    @classmethod
    def from_spec(cls, spec: Mapping) -> JointFileProgram:
        """Read and smooth the file a ``joint_file`` trajectory names."""
        from scipy.interpolate import make_smoothing_spline

        cycle = float(spec["cycle"])
        t, q = read_joint_file(spec["file"], cycle)
        return cls(tuple(make_smoothing_spline(t, q[:, j]) for j in range(3)), cycle)

    def evaluate(self, t) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
        """Position, velocity and acceleration of every joint at times t."""
        tc = np.clip(np.asarray(t, float), 0.0, self.cycle)
        return tuple(np.stack([s.derivative(n)(tc) if n else s(tc) for s in self.splines], -1) for n in (0, 1, 2))

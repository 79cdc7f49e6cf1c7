"""Several vectorised searches in lockstep: each generation of every search evaluated in one call.

:func:`scipy.optimize.differential_evolution` with ``vectorized=True`` asks for one generation's
population at a time. Run in threads, the searches of Fig. 18's cells hand their populations to
one :class:`Lockstep`, which evaluates them together once every live search has handed in its
own (or finished): one kernel call per generation for every cell, instead of one per cell. Each
search sees the values it would see alone (an architecture's energy does not depend on the
others of its call), so the optima, generations and evaluations are those of the searches run
one after another.
"""

from __future__ import annotations

import threading
from collections.abc import Callable, Sequence
from concurrent.futures import ThreadPoolExecutor

import numpy as np


class Lockstep:
    """Gathers the (dims, S) populations of ``searches`` searches into one ``evaluate`` call
    ((dims, sum S) -> (sum S,)) per round, a round complete when every search that has not yet
    left has handed in its population."""

    def __init__(self, evaluate: Callable[[np.ndarray], np.ndarray], searches: int):
        self._evaluate = evaluate
        self._live = int(searches)
        self._pending: dict[int, np.ndarray] = {}
        self._results: dict[int, np.ndarray] = {}
        self.error: BaseException | None = None  # the first error of an evaluation
        self._cond = threading.Condition()
        self.calls = 0  # the evaluate calls made

    def evaluate(self, key: int, x: np.ndarray) -> np.ndarray:
        """Search ``key``'s values at ``x`` (dims, S), once the round is complete."""
        with self._cond:
            if self.error is not None:
                raise RuntimeError("another search of the lockstep failed") from self.error
            self._pending[key] = np.asarray(x, float)
            self._run_if_complete()
            while key not in self._results and self.error is None:
                self._cond.wait()
            if key not in self._results:
                raise RuntimeError("another search of the lockstep failed") from self.error
            return self._results.pop(key)

    def leave(self) -> None:
        """A search has finished: the rounds no longer wait for it."""
        with self._cond:
            self._live -= 1
            self._run_if_complete()

    def _run_if_complete(self) -> None:
        if not self._pending or len(self._pending) < self._live or self.error is not None:
            return
        keys = list(self._pending)
        xs = [self._pending.pop(k) for k in keys]
        try:
            values = np.asarray(self._evaluate(np.concatenate(xs, axis=1)))
        except BaseException as exc:
            self.error = exc
            self._cond.notify_all()
            raise
        self.calls += 1
        for k, part in zip(keys, np.split(values, np.cumsum([x.shape[1] for x in xs])[:-1]), strict=True):
            self._results[k] = part
        self._cond.notify_all()


def run_in_lockstep(
    evaluate: Callable[[np.ndarray], np.ndarray],
    searches: Sequence[Callable[[Callable[[np.ndarray], np.ndarray]], object]],
) -> tuple[list, int]:
    """Run each of ``searches`` (a function of its objective) in its own thread, their objectives
    evaluated together by one :class:`Lockstep` on ``evaluate``. Returns their results in order
    and the number of ``evaluate`` calls; the first error of a search is raised."""
    step = Lockstep(evaluate, len(searches))

    def run(k: int):
        try:
            return searches[k](lambda x: step.evaluate(k, x))
        finally:
            step.leave()

    if not searches:
        return [], 0
    with ThreadPoolExecutor(max_workers=len(searches)) as pool:  # every search alive at once
        futures = [pool.submit(run, k) for k in range(len(searches))]
    errors = [f.exception() for f in futures if f.exception() is not None]
    if errors:
        raise step.error if step.error is not None else errors[0]
    return [f.result() for f in futures], step.calls

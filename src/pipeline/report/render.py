"""The report's figures drawn by worker processes, the page filled in once every one is written.

Drawing (matplotlib, Agg) is most of the report job's time, four figures a session, and every
figure is independent of the others. With more than one worker the figures are
drawn in that many processes, forked before the job has read anything (so that no thread is
inherited half-way), while the job itself reads the stage files and builds the page; with one,
in the job's own process. A figure's PNG bytes do not depend on the process that draws it.

At most :data:`IN_FLIGHT` figures per worker wait to be drawn: a figure's arguments (a session's
tables) are held until it is drawn, so the job's memory stays that of a few sessions however many
the report has, instead of every session's tables queued at once.
"""

from __future__ import annotations

import base64
import multiprocessing
import sys
from concurrent.futures import Future, ProcessPoolExecutor
from pathlib import Path

#: figures per worker submitted and not yet drawn, at most (the job waits for the oldest beyond)
IN_FLIGHT = 2


def _draw(name: str, args: tuple, path: str) -> None:
    """Draw figure ``name`` of :mod:`pipeline.report.figures` with ``args`` and write it to ``path``."""
    from . import figures as drawing

    drawing.save(getattr(drawing, name)(*args), path)


def _started() -> None:
    """A task that does nothing: the first one forks every worker (the fork start method starts
    them all at once, at the first task)."""


class Image:
    """A figure of the page: its PNG as a data URI, read when the page is rendered (after
    :meth:`FigureWriter.wait`)."""

    def __init__(self, path: str | Path):
        self.path = Path(path)

    def __html__(self) -> str:
        return "data:image/png;base64," + base64.b64encode(self.path.read_bytes()).decode()

    __str__ = __html__


class FigureWriter:
    """Draws the report's figures, in ``workers`` processes or (one) in this one; with a
    ``cache`` folder, a figure drawn before from the same arguments and code is copied from it
    instead (:mod:`pipeline.report.figure_cache`)."""

    def __init__(self, workers: int = 1, cache: str | Path | None = None):
        self._pending: list[tuple[Future | None, str, str | None]] = []
        self._pool = None
        self._cache = cache
        self.drawn = self.copied = 0
        self._workers = workers
        if workers > 1:
            self._pool = ProcessPoolExecutor(workers, mp_context=multiprocessing.get_context("fork"))
            self._pool.submit(_started).result()

    def draw(self, name: str, *args, path: str | Path) -> Image:
        """Figure ``name`` (a function of :mod:`pipeline.report.figures`) of ``args``, written to ``path``."""
        digest = None
        if self._cache is not None:
            from . import figure_cache

            digest = figure_cache.key(name, args)
            if self._copied(path, digest):
                return Image(path)
        return self._submit(name, args, path, digest)

    def draw_files(self, name: str, reader, files: tuple, *values, path: str | Path) -> Image:
        """Figure ``name`` drawn from ``reader(*files, *values)`` (a function of
        :mod:`pipeline.report.figure_inputs`: the figure's arguments read from ``files``), written
        to ``path``. With a cache, the figure is keyed on the files' bytes and ``values``
        (:func:`pipeline.report.figure_cache.files_key`), and ``reader`` runs only if the figure
        must be drawn: a figure that stands costs the files' digests, not their tables."""
        digest = None
        if self._cache is not None:
            from . import figure_cache

            digest = figure_cache.files_key(name, reader.__name__, tuple(map(str, files)), values)
            if self._copied(path, digest):
                return Image(path)
        return self._submit(name, reader(*files, *values), path, digest)

    def _copied(self, path: str | Path, digest: str) -> bool:
        """Whether the cache held the figure under ``digest`` (then it is written to ``path``)."""
        from . import figure_cache

        png = figure_cache.load(self._cache, path, digest)
        if png is None:
            return False
        Path(path).write_bytes(png)
        self.copied += 1
        return True

    def _submit(self, name: str, args: tuple, path: str | Path, digest: str | None) -> Image:
        """Draw figure ``name`` of ``args`` to ``path`` (in a worker, if any); kept under ``digest``."""
        self.drawn += 1
        if self._pool is None:
            _draw(name, args, str(path))
            self._pending.append((None, str(path), digest))
        else:
            self._pending.append((self._pool.submit(_draw, name, args, str(path)), str(path), digest))
            self._bound()
        return Image(path)

    def undrawn(self) -> list[Future]:
        """The figures submitted to the workers and not yet drawn, oldest first."""
        return [f for f, _, _ in self._pending if f is not None and not f.done()]

    def _bound(self) -> None:
        """Wait for the oldest figures while more than :data:`IN_FLIGHT` per worker are undrawn."""
        undrawn = self.undrawn()
        for future in undrawn[: max(0, len(undrawn) - IN_FLIGHT * self._workers)]:
            future.result()

    def wait(self) -> None:
        """Every figure asked for is written (a worker's error raised here) and kept in the cache."""
        pending, self._pending = self._pending, []
        for future, path, digest in pending:
            if future is not None:
                future.result()
            if digest is not None:
                from . import figure_cache

                try:
                    figure_cache.store(self._cache, path, digest)
                except OSError as exc:  # the figure stands without its copy
                    print(f"report: figure {Path(path).name} not kept in {self._cache} ({exc})", file=sys.stderr)

    def close(self) -> None:
        if self._pool is not None:
            self._pool.shutdown(wait=True, cancel_futures=True)
            self._pool = None

    def __enter__(self) -> FigureWriter:
        return self

    def __exit__(self, *exc) -> None:
        self.close()

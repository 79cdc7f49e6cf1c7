"""The errors a stage refuses bad input with: one line naming the file, the line or field, and
what is wrong (the CLI prints it and exits with status 2). Kept free of heavy imports so that
the CLI starts fast."""

from __future__ import annotations


class LogFormatError(ValueError):
    """A raw log or session file that does not follow the format: ``file:line: problem``."""

    def __init__(self, path, line: int | None, problem: str):
        self.path = str(path)
        self.line = line
        self.problem = problem
        where = f"{self.path}:{line}" if line is not None else self.path
        super().__init__(f"{where}: {problem}")


class SegmentError(ValueError):
    """No cycle found in a run (message: one line)."""


class SyncError(ValueError):
    """Runs that cannot be put on one clock (message: one line)."""


class InfeasibleError(ValueError):
    """An architecture that cannot follow a task's path (message: one line)."""


class ConfigError(ValueError):
    """A configuration that does not satisfy the schema (message: one line)."""


#: every input error a stage refuses with one line (the CLI and the rule wrapper print it, exit 2)
INPUT_ERRORS = (ConfigError, LogFormatError, SegmentError, SyncError, InfeasibleError, FileExistsError)


#: the longest refusal line [characters]
MAX_LINE = 300


def shorten(text, limit: int = 60) -> str:
    """``text`` cut to ``limit`` characters, an ellipsis marking the cut."""
    text = str(text)
    return text if len(text) <= limit else text[: limit - 1] + "…"


def bounded(message, limit: int = MAX_LINE) -> str:
    """A refusal as one line of at most ``limit`` characters."""
    return shorten(" ".join(str(message).split()), limit)


def unexpected(stage: str, exc: BaseException, part: str) -> str:
    """A bug met in one ``part`` of a job that goes on without it (one session's part of the
    report): the traceback to stderr (the job's log), one line of at most :data:`MAX_LINE`
    characters to the console (the process's own stderr) too; returns the line."""
    import sys
    import traceback

    traceback.print_exception(exc, file=sys.stderr)
    tail = f" ({part} left out, the rest goes on; the traceback in the job's log)"
    line = bounded(f"{stage}: unexpected {type(exc).__name__}: {exc}", MAX_LINE - len(tail)) + tail
    print(line, file=sys.stderr)
    if sys.__stderr__ is not None and sys.stderr is not sys.__stderr__:
        print(line, file=sys.__stderr__)
    return line


def stop(message) -> None:
    """Stop the workflow while Snakemake parses it (a bad config, no session): ``message`` as one
    bounded line on stderr and exit status 1, nothing else (a ``WorkflowError`` would add
    Snakemake's frame of the Snakefile to the console)."""
    import sys

    print(bounded(message), file=sys.stderr)
    raise SystemExit(1)


def refusal(exc: BaseException) -> str | None:
    """The one line (at most :data:`MAX_LINE` characters) to print for an input error or a failed
    write (a full disk, a denied folder); None for anything else (a bug: let it raise)."""
    import errno

    if isinstance(exc, INPUT_ERRORS):
        text = str(exc)
    elif isinstance(exc, OSError) and exc.errno in (errno.ENOSPC, errno.EDQUOT):
        text = f"no space left on device writing {exc.filename or 'an output'}"
    elif isinstance(exc, OSError) and exc.errno in (errno.EACCES, errno.EROFS, errno.EPERM):
        text = f"cannot write {exc.filename or 'an output'}: {exc.strerror}"
    elif isinstance(exc, MemoryError):
        text = "out of memory (an input far larger than the stage expects?)"
    else:
        return None
    return bounded(text)


#: the largest joint program file read [bytes] (a 9 s cycle at 1 kHz is about 0.4 MB of CSV)
MAX_PROGRAM_BYTES = 16 * 1024 * 1024


def program_file_problem(path, max_bytes: int = MAX_PROGRAM_BYTES) -> str | None:
    """Why the joint program file ``path`` cannot be read, before reading it (missing, not a
    file, larger than ``max_bytes``), or None: the one check of it before any job (the config's)
    and before a stage reads it."""
    from pathlib import Path

    path = Path(path)
    if not path.is_file():
        return f"no such joint program file: {path}"
    size = path.stat().st_size
    if size > max_bytes:
        return f"{path}: {size} bytes, more than the {max_bytes} a joint program file may hold"
    return None

"""The end of a Snakemake run without the scheduler's last second.

Snakemake's job scheduler rate-limits job starts (``--max-jobs-per-timespan``, default 100/1s): after
each scheduling round it starts a ``threading.Timer`` of the timespan that wakes the scheduler
again. The timer's thread is not a daemon, so when the run ends the interpreter waits for the last
one: every run with jobs ended up to a second after its last job (measured: 1.0 s between
``main()`` returning and the exit, in a new-session run of 8 s). The workflow's ``onsuccess`` and
``onerror`` hooks, which run once the scheduler is done, cancel those timers (:func:`cancel`), and
only those. (A timespan under a second cannot be given instead: ``--max-jobs-per-timespan 100/100ms``
parses as 100 per 100 minutes.)
"""

from __future__ import annotations

import threading

#: the scheduler's timer callback: module and the start of its qualified name
SCHEDULER = ("snakemake.scheduling.job_scheduler", "JobScheduler._schedule_reevalutation.")


def cancel() -> int:
    """Cancel every pending timer of Snakemake's scheduler in this process; returns how many."""
    n = 0
    for thread in threading.enumerate():
        function = getattr(thread, "function", None)
        if (
            isinstance(thread, threading.Timer)
            and getattr(function, "__module__", None) == SCHEDULER[0]
            and getattr(function, "__qualname__", "").startswith(SCHEDULER[1])
        ):
            thread.cancel()
            n += 1
    return n

"""The workflow's end hooks cancel Snakemake's scheduler timers, and nothing else."""

from __future__ import annotations

import threading

from pipeline import scheduler_timers


def test_the_schedulers_timers_are_cancelled_and_others_left():
    from snakemake.scheduling import job_scheduler

    # the name matched is Snakemake's own: an upgrade that renames it fails here, not silently
    assert hasattr(job_scheduler.JobScheduler, "_schedule_reevalutation")

    def reevaluate():  # what the scheduler's lambda looks like from outside
        pass

    reevaluate.__module__ = scheduler_timers.SCHEDULER[0]
    reevaluate.__qualname__ = scheduler_timers.SCHEDULER[1] + "<locals>.<lambda>"
    fired = threading.Event()
    ours, other = threading.Timer(60.0, reevaluate), threading.Timer(0.3, fired.set)
    ours.start()
    other.start()
    assert scheduler_timers.cancel() == 1
    ours.join(timeout=5.0)
    assert not ours.is_alive()  # it ended at once, without running
    assert fired.wait(timeout=5.0)  # the other timer ran as it would have
    other.join(timeout=5.0)

"""Works around Snakemake 9's exit wait: the scheduler's re-evaluation timer.

After every scheduling round that started jobs, Snakemake 9's ``JobScheduler`` starts a
non-daemon :class:`threading.Timer` (``_schedule_reevalutation``, for its job rate limiter,
``--max-jobs-per-timespan``, default ``100/1s``) that wakes the scheduler one second later. The
last round's timer outlives the run, and Python waits for it before the process exits: a run
that executed any job ends up to a second after its last job (bench/bench_workflow.py compares
with ``--no-hooks``). No setting removes the timer: ``--max-jobs-per-timespan`` accepts only
whole timespans (its pattern reads ``100ms`` as 100 minutes) and its smallest useful one, ``1s``,
is the default; ``0s`` would make the scheduler spin while a job waits for cores.

The workflow's ``onsuccess`` and ``onerror`` handlers, when no job is left to schedule, call
:func:`release_exit_timer`; ``tests/test_snakemake_timer.py`` runs a real workflow and fails
when Snakemake no longer leaves this timer or it is no longer recognised.
"""

from __future__ import annotations

import threading
from typing import Any


def scheduler_timers(scheduler: Any) -> list[threading.Timer]:
    """The pending timers of Snakemake's `scheduler` (``workflow.scheduler``): the live
    :class:`threading.Timer` threads whose function closes over that scheduler. Timers of
    anyone else are not among them."""
    return [
        thread
        for thread in threading.enumerate()
        if isinstance(thread, threading.Timer)
        and thread.is_alive()
        and any(
            cell.cell_contents is scheduler
            for cell in getattr(thread.function, "__closure__", None) or ()
        )
    ]


def release_exit_timer(scheduler: Any) -> int:
    """Cancel the pending timers of Snakemake's `scheduler` and wait for their threads to end
    (at once: a cancelled timer does not wait out its delay); return how many there were.

    Call it only when the run is over (``onsuccess``, ``onerror``): the timer's only job is to
    wake the scheduler for another round.
    """
    timers = scheduler_timers(scheduler)
    for timer in timers:
        timer.cancel()
    for timer in timers:
        timer.join()
    return len(timers)

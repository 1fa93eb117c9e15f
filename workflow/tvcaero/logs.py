"""A job's log: :func:`run_step` runs one step of a Snakemake job with the rule's log file and
turns a :class:`~tvcaero.errors.TvcaeroError` into one clear line in that log and a failed job;
the workflow's ``onerror`` handler reads that line back from the log
(:mod:`tvcaero.pipeline.failures`).

A step may run in a thread of the Snakemake process (a ``run:`` rule under
``--force-use-threads``, several at once: the per-step rules of ``workflow/rules/products.smk``)
or alone in a process of its own (a ``script:`` or ``shell:`` job: the CFD run matrix, the
design, the Monte Carlo chunks, the publish: :func:`run_logged`). So the log's handlers are the
job's own: added for the step and removed after it, and each takes only the messages of the
thread that runs the step; the logging set-up of the process (Snakemake's) is left as it is.
"""

from __future__ import annotations

import logging
import sys
import threading
from collections.abc import Callable, Iterator
from contextlib import contextmanager
from typing import Any

from tvcaero.errors import TvcaeroError

log = logging.getLogger("tvcaero")


class StepFailed(Exception):
    """A step stopped on bad input; its message is the last line of the job's log (and the
    last line of the run: :func:`tvcaero.pipeline.failures.print_failure`)."""


class _ThisThread(logging.Filter):
    """Passes the messages logged by the thread that made it: tvcaero's from INFO, other
    libraries' from WARNING (not fontTools' dozens of lines per PDF font subset)."""

    def __init__(self) -> None:
        super().__init__()
        self.thread = threading.get_ident()

    def filter(self, record: logging.LogRecord) -> bool:
        if record.thread != self.thread:
            return False
        return record.levelno >= logging.WARNING or record.name.startswith("tvcaero")


@contextmanager
def _job_handlers(log_file: str) -> Iterator[logging.Handler]:
    """The job's handlers on the root logger for the block: everything of this thread (see
    :class:`_ThisThread`) to `log_file`, its warnings and errors to stderr; yields the stderr
    handler."""
    only_here = _ThisThread()
    file = logging.FileHandler(log_file, mode="w")
    terminal = logging.StreamHandler(sys.stderr)
    terminal.setLevel(logging.WARNING)
    for handler in (file, terminal):
        handler.setFormatter(logging.Formatter("%(asctime)s %(levelname)s %(message)s"))
        handler.addFilter(only_here)
        logging.getLogger().addHandler(handler)
    if log.level == logging.NOTSET or log.level > logging.INFO:
        log.setLevel(logging.INFO)
    try:
        yield terminal
    finally:
        for handler in (file, terminal):
            logging.getLogger().removeHandler(handler)
        file.close()


def run_step(log_file: str, step: Callable[..., None], *args: Any, **kwargs: Any) -> None:
    """Run `step` logging its messages (and other libraries' warnings) to `log_file` and its
    warnings and errors to stderr; on bad input (a :class:`~tvcaero.errors.TvcaeroError`, one
    message per bad input) log the message to `log_file` only and raise :class:`StepFailed`."""
    with _job_handlers(log_file) as terminal:
        try:
            step(*args, **kwargs)
        except TvcaeroError as e:
            # into the log only: the workflow's onerror handler prints it as the run's last lines
            terminal.setLevel(logging.CRITICAL + 1)
            log.error("%s", e)
            raise StepFailed(f"bad input: the message is in {log_file}") from None
        except Exception:
            log.exception("unexpected error (please report it with this log)")
            raise


def run_logged(log_file: str, step: Callable[..., None], *args: Any, **kwargs: Any) -> None:
    """:func:`run_step` in a job's own process: exit 1 on bad input."""
    try:
        run_step(log_file, step, *args, **kwargs)
    except StepFailed:
        sys.exit(1)

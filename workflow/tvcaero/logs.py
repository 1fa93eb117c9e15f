"""A job's log: :func:`run_logged` runs one step of a Snakemake job (the products, the CFD run
matrix, the design, the Monte Carlo chunks, the publish) with the rule's log file, and turns a
:class:`~tvcaero.errors.TvcaeroError` into one clear line and a failed job; the workflow's
``onerror`` handler reads that line back from the log (:mod:`tvcaero.pipeline.failures`)."""

from __future__ import annotations

import logging
import sys
from collections.abc import Callable
from typing import Any

from tvcaero.errors import TvcaeroError

log = logging.getLogger("tvcaero")


def run_logged(log_file: str, step: Callable[..., None], *args: Any, **kwargs: Any) -> None:
    """Run `step` logging tvcaero's messages (and other libraries' warnings) to `log_file` and
    warnings and errors to stderr; exit 1 with the error's message (one per bad input) when
    the input is bad."""
    terminal = logging.StreamHandler(sys.stderr)
    terminal.setLevel(logging.WARNING)
    logging.basicConfig(
        level=logging.WARNING,  # not fontTools' dozens of lines per PDF font subset
        format="%(asctime)s %(levelname)s %(message)s",
        handlers=[logging.FileHandler(log_file, mode="w"), terminal],
        force=True,
    )
    log.setLevel(logging.INFO)
    try:
        step(*args, **kwargs)
    except TvcaeroError as e:
        # into the log only: the workflow's onerror handler prints it as the run's last lines
        logging.getLogger().removeHandler(terminal)
        log.error("%s", e)
        sys.exit(1)
    except Exception:
        log.exception("unexpected error (please report it with this log)")
        raise

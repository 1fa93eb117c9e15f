"""The last lines of a failed run: tvcaero's own message of every job that failed.

Snakemake ends a failed run with its own lines (the failed job's rule, files and command,
"Shutting down…", "Exiting because…", "WorkflowError: At least one job did not complete
successfully."); the workflow's ``onerror`` handler calls :func:`print_failure`, which prints
the messages when the process exits, after all of those, so that what the user reads last is
what was wrong and what to do.
"""

from __future__ import annotations

import atexit
import re
import sys
from collections.abc import Iterator, Sequence
from contextlib import contextmanager
from pathlib import Path

from tvcaero.errors import TvcaeroError

#: In Snakemake's run log, the log file of a failed job ("log: build/logs/x.log (check …)").
_FAILED_LOG = re.compile(r"^\s*log: (\S+) \(check log file", re.MULTILINE)
#: In a step's log (tvcaero.logs.run_logged): the error, to the end of the file.
_ERROR = re.compile(r"^\S+ \S+ ERROR (.*)\Z", re.MULTILINE | re.DOTALL)


def job_error(log_file: Path) -> str | None:
    """The error a step logged last, or None; a bug's traceback is left in the log."""
    try:
        match = _ERROR.search(log_file.read_text(encoding="utf-8", errors="replace"))
    except OSError:
        return None
    if match is None:
        return None
    message = match.group(1).rstrip()
    if "\nTraceback (most recent call last):" in message:
        return f"{message.splitlines()[0]}: the traceback is in {log_file}"
    return message


def print_failure(run_logs: str | Path | Sequence[str | Path] | None) -> None:
    """Print to stderr, at exit, the error of each failed job named in Snakemake's run log
    (the ``onerror`` handler's argument: one path, or a list in Snakemake 9), once each."""
    paths = [run_logs] if isinstance(run_logs, str | Path) else list(run_logs or [])
    text = ""
    for path in paths:
        try:
            text += Path(path).read_text(encoding="utf-8", errors="replace")
        except OSError:
            continue
    messages = dict.fromkeys(
        message
        for name in _FAILED_LOG.findall(text)
        if (message := job_error(Path(name))) is not None
    )
    if messages:
        text = "\n" + "\n".join(f"Error: {message}" for message in messages)
        atexit.register(print, text, file=sys.stderr, flush=True)


_FAILED_RULE = re.compile(r"^Error in rule (\w+):", re.M)


def failed_rules(run_logs: str | Path | Sequence[str | Path] | None) -> set[str]:
    """The rules of the failed jobs named in Snakemake's run log (as :func:`print_failure`
    reads it)."""
    paths = [run_logs] if isinstance(run_logs, str | Path) else list(run_logs or [])
    rules: set[str] = set()
    for path in paths:
        try:
            rules |= set(
                _FAILED_RULE.findall(Path(path).read_text(encoding="utf-8", errors="replace"))
            )
        except OSError:
            continue
    return rules


@contextmanager
def stop_on_bad_input() -> Iterator[None]:
    """Around the Snakefile's parse-time reading of the config and the manifest: a bad input
    ends the run with tvcaero's message as its last line and exit status 1, not under the
    traceback Snakemake prints for an exception raised while it parses the workflow."""
    try:
        yield
    except TvcaeroError as error:
        print(f"Error: {error}", file=sys.stderr, flush=True)
        raise SystemExit(1) from None

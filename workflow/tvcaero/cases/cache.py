"""Caches whose entries cannot lie: every entry carries the SHA-256 of its key and its content,
checked on every read.

An entry that fails the check (edited by hand, truncated, copied over another key's entry,
not text) is reported with a log line and treated as missing, so the caller recomputes it; a
cache never crashes a run and is never trusted beyond its digest.
"""

from __future__ import annotations

import json
import logging
import shutil
from collections.abc import Iterable
from pathlib import Path

from tvcaero.files import seal, write_atomic

log = logging.getLogger("tvcaero")


class RecordCache:
    """A folder of JSON records, one file ``<key>.json`` per key (the caller's content hash).

    A file holds a header line ``{"key": …, "sha256": …}``, with ``sha256`` =
    :func:`seal` (key, record), and the record as one line of compact JSON. Records are handed
    out as that text, never decoded, so joining many cached records costs one digest each.
    """

    def __init__(self, directory: str | Path) -> None:
        self.directory = Path(directory)

    def path(self, key: str) -> Path:
        return self.directory / f"{key}.json"

    def get(self, key: str) -> str | None:
        """The record stored under `key` as JSON text, or None if there is none or it fails
        its check (logged)."""
        path = self.path(key)
        try:
            raw = path.read_bytes()
        except FileNotFoundError:
            return None
        except OSError as e:
            log.warning("%s: cannot read this cache entry (%s); recomputing it", path, e)
            return None
        record, problem = _unsealed(raw, key)
        if problem:
            log.warning("%s: cache entry %s; recomputing it", path, problem)
        return record

    def put(self, key: str, record: str) -> None:
        """Store `record` (one line of JSON text) under `key`."""
        header = json.dumps({"key": key, "sha256": seal(key, record)})
        write_atomic(self.path(key), f"{header}\n{record}\n")

    def keep_only(self, keys: Iterable[str]) -> None:
        """Delete every entry but those of `keys` (and temporary files a killed run left)."""
        kept = {self.path(key).name for key in keys}
        for path in self.directory.glob("*.json*"):
            if path.name not in kept:
                path.unlink()

    def clear(self) -> None:
        """Delete every entry (a forced run recomputes everything)."""
        if self.directory.is_dir():
            shutil.rmtree(self.directory)
            log.info("%s: cache cleared (forced run)", self.directory)


def _unsealed(raw: bytes, key: str) -> tuple[str | None, str | None]:
    """(record, None) for a sound entry of `key`, (None, what is wrong) for any other."""
    try:
        text = raw.decode("utf-8")
    except UnicodeDecodeError:
        return None, "is not UTF-8 text"
    header, _, record = text.partition("\n")
    if not record.endswith("\n"):
        return None, "is truncated"
    record = record[:-1]
    try:
        fields = json.loads(header)
        stored_key, digest = fields["key"], fields["sha256"]
    except (ValueError, KeyError, TypeError):
        return None, "has no readable header line"
    if stored_key != key:
        return None, f"holds the entry of another key ({str(stored_key)[:16]}…)"
    if digest != seal(key, record):
        return None, "fails its SHA-256 check (edited or damaged)"
    return record, None

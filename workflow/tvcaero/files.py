"""File helpers shared by the pipeline steps: atomic writes, checksums, stable JSON."""

from __future__ import annotations

import functools
import hashlib
import json
import os
import tempfile
from importlib import resources
from pathlib import Path
from typing import Any


def package_data(name: str) -> Path:
    """The file `name` of tvcaero's package data (``tvcaero/data/``: the config and coefficients
    schemas, the figures' matplotlib style), wherever tvcaero is installed (a wheel, an
    editable checkout). The package is installed as files, never zipped, so the resource is a
    file on disk (matplotlib and Snakemake take it as a path)."""
    resource = resources.files(__package__).joinpath("data", name)
    if not isinstance(resource, Path) or not resource.is_file():
        raise FileNotFoundError(f"tvcaero's package data {name!r} is missing ({resource})")
    return resource


def write_atomic(path: str | Path, data: str | bytes) -> None:
    """Write `data` to `path` through a temporary file in the same folder, so that a reader (or
    a failed run) never sees a half-written file."""
    path = Path(path)
    path.parent.mkdir(parents=True, exist_ok=True)
    raw = data.encode("utf-8") if isinstance(data, str) else data
    handle, temporary = tempfile.mkstemp(dir=path.parent, prefix=f".{path.name}.")
    try:
        with os.fdopen(handle, "wb") as stream:
            stream.write(raw)
        # mkstemp makes the file private (0600); give it the mode any new file gets here
        os.chmod(temporary, 0o666 & ~_umask())
        os.replace(temporary, path)
    except BaseException:
        Path(temporary).unlink(missing_ok=True)
        raise


@functools.cache
def _umask() -> int:
    """This process's umask (read once: setting and restoring it is the only way to read it)."""
    mask = os.umask(0o022)
    os.umask(mask)
    return mask


def sha256(path: str | Path) -> str:
    """Hex SHA-256 of the file at `path`, read in chunks (memory stays small for any size)."""
    with Path(path).open("rb") as stream:
        return hashlib.file_digest(stream, "sha256").hexdigest()


def seal(key: str, content: str) -> str:
    """Hex SHA-256 of `content` stored under `key` (so neither can change unnoticed): the check
    of an entry of the case cache and of the unit cache."""
    return hashlib.sha256(f"{key}\n{content}".encode()).hexdigest()


def dumps_json(document: Any, *, compact: bool = False) -> str:
    """JSON text with the document's own key order, two-space indent (none if `compact`) and a
    final newline.

    Floats are written by Python's shortest round-trip repr, so the text is the same on every
    run with the same values. `compact` is for the intermediate files: the json module encodes
    indented text in Python but compact text in C, about ten times faster.
    """
    if compact:
        return (
            json.dumps(document, separators=(",", ":"), ensure_ascii=False, allow_nan=False) + "\n"
        )
    return json.dumps(document, indent=2, ensure_ascii=False, allow_nan=False) + "\n"

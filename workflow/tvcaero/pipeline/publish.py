"""The publish step: put every product into ``fits/`` at once, or leave ``fits/`` as it was.

The new set is built in ``.fits.new/`` beside ``fits/`` (same file system), flushed to disk,
and swapped with ``fits/`` in one step (:mod:`tvcaero.exchange`); the old set, now in
``.fits.old/``, is then removed. A reader thus sees the complete old set or the complete new
one, never a missing file; a kill leaves at most those sibling folders, which the next run
removes (:func:`recover`). The step's declared output is a manifest under ``build/`` (each
published file's SHA-256, size and mtime), so Snakemake never deletes a file of ``fits/``;
:func:`fits_change` compares ``fits/`` with it, so that a hand edit is published over.
"""

from __future__ import annotations

import errno
import fcntl
import hashlib
import json
import logging
import os
import shutil
import sys
from collections.abc import Sequence
from pathlib import Path

from tvcaero.errors import TvcaeroError
from tvcaero.exchange import exchange
from tvcaero.files import dumps_json, write_atomic

log = logging.getLogger(__name__)

#: Subfolders of fits/ published by targets outside the default run (workflow/rules/tvc.smk),
#: each swapped in whole by its own publish: a publish of fits/ carries them over.
OPTIONAL_FOLDERS = ("tvc", "montecarlo", "design")


class PublishError(TvcaeroError):
    """A product that could not be written into the new set (disk full, no permission)."""


def _siblings(target: Path) -> tuple[Path, Path]:
    """The folders beside `target` where the new set is built and the old one is put aside."""
    return target.with_name(f".{target.name}.new"), target.with_name(f".{target.name}.old")


def recover(target: Path) -> None:
    """Undo what a killed publish left: the old set put back if the kill hit the two-rename
    fallback between its renames, then both sibling folders removed."""
    new, old = _siblings(target)
    if old.is_dir() and not target.exists():
        os.rename(old, target)
        log.warning("put back %s from %s, left by a killed run", target, old)
    for leftover in (new, old):
        if leftover.exists():
            shutil.rmtree(leftover)
            log.info("removed %s, left by a killed run", leftover)


def _copy(source: Path, destination: Path) -> dict[str, object]:
    """Copy one file, flushed to disk (a full disk fails here, not later); its manifest entry."""
    destination.parent.mkdir(parents=True, exist_ok=True)
    data = source.read_bytes()
    with destination.open("wb") as stream:
        stream.write(data)
        stream.flush()
        os.fsync(stream.fileno())
    return {"sha256": hashlib.sha256(data).hexdigest(), "size": len(data)}


def _build(new: Path, products: dict[str, Path], target: Path) -> dict[str, dict[str, object]]:
    """The new set in `new`, every file and folder flushed; on failure `new` is removed and
    the error names the file of `target` that could not be written."""
    name = "."
    try:
        new.mkdir()
        entries = {}
        for name, source in sorted(products.items()):
            entries[name] = _copy(source, new / name)
        for folder in sorted({(new / name).parent for name in products}, reverse=True):
            _fsync_dir(folder)
    except OSError as error:
        shutil.rmtree(new, ignore_errors=True)
        raise _cannot_write(target, name, error) from None
    return entries


def _fsync_dir(folder: Path) -> None:
    handle = os.open(folder, os.O_RDONLY)
    try:
        os.fsync(handle)
    finally:
        os.close(handle)


def _cannot_write(target: Path, name: str, error: OSError) -> PublishError:
    full = error.errno in (errno.ENOSPC, errno.EDQUOT, errno.EFBIG)
    reason = "the disk is full" if full else error.strerror
    action = "Free space on its disk" if full else "Fix that"
    return PublishError(
        f"{target / name}: could not be written ({reason}); {target}/ is unchanged, it still "
        f"holds the last good results. {action} and run snakemake again."
    )


def _remove_old(old: Path) -> None:
    """Remove the old set; a folder that cannot be removed (chattr +i) is reported, not fatal:
    the new set is in place, and the next run tries again."""

    def report(function, path, error):  # shutil.rmtree's onexc signature
        log.warning("could not remove %s (%s); remove %s by hand", path, error, old)

    if sys.version_info >= (3, 12):
        shutil.rmtree(old, onexc=report)
    else:
        shutil.rmtree(old, onerror=lambda function, path, info: report(function, path, info[1]))


def publish(products: dict[str, Path], target: Path, manifest: Path) -> None:
    """Publish `products` (name in `target` -> source file) as the whole of `target`, then
    write the manifest of what was published."""
    target = Path(target)
    new, old = _siblings(target)
    lock = os.open(target.resolve().parent, os.O_RDONLY)
    try:
        fcntl.flock(lock, fcntl.LOCK_EX)  # two runs at once publish one after the other
        recover(target)
        entries = _build(new, products, target)
        _carry_over(target, new, products)
        if target.exists():
            exchange(new, target, old)
            _remove_old(old)
        else:
            os.rename(new, target)
        _fsync_dir(target.resolve().parent)
        for name, entry in entries.items():
            entry["mtime_ns"] = (target / name).stat().st_mtime_ns
        write_atomic(manifest, dumps_json({"folder": str(target), "files": entries}))
    finally:
        os.close(lock)  # releases the lock (a kill releases it too)
    log.info("published %d files into %s/", len(entries), target)


def _carry_over(target: Path, new: Path, products: dict[str, Path]) -> None:
    """Hard-link each :data:`OPTIONAL_FOLDERS` folder of the old set into the new one, unless
    the products hold files of it (same file system: the folders are siblings)."""
    for name in OPTIONAL_FOLDERS:
        old = target / name
        if old.is_dir() and not any(p.split("/")[0] == name for p in products):
            shutil.copytree(old, new / name, copy_function=os.link)


def fits_change(manifest: str | Path) -> str:
    """How the folder of the last publish differs from its manifest: "" when every file is as
    published (or there is no manifest yet), else a digest of the changed files as they are
    now, which names the republish job's output. A file whose size and mtime are as recorded
    is taken as unchanged; any other is hashed."""
    try:
        document = json.loads(Path(manifest).read_text(encoding="utf-8"))
        folder, entries = Path(document["folder"]), dict(document["files"])
    except (OSError, ValueError, KeyError, TypeError):
        return ""
    changed = []
    for name, entry in sorted(entries.items()):
        try:
            status = (folder / name).stat()
        except OSError:
            changed.append(f"{name} missing")
            continue
        if (status.st_size, status.st_mtime_ns) == (entry.get("size"), entry.get("mtime_ns")):
            continue
        digest = hashlib.sha256((folder / name).read_bytes()).hexdigest()
        if digest != entry.get("sha256"):
            changed.append(f"{name} {digest}")
    if not changed:
        return ""
    return hashlib.sha256("\n".join(changed).encode()).hexdigest()[:16]


def forget(steps_outputs: Sequence[str | Path]) -> None:
    """After a failed run (the workflow's ``onerror``), remove the outputs in ``build/`` of
    every step, the publish manifest among them, so the next run runs the steps again and
    fails again on the same bad input: Snakemake does not rerun a step whose output a failure
    deleted while outputs downstream of it still exist, and would report "Nothing to be
    done" over a stale ``fits/``. ``fits/`` itself is left as it is; the case cache keeps the
    rerun of the reduction cheap. A folder output (the figures) is removed with its files."""
    for path in map(Path, steps_outputs):
        if path.is_dir() and not path.is_symlink():
            shutil.rmtree(path)
        else:
            path.unlink(missing_ok=True)


def folder_files(products: dict[str, Path]) -> dict[str, Path]:
    """`products` (name → source) with every source folder replaced by its files, each named
    ``<folder's name>/<path in the folder>``, so that a step whose set of files depends on the
    data (the figures) publishes whatever its folder holds. Hidden files are not products: they
    are Snakemake's ``.snakemake_timestamp`` of a folder output and temporary files."""
    files = {}
    for name, source in products.items():
        if not source.is_dir():
            files[name] = source
            continue
        for path in sorted(source.rglob("*")):
            relative = path.relative_to(source)
            if path.is_file() and not any(part.startswith(".") for part in relative.parts):
                files[f"{name}/{relative.as_posix()}"] = path
    return files


def publish_targets(manifest: str, republish: str) -> list[str]:
    """What the workflow's rule ``all`` asks for: the publish manifest, and the republish
    output (its ``{change}`` filled in by :func:`fits_change`) when ``fits/`` was changed."""
    change = fits_change(manifest)
    return [manifest, *([republish.format(change=change)] if change else [])]


def main(argv: Sequence[str] | None = None) -> None:
    """``python -m tvcaero.pipeline.publish LOG FOLDER MANIFEST SOURCE… NAME…``: publish each source
    under the name in the same position, a source folder as its files (:func:`folder_files`;
    the workflow's publish step)."""
    from tvcaero.logs import run_logged

    paths = list(sys.argv[1:] if argv is None else argv)
    if len(paths) < 3 or len(paths) % 2 == 0:
        raise SystemExit(
            "usage: python -m tvcaero.pipeline.publish LOG FOLDER MANIFEST SOURCE... NAME..."
        )
    log_file, folder, manifest, *pairs = paths
    half = len(pairs) // 2
    products = dict(zip(pairs[half:], map(Path, pairs[:half]), strict=True))
    run_logged(log_file, publish, folder_files(products), Path(folder), Path(manifest))


if __name__ == "__main__":
    main()

"""Swap two directories in one step: Linux ``renameat2(RENAME_EXCHANGE)``, or two renames.

The publish step builds the new ``fits/`` beside the old one and swaps them, so that a reader
sees either every old file or every new one. Linux (3.15+, on ext4, xfs, btrfs, tmpfs, …) swaps
two paths atomically with ``renameat2(…, RENAME_EXCHANGE)`` (man 2 rename), called here through
ctypes. Where it is missing (another OS, an old kernel or glibc, a file system without it), the
fallback moves the old directory aside and the new one into place: two renames, each atomic,
with a moment between them in which the folder is absent (a reader retrying finds the new set);
a kill in that moment leaves the old set under its aside name, which the next publish puts back
(tvcaero.pipeline.publish.recover).
"""

from __future__ import annotations

import ctypes
import errno
import functools
import os
from pathlib import Path

#: linux/fs.h: swap the two paths.
RENAME_EXCHANGE = 2
#: AT_FDCWD of fcntl.h on Linux: paths relative to the working directory.
_AT_FDCWD = -100
#: errno values meaning "this system cannot exchange these paths", not "these paths are bad".
_UNSUPPORTED = {errno.ENOSYS, errno.EINVAL, errno.ENOTSUP, errno.EOPNOTSUPP}


@functools.cache
def _renameat2():
    """libc's renameat2, or None where the C library has none (glibc < 2.28, macOS, Windows)."""
    try:
        function = ctypes.CDLL(None, use_errno=True).renameat2
    except (AttributeError, OSError):
        return None
    function.argtypes = [
        ctypes.c_int,
        ctypes.c_char_p,
        ctypes.c_int,
        ctypes.c_char_p,
        ctypes.c_uint,
    ]
    function.restype = ctypes.c_int
    return function


def exchange_atomic(first: str | Path, second: str | Path) -> bool:
    """Swap the two existing paths in one system call; False where the system cannot."""
    function = _renameat2()
    if function is None:
        return False
    result = function(
        _AT_FDCWD, os.fsencode(first), _AT_FDCWD, os.fsencode(second), RENAME_EXCHANGE
    )
    if result == 0:
        return True
    code = ctypes.get_errno()
    if code in _UNSUPPORTED:
        return False
    raise OSError(code, os.strerror(code), str(first), None, str(second))


def exchange(new: str | Path, current: str | Path, aside: str | Path) -> None:
    """Put directory `new` at `current` and the old `current` at `aside` (which must not exist).

    One atomic swap where the system has it; otherwise `current` -> `aside`, then `new` ->
    `current` (see the module docstring).
    """
    if exchange_atomic(new, current):
        os.rename(new, aside)
        return
    os.rename(current, aside)
    os.rename(new, current)

"""tvcaero's version: the installed distribution's, read once (the package metadata is parsed on
every lookup), or ``0+unknown`` in a source tree that was not installed. ``tvcaero.__version__``
is this value; modules inside the package import it from here, not from the package itself."""

from __future__ import annotations

from functools import cache


@cache
def version() -> str:
    from importlib.metadata import PackageNotFoundError
    from importlib.metadata import version as installed

    try:
        return installed("tvcaero")
    except PackageNotFoundError:  # running from a source tree that was not installed
        return "0+unknown"

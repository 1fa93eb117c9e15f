"""Filling in the case template: OpenFOAM dictionaries with ``@name`` placeholders.

The template files (the built-in ``tvcaero/cfd/template``, a user's ``cfd.template`` folder over
it) are OpenFOAM dictionaries in which ``@name`` stands for a value the config gives (OpenFOAM's
own macros use ``$``, so the two never meet). :class:`string.Template` does the filling, with
``@`` as its delimiter; an unknown placeholder is an error naming the file and the placeholder.
Numbers are written with 12 significant digits, vectors as ``(x y z)``.
"""

from __future__ import annotations

import string
from collections.abc import Mapping, Sequence
from importlib import resources
from pathlib import Path

from tvcaero.errors import ConfigError

#: The built-in case template, inside the package.
TEMPLATE = resources.files("tvcaero.cfd") / "template"


class _Template(string.Template):
    delimiter = "@"


def number(value: float) -> str:
    """A float as OpenFOAM reads it, 12 significant digits (``-0`` written ``0``)."""
    return f"{float(value) + 0.0:.12g}"


def vector(values: Sequence[float]) -> str:
    return "(" + " ".join(number(v) for v in values) + ")"


def fill(text: str, values: Mapping[str, str], where: str) -> str:
    """`text` with every ``@name`` replaced by ``values[name]``."""
    try:
        return _Template(text).substitute(values)
    except KeyError as missing:
        known = ", ".join(sorted(values))
        raise ConfigError(
            f"{where}: unknown placeholder @{missing.args[0]}; the case template knows {known}"
        ) from None
    except ValueError as bad:
        raise ConfigError(f"{where}: {bad}; write a literal @ as @@") from None


def template_files(override: str | Path | None) -> dict[str, tuple[str, str]]:
    """Every template file as {relative path: (text, where it came from)}: the built-in ones,
    replaced or added to by the files of the `override` folder (``cfd.template``)."""
    files: dict[str, tuple[str, str]] = {}
    for folder in ("0", "constant", "system"):
        for entry in sorted((TEMPLATE / folder).iterdir(), key=lambda e: e.name):
            files[f"{folder}/{entry.name}"] = (
                entry.read_text(encoding="utf-8"),
                f"template {folder}/{entry.name}",
            )
    if override is not None:
        root = Path(override)
        if not root.is_dir():
            raise ConfigError(f"cfd.template: {root} is not a folder; create it or set it to null")
        for path in sorted(
            p for p in root.rglob("*") if p.is_file() and not p.name.startswith(".")
        ):
            relative = path.relative_to(root).as_posix()
            if relative.split("/")[0] not in ("0", "constant", "system"):
                raise ConfigError(
                    f"cfd.template: {path} is outside 0/, constant/ and system/; a case template "
                    "holds only those folders"
                )
            files[relative] = (path.read_text(encoding="utf-8"), str(path))
    return files

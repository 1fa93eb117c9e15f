"""OpenFOAM dictionaries (``system/controlDict``, ``system/forceCoeffs`` …) read as data.

Only what the reference values need: ``key value;`` entries, ``{ }`` sub-dictionaries, ``( )``
lists (also ``functions ( name { … } );``), ``$name`` macros looked up in the enclosing
dictionaries, and ``#include "file"`` / ``#includeIfPresent`` resolved relative to the
including file (the OpenFOAM User Guide, section 4.2 "Basic input/output file format").
Nothing is executed: a ``#calc`` or ``#codeStream`` value has no value here, and an
``#includeEtc`` file (from the OpenFOAM installation, absent here) is noted as not read, so a
message can say where the value would have come from.
"""

from __future__ import annotations

import re
from collections.abc import Callable
from dataclasses import dataclass, field
from pathlib import Path

from tvcaero.cases.readers.text import NUMBER
from tvcaero.errors import OpenFOAMParseError

_TOKEN = re.compile(
    r'"(?:[^"\\]|\\.)*"|//[^\n]*|/\*.*?\*/|[{}();]|#\w+|\$\{[^}]*\}|[^\s{}();"]+', re.DOTALL
)
#: Directives that stand alone and take one argument (a name or a quoted file).
_SKIPPED = ("#includeFunc", "#remove", "#inputMode", "#default", "#sinclude")


@dataclass
class FoamDict:
    """One dictionary: entries by key (token lists, or sub-dictionaries), its enclosing
    dictionary (for ``$macro`` look-up), and the ``#includeEtc`` files it could not read."""

    entries: dict[str, list | FoamDict] = field(default_factory=dict)
    parent: FoamDict | None = None
    not_read: list[str] = field(default_factory=list)

    def get(self, key: str) -> list | FoamDict | None:
        """The entry `key` of this dictionary or, as ``$key`` is looked up, an enclosing one."""
        scope: FoamDict | None = self
        while scope is not None:
            if key in scope.entries:
                return scope.entries[key]
            scope = scope.parent
        return None

    def numbers(self, key: str) -> tuple[float, ...] | None:
        """Entry `key` as numbers (a scalar, or a list such as ``(0 0 1)``), macros expanded;
        None if absent or not plain numbers (``#calc``, a word)."""
        value = self.entries.get(key)
        if not isinstance(value, list):
            return None
        tokens = self._expanded(value, depth=0)
        if tokens is None:
            return None
        numbers = [t for t in tokens if t not in "()"]
        if not numbers or not all(NUMBER.match(t) for t in numbers):
            return None
        return tuple(float(t) for t in numbers)

    def _expanded(self, tokens: list, depth: int) -> list[str] | None:
        out: list[str] = []
        for token in tokens:
            if not isinstance(token, str) or depth > 8:
                return None
            if token.startswith("$"):
                value = self.get(token.strip("${}"))
                if not isinstance(value, list):
                    return None
                inner = self._expanded(value, depth + 1)
                if inner is None:
                    return None
                out.extend(inner)
            else:
                out.append(token)
        return out

    def all_not_read(self) -> list[str]:
        scope, found = self, []
        while scope is not None:
            found.extend(scope.not_read)
            scope = scope.parent
        return found


Loader = Callable[[Path], str]


def parse_dictionary(
    text: str, path: Path, load: Loader, parent: FoamDict | None = None
) -> FoamDict:
    """The dictionary in `text` (read from `path`); `load` reads an ``#include``d file."""
    tokens = [t for t in _TOKEN.findall(text) if not t.startswith(("//", "/*"))]
    dictionary = FoamDict(parent=parent)
    position = _entries(tokens, 0, dictionary, path, load, depth=0)
    if position != len(tokens):
        raise OpenFOAMParseError(f"unbalanced '{tokens[position]}' in the dictionary", path)
    return dictionary


def _entries(
    tokens: list[str], i: int, into: FoamDict, path: Path, load: Loader, depth: int
) -> int:
    """Read entries from `tokens[i]` up to a closing ``}`` (not consumed) into `into`."""
    while i < len(tokens) and tokens[i] != "}":
        token = tokens[i]
        if token in ("#include", "#includeIfPresent") and i + 1 < len(tokens):
            _include(tokens[i + 1].strip('"'), into, path, load, token == "#include", depth)
            i += 2
        elif token == "#includeEtc" and i + 1 < len(tokens):
            into.not_read.append(tokens[i + 1].strip('"'))
            i += 2
        elif token in _SKIPPED or token == ";":
            i += 1 if token == ";" else 2
        elif i + 1 < len(tokens) and tokens[i + 1] == "{":
            sub = FoamDict(parent=into)
            i = _entries(tokens, i + 2, sub, path, load, depth)
            into.entries[token.strip('"')] = sub
            i += 1  # the closing brace
        else:
            i = _value(tokens, i + 1, into, token.strip('"'))
    return i


def _value(tokens: list[str], i: int, into: FoamDict, key: str) -> int:
    """The tokens of entry `key` up to its ``;`` at bracket depth 0; named dictionaries in a
    list (``functions ( forces { … } );``) become entries of a sub-dictionary `key`."""
    value: list = []
    listing = FoamDict(parent=into)
    depth = 0
    while i < len(tokens) and not (depth == 0 and tokens[i] in (";", "}")):
        token = tokens[i]
        if token == "{" and value and isinstance(value[-1], str):  # name { … } in a list
            sub = FoamDict(parent=into)
            i = _entries(tokens, i + 1, sub, Path("."), _no_include, 0)
            listing.entries[value.pop().strip('"')] = sub
        else:
            depth += (token == "(") - (token == ")")
            value.append(token)
        i += 1
    into.entries[key] = listing if listing.entries else value
    return i + (i < len(tokens) and tokens[i] == ";")


def _no_include(path: Path) -> str:  # pragma: no cover - lists hold no #include
    raise OpenFOAMParseError("an #include inside a list is not read", path)


def _include(name: str, into: FoamDict, path: Path, load: Loader, needed: bool, depth: int) -> None:
    target = (path.parent / name) if not Path(name).is_absolute() else Path(name)
    if depth > 16:
        raise OpenFOAMParseError(f"#include {name!r} nests more than 16 deep (a cycle?)", path)
    try:
        text = load(target)
    except OSError:
        if needed:
            into.not_read.append(str(target))
        return
    tokens = [t for t in _TOKEN.findall(text) if not t.startswith(("//", "/*"))]
    _entries(tokens, 0, into, target, load, depth + 1)


def function_object(dictionary: FoamDict, name: str) -> FoamDict | None:
    """The function object `name` of a ``system/`` file: a top-level entry or one of its
    ``functions``."""
    for scope in (dictionary, dictionary.entries.get("functions")):
        if isinstance(scope, FoamDict) and isinstance(scope.entries.get(name), FoamDict):
            return scope.entries[name]  # type: ignore[return-value]
    return None

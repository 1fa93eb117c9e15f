"""Read an SU2 configuration file (``.cfg``) as data: the reference values and freestream state
its force coefficients were normalised with.

Grammar, as SU2's own parser reads it (``CConfig::SetConfig_Parsing`` and
``CConfig::TokenizeString``, su2code/SU2 ``Common/src/CConfig.cpp``): one ``NAME= value`` option
a line; ``%`` starts a comment to the end of the line; a line without ``=`` is ignored; the
value's tokens are separated by spaces, commas and parentheses (``( airfoil, 0.0 )``); an option
given twice is an error. Nothing in the file is evaluated.

Defaults are SU2's own (``CConfig::SetConfig_Options``: ``AOA`` 0, ``SIDESLIP_ANGLE`` 0,
``FREESTREAM_PRESSURE`` 101325 Pa, ``FREESTREAM_TEMPERATURE`` 288.15 K, ``GAMMA_VALUE`` 1.4,
``REF_ORIGIN_MOMENT_X/Y/Z`` 0), because the solver ran with them. ``REF_AREA``, ``REF_LENGTH``
and ``MACH_NUMBER`` are required: SU2's defaults for them (1 m², 1 m, 0) are placeholders, and
``REF_AREA= 0`` makes SU2 use the projected area of the mesh, which no output file states.
"""

from __future__ import annotations

import math
import re
from dataclasses import dataclass
from pathlib import Path

from tvcaero.errors import ManifestError, SU2ParseError

#: SU2's default of each option read here (CConfig.cpp), None where tvcaero requires it.
DEFAULTS: dict[str, float | None] = {
    "REF_AREA": None,
    "REF_LENGTH": None,
    "MACH_NUMBER": None,
    "AOA": 0.0,
    "SIDESLIP_ANGLE": 0.0,
    "FREESTREAM_PRESSURE": 101325.0,
    "FREESTREAM_TEMPERATURE": 288.15,
    "GAMMA_VALUE": 1.4,
    "REF_ORIGIN_MOMENT_X": 0.0,
    "REF_ORIGIN_MOMENT_Y": 0.0,
    "REF_ORIGIN_MOMENT_Z": 0.0,
}
#: What each required option is for (messages).
_REQUIRED_FOR = {
    "REF_AREA": "the reference area SU2 divided every force coefficient by",
    "REF_LENGTH": "the reference length SU2 divided every moment coefficient by",
    "MACH_NUMBER": "the freestream Mach number of the run",
}
_SEPARATORS = re.compile(r"[\s,()\[\]{}:;]+")
_OPTION = re.compile(r"[A-Za-z][A-Za-z0-9_]*\Z")


@dataclass(frozen=True)
class Option:
    """One option of a cfg: its value tokens and the 1-based line it is set on."""

    tokens: tuple[str, ...]
    line: int


@dataclass(frozen=True)
class Su2Config:
    """The options of one cfg by name (upper case), and the file they came from."""

    path: str
    options: dict[str, Option]

    def number(self, name: str) -> tuple[float, int | None]:
        """Option `name` as a finite number and its line (None where SU2's default applies)."""
        option = self.options.get(name)
        if option is None:
            default = DEFAULTS[name]
            if default is None:
                raise SU2ParseError(
                    f"the SU2 config does not set {name} ({_REQUIRED_FOR[name]}); tvcaero needs "
                    f"it to turn the history's coefficients back into loads: add '{name}= <value>' "
                    "as the run used it",
                    self.path,
                )
            return default, None
        values = {_number(token, name, self.path, option.line) for token in option.tokens}
        if len(values) != 1:
            raise SU2ParseError(
                f"{name} has the values {list(option.tokens)}, one per monitored marker; the "
                "history's totals are then sums about different points, which no single load "
                "states: give one value",
                self.path,
                option.line,
            )
        return values.pop(), option.line

    def word(self, name: str) -> str | None:
        """Option `name` as one upper-case word (``RANS``), None if it is not set."""
        option = self.options.get(name)
        return " ".join(option.tokens).upper() if option else None

    def where(self, name: str) -> str:
        """``<path>, line N`` of option `name`, or that it is SU2's default (messages)."""
        option = self.options.get(name)
        if option is None:
            return f"{self.path} (not set: SU2's default)"
        return f"{self.path}, line {option.line}"


def parse_config(text: str, path: str = "<cfg>") -> Su2Config:
    """The options of the cfg in `text` (:class:`SU2ParseError` naming `path` and the line)."""
    options: dict[str, Option] = {}
    for number, line in enumerate(text.removeprefix("\ufeff").splitlines(), start=1):
        content = line.split("%", 1)[0]
        if "=" not in content:
            continue
        name, _, value = content.partition("=")
        name = name.strip().upper()
        if not _OPTION.match(name):
            raise SU2ParseError(
                f"{name!r} is not an SU2 option name (letters, digits and '_'): the line is not "
                "NAME= value",
                path,
                number,
            )
        if name in options:
            raise SU2ParseError(
                f"{name} is set twice (also on line {options[name].line}); SU2 refuses such a "
                "config: keep the line the run used",
                path,
                number,
            )
        tokens = tuple(t for t in _SEPARATORS.split(value.strip()) if t)
        options[name] = Option(tokens, number)
    return Su2Config(path, options)


def _number(token: str, name: str, path: str, line: int) -> float:
    try:
        value = float(token)
    except ValueError:
        raise SU2ParseError(f"{name}= {token!r} is not a number", path, line) from None
    if not math.isfinite(value):
        raise SU2ParseError(f"{name}= {token!r} is not a finite number", path, line)
    return value


def looks_like_config(text: str) -> bool:
    """Whether every line of `text` that is not blank or a ``%`` comment is ``NAME= value``,
    and at least one is (a cheap test for the case reader's choice)."""
    found = False
    for line in text.removeprefix("\ufeff").splitlines():
        content = line.split("%", 1)[0].strip()
        if not content:
            continue
        name, equals, _ = content.partition("=")
        if not equals or not _OPTION.match(name.strip()):
            return False
        found = True
    return found


#: The start of an SU2 history's header: a double-quoted name, then a comma (FORMATS.md, I).
_SU2_HEADER = re.compile(rb'\A(?:\xef\xbb\xbf)?\s*"[^"\r\n]+"\s*,')


def config_of(export: Path, configured: str | None, manifest: Path, line: int) -> Path | None:
    """The cfg of `export` if it is an SU2 history (a ``.csv`` whose header starts with a
    quoted name and a comma), else None. The cfg is `configured` (``exports.su2.config``, a path
    from the history's folder) if set, else the ``.cfg`` of the history's name beside it, else
    the one ``.cfg`` beside it. It is an export of the case, so editing it reruns the case."""
    if export.suffix.lower() != ".csv":
        return None
    with export.open("rb") as handle:
        if not _SU2_HEADER.match(handle.read(256)):
            return None
    if configured is not None:
        cfg = export.parent / configured
        if not cfg.is_file():
            raise ManifestError(
                f"the SU2 history {export} has no config {cfg} (exports.su2.config "
                f"{configured!r}, from the history's folder); correct exports.su2.config",
                manifest,
                line,
            )
        return cfg
    same_name = export.with_suffix(".cfg")
    if same_name.is_file():
        return same_name
    beside = sorted(p for p in export.parent.glob("*.cfg") if not p.name.startswith("."))
    if len(beside) == 1:
        return beside[0]
    found = f"finds {[p.name for p in beside]}" if beside else "finds none"
    raise ManifestError(
        f"the SU2 history {export} needs the .cfg of its run beside it, which gives the "
        f"reference values; looking for one .cfg in {export.parent} {found}: keep the run's cfg "
        "there, or name it with exports.su2.config",
        manifest,
        line,
    )

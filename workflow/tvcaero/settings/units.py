"""Units: the one pint registry of the project and the conversions to SI it performs.

Config values are strings with units (``"0.5 ft^2"``); they are converted once, here, to SI
floats. Fluent prints its own unit labels (``Forces (n)``, ``Moments (n-m)``, ``Forces [N]``);
:func:`fluent_label_units` reads them.
"""

from __future__ import annotations

import json
import logging
import math
import re
from collections.abc import Iterator
from contextlib import contextmanager
from contextvars import ContextVar
from functools import cache
from importlib import metadata
from pathlib import Path

from tvcaero.errors import ConfigError

log = logging.getLogger("tvcaero")

#: SI unit each physical kind is converted to.
SI_UNITS = {
    "length": "m",
    "area": "m^2",
    "pressure": "Pa",
    "temperature": "K",
    "specific_gas_constant": "J/(kg*K)",
    "force": "N",
    "moment": "N*m",
    "density": "kg/m^3",
    "velocity": "m/s",
    "angle": "rad",
    "angular_velocity": "rad/s",
    "time": "s",
    "frequency": "Hz",
}


@cache
def registry():
    """The project's unit registry (built on first use: importing pint and building it costs
    about 0.5 s, which is why pint is imported only here)."""
    import pint

    return pint.UnitRegistry(autoconvert_offset_to_baseunit=True)


class UnitCache:
    """Conversions pint made, ``"text|kind"`` → SI value, kept between runs in a JSON file.

    Snakemake parses the workflow on every invocation, so without this a run that has nothing
    to do would still import pint (and, through it, SciPy). The file is read when the workflow
    is parsed and written only by :meth:`save` (from the workflow's ``onstart`` handler, so a
    dry run writes nothing). Each entry carries :func:`~tvcaero.files.seal` (key, value) and
    the file the pint version: an entry that fails its check is logged and converted again.
    Only conversions pint made are stored; bad values are never cached, so they are reported
    every time.
    """

    def __init__(self, path: str | Path) -> None:
        self.path = Path(path)
        self.conversions: dict[str, float] = {}
        self._unsaved = False

    @classmethod
    def read(cls, path: str | Path) -> UnitCache:
        """The cache stored at `path`, without the entries that fail their check."""
        found = cls(path)
        try:
            stored = json.loads(found.path.read_bytes())
        except FileNotFoundError:
            return found
        except (OSError, ValueError) as e:
            log.warning("%s: unreadable unit cache (%s); converting with pint", path, e)
            found._unsaved = True
            return found
        if not isinstance(stored, dict) or stored.get("pint") != _pint_version():
            found._unsaved = True
            return found
        entries = stored.get("conversions")
        for key, entry in (entries if isinstance(entries, dict) else {}).items():
            value = _checked(key, entry)
            if value is None:
                log.warning("%s: entry %r fails its check; converting it again", path, key)
                found._unsaved = True
            else:
                found.conversions[key] = value
        return found

    @contextmanager
    def used(self) -> Iterator[UnitCache]:
        """Let :func:`to_si` use and fill this cache inside the ``with`` block (only there)."""
        token = _ACTIVE.set(self)
        try:
            yield self
        finally:
            _ACTIVE.reset(token)

    def remember(self, key: str, value: float) -> None:
        self.conversions[key] = value
        self._unsaved = True

    def save(self) -> None:
        """Write the file, if a conversion was added or an entry dropped since it was read."""
        if not self._unsaved:
            return
        from tvcaero.files import seal, write_atomic

        conversions = {
            key: {"si": value, "sha256": seal(key, repr(value))}
            for key, value in sorted(self.conversions.items())
        }
        document = {"pint": _pint_version(), "conversions": conversions}
        write_atomic(self.path, json.dumps(document, indent=1) + "\n")
        self._unsaved = False


def _checked(key: str, entry: object) -> float | None:
    """The SI value of a stored entry, or None unless it is a float sealed under `key`."""
    from tvcaero.files import seal

    if not isinstance(entry, dict):
        return None
    value = entry.get("si")
    if type(value) is not float or entry.get("sha256") != seal(key, repr(value)):
        return None
    return value


#: The cache :func:`to_si` uses, set only inside :meth:`UnitCache.used`.
_ACTIVE: ContextVar[UnitCache | None] = ContextVar("tvcaero_unit_cache", default=None)


def _pint_version() -> str:
    return metadata.version("pint")


def to_si(text: object, kind: str, where: str) -> float:
    """Convert a string with units, such as ``"0.5 ft^2"``, to a float in the SI unit of `kind`.

    `where` names the config key for the error message. A bare number, an unknown unit or a unit
    of the wrong dimension raises :class:`ConfigError`.
    """
    target = SI_UNITS[kind]
    if not isinstance(text, str):
        raise ConfigError(
            f"{where}: expected a number with a unit as a string, such as '{_example(kind)}', "
            f"got {text!r}"
        )
    key = f"{text}|{kind}"
    active = _ACTIVE.get()
    if active is not None and key in active.conversions:
        return active.conversions[key]
    value = _convert(text, kind, target, where)
    if active is not None:
        active.remember(key, value)
    return value


def _convert(text: str, kind: str, target: str, where: str) -> float:
    import pint

    ureg = registry()
    try:
        quantity = ureg.Quantity(text)
    except (pint.errors.PintError, ValueError, TypeError, AttributeError) as e:
        raise ConfigError(
            f"{where}: cannot read {text!r} as a quantity ({e}); write it like '{_example(kind)}'"
        ) from e
    # an angle is dimensionless in pint ("5 deg"): refuse only a number without any unit
    unitless = quantity.unitless if kind == "angle" else quantity.dimensionless
    if not isinstance(quantity, pint.Quantity) or unitless:
        raise ConfigError(
            f"{where}: {text!r} has no unit; write it with one, like '{_example(kind)}'"
        )
    try:
        value = float(quantity.to(target).magnitude)
    except pint.errors.DimensionalityError as e:
        raise ConfigError(
            f"{where}: {text!r} is not {_article(kind)} {kind.replace('_', ' ')} "
            f"(expected units convertible to {target}, like '{_example(kind)}')"
        ) from e
    if not math.isfinite(value):  # "inf m", "1e400 ft": no coefficient can be computed with it
        raise ConfigError(f"{where}: {text!r} is not a finite {kind.replace('_', ' ')}")
    return value


def _article(kind: str) -> str:
    return "an" if kind[0] in "aeiou" else "a"


def _example(kind: str) -> str:
    return {
        "length": "0.5 ft",
        "area": "0.5 ft^2",
        "pressure": "101325 Pa",
        "temperature": "288.15 K",
        "specific_gas_constant": "287.05 J/(kg*K)",
        "density": "1.225 kg/m^3",
        "velocity": "1 m/s",
        "angle": "5 deg",
        "angular_velocity": "100 deg/s",
        "time": "20 ms",
        "frequency": "100 Hz",
    }.get(kind, SI_UNITS[kind])


_FLUENT_LABEL = re.compile(r"^[A-Za-z]+(?:-[A-Za-z]+)?$", re.ASCII)
#: Fluent's lowercase unit spellings (Fluent 15 prints ``(n)`` and ``(n-m)``).
_FLUENT_ALIASES = {
    "n": "N",
    "m": "m",
    "lbf": "lbf",
    "ft": "ft",
    "in": "inch",
    "mm": "mm",
    "cm": "cm",
    "kn": "kN",
    "dyne": "dyne",
    "kgf": "kgf",
    "pdl": "poundal",
}


#: Fluent's labels of SI units (any case: ``n``, ``N-m``), whose scale factors are 1: they are
#: read without pint, whose import and registry cost about 0.4 s in the job that reduces the
#: exports, for a conversion that is the identity (tests/test_fluent.py checks them against
#: pint's).
SI_LABELS = ("n", "n-m")


@cache  # a transcript repeats its few labels thousands of times
def fluent_label_units(label: str) -> tuple[float, float]:
    """Scale factors to SI of a Fluent unit label: (force in N per unit, length in m per unit).

    ``"n"`` and ``"N"`` give (1, 1); ``"n-m"`` gives (1, 1); ``"lbf-ft"`` gives
    (4.448…, 0.3048). A force label has no length part and gets 1 for it. Raises
    :class:`ValueError` for a label it cannot read.
    """
    if not _FLUENT_LABEL.match(label.strip()):
        raise ValueError(f"unit label {label!r} is neither 'force' nor 'force-length'")
    if label.strip().lower() in SI_LABELS:
        return 1.0, 1.0
    return _pint_label_units(label)


def _pint_label_units(label: str) -> tuple[float, float]:
    """:func:`fluent_label_units` of a well-formed label, converted by pint."""
    import pint

    parts = label.strip().split("-")
    ureg = registry()
    force_unit = _FLUENT_ALIASES.get(parts[0].lower(), parts[0])
    try:
        force = ureg.Quantity(1, force_unit).to("N").magnitude
        length = 1.0
        if len(parts) == 2:
            length_unit = _FLUENT_ALIASES.get(parts[1].lower(), parts[1])
            length = ureg.Quantity(1, length_unit).to("m").magnitude
    except (pint.errors.PintError, ValueError, AttributeError) as e:
        raise ValueError(f"unit label {label!r} is not a force or a moment unit: {e}") from e
    return float(force), float(length)

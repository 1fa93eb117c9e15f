"""Units: the one pint registry of the project and the conversions to SI it performs.

Config values are strings with units (``"0.5 ft^2"``); they are converted once, here, to SI
floats. Fluent prints its own unit labels (``Forces (n)``, ``Moments (n-m)``, ``Forces [N]``);
:func:`fluent_label_units` reads them.
"""

from __future__ import annotations

import json
import math
import re
from functools import cache
from importlib import metadata
from pathlib import Path

from .errors import ConfigError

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
}


@cache
def registry():
    """The project's unit registry (built on first use: importing pint and building it costs
    about 0.5 s, which is why pint is imported only here)."""
    import pint

    return pint.UnitRegistry(autoconvert_offset_to_baseunit=True)


#: Conversions already made by pint, ``"text|kind"`` → SI value (see :func:`use_cache`).
_CONVERSIONS: dict[str, float] = {}


def use_cache(path: str | Path) -> None:
    """Remember pint's conversions in the JSON file at `path` between runs.

    Snakemake parses the workflow on every invocation, so without this a run that has nothing
    to do would still import pint (and, through it, SciPy). Only conversions pint made are
    stored, keyed by the exact text and the pint version; bad values are never cached, so they
    are reported every time.
    """
    global _CACHE_PATH
    _CACHE_PATH = Path(path)
    try:
        stored = json.loads(_CACHE_PATH.read_text())
    except (OSError, ValueError):
        return
    if isinstance(stored, dict) and stored.get("pint") == _pint_version():
        _CONVERSIONS.update(stored.get("conversions", {}))


_CACHE_PATH: Path | None = None


def _pint_version() -> str:
    return metadata.version("pint")


def _remember(key: str, value: float) -> None:
    _CONVERSIONS[key] = value
    if _CACHE_PATH is not None:
        from .files import write_atomic

        document = {"pint": _pint_version(), "conversions": dict(sorted(_CONVERSIONS.items()))}
        write_atomic(_CACHE_PATH, json.dumps(document, indent=1) + "\n")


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
    if key in _CONVERSIONS:
        return _CONVERSIONS[key]
    value = _convert(text, kind, target, where)
    _remember(key, value)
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
    if not isinstance(quantity, pint.Quantity) or quantity.dimensionless:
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


@cache  # a transcript repeats its few labels thousands of times
def fluent_label_units(label: str) -> tuple[float, float]:
    """Scale factors to SI of a Fluent unit label: (force in N per unit, length in m per unit).

    ``"n"`` and ``"N"`` give (1, 1); ``"n-m"`` gives (1, 1); ``"lbf-ft"`` gives
    (4.448…, 0.3048). A force label has no length part and gets 1 for it. Raises
    :class:`ValueError` for a label it cannot read.
    """
    if not _FLUENT_LABEL.match(label.strip()):
        raise ValueError(f"unit label {label!r} is neither 'force' nor 'force-length'")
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

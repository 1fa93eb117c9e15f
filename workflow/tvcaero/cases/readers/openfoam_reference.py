"""The reference values of an OpenFOAM ``forceCoeffs`` file, and its columns as loads.

Each value is taken from the file's header where its layout writes it, else from the function
object's dictionary in the case's ``system/``, else from ``exports.openfoam.reference_values``.
``rhoInf`` is in no header. The axes are those the header states: ESI's ``coefficient.dat``
(layouts E, F) derives ``pitchAxis = liftDir × dragDir`` and may flip it against the
dictionary (FORMATS.md, section E), so a coefficient is always taken about its file's axis.

Definitions (OpenFOAM ``forceCoeffs.C``; FORMATS.md, section D): q = ½·rhoInf·magUInf²,
C_F = F·dir/(q·Aref), C_M = M·axis/(q·Aref·lRef), moments about ``CofR``. So
F·dir = C_F·q·Aref [N] and M·axis = C_M·q·Aref·lRef [N·m].
"""

from __future__ import annotations

import logging
from dataclasses import dataclass
from typing import TYPE_CHECKING

import numpy as np

from tvcaero.errors import OpenFOAMParseError
from tvcaero.settings.config import ReportDefinition, unit_vector

if TYPE_CHECKING:
    from tvcaero.cases.readers.openfoam_dict import FoamDict
    from tvcaero.cases.readers.openfoam_layouts import FoamFile
    from tvcaero.settings.config import OpenFOAMReference

log = logging.getLogger(__name__)

#: Each coefficient column: force or moment, and the header key of its direction or axis.
COLUMNS = {
    "Cd": ("force", "dragDir"),
    "Cs": ("force", "sideDir"),
    "Cl": ("force", "liftDir"),
    "Cm": ("moment", "pitchAxis"),
    "CmRoll": ("moment", "rollAxis"),
    "CmPitch": ("moment", "pitchAxis"),
    "CmYaw": ("moment", "yawAxis"),
}
_SCALARS = ("rhoInf", "magUInf", "Aref", "lRef")


@dataclass(frozen=True)
class Column:
    """One coefficient column as a load: what it measured and the factor [N or N·m] that turns
    it into one."""

    name: str
    definition: ReportDefinition
    scale: float


def value(
    key: str, file: FoamFile, entry: FoamDict | None, fallback: OpenFOAMReference, where: str
) -> float | tuple[float, ...]:
    """Reference value `key` of `file` (header, then dictionary `entry`, then config); a value
    in none of them is an error that says where it was looked for (`where`: the dictionary)."""
    found: float | tuple[float, ...] | None = file.header.get(key)
    source = "the file's header"
    if entry is not None:
        in_dict = entry.numbers(key)
        if in_dict is not None:
            in_dict = in_dict[0] if len(in_dict) == 1 else in_dict
            if found is None:
                found, source = in_dict, where
            elif not np.allclose(found, in_dict, rtol=1e-5, atol=1e-9):
                derived = file.layout in "EF" and key.endswith(("Dir", "Axis"))
                (log.info if derived else log.warning)(
                    "%s: header %s %s differs from %s %s: the header is used (%s)",
                    file.path,
                    key,
                    found,
                    where,
                    in_dict,
                    "ESI derives the axes from liftDir and dragDir"
                    if derived
                    else "the file was written by another run or dictionary",
                )
    if found is None:
        found, source = getattr(fallback, key, None), "exports.openfoam.reference_values"
    if found is None:
        raise OpenFOAMParseError(_missing(key, entry, where), file.path, file.column_line)
    log.debug("%s: %s = %s from %s", file.path, key, found, source)
    return found


def _missing(key: str, entry: FoamDict | None, where: str) -> str:
    not_read = entry.all_not_read() if entry else []
    looked = f"{where} (not read there: {', '.join(not_read)})" if not_read else where
    message = (
        f"no {key} for this coefficient file: it is not in the file's header, in {looked}, nor "
        f"in config exports.openfoam.reference_values.{key}; give it there"
    )
    if key == "rhoInf":
        message += (
            " (the density forceCoeffs divided by: OpenFOAM writes no rhoInf into the file; in "
            "an incompressible run, whose pressure is kinematic, rhoInf is the fluid's density "
            "the run was set up with, e.g. '1.225 kg/m^3')"
        )
    return message


def columns(
    file: FoamFile, entry: FoamDict | None, fallback: OpenFOAMReference, where: str
) -> list[Column]:
    """Every coefficient column of `file` with a known meaning, as loads about its CofR."""
    rho, speed, area, length = (
        float(value(k, file, entry, fallback, where))
        for k in _SCALARS  # type: ignore[arg-type]
    )
    q_area = 0.5 * rho * speed**2 * area  # [N]
    center = _vector(value("CofR", file, entry, fallback, where), "CofR", file)
    found = []
    for name in sorted(set(file.series) & COLUMNS.keys()):
        kind, key = COLUMNS[name]
        direction = _unit(value(key, file, entry, fallback, where), key, file)
        if kind == "force":
            definition = ReportDefinition("force", False, direction=direction)
            found.append(Column(name, definition, q_area))
        else:
            definition = ReportDefinition("moment", False, axis=direction, center=center)
            found.append(Column(name, definition, q_area * length))
    return found


def _vector(values, key: str, file: FoamFile) -> tuple[float, float, float]:
    if isinstance(values, float) or len(values) != 3:
        raise OpenFOAMParseError(
            f"{key} is {values}, not a vector (x y z)", file.path, file.column_line
        )
    return tuple(float(v) for v in values)  # type: ignore[return-value]


def _unit(values, key: str, file: FoamFile) -> tuple[float, float, float]:
    """A direction as a unit vector (the header prints 7 digits, so it is normalised)."""
    vector = unit_vector(
        _vector(values, key, file),
        1e-5,
        lambda length: OpenFOAMParseError(
            f"{key} {values} is not a unit vector (length {length:.6g}): the function object's "
            "directions must be unit vectors; correct the dictionary and run again",
            file.path,
            file.column_line,
        ),
    )
    return tuple((vector / np.linalg.norm(vector)).tolist())  # type: ignore[return-value]

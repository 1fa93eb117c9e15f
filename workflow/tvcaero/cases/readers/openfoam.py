"""Read an OpenFOAM case's ``forces`` or ``forceCoeffs`` function-object output.

A case's files are its ``.dat`` files (:mod:`.openfoam_layouts`) and its ``system/``
dictionaries (:mod:`.openfoam_dict`). The function object read is the case's only one, or
``exports.openfoam.function_object``. Its files of each kind (``force``/``moment``/
``coefficient``/``forces``/``forceCoeffs``) are joined over time directories
(:func:`.openfoam_case.join`) into histories: forces as their x, y, z components [N] and
moments about the file's ``CofR`` [N·m], in the case's coordinates; coefficients turned back
into loads (:mod:`.openfoam_reference`). The window statistics and the convergence verdict are
those of every history (:func:`tvcaero.cases.convergence.check`).
"""

from __future__ import annotations

import logging
from collections.abc import Sequence
from pathlib import Path
from typing import TYPE_CHECKING

import numpy as np

from tvcaero.cases.readers import openfoam_case, openfoam_reference
from tvcaero.cases.readers.openfoam_dict import FoamDict, function_object, parse_dictionary
from tvcaero.cases.readers.openfoam_layouts import FoamFile, looks_like, parse_foam_file
from tvcaero.cases.readers.record import History, Readings
from tvcaero.cases.readers.text import decode
from tvcaero.errors import OpenFOAMParseError, ReductionError
from tvcaero.settings.config import ReportDefinition

if TYPE_CHECKING:
    from tvcaero.settings.config import ReductionSettings

log = logging.getLogger(__name__)

NAME = "OpenFOAM forces/forceCoeffs"
LOOKS_FOR = "no '# Force', '# Force coefficients', '# Moment' or '# Time forces(' header line"
recognises = looks_like
_AXES = {"x": (1.0, 0.0, 0.0), "y": (0.0, 1.0, 0.0), "z": (0.0, 0.0, 1.0)}


def claims(path: str, settings: ReductionSettings) -> bool:
    """Whether the file at `path` is a dictionary of an OpenFOAM case (read as data here)."""
    return openfoam_case.is_dictionary(path)


def read(files: Sequence[tuple[str, str]], settings: ReductionSettings, case: str) -> Readings:
    """The histories of the case's function object from its files ((path, text) each)."""
    texts = {Path(p): t for p, t in files}
    parsed = [parse_foam_file(t, p) for p, t in files if p.endswith(".dat")]
    if not parsed:
        if files:
            raise ReductionError(
                f"case {case}: OpenFOAM dictionaries ({', '.join(p for p, _ in files)}) but no "
                "forces or forceCoeffs .dat file; list the case folder or its .dat files"
            )
        return Readings()
    chosen = _function(parsed, settings.openfoam.function_object, case)
    by_stem: dict[str, list[FoamFile]] = {}
    for file in chosen:
        by_stem.setdefault(openfoam_case.place(file.path).stem, []).append(file)
    histories: list[History] = []
    joined = {stem: openfoam_case.join(group) for stem, group in sorted(by_stem.items())}
    _refuse_all_zero([series for _, series in joined.values()], chosen)
    for stem, (time, series) in joined.items():
        group = by_stem[stem]
        last = max(group, key=lambda f: (openfoam_case.place(f.path).start or 0.0, f.path))
        histories.extend(_histories(last, time, series, texts, settings, stem))
    return Readings(histories=tuple(histories))


def _function(parsed: list[FoamFile], wanted: str | None, case: str) -> list[FoamFile]:
    """The files of the function object the case is read from."""
    functions = sorted({openfoam_case.place(f.path).function for f in parsed})
    if wanted is None and len(functions) > 1:
        raise ReductionError(
            f"case {case}: several function objects wrote forces ({', '.join(functions)}); "
            "name the one to read in config exports.openfoam.function_object"
        )
    name = wanted or functions[0]
    if name not in functions:
        raise ReductionError(
            f"case {case}: no files of function object {name!r} (exports.openfoam."
            f"function_object); the case has {', '.join(functions)}"
        )
    return [f for f in parsed if openfoam_case.place(f.path).function == name]


def _refuse_all_zero(series: list[dict[str, np.ndarray]], files: list[FoamFile]) -> None:
    """Refuse a function object whose every file is all zero. One all-zero file beside others
    with loads is a legitimate result: the moment file of an α = 0 case of a symmetric body,
    whose force file carries its drag."""
    if all(not np.any(v) for one in series for v in one.values()):
        raise ReductionError(
            f"{', '.join(f.path for f in files)}: every value is 0 — the function object "
            "integrated no load (a wrong patch or region name, or a stale file of a run that "
            "wrote nothing); correct its patches and run the case again"
        )


def _histories(
    file: FoamFile,
    time: np.ndarray,
    series: dict[str, np.ndarray],
    texts: dict[Path, str],
    settings: ReductionSettings,
    stem: str,
) -> list[History]:
    function = openfoam_case.place(file.path).function
    entry, where = _dictionary_entry(file, texts, function)
    fallback = settings.openfoam.reference_values
    if file.coefficients:
        columns = openfoam_reference.columns(file, entry, fallback, where)
        return [
            History(
                f"{function}/{c.name}",
                c.definition,
                time,
                series[c.name] * c.scale,
                file.path,
                file.column_line,
            )
            for c in columns
        ]
    histories = []
    for name, values in sorted(series.items()):
        axis = _AXES[name[1]]
        if name[0] == "F":
            definition = ReportDefinition("force", False, direction=axis)
        else:
            center = openfoam_reference.value("CofR", file, entry, fallback, where)
            definition = ReportDefinition("moment", False, axis=axis, center=tuple(center))  # type: ignore[arg-type]
        histories.append(
            History(f"{function}/{name}", definition, time, values, file.path, file.column_line)
        )
    return histories


def _dictionary_entry(
    file: FoamFile, texts: dict[Path, str], function: str
) -> tuple[FoamDict | None, str]:
    """The dictionary of function object `function` in its case's ``system/`` (None if the
    case, or the entry, is not among the files), and where it is (for messages)."""
    case = openfoam_case.place(file.path).case
    if case is None:
        return None, "no system/ dictionary (the file is not in an OpenFOAM case folder)"

    def load(path: Path) -> str:
        text = texts.get(Path(path)) or texts.get(Path(str(path)))
        if text is None:
            text = decode(Path(path).read_bytes(), str(path))
        return text

    for path in sorted(p for p in texts if (case / "system") in p.parents):
        try:
            entry = function_object(parse_dictionary(texts[path], path, load), function)
        except OpenFOAMParseError as e:
            log.warning("%s (the dictionary is skipped)", e)
            continue
        if entry is not None:
            return entry, f"the dictionary {function!r} of {path}"
    return None, f"no dictionary {function!r} in {case / 'system'}"

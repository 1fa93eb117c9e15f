"""Where an OpenFOAM case keeps its force files, and how their time directories join.

On disk (shared/cfd-samples/FORMATS.md, "Where the files live"): ``<case>/postProcessing/
<function>/<startTime>/<file>.dat`` (foam-extend and early OpenFOAM: ``<case>/<function>/…``),
the function object's dictionary in ``<case>/system/``. A restart opens a new time directory
named after its start time; a re-run into an existing directory writes a suffixed file
(``force_0.dat``, ``forceCoeffs_1.dat``), the unsuffixed file being the older run.

This module only looks at names and the first bytes of files (it runs while Snakemake parses
the Snakefile, for the manifest's export lists); :func:`join` works on parsed files.
"""

from __future__ import annotations

import logging
import os
import re
from collections.abc import Sequence
from dataclasses import dataclass
from pathlib import Path
from typing import TYPE_CHECKING

from tvcaero.errors import ManifestError, OpenFOAMParseError

if TYPE_CHECKING:
    import numpy as np

    from tvcaero.cases.readers.openfoam_layouts import FoamFile

log = logging.getLogger(__name__)

_NAME = re.compile(r"^(?P<stem>.+?)(?:_(?P<run>\d+))?\.dat$")
_INCLUDE = re.compile(r'^\s*#include(?:IfPresent)?\s+"([^"]+)"', re.MULTILINE)
_SIGNATURES = (b"# Force", b"# Moment", b"# Time\tforces(", b"# Time forces(")


@dataclass(frozen=True)
class Place:
    """Where one ``.dat`` file sits: its function object's name, its time directory's time
    (None outside a time directory), its stem (``force``, ``coefficient``, ``forces`` …), its
    re-run suffix (-1 for none) and the case folder (None if not found)."""

    function: str
    start: float | None
    stem: str
    run: int
    case: Path | None


def place(path: str | Path) -> Place:
    path = Path(path)
    match = _NAME.match(path.name)
    stem, run = (match.group("stem"), int(match.group("run") or -1)) if match else (path.stem, -1)
    start = _time(path.parent.name)
    function_dir = path.parent.parent if start is not None else path.parent
    return Place(function_dir.name, start, stem, run, _case_of(function_dir))


def _time(name: str) -> float | None:
    try:
        return float(name)
    except ValueError:
        return None


def _case_of(function_dir: Path) -> Path | None:
    """The case folder of a function object's folder: above ``postProcessing/``, or (foam-extend)
    the folder holding it, if that has a ``system/``."""
    above = function_dir.parent
    for candidate in (above.parent, above) if above.name == "postProcessing" else (above,):
        if (candidate / "system").is_dir():
            return candidate
    return None


def is_force_file(path: Path) -> bool:
    """Whether `path` is a ``.dat`` file that starts like forces/forceCoeffs output."""
    if path.suffix != ".dat" or not path.is_file():
        return False
    with path.open("rb") as handle:
        return handle.read(32).lstrip(b"\xef\xbb\xbf").startswith(_SIGNATURES)


def case_files(folder: Path) -> list[Path] | None:
    """The files of an OpenFOAM case folder or function object's folder that a case is read
    from (its force files in time directories, the ``system/`` dictionaries and what they
    ``#include``), sorted; None if `folder` is neither."""
    if (folder / "postProcessing").is_dir():
        functions, case = _subfolders(folder / "postProcessing"), folder
    elif (folder / "system").is_dir():
        functions, case = _subfolders(folder), folder
    elif any(_time(d.name) is not None for d in _subfolders(folder)):
        functions, case = [folder], _case_of(folder)
    else:
        return None
    data = [
        path
        for function in functions
        for time_dir in _subfolders(function)
        if _time(time_dir.name) is not None
        for path in sorted(time_dir.iterdir())
        if is_force_file(path)
    ]
    return sorted({*data, *(dictionaries(case) if case else [])})


def _subfolders(folder: Path) -> list[Path]:
    return sorted(p for p in folder.iterdir() if p.is_dir() and not p.name.startswith("."))


def dictionaries(case: Path) -> list[Path]:
    """Every file under ``case/system`` and every existing file they ``#include``."""
    found = {p for p in (case / "system").rglob("*") if p.is_file() and not p.name.startswith(".")}
    todo = sorted(found)
    while todo:
        path = todo.pop()
        for name in _INCLUDE.findall(path.read_bytes().decode("latin-1")):
            target = Path(os.path.normpath(path.parent / name))
            if target.is_file() and target not in found:
                found.add(target)
                todo.append(target)
    return sorted(found)


def is_dictionary(path: str | Path) -> bool:
    """Whether `path` is a dictionary of an OpenFOAM case: not a ``.dat`` file, under or beside
    a case folder's ``system/`` (a file a dictionary ``#include``s may sit in the case)."""
    path = Path(path)
    if path.suffix == ".dat":
        return False
    return any((parent / "system").is_dir() for parent in path.parents)


def newest(files: Sequence[FoamFile]) -> list[FoamFile]:
    """Of the files of one time directory and stem, the newest run (highest suffix; the
    unsuffixed file is the oldest), with the choice logged."""
    ranked = sorted(files, key=lambda f: place(f.path).run)
    chosen = ranked[-1]
    for older in ranked[:-1]:
        log.info(
            "%s: older run ignored (%s is the newer run in the same time directory)",
            older.path,
            Path(chosen.path).name,
        )
    return [chosen]


def join(files: Sequence[FoamFile]) -> tuple[np.ndarray, dict[str, np.ndarray]]:
    """The history of one function object's files of one stem: the newest run of each time
    directory (:func:`newest`), in time order, each restart replacing the rows of the one
    before from its first time on. A file whose rows start before its directory's time is an
    error (the time directories go backwards)."""
    import numpy as np

    by_start: dict[float | None, list[FoamFile]] = {}
    for file in files:
        by_start.setdefault(place(file.path).start, []).append(file)
    chosen = [newest(group)[0] for _, group in sorted(by_start.items(), key=_start_key)]
    time, series = chosen[0].time[:0], {k: v[:0] for k, v in chosen[0].series.items()}
    for file in chosen:
        start = place(file.path).start
        if start is not None and file.time[0] < start - 1e-9 * max(1.0, abs(start)):
            raise OpenFOAMParseError(
                f"the first time {file.time[0]:g} is before its time directory's {start:g}: "
                "the time directories go backwards (a file copied into the wrong directory?); "
                "put each run's files in the directory of its start time",
                file.path,
                file.first_line,
            )
        keep = time < file.time[0]
        time = np.concatenate([time[keep], file.time])
        series = {k: np.concatenate([v[keep], file.series[k]]) for k, v in series.items()}
        replaced = f", replacing the rows from time {file.time[0]:g} on" if not keep.all() else ""
        log.info("%s: used%s", file.path, replaced)
    return time, series


def _start_key(item: tuple[float | None, object]) -> float:
    return -float("inf") if item[0] is None else item[0]


def row_exports(export: Path, file: str, manifest: Path, line: int) -> tuple[Path, ...] | None:
    """The files of a manifest row (`file`, at `line` of `manifest`) whose export is an OpenFOAM
    case folder (its force files and dictionaries, :func:`case_files`) or one of its force
    files (with the case's dictionaries); None if `export` is neither."""
    if not export.is_dir():
        case = place(export).case if export.suffix == ".dat" else None
        return tuple(sorted({export, *dictionaries(case)})) if case else None
    found = case_files(export)
    if found is not None and not found:
        raise ManifestError(
            f"OpenFOAM case folder {file!r} ({export}) holds no forces or forceCoeffs "
            ".dat files in postProcessing/<function>/<time>/; run the case with such a "
            "function object, or remove the row",
            manifest,
            line,
        )
    return None if found is None else tuple(found)

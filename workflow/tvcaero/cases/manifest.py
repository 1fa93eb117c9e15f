"""The case manifest, ``cases.csv``: one row per CFD case, naming its export and flight state.

Columns: ``file`` (relative to the manifest's folder: one export, or a folder whose every file
belongs to the case), ``alpha_deg``, ``mach``, and optionally
``pressure_pa`` and ``temperature_k``, which override the config's freestream for that row.
Every export must be a regular file inside the manifest's folder (unless ``allow_outside``), so
that a device or FIFO is never read and provenance names files relative to the manifest.
Read with the standard library so that Snakemake's parse step stays cheap.
"""

from __future__ import annotations

import csv
import math
import os
import re
import stat
from collections.abc import Iterable
from dataclasses import dataclass
from pathlib import Path
from typing import TYPE_CHECKING

from tvcaero.cases import readers
from tvcaero.errors import ManifestError

if TYPE_CHECKING:
    from tvcaero.settings.config import Freestream

REQUIRED_COLUMNS = ("file", "alpha_deg", "mach")
OPTIONAL_COLUMNS = ("pressure_pa", "temperature_k")
#: The unit of each numeric column, fixed by its name.
UNITS = {
    "alpha_deg": "degrees",
    "mach": "none, a Mach number",
    "pressure_pa": "pascals",
    "temperature_k": "kelvins",
}
#: A number followed by something else, e.g. ``4 deg`` or ``288.15K``: a unit written in.
_NUMBER_AND_UNIT = re.compile(r"[-+]?(\d+\.?\d*|\.\d+)([eE][-+]?\d+)?\s*[^\d\s.,+-]")
_SEPARATORS = {";": "semicolons", "\t": "tabs"}
_OUTSIDE_HINT = (
    "move the export under the manifest's folder, or set exports.allow_outside: true in config.yaml"
)


@dataclass(frozen=True)
class Case:
    """One manifest row. `file` is its path relative to the manifest's folder, normalised
    (``./a.frp`` is ``a.frp``); `path` is the export as written, from the manifest's folder;
    `exports` is that file, or the files of the case's folder (hidden files left out), sorted.
    `pressure` [Pa] and `temperature` [K] are None where the row leaves them to the config."""

    id: str
    file: str
    path: Path
    alpha_deg: float
    mach: float
    pressure: float | None
    temperature: float | None
    line: int
    exports: tuple[Path, ...]


def case_entries(cases: Iterable[Case], freestream: Freestream) -> dict[str, dict]:
    """What the reduction takes of each case (:func:`tvcaero.pipeline.steps.reduce_cases_step`),
    sorted by case: its manifest ``file``, its ``exports`` and its ``state`` (the manifest row's
    freestream, the config's defaults filled in), as plain data for Snakemake's params."""
    return {
        case.id: {
            "file": case.file,
            "exports": [str(path) for path in case.exports],
            "state": {
                "alpha_deg": case.alpha_deg,
                "mach": case.mach,
                "pressure": freestream.pressure if case.pressure is None else case.pressure,
                "temperature": (
                    freestream.temperature if case.temperature is None else case.temperature
                ),
                "gamma": freestream.gamma,
                "gas_constant": freestream.gas_constant,
            },
        }
        for case in sorted(cases, key=lambda case: case.id)
    }


def case_id(file: str) -> str:
    """The case's name in the workflow: its file path with ``/`` written as ``__``."""
    return file.strip("/").replace("/", "__")


def read_manifest(
    path: str | Path,
    *,
    default_pressure: float | None = None,
    default_temperature: float | None = None,
    allow_outside: bool = False,
    su2_config: str | None = None,
    max_alpha_deg: float | None = None,
) -> list[Case]:
    """Every case of the manifest at `path`, in file order; raises :class:`ManifestError`.

    `default_pressure` [Pa] and `default_temperature` [K] are the config's freestream, which a
    blank field stands for: two rows are the same state when their values, with these filled
    in, are equal. `allow_outside` accepts exports outside the manifest's folder. An SU2
    history's cfg joins the case's exports (:func:`tvcaero.cases.readers.companions`; `su2_config`
    is ``exports.su2.config``). `max_alpha_deg` (config ``fit.max_alpha_deg``) refuses a row with
    a larger |α|.
    """
    path = Path(path)
    if not path.is_file():
        what = "is not a regular file" if path.exists() else "does not exist"
        raise ManifestError(
            f"the manifest {what}; create it (columns file, alpha_deg, mach) or set "
            "exports.manifest in config.yaml",
            path,
        )
    try:
        with path.open(newline="", encoding="utf-8-sig") as handle:
            reader = csv.reader(handle)
            columns = _columns(next(reader, None), path)
            cases = [
                _case(
                    fields, columns, path, reader.line_num, allow_outside, su2_config, max_alpha_deg
                )
                for fields in reader
                if fields
            ]
    except UnicodeDecodeError as e:
        raise ManifestError(f"not UTF-8 text ({e.reason}); save it as UTF-8 CSV", path) from e
    except csv.Error as e:
        raise ManifestError(f"not a CSV file ({e}); save it as CSV", path, reader.line_num) from e
    if not cases:
        raise ManifestError("the manifest lists no cases", path)
    _check_unique(cases, path, (default_pressure, default_temperature))
    return cases


def _columns(header: list[str] | None, path: Path) -> list[str]:
    columns = [name.strip() for name in header or []]
    for separator, name in _SEPARATORS.items():
        if any(separator in column for column in columns):
            raise ManifestError(
                f"the header is separated by {name}; use commas: file,alpha_deg,mach", path, 1
            )
    missing = [c for c in REQUIRED_COLUMNS if c not in columns]
    unknown = [c for c in columns if c not in REQUIRED_COLUMNS + OPTIONAL_COLUMNS]
    repeated = sorted({c for c in columns if columns.count(c) > 1})
    if missing or unknown or repeated:
        raise ManifestError(
            f"header has missing columns {missing}, unknown columns {unknown} and repeated "
            f"columns {repeated}; the columns are {', '.join(REQUIRED_COLUMNS)} and optionally "
            f"{', '.join(OPTIONAL_COLUMNS)}, each once",
            path,
            1,
        )
    return columns


def _case(
    fields: list[str],
    columns: list[str],
    path: Path,
    line: int,
    outside: bool,
    su2_config: str | None = None,
    max_alpha_deg: float | None = None,
) -> Case:
    if len(fields) > len(columns):
        raise ManifestError(
            f"the row has {len(fields)} fields but the header only {len(columns)} "
            f"({','.join(columns)}); remove the extra fields, or quote a field that holds a "
            "comma",
            path,
            line,
        )
    # a short row leaves its last columns blank (an optional column added for a few rows)
    row = {column: field.strip() for column, field in zip(columns, fields, strict=False)}
    file = row["file"]
    if not file:
        raise ManifestError("the 'file' column is empty", path, line)
    alpha_deg = _number(row, "alpha_deg", path, line)
    _check_alpha(alpha_deg, max_alpha_deg, path, line)
    mach = _number(row, "mach", path, line)
    if not 0 < mach < 1:
        raise ManifestError(f"mach = {mach} is outside (0, 1): the model is subsonic", path, line)
    optional = {
        name: (_number(row, name, path, line) if row.get(name) else None)
        for name in OPTIONAL_COLUMNS
    }
    for name, value in optional.items():
        if value is not None and value <= 0:
            raise ManifestError(f"{name} = {value} must be positive", path, line)
    folder = path.parent
    export = folder / file
    _check_export(export, file, folder, outside, path, line)
    relative = Path(os.path.relpath(export, folder)).as_posix()
    exports = _exports(export, file, folder, outside, path, line)
    cfgs = readers.companions(exports, su2_config, path, line)
    for cfg in cfgs:
        _check_export(cfg, str(cfg), folder, outside, path, line)
    return Case(
        id=case_id(relative),
        file=relative,
        path=export,
        alpha_deg=alpha_deg,
        mach=mach,
        pressure=optional["pressure_pa"],
        temperature=optional["temperature_k"],
        line=line,
        exports=tuple(sorted({*exports, *cfgs})),
    )


def _number(row: dict[str, str], column: str, path: Path, line: int) -> float:
    text = row.get(column, "")
    if not text:
        raise ManifestError(f"{column} is empty; every row needs a number there", path, line)
    try:
        value = float(text)
    except ValueError:
        if _NUMBER_AND_UNIT.match(text):
            raise ManifestError(
                f"{column} = {text!r} is not a number: the column's unit is fixed by its name "
                f"({UNITS[column]}); write the number alone, in that unit",
                path,
                line,
            ) from None
        value = math.nan
    if not math.isfinite(value):
        raise ManifestError(f"{column} = {text!r} is not a finite number", path, line)
    return value


def _check_alpha(alpha_deg: float, max_alpha_deg: float | None, path: Path, line: int) -> None:
    """|α| within the models' small-angle domain: the paper's forms are linear in α (Eqs 3, 4;
    Eq 6 adds a quadratic term), fitted to α of a few degrees; far beyond, a row is a typo
    (400 for 4.00) or a case the models cannot describe, and would drag every fit with it."""
    if max_alpha_deg is not None and abs(alpha_deg) > max_alpha_deg:
        raise ManifestError(
            f"alpha_deg = {alpha_deg:g} is outside the models' small-angle domain |alpha| <= "
            f"{max_alpha_deg:g} deg (config fit.max_alpha_deg): correct the row if it is a typo, "
            "remove it if the case is not for these models, or raise fit.max_alpha_deg in "
            "config.yaml if Eqs 3, 4 and 6 are to be fitted to it",
            path,
            line,
        )


def _check_export(
    export: Path, file: str, folder: Path, outside: bool, path: Path, line: int
) -> None:
    """The row's export exists, is a regular file or a folder, and (unless `outside`) lies
    in the manifest's folder once symlinks and ``..`` are resolved."""
    if not export.exists():
        raise ManifestError(
            f"file {file!r} does not exist (looked for {export}); fix the path or add the export",
            path,
            line,
        )
    if not outside and not export.resolve().is_relative_to(folder.resolve()):
        raise ManifestError(
            f"file {file!r} is outside the manifest's folder {folder.resolve()} (it is "
            f"{export.resolve()}); {_OUTSIDE_HINT}",
            path,
            line,
        )
    if not (export.is_file() or export.is_dir()):
        raise ManifestError(
            f"file {file!r} is {_file_type(export)}, not a regular file or folder; name the "
            "export file itself",
            path,
            line,
        )


def _exports(
    export: Path, file: str, folder: Path, outside: bool, path: Path, line: int
) -> tuple[Path, ...]:
    """The row's export in a solver's own layout (:func:`tvcaero.cases.readers.row_exports`: an
    OpenFOAM case folder or force file with its dictionaries), else the export itself, or
    every non-hidden entry of its folder, each a regular file."""
    own = readers.row_exports(export, file, path, line)
    if own is not None:
        return own
    if not export.is_dir():
        return (export,)
    members = []
    with os.scandir(export) as entries:
        for entry in entries:
            if entry.name.startswith("."):
                continue
            member = Path(entry.path)
            if not entry.is_file():
                raise ManifestError(
                    f"{member} in case folder {file!r} is {_file_type(member)}, not a regular "
                    "file; a case folder holds only the case's export files: move it out",
                    path,
                    line,
                )
            linked_out = entry.is_symlink() and not member.resolve().is_relative_to(
                folder.resolve()
            )
            if linked_out and not outside:
                raise ManifestError(
                    f"{member} in case folder {file!r} links outside the manifest's folder "
                    f"(to {member.resolve()}); {_OUTSIDE_HINT}",
                    path,
                    line,
                )
            members.append(member)
    if not members:
        raise ManifestError(
            f"case folder {file!r} ({export}) holds no export files; put the case's exports in "
            "it or remove the row",
            path,
            line,
        )
    return tuple(sorted(members))


def _file_type(path: Path) -> str:
    """What a path that is not a regular file is, for error messages."""
    try:
        mode = path.stat().st_mode
    except OSError:
        return "a broken symbolic link"
    kinds = (
        (stat.S_ISDIR, "a folder"),
        (stat.S_ISFIFO, "a FIFO (named pipe)"),
        (stat.S_ISCHR, "a character device"),
        (stat.S_ISBLK, "a block device"),
        (stat.S_ISSOCK, "a socket"),
    )
    return next((name for test, name in kinds if test(mode)), "not a regular file")


def _check_unique(
    cases: list[Case], path: Path, defaults: tuple[float | None, float | None]
) -> None:
    """No file in two rows (however spelled, or as a folder's member), no two case names
    alike, no state twice."""
    by_file: dict[Path, Case] = {}
    by_id: dict[str, Case] = {}
    by_state: dict[tuple[float | None, ...], Case] = {}
    for case in cases:
        named = {p.resolve() for p in (case.path, *case.exports)}
        clash = sorted(named & by_file.keys())
        if clash:
            resolved, other = clash[0], by_file[clash[0]]
            raise ManifestError(
                f"file {case.file!r} is listed twice (also on line {other.line} as "
                f"{other.file!r}; both name {resolved}); keep one row per case",
                path,
                case.line,
            )
        if case.id in by_id:
            other = by_id[case.id]
            raise ManifestError(
                f"files {case.file!r} and {other.file!r} (line {other.line}) get the same case "
                f"name {case.id!r} ('/' becomes '__'); rename one of them",
                path,
                case.line,
            )
        state = _state(case, defaults)
        if state in by_state:
            raise ManifestError(
                f"the state {_describe(state)} is listed twice (also on line "
                f"{by_state[state].line}); keep one row per case",
                path,
                case.line,
            )
        by_file.update(dict.fromkeys(named, case))
        by_id[case.id] = by_state[state] = case


def _state(case: Case, defaults: tuple[float | None, float | None]) -> tuple[float | None, ...]:
    """alpha, Mach, p, T with blanks filled from `defaults`, rounded to 12 digits so that a
    value written in the manifest equals the same value converted from the config's units."""
    pressure = case.pressure if case.pressure is not None else defaults[0]
    temperature = case.temperature if case.temperature is not None else defaults[1]
    values = (case.alpha_deg, case.mach, pressure, temperature)
    return tuple(None if v is None else float(f"{v:.12g}") for v in values)


def _describe(state: tuple[float | None, ...]) -> str:
    names = ("alpha_deg", "mach", "pressure_pa", "temperature_k")
    return ", ".join(f"{n}={v:g}" for n, v in zip(names, state, strict=True) if v is not None)

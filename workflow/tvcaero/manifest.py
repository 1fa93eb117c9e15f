"""The case manifest, ``cases.csv``: one row per CFD case, naming its export and flight state.

Columns: ``file`` (relative to the manifest's folder: one export, or a folder whose every file
belongs to the case), ``alpha_deg``, ``mach``, and optionally
``pressure_pa`` and ``temperature_k``, which override the config's freestream for that row.
Read with the standard library so that Snakemake's parse step stays cheap.
"""

from __future__ import annotations

import csv
import math
from dataclasses import dataclass
from pathlib import Path

from .errors import ManifestError

REQUIRED_COLUMNS = ("file", "alpha_deg", "mach")
OPTIONAL_COLUMNS = ("pressure_pa", "temperature_k")


@dataclass(frozen=True)
class Case:
    """One manifest row. `file` is as written in the manifest; `path` is resolved from the
    manifest's folder. `pressure` [Pa] and `temperature` [K] are None where the row leaves them
    to the config."""

    id: str
    file: str
    path: Path
    alpha_deg: float
    mach: float
    pressure: float | None
    temperature: float | None
    line: int

    @property
    def exports(self) -> list[Path]:
        """The export file, or the files of the case's folder (hidden files left out), sorted."""
        if self.path.is_dir():
            return sorted(
                p for p in self.path.iterdir() if p.is_file() and not p.name.startswith(".")
            )
        return [self.path]


def case_id(file: str) -> str:
    """The case's name in the workflow: its file path with ``/`` written as ``__``."""
    return file.strip("/").replace("/", "__")


def read_manifest(path: str | Path) -> list[Case]:
    """Every case of the manifest at `path`, in file order; raises :class:`ManifestError`."""
    path = Path(path)
    if not path.is_file():
        raise ManifestError(
            "the manifest does not exist; create it (columns file, alpha_deg, mach) or set "
            "exports.manifest in config.yaml",
            path,
        )
    with path.open(newline="", encoding="utf-8-sig") as handle:
        reader = csv.DictReader(handle)
        _check_columns(reader.fieldnames, path)
        cases = [_case(row, path, reader.line_num) for row in reader]
    if not cases:
        raise ManifestError("the manifest lists no cases", path)
    _check_unique(cases, path)
    return cases


def _check_columns(fieldnames: list[str] | None, path: Path) -> None:
    columns = [name.strip() for name in fieldnames or []]
    missing = [c for c in REQUIRED_COLUMNS if c not in columns]
    unknown = [c for c in columns if c not in REQUIRED_COLUMNS + OPTIONAL_COLUMNS]
    if missing or unknown:
        raise ManifestError(
            f"header has missing columns {missing} and unknown columns {unknown}; the columns are "
            f"{', '.join(REQUIRED_COLUMNS)} and optionally {', '.join(OPTIONAL_COLUMNS)}",
            path,
            1,
        )


def _case(row: dict[str, str | None], path: Path, line: int) -> Case:
    row = {(k or "").strip(): (v or "").strip() for k, v in row.items()}
    file = row["file"]
    if not file:
        raise ManifestError("the 'file' column is empty", path, line)
    mach = _number(row, "mach", path, line)
    if not 0 < mach < 1:
        raise ManifestError(f"mach = {mach} is outside (0, 1): the model is subsonic", path, line)
    export = path.parent / file
    if not export.exists():
        raise ManifestError(
            f"file {file!r} does not exist (looked for {export}); fix the path or add the export",
            path,
            line,
        )
    optional = {
        name: (_number(row, name, path, line) if row.get(name) else None)
        for name in OPTIONAL_COLUMNS
    }
    for name, value in optional.items():
        if value is not None and value <= 0:
            raise ManifestError(f"{name} = {value} must be positive", path, line)
    return Case(
        id=case_id(file),
        file=file,
        path=export,
        alpha_deg=_number(row, "alpha_deg", path, line),
        mach=mach,
        pressure=optional["pressure_pa"],
        temperature=optional["temperature_k"],
        line=line,
    )


def _number(row: dict[str, str], column: str, path: Path, line: int) -> float:
    text = row.get(column, "")
    try:
        value = float(text)
    except ValueError:
        value = math.nan
    if not math.isfinite(value):
        raise ManifestError(f"{column} = {text!r} is not a finite number", path, line)
    return value


def _check_unique(cases: list[Case], path: Path) -> None:
    seen_files: dict[str, Case] = {}
    seen_states: dict[tuple[float, float, float | None, float | None], Case] = {}
    for case in cases:
        for seen, key, what in (
            (seen_files, case.id, f"file {case.file!r}"),
            (
                seen_states,
                (case.alpha_deg, case.mach, case.pressure, case.temperature),
                f"the state alpha_deg={case.alpha_deg:g}, mach={case.mach:g}",
            ),
        ):
            if key in seen:
                raise ManifestError(
                    f"{what} is listed twice (also on line {seen[key].line}); "
                    "keep one row per case",
                    path,
                    case.line,
                )
            seen[key] = case

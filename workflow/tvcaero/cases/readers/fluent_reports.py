"""Read the report files Fluent writes for its report definitions (``*.out``).

Layout (shared/fluent-samples/FORMATS.md, section 2): a quoted title line (often not the file
name), a quoted header line (``"Iteration" "cd-1 etc.."``), a parenthesised list of the column
names, then one row of numbers per iteration or time step. Steady files index by
``Iteration``, transient ones by ``Time Step`` with ``flow-time`` as a column; per-zone
columns are named ``name(zone)``. Legacy force-monitor histories (``cd-1-history``) have no
parenthesised line: their columns are the quoted header. A restart goes back in the index: the
rows it writes replace every earlier row from its first step on. Columns are addressed by name,
never by position.
"""

from __future__ import annotations

import functools
import logging
import math
import re
from collections.abc import Sequence
from dataclasses import dataclass
from fnmatch import fnmatchcase
from pathlib import Path
from typing import TYPE_CHECKING

import numpy as np

from tvcaero.cases.readers.record import History, Readings
from tvcaero.cases.readers.text import NUMBER, NUMBER_TEXT, decode
from tvcaero.errors import FluentParseError, ReductionError

if TYPE_CHECKING:
    from tvcaero.settings.config import FluentReference, ReductionSettings, ReportDefinition

log = logging.getLogger(__name__)

_QUOTED = re.compile(r'"([^"]*)"')
_ZONE_COLUMN = re.compile(r"^(?P<name>.+)\((?P<zone>[^()]*)\)$")


@dataclass(frozen=True)
class ReportFile:
    """The rows of one report file, restarts resolved (each index once, the later row kept),
    sorted by the index (iteration or time step)."""

    path: str
    title: str
    index_name: str
    columns: tuple[str, ...]
    index: np.ndarray
    values: np.ndarray  # shape (len(index), len(columns))
    column_line: int = 3  # the 1-based line that names the columns

    def series(self, name: str) -> np.ndarray | None:
        """The values of report definition `name`: its column, or the sum of its per-zone
        columns ``name(zone)``; None if the file has neither."""
        if name in self.columns:
            return self.values[:, self.columns.index(name)]
        zones = [i for i, c in enumerate(self.columns) if _zone_base(c) == name]
        return self.values[:, zones].sum(axis=1) if zones else None

    def definitions(self) -> set[str]:
        """Every report definition the file holds (per-zone columns under their base name)."""
        return {_zone_base(c) or c for c in self.columns if c != "flow-time"}


def _zone_base(column: str) -> str | None:
    match = _ZONE_COLUMN.match(column)
    return match.group("name") if match else None


_REPORT_FILE_START = re.compile(
    r"\ufeff*(?:#[^\r\n]*(?:\r\n|\r|\n))*"  # comment lines (_without_comments)
    r'[^\S\r\n]*"[^\r\n]*(?:(?:\r\n|\r|\n)[^\S\r\n]*"|"\s*\Z)'
)


def is_report_file(text: str) -> bool:
    """Whether `text` starts like a report file (after any ``#`` comment lines): a quoted title
    line, then a quoted header; or is only a quoted title line (a report file cut after it:
    parsing says so)."""
    return _REPORT_FILE_START.match(text) is not None


def parse_report_file(text: str, path: str = "<text>") -> ReportFile:
    """The report file in `text`; `path` names it in errors (:class:`FluentParseError`)."""
    body = text.removeprefix("\ufeff")
    if "\r" in body:
        body = body.replace("\r\n", "\n").replace("\r", "\n")
    body, skipped = _without_comments(body)
    head = body.split("\n", 3)  # title, header, the column list (or a row), the rest
    if head[-1] == "":
        head.pop()  # the final newline ends the last line; it starts no new one
    if len(head) < 2:
        raise FluentParseError(
            f"too short for a report file: it {'ends after its title line' if head else 'is empty'}"
            "; a report file has a title, a quoted header and rows of values, so it is cut or "
            "Fluent stopped before writing them: write it again",
            path,
            skipped + 1,
        )
    title = _quoted(head[0], path, skipped + 1)
    header = _quoted_all(head[1], path, skipped + 2)
    if len(head) > 2 and head[2].lstrip().startswith("("):
        inner = head[2].strip()
        if not inner.endswith(")"):
            raise FluentParseError("the column list does not end with ')'", path, skipped + 3)
        names = _quoted_all(inner[1:-1], path, skipped + 3)
        first_row = 3
    else:  # legacy monitor history: the quoted header names the columns
        names = header
        first_row = 2
    if len(names) < 1:
        raise FluentParseError("the report file names no columns", path, skipped + first_row)
    table = _rows("\n".join(head[first_row:]), skipped + first_row, len(names), path)
    if not len(table):
        raise FluentParseError(
            "the report file has only its header, no rows of values: Fluent had written no "
            "iteration or time step into it (the run stopped first, or the file was cut); export "
            "it after the run has iterated",
            path,
            skipped + first_row + 1,
        )
    index = table[:, 0]
    keep = _after_restarts(index)
    columns = tuple(names[1:])
    line = skipped + first_row
    return ReportFile(path, title, names[0], columns, index[keep], table[keep, 1:], line)


def _without_comments(body: str) -> tuple[str, int]:
    """`body` (LF line ends) without its leading comment lines, those starting with ``#``, and
    their count. Fluent writes none; the bundled example starts every file with one
    (:data:`tvcaero.cases.readers.dispatch.RECONSTRUCTED_MARK`), and a user may note a file's origin
    so."""
    skipped = 0
    while body.startswith("#"):
        body = body.partition("\n")[2]
        skipped += 1
    return body, skipped


def _after_restarts(index: np.ndarray) -> np.ndarray:
    """Mask of the rows that survive the restarts. A row whose step is not after the previous
    one starts a restart from that step, which replaces every earlier row from that step on
    (also the abandoned run's tail beyond where the restart stopped); so a row survives exactly
    when every later row has a larger step."""
    later_minimum = np.minimum.accumulate(index[::-1])[::-1]
    return index < np.append(later_minimum[1:], np.inf)


def read_report_file(path: str | Path) -> ReportFile:
    return parse_report_file(decode(Path(path).read_bytes(), str(path)), str(path))


@functools.cache
def _block_of_rows(width: int) -> re.Pattern:
    """A whole data block of rows of `width` numbers each (blank lines allowed)."""
    row = rf"[ \t]*(?:{NUMBER_TEXT}(?:[ \t]+{NUMBER_TEXT}){{{width - 1}}}[ \t]*)?"
    return re.compile(rf"{row}(?:\n{row})*")


def _rows(block: str, start: int, width: int, path: str) -> np.ndarray:
    """The rows of numbers of `block` (the file from line `start` + 1 on, LF line ends), shape
    (rows, `width`). A block that is all numbers, as Fluent writes it, is converted at once;
    otherwise its rows are read one by one to name the first bad line."""
    if _block_of_rows(width).fullmatch(block):
        table = np.array(block.split(), dtype=float).reshape(-1, width)
        if np.isfinite(table).all():
            return table
    rows = _checked_rows(block.split("\n"), start, width, path)
    return np.array(rows, dtype=float).reshape(-1, width)


def _checked_rows(lines: list[str], start: int, width: int, path: str) -> list[float]:
    rows = []
    for number, line in enumerate(lines, start=start + 1):
        tokens = line.split()
        if not tokens:
            continue
        if len(tokens) != width:
            raise FluentParseError(
                f"row has {len(tokens)} values, expected {width} (one per column); the file is "
                "cut or altered",
                path,
                number,
            )
        bad = [token for token in tokens if not NUMBER.match(token)]
        if bad:
            diverged = bad[0].lower().lstrip("+-") in ("nan", "inf", "infinity")
            what = "non-finite value (the solution diverged)" if diverged else "not a number"
            raise FluentParseError(f"{what} {bad[0]!r} in {line.strip()!r}", path, number)
        numbers = [float(token) for token in tokens]
        if not all(map(math.isfinite, numbers)):
            raise FluentParseError(
                f"non-finite value in {line.strip()!r}: the solution diverged", path, number
            )
        rows.extend(numbers)
    return rows


def _quoted(line: str, path: str, number: int) -> str:
    names = _quoted_all(line, path, number)
    if len(names) != 1:
        raise FluentParseError(f"expected one quoted title, found {line.strip()!r}", path, number)
    return names[0]


def _quoted_all(line: str, path: str, number: int) -> list[str]:
    names = _QUOTED.findall(line)
    if _QUOTED.sub("", line).strip():
        raise FluentParseError(f"unexpected text outside quotes in {line.strip()!r}", path, number)
    return names


# --- the reader of the case record (tvcaero.cases.readers) --------------------------------------

NAME = "Fluent report files"
LOOKS_FOR = "no quoted title line followed by a quoted header line"
recognises = is_report_file


def claims(path: str, settings: ReductionSettings) -> bool:
    """Whether the file at `path` is named as a report file (``exports.report_files.pattern``):
    it is read as one, whatever it holds, and a report file not so named is refused."""
    return fnmatchcase(Path(path).name, settings.report_files_pattern)


def refuse_unclaimed(path: str, settings: ReductionSettings) -> ReductionError:
    """The error for a report file whose name does not match the pattern."""
    return ReductionError(
        f"{path}: a Fluent report file whose name does not match "
        f"exports.report_files.pattern {settings.report_files_pattern!r}, so it is not read; "
        "rename it to match if it belongs to the case, or move it out of the case's folder"
    )


def read(files: Sequence[tuple[str, str]], settings: ReductionSettings, case: str) -> Readings:
    """The histories [N, N·m] of every report definition the config names, from a case's report
    files ((path, text) each); a named definition in none of them is an error."""
    definitions = settings.report_definitions
    found: dict[str, History] = {}
    reports = [parse_report_file(text, path) for path, text in files]
    log.info("%s: %d report files", case, len(reports))
    for report in reports:
        unknown = sorted(report.definitions() - set(definitions))
        if unknown:
            log.info("%s: columns not in report_definitions, ignored: %s", report.path, unknown)
        for name in sorted(set(definitions) & report.definitions()):
            values = _dimensional(report.series(name), definitions[name], settings.fluent_reference)
            found[name] = History(
                name, definitions[name], report.index, values, report.path, report.column_line
            )
    missing = sorted(set(definitions) - set(found)) if reports else []
    if missing:
        raise ReductionError(
            f"case {case}: report definitions {missing} are in config.yaml but in none of the "
            f"case's report files ({', '.join(r.path for r in reports)}); remove them from "
            "report_definitions or export them"
        )
    return Readings(histories=tuple(found.values()))


def _dimensional(
    values: np.ndarray, definition: ReportDefinition, reference: FluentReference | None
) -> np.ndarray:
    """A column in N or N·m: a coefficient times Fluent's ½·ρ·V²·S (and its reference length
    for a moment), the values Fluent divided it by (its Report > Reference Values)."""
    if not definition.coefficient:
        return values
    assert reference is not None  # config: coefficients need fluent_reference_values
    return values * reference.force * (reference.length if definition.kind == "moment" else 1)

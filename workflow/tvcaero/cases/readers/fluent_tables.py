"""Read the force and moment tables Ansys Fluent prints (Reports > Forces, ``/report/forces``).

The text may come from a report file written by Fluent, from a transcript, or from console
output pasted into a file: any number of tables, other text between them (GUI journal lines,
``>`` prompt echoes, centre-of-pressure and surface-integral tables, notes), and LF, CRLF or
mixed line endings. Two table shapes are read (shared/fluent-samples/FORMATS.md, section 1):

* the scalar form, ``Forces - Direction Vector (x y z)`` and
  ``Moments - Moment Center (x y z) Moment Axis (x y z)``, one number per cell;
* the global vector form, ``Forces`` and ``Moments - Moment Center (x y z)``, one ``(x y z)``
  triple per cell. Cells overflow their fixed width, so rows are tokenised on the
  parentheses, never sliced by column.

Only the Total column of the Net row is kept, converted to SI with the table's unit label
(``Forces (n)``, ``Moments (n-m)``, ``Forces [N]``, …). The Coefficients columns are never used:
Fluent computes them with its own reference values, often its defaults (area 1 m², density
1.225 kg/m³, velocity 1 m/s). This module only reads text; it does no physics.
"""

from __future__ import annotations

import logging
import math
import re
from collections.abc import Sequence
from dataclasses import dataclass, replace
from pathlib import Path
from typing import TYPE_CHECKING, Literal

from tvcaero.cases.readers.record import CONSISTENCY_TOLERANCE, Load, Readings, Vector
from tvcaero.cases.readers.text import NUMBER, NUMBER_TEXT, decode
from tvcaero.errors import FluentParseError
from tvcaero.settings.units import fluent_label_units

if TYPE_CHECKING:
    from tvcaero.settings.config import ReductionSettings

log = logging.getLogger(__name__)

_TRIPLE = r"\(([^()]*)\)"
_TITLES = (
    ("force", "vector", re.compile(r"^Forces$")),
    ("force", "scalar", re.compile(rf"^Forces - Direction Vector {_TRIPLE}$")),
    ("moment", "vector", re.compile(rf"^Moments - Moment Center {_TRIPLE}$")),
    ("moment", "scalar", re.compile(rf"^Moments - Moment Center {_TRIPLE} Moment Axis {_TRIPLE}$")),
)
_REPORT_TITLE = '"Force Report"'  # the first line of a report file Fluent writes
_UNIT_HEADER = re.compile(r"^\s+(Forces|Moments)\s*[(\[]([^()\[\]]*)[)\]]\s+Coefficients$")
_COLUMN_HEADER = re.compile(r"^Zone\s+Pressure\s+Viscous\s+Total\s+Pressure\s+Viscous\s+Total$")
_RULE = re.compile(r"^-{25}(?: -+)+$")
_CELLS_PER_ROW = 6
_TRIPLE_TEXT = rf"{NUMBER_TEXT}\s+{NUMBER_TEXT}\s+{NUMBER_TEXT}"  # inside "(x y z)"
#: A well-formed zone row, checked in one match (the cells of zone rows are not used): the
#: zone name up to the first space, then six numbers or six ``(x y z)`` triples.
_WELL_FORMED_ROW = {
    "scalar": re.compile(rf"[^ ]* \s*{NUMBER_TEXT}(?:\s+{NUMBER_TEXT}){{5}}\s*"),
    "vector": re.compile(rf"[^ ]* \s*(?:\(\s*{_TRIPLE_TEXT}\s*\)\s*){{6}}"),
}
_TOTAL_COLUMN = 2  # Pressure, Viscous, Total (dimensional), then the three coefficients


@dataclass(frozen=True)
class Block:
    """One force or moment table: the Total of its Net row, in SI units.

    `total` has one component for a scalar table (the force along `direction`, or the moment
    about `axis`) and three for a vector table. `center` is the moment centre in m; `line`
    is the 1-based line of the table's title in `path`. `report` is the line of the
    ``"Force Report"`` title the table follows (Fluent starts every report file it writes with
    one), None in a transcript or pasted console text, which have none.
    """

    kind: Literal["force", "moment"]
    form: Literal["scalar", "vector"]
    total: tuple[float, ...]
    direction: Vector | None
    center: Vector | None
    unit_label: str
    path: str
    line: int
    report: int | None = None

    @property
    def where(self) -> str:
        return f"{self.path}, line {self.line}"

    @property
    def load(self) -> Load:
        """The table's Net total as a load of the case record."""
        return Load(
            self.kind, self.form, self.total, self.direction, self.center, self.path, self.line
        )


def read_blocks(path: str | Path) -> list[Block]:
    """Every force and moment table in the file at `path`, in file order."""
    return parse_blocks(decode(Path(path).read_bytes(), str(path)), str(path))


def parse_blocks(text: str, path: str = "<text>") -> list[Block]:
    """Every force and moment table in `text`; `path` names the source in errors."""
    lines = [line.rstrip() for line in re.split(r"\r\n|\r|\n", text.removeprefix("\ufeff"))]
    if lines[-1] == "":
        lines.pop()  # the final newline ends the last line; it starts no new one
    blocks = []
    index = 0
    report = None
    last = max((i for i, line in enumerate(lines) if line.strip()), default=0)
    while index < len(lines):
        title = _match_title(lines[index])
        if title is None:
            if lines[index].endswith(_REPORT_TITLE) and lines[index].strip() == _REPORT_TITLE:
                report = index + 1
            index += 1
            continue
        block, index = _parse_table(lines, index, title, path, last)
        blocks.append(replace(block, report=report))
    return blocks


def _match_title(line: str) -> tuple[str, str, re.Match[str]] | None:
    if not line.startswith(("Forces", "Moments")):  # most lines: skip the four patterns
        return None
    for kind, form, pattern in _TITLES:
        match = pattern.match(line)
        if match:
            return kind, form, match
    return None


def _parse_table(
    lines: list[str], start: int, title: tuple[str, str, re.Match[str]], path: str, last: int
) -> tuple[Block, int]:
    """Parse the table whose title is at `start`; return it and the index after its Net row.

    `last` is the index of the file's last non-blank line, to tell a cut file in errors.
    """
    kind, form, match = title

    def fail(message: str, index: int, missing: bool = False) -> FluentParseError:
        """The error at line `index`; `missing`: a part of the table is absent there."""
        if missing and index >= last and "truncated" not in message:
            message += "; the file ends here, so it is probably truncated (write or copy it again)"
        return FluentParseError(message, path, index + 1)

    unit_label, force_scale, length_scale = _unit_header(lines, start, kind, fail)
    net_index = _net_row_index(lines, start + 2, form, fail)
    _, cells = _parse_row(lines[net_index], form, lambda m: fail(m, net_index))
    scale = force_scale * (length_scale if kind == "moment" else 1.0)
    total = tuple(value * scale for value in cells[_TOTAL_COLUMN])
    if not all(map(math.isfinite, total)):
        raise fail(
            f"the Net total {cells[_TOTAL_COLUMN]} is not finite in SI units (overflow)", net_index
        )
    groups = match.groups()
    title_vector = lambda text: _parse_triple(text, lambda m: fail(m, start))  # noqa: E731
    if kind == "force":
        direction = title_vector(groups[0]) if form == "scalar" else None
        center = None
    else:
        center = tuple(c * length_scale for c in title_vector(groups[0]))
        direction = title_vector(groups[1]) if form == "scalar" else None
    block = Block(kind, form, total, direction, center, unit_label, path, start + 1)
    return block, net_index + 1


def _unit_header(lines: list[str], start: int, kind: str, fail) -> tuple[str, float, float]:
    """The unit label of the table titled at `start` (the next line) and its force and length
    scales to SI."""
    header_index = start + 1
    header = _UNIT_HEADER.match(lines[header_index]) if header_index < len(lines) else None
    expected_word = "Forces" if kind == "force" else "Moments"
    if header is None or header.group(1) != expected_word:
        raise fail(
            f"the table titled {lines[start]!r} has no '{expected_word} (unit) … Coefficients' "
            "header on the next line; the table is cut or altered. Write the report again "
            "from Fluent (Reports > Forces > Write).",
            min(header_index, len(lines) - 1),
            missing=True,
        )
    unit_label = header.group(2).strip()
    try:
        force_scale, length_scale = fluent_label_units(unit_label)
    except ValueError as e:
        raise fail(f"cannot read the unit label of this table: {e}", header_index) from e
    if (kind == "moment") != (unit_label.count("-") == 1):
        raise fail(
            f"unit label {unit_label!r} does not fit a {kind} table "
            f"(expected {'force-length, like n-m' if kind == 'moment' else 'a force, like n'})",
            header_index,
        )
    return unit_label, force_scale, length_scale


def _net_row_index(lines: list[str], columns_index: int, form: str, fail) -> int:
    """The index of the Net row of the table whose column header is at `columns_index`, its
    zone rows checked on the way (their cells are not used)."""
    if columns_index >= len(lines) or not _COLUMN_HEADER.match(lines[columns_index]):
        raise fail(
            "expected the column header 'Zone  Pressure  Viscous  Total  Pressure  Viscous  "
            "Total'; the table is cut or altered",
            min(columns_index, len(lines) - 1),
            missing=True,
        )
    index = columns_index + 1
    while index < len(lines) and not _RULE.match(lines[index]):
        if not lines[index].strip() or _match_title(lines[index]):
            raise fail(
                "the table ends before its '-----' rule and 'Net' row: the table is truncated",
                index,
            )
        if not _WELL_FORMED_ROW[form].fullmatch(lines[index]):
            _parse_row(lines[index], form, lambda m, i=index: fail(m, i))  # says what is wrong
        index += 1
    if index >= len(lines):
        raise fail(
            "the file ends before the table's '-----' rule and 'Net' row: truncated", index - 1
        )
    net_index = index + 1
    if net_index >= len(lines) or not lines[net_index].startswith("Net "):
        raise fail(
            "the table has no 'Net' row after its '-----' rule",
            min(net_index, len(lines) - 1),
            missing=True,
        )
    return net_index


def _parse_row(line: str, form: str, fail) -> tuple[str, list[tuple[float, ...]]]:
    """Split a zone or Net row into its name and six cells (numbers or triples)."""
    name, _, rest = line.partition(" ")
    if form == "scalar":
        cells = [(_parse_number(token, fail),) for token in rest.split()]
    else:
        if re.sub(_TRIPLE, " ", rest).strip():
            raise fail(f"row {name!r} has text outside its '(x y z)' cells")
        cells = [_parse_triple(inner, fail) for inner in re.findall(_TRIPLE, rest)]
    if len(cells) != _CELLS_PER_ROW:
        raise fail(
            f"row {name!r} has {len(cells)} cells, expected {_CELLS_PER_ROW} "
            "(Pressure, Viscous, Total, then three coefficients): the row is cut or altered"
        )
    return name, cells


def _parse_triple(text: str, fail) -> Vector:
    tokens = text.split()
    if len(tokens) != 3:
        raise fail(f"expected three components in '({text})'")
    x, y, z = (_parse_number(token, fail) for token in tokens)
    return x, y, z


def _parse_number(token: str, fail) -> float:
    value = float(token) if NUMBER.match(token) else math.nan
    if not math.isfinite(value):
        raise fail(
            f"{token!r} is not a finite number; the solution diverged or the export is broken"
        )
    return value


def latest_tables(blocks: list[Block]) -> list[Block]:
    """The last table of each kind (force or moment, form, direction or axis, centre).

    A transcript prints a table each time the user asked for it during the run; the last one
    belongs to the final solution. Earlier ones would otherwise disagree with it. A report file
    Fluent writes holds one solution, so two written reports in one file (each starts with a
    ``"Force Report"`` title) whose tables of one kind differ are two solutions, such as two
    cases' exports concatenated: refused (:class:`FluentParseError`), never resolved by order.
    """
    latest: dict[tuple, Block] = {}
    for block in blocks:
        key = (block.kind, block.form, block.direction, block.center)
        earlier = latest.get(key)
        if earlier is not None and earlier.path == block.path:
            _check_one_solution(earlier, block)
        latest[key] = block
    return sorted(latest.values(), key=lambda b: (b.path, b.line))


def _check_one_solution(earlier: Block, later: Block) -> None:
    """Refuse two tables of one kind in one file from two written reports that differ."""
    if earlier.report == later.report:
        return  # one transcript (a history: the last is kept) or one report
    difference = max(abs(b - a) for a, b in zip(earlier.total, later.total, strict=True))
    if difference <= CONSISTENCY_TOLERANCE * max(map(abs, (*earlier.total, *later.total))):
        return  # the same solution written twice (e.g. Fluent's FX and FY files concatenated)
    raise FluentParseError(
        f"the {later.load.what} at line {later.line} differs from the one at line "
        f"{earlier.line} (Net totals {list(later.total)} and {list(earlier.total)}, SI units), "
        f'and the "Force Report" title at line {later.report} starts a second report Fluent '
        "wrote: the file is two exports of two solutions concatenated, probably of two cases. "
        "Give each case its own file, or keep only the last report if they are the history of "
        "one run",
        later.path,
    )


# --- the reader of the case record (tvcaero.cases.readers) --------------------------------------

NAME = "Fluent force tables"
LOOKS_FOR = "no force table or moment table title ('Forces', 'Moments - Moment Center …')"
_TITLE_LINE = re.compile(r"^(?:Forces|Moments)[^\r\n]*", re.MULTILINE)


def recognises(text: str) -> bool:
    """Whether a line of `text` is a force or moment table's title."""
    lines = _TITLE_LINE.finditer(text.removeprefix("\ufeff"))
    return any(_match_title(line.group().rstrip()) for line in lines)


def read(files: Sequence[tuple[str, str]], settings: ReductionSettings, case: str) -> Readings:
    """The loads of a case's table files ((path, text) each): the last table of each kind."""
    blocks = [block for path, text in files for block in parse_blocks(text, path)]
    tables = latest_tables(blocks)
    log.info(
        "%s: %d tables (%d after keeping the last of each kind)", case, len(blocks), len(tables)
    )
    return Readings(loads=tuple(block.load for block in tables))

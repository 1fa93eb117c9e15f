"""The grammar of the files OpenFOAM's ``forces`` and ``forceCoeffs`` function objects write.

Layouts (shared/cfd-samples/FORMATS.md, sections A–H), told apart by the file's own header,
never by a dictionary's version banner (copied templates, often wrong):

* A  foam-extend ``# Time<TAB>forces(pressure, viscous) moment(pressure, viscous)``;
* B  classic ``forces.dat``: ``# Forces``, ``# CofR``, ``forces(pressure viscous porous)
  moment(...)`` (singular ``moment``);
* C  Foundation v10+ ``forces(pressure viscous[ porous])<TAB>moments(...)``;
* D  classic ``forceCoeffs.dat``: ``# Force coefficients``, ``liftDir`` first, ``Cm Cd Cl``;
* E  ESI v1906–v2106 ``coefficient.dat``: ``dragDir`` first, ``Cd Cs Cl CmRoll CmPitch …``;
* F  ESI v2112+ ``coefficient.dat``: ``# Force and moment coefficients``, alphabetical columns;
* G  ESI ``force.dat``/``moment.dat``: ``total_x total_y total_z`` (space-separated rows);
* H  ESI v1612–v1812 (from source, no sample): ``(total_x total_y total_z)``, parenthesised.

A row is the time, then numbers; parentheses only group them (A, B, C, H), so they are read
as separators. Columns are addressed by name, never by position (F reorders them).
"""

from __future__ import annotations

import functools
import math
import re
from dataclasses import dataclass

import numpy as np

from tvcaero.cases.readers.text import NUMBER, NUMBER_TEXT
from tvcaero.errors import OpenFOAMParseError

#: Every layout read, with what its header looks like (the unknown-layout message lists them).
LAYOUTS = {
    "A": "foam-extend forces.dat: '# Time<TAB>forces(pressure, viscous) moment(pressure, viscous)'",
    "B": "classic forces.dat: '# Forces', '# CofR', 'forces(pressure viscous porous) moment(...)'",
    "C": "Foundation v10+ forces.dat: 'forces(pressure viscous)<TAB>moments(pressure viscous)'",
    "D": "classic forceCoeffs.dat: '# Force coefficients', liftDir first, 'Cm Cd Cl Cl(f) Cl(r)'",
    "E": "ESI v2006 coefficient.dat: '# Force coefficients', dragDir first, 'Cd Cs Cl CmRoll ...'",
    "F": "ESI v2112+ coefficient.dat: '# Force and moment coefficients', alphabetical columns",
    "G": "ESI force.dat/moment.dat: '# Force'/'# Moment', 'total_x total_y total_z'",
    "H": "ESI v1612-v1812 force.dat/moment.dat: '(total_x total_y total_z)'",
}
#: The coefficient columns each coefficient layout must have.
_NEEDED = {"D": ("Cm", "Cd", "Cl"), "H": ("Cm", "Cd", "Cl")}
_NEEDED_ESI = ("Cd", "Cs", "Cl", "CmRoll", "CmPitch", "CmYaw")
_GROUPS = re.compile(r"forces\((?P<types>[^()]*)\)\s*(?P<moment>moments?)\((?P<mtypes>[^()]*)\)")
_ENTRY = re.compile(r"#\s*(?P<key>\w+)\s*:\s*(?P<value>.*?)\s*$")
_PARENTHESES = str.maketrans("()", "  ")


@dataclass(frozen=True)
class FoamFile:
    """One function-object file: its `layout` (a key of :data:`LAYOUTS`), the header's
    ``# key : value`` entries (`header`: vectors as 3-tuples, scalars as floats), the rows'
    times and, by name, the series they hold: ``Fx Fy Fz`` [N] and/or ``Mx My Mz`` [N·m]
    (totals over pressure, viscous and porous parts) for forces, the coefficient columns
    (``Cd``, ``Cl``, ``CmPitch`` …) for coefficients. `column_line` is the 1-based line naming
    the columns, `first_line` that of the first row."""

    path: str
    layout: str
    header: dict[str, float | tuple[float, float, float]]
    time: np.ndarray
    series: dict[str, np.ndarray]
    column_line: int
    first_line: int

    @property
    def coefficients(self) -> bool:
        return self.layout in ("D", "E", "F") or (self.layout == "H" and "Cd" in self.series)

    def line_of(self, row: int) -> int:
        """The 1-based line of data row `row` (0-based; the rows have no blank lines)."""
        return self.first_line + row


def looks_like(text: str) -> bool:
    """Whether `text` starts like a ``forces``/``forceCoeffs`` file (a cheap first look)."""
    first = text[:200].lstrip("\ufeff")
    return first.startswith(("# Force", "# Moment", "# Time\tforces(", "# Time forces("))


def parse_foam_file(text: str, path: str = "<text>") -> FoamFile:
    """The file in `text` (`path` names it in :class:`OpenFOAMParseError`)."""
    lines = text.removeprefix("\ufeff").replace("\r\n", "\n").split("\n")
    count = next((i for i, line in enumerate(lines) if not line.startswith("#")), len(lines))
    head = lines[:count]
    if not head:
        raise _unknown(path, "it has no '#' header line")
    column_line = count  # 1-based: the last header line names the columns
    columns = head[-1]
    header = _entries(head, path)
    layout = _layout(head, path)
    body = "\n".join(lines[count:])
    names, width = _columns(layout, columns, path, column_line)
    table = _rows(body, count, width + 1, path)
    if not len(table):
        raise OpenFOAMParseError(
            "the file has only its header, no rows: the run stopped before the function "
            "object wrote a time step; list the file after the run has written some",
            path,
            count + 1,
        )
    time = table[:, 0]
    _check_increasing(time, path, count + 1)
    return FoamFile(
        path,
        layout,
        header,
        time,
        _series(layout, names, table[:, 1:], "M" if head[0].startswith("# Moment") else "F"),
        column_line,
        count + 1,
    )


def _layout(head: list[str], path: str) -> str:
    """The layout of a file whose header lines are `head` (FORMATS.md, quick signatures)."""
    title, columns = head[0].rstrip(), head[-1]
    groups = _GROUPS.search(columns)
    keys = [m.group("key") for m in map(_ENTRY.match, head[1:]) if m]
    if columns.startswith("# Time") and groups:
        if "," in groups.group("types"):
            return "A"
        return "B" if groups.group("moment") == "moment" else "C"
    if title in ("# Force", "# Moment") and "total_x" in columns:
        return "H" if "(total_x" in columns else "G"
    if title == "# Force and moment coefficients":
        return "F"
    if title == "# Force coefficients" and keys:
        if keys[0] == "liftDir":
            return "H" if any(line.strip() == "#" for line in head) else "D"
        if keys[0] == "dragDir":
            return "E"
    raise _unknown(path, f"its header starts {title!r} and names the columns {columns.strip()!r}")


def _unknown(path: str, what: str) -> OpenFOAMParseError:
    known = "; ".join(f"{k}: {v}" for k, v in LAYOUTS.items())
    return OpenFOAMParseError(
        f"not a layout of OpenFOAM's forces or forceCoeffs output: {what}. The layouts read "
        f"are {known}. List the function object's .dat file as OpenFOAM wrote it",
        path,
        1,
    )


def _entries(head: list[str], path: str) -> dict[str, float | tuple[float, float, float]]:
    """The ``# key : value`` lines of the header: numbers or ``(x y z)`` vectors."""
    entries: dict[str, float | tuple[float, float, float]] = {}
    for number, line in enumerate(head, start=1):
        match = _ENTRY.match(line)
        if not match:
            continue
        value = match.group("value")
        tokens = value.translate(_PARENTHESES).split()
        if not tokens or not all(NUMBER.match(t) for t in tokens) or len(tokens) not in (1, 3):
            raise OpenFOAMParseError(
                f"header entry {match.group('key')!r} is {value!r}, not a number or a vector "
                "(x y z); the header is cut or altered",
                path,
                number,
            )
        numbers = tuple(float(t) for t in tokens)
        entries[match.group("key")] = numbers[0] if len(numbers) == 1 else numbers  # type: ignore[assignment]
    return entries


def _columns(layout: str, line: str, path: str, number: int) -> tuple[list[str], int]:
    """The value columns' names of the column line (without Time) and how many numbers a row
    holds after its time."""
    if layout in "ABC":
        groups = _GROUPS.search(line)
        assert groups is not None
        types = groups.group("types").replace(",", " ").split()
        names = [f"{q}_{t}_{c}" for q in ("F", "M") for t in types for c in "xyz"]
        return names, len(names)
    names = line.removeprefix("#").split()[1:]  # Cl(f) is a name; (total_x ...) a group
    if "(total_x" in line:
        names = " ".join(names).translate(_PARENTHESES).split()
    needed = _NEEDED.get(layout, ("total_x", "total_y", "total_z"))
    if layout in "EF" or (layout == "H" and "Cd" in names):
        needed = _NEEDED_ESI if layout in "EF" else needed
    missing = [n for n in needed if n not in names]
    if missing or len(set(names)) != len(names):
        raise OpenFOAMParseError(
            f"the column line names {names}: missing {missing} or a column twice (layout "
            f"{layout}, {LAYOUTS[layout]}); the header is cut or altered",
            path,
            number,
        )
    return names, len(names)


def _series(
    layout: str, names: list[str], values: np.ndarray, quantity: str
) -> dict[str, np.ndarray]:
    """The named series of a table: the forces' and moments' totals (`quantity` ``F`` or ``M``
    for a file of one of them), or the coefficient columns."""
    columns = {name: values[:, i] for i, name in enumerate(names)}
    if layout in "ABC":
        return {
            f"{q}{c}": sum(v for n, v in columns.items() if n[0] == q and n.endswith(c))
            for q in "FM"
            for c in "xyz"
        }  # type: ignore[misc]
    if "total_x" in columns:
        return {f"{quantity}{c}": columns[f"total_{c}"] for c in "xyz"}
    return columns


@functools.cache
def _block_of_rows(width: int) -> re.Pattern:
    """A whole data block of rows of `width` numbers each (the parentheses made spaces)."""
    row = rf"[ \t]*{NUMBER_TEXT}(?:[ \t]+{NUMBER_TEXT}){{{width - 1}}}[ \t]*"
    return re.compile(rf"(?:{row}\n)*(?:{row})?\n*")


def _rows(body: str, start: int, width: int, path: str) -> np.ndarray:
    """The rows of `body` (the file after its `start` header lines), shape (rows, `width`).
    All numbers, as OpenFOAM writes them: converted at once; else the first bad line named."""
    flat = body.translate(_PARENTHESES)
    if _block_of_rows(width).fullmatch(flat):
        table = np.array(flat.split(), dtype=float).reshape(-1, width)
        if np.isfinite(table).all():
            return table
    for number, line in enumerate(flat.rstrip("\n").split("\n"), start=start + 1):
        problem = _bad_row(line.split(), width)
        if problem:
            raise OpenFOAMParseError(problem, path, number)
    raise AssertionError("a block that does not match has a bad row")  # pragma: no cover


def _bad_row(tokens: list[str], width: int) -> str | None:
    """What is wrong with one row's tokens, or None."""
    if not tokens:
        return "a blank line among the rows: the file is cut or altered"
    if len(tokens) != width:
        return (
            f"the row has {len(tokens)} numbers (with its time), expected {width} as the header "
            "says: the file is cut (a run stopped while writing) or altered; remove the line, "
            "or run the case again"
        )
    bad = next((t for t in tokens if not NUMBER.match(t)), None)
    if bad is not None:
        if bad.lower().lstrip("+-") in ("nan", "inf", "infinity"):
            return f"non-finite value {bad!r}: the solution diverged"
        return f"{bad!r} is not a number"
    if not all(math.isfinite(float(t)) for t in tokens):
        return "non-finite value (the number overflows): the solution diverged"
    return None


def _check_increasing(time: np.ndarray, path: str, first_line: int) -> None:
    """The times of one file increase (a later run writes a new file or time directory)."""
    back = np.flatnonzero(np.diff(time) <= 0)
    if len(back):
        row = int(back[0]) + 1
        raise OpenFOAMParseError(
            f"time {time[row]:g} is not after the row before ({time[row - 1]:g}): OpenFOAM "
            "writes the times of one file in increasing order (a restart writes a new time "
            "directory or a suffixed file), so the file was joined or edited by hand; list "
            "the time directories as OpenFOAM wrote them",
            path,
            first_line + row,
        )

"""Write force and moment tables in the exact layout Fluent prints them.

Used by the bundled example (:mod:`tvcaero.example.table2`) and by the parser's round-trip tests.
The layout is the one measured on the genuine samples (shared/fluent-samples/FORMATS.md,
section 1.0), and a test reproduces the genuine files byte for byte with it: zone field 26
wide; scalar cells 16 wide (the last 15), vector ``(x y z)`` cells 46 wide (the last 45), a
cell too long for its field followed by one space; numbers in ``%.8g``; title vectors in ``%g``.
"""

from __future__ import annotations

from collections.abc import Sequence

Cell = float | Sequence[float]
_ZONE_WIDTH = 26
_WIDTH = {"scalar": 16, "vector": 46}
_COLUMNS = ("Pressure", "Viscous", "Total", "Pressure", "Viscous", "Total")


def force_title(direction: Sequence[float] | None = None) -> str:
    """``Forces`` (global vector table) or ``Forces - Direction Vector (x y z)``."""
    return (
        "Forces" if direction is None else f"Forces - Direction Vector {_title_vector(direction)}"
    )


def moment_title(center: Sequence[float], axis: Sequence[float] | None = None) -> str:
    """``Moments - Moment Center (x y z)``, with `` Moment Axis (x y z)`` for a scalar table."""
    title = f"Moments - Moment Center {_title_vector(center)}"
    return title if axis is None else f"{title} Moment Axis {_title_vector(axis)}"


def format_table(
    title: str,
    unit_label: str,
    rows: Sequence[tuple[str, Sequence[Cell]]],
    brackets: str = "()",
    digits: int = 8,
) -> str:
    """One table: title, unit header, column header, zone rows, rule and the Net row.

    `rows` are (zone name, six cells), the last being ``Net``; a cell is a number (scalar
    table) or three numbers (vector table). `brackets` is ``"()"`` as Fluent 15 prints the unit
    label (``Forces (n)``) or ``"[]"`` as Fluent 2022 does (``Forces [N]``). Numbers are
    ``%.{digits}g``: Fluent's 8, or more where a test or the example needs the values to survive
    the round trip exactly (a cell too long for its field is followed by one space, as Fluent
    writes an overflowing one). The text ends with a newline.
    """
    form = "scalar" if title.startswith("Forces - ") or "Moment Axis" in title else "vector"
    width = _WIDTH[form]
    group = "Forces" if title.startswith("Forces") else "Moments"
    lines = [
        title,
        " " * _ZONE_WIDTH
        + f"{group} {brackets[0]}{unit_label}{brackets[1]}".ljust(3 * width)
        + "Coefficients".ljust(3 * width - 1),
        _join("Zone", _COLUMNS, width),
    ]
    for name, cells in rows:
        if name == "Net":
            lines.append("-" * (_ZONE_WIDTH - 1) + (" " + "-" * (width - 1)) * len(_COLUMNS))
        lines.append(_join(name, [_cell(c, digits) for c in cells], width))
    return "\n".join(lines) + "\n"


def _join(name: str, cells: Sequence[str], width: int) -> str:
    text = name.ljust(_ZONE_WIDTH)
    for index, cell in enumerate(cells):
        if index == len(cells) - 1:
            text += cell.ljust(width - 1)
        else:
            text += cell.ljust(width) if len(cell) < width else cell + " "
    return text


def _cell(cell: Cell, digits: int) -> str:
    if isinstance(cell, int | float):
        return _number(cell, digits)
    return "(" + " ".join(_number(c, digits) for c in cell) + ")"


def _number(value: float, digits: int) -> str:
    return f"{value + 0.0:.{digits}g}"  # + 0.0 prints -0.0 as 0, as Fluent does


def _title_vector(vector: Sequence[float]) -> str:
    return "(" + " ".join("%g" % (v + 0.0) for v in vector) + ")"


def format_report_file(
    title: str,
    index_name: str,
    columns: Sequence[str],
    index: Sequence[float],
    rows: Sequence[Sequence[float]],
    digits: int = 16,
) -> str:
    """A report file as Fluent writes it (FORMATS.md section 2): the quoted title, the quoted
    header (with ``etc..`` when there is more than one column), the parenthesised column list,
    then one row per iteration or time step, numbers in ``%.{digits}g``."""
    names = [index_name, *columns]
    header = f'"{index_name}" "{columns[0]}{" etc.." if len(columns) > 1 else ""}"'
    lines = [f'"{title}"', header, "(" + " ".join(f'"{n}"' for n in names) + ")"]
    for step, row in zip(index, rows, strict=True):
        lines.append(" ".join([f"{step:.16g}", *(f"{v:.{digits}g}" for v in row)]))
    return "\n".join(lines) + "\n"

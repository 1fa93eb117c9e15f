"""Write SU2's ``history.csv`` and ``.cfg`` in the layout SU2 writes them.

Used by the SU2 form of the bundled example (:mod:`tvcaero.example.su2`) and by the parser's
round-trip tests. The layout is the one measured on the genuine samples (FORMATS.md, section I),
and a test reproduces their header and rows byte for byte with it: each field is as wide as
its quoted name, at least 11 characters for an iteration column and 18 for the others; names
are centred (the odd space on the left), values right-aligned in ``%.10g``; no space around the
commas.
"""

from __future__ import annotations

from collections.abc import Mapping, Sequence

import numpy as np

from tvcaero.cases.readers.su2 import ITERATION_COLUMNS


def _width(name: str) -> int:
    return max(len(name) + 2, 11 if name in ITERATION_COLUMNS else 18)


def _centred(name: str) -> str:
    quoted = f'"{name}"'
    pad = _width(name) - len(quoted)
    return " " * (pad - pad // 2) + quoted + " " * (pad // 2)


def format_history(columns: Sequence[str], rows: np.ndarray, newline: str = "\n") -> str:
    """The history text: the header of `columns`, then `rows` (shape (rows, columns)), each
    iteration column as a whole number; `newline` is ``"\\n"`` or ``"\\r\\n"`` (Windows)."""
    widths = [_width(c) for c in columns]
    iteration = [c in ITERATION_COLUMNS for c in columns]
    lines = [",".join(_centred(c) for c in columns)]
    for row in np.asarray(rows, dtype=float):
        cells = [
            (f"{int(v)}" if whole else f"{v + 0.0:.10g}").rjust(w)
            for v, w, whole in zip(row, widths, iteration, strict=True)
        ]
        lines.append(",".join(cells))
    return newline.join(lines) + newline


def format_config(options: Mapping[str, str], title: str) -> str:
    """A cfg: a ``%`` comment title, then one ``NAME= value`` line per option."""
    return f"% {title}\n" + "".join(f"{name}= {value}\n" for name, value in options.items())

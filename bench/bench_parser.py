"""Parser throughput on a large transcript, against reading the same file with ``str.split``.

The transcript is the bundled example's tables (every case's Forces report) repeated until the
file is about 50 MB, as a long run that printed its tables many times would be. Prints MB/s of
``tvcaero.cases.readers.fluent_tables.read_blocks`` and of ``Path.read_text().split()`` measured in
the same run, and their ratio. Then the same for an SU2 history (:mod:`tvcaero.cases.readers.su2`):
the example's SU2 form (``HISTORY_OUTPUT= (ITER, AERO_COEFF)``) with its rows repeated to about 50
MB (a long unsteady run), ``parse_history`` against ``str.split`` of the same text.
"""

from __future__ import annotations

import tempfile
from pathlib import Path

from bench.timing import best_of
from tvcaero.cases.readers.fluent_tables import read_blocks
from tvcaero.cases.readers.openfoam_layouts import parse_foam_file
from tvcaero.cases.readers.su2 import parse_history
from tvcaero.example.su2 import case_history
from tvcaero.example.table2 import example_cases, half_model_tables

TARGET_BYTES = 50_000_000


def main() -> None:
    one_pass = "".join(
        half_model_tables(case) + "\n> /report/forces/wall-forces\n" for case in example_cases()
    )
    text = one_pass * (TARGET_BYTES // len(one_pass) + 1)
    with tempfile.TemporaryDirectory() as directory:
        path = Path(directory) / "run.trn"
        path.write_text(text)
        size = path.stat().st_size / 1e6
        blocks = len(read_blocks(path))
        parse = best_of(lambda: read_blocks(path))
        split = best_of(lambda: path.read_text().split())
    print(
        f"parser: {size:.1f} MB transcript, {blocks} tables: read_blocks {size / parse:.1f} MB/s, "
        f"str.split {size / split:.1f} MB/s, ratio {parse / split:.1f}x slower than str.split"
    )
    openfoam()


def openfoam() -> None:
    """The OpenFOAM reader on one ESI force.dat of about 50 MB (the example's first case,
    its rows repeated with increasing times), against ``str.split`` of the same text."""
    from tvcaero.example.openfoam import openfoam_case_files

    text = openfoam_case_files(example_cases()[0])["postProcessing/forces/300/force.dat"]
    header, rows = text[: text.index("\n301 ") + 1], text[text.index("\n301 ") + 1 :]
    values = [row.split(" ", 1)[1] for row in rows.splitlines()]
    repeats = TARGET_BYTES // len(rows) + 1
    body = "".join(
        f"{i + 1:<20d} {values[i % len(values)]}\n" for i in range(repeats * len(values))
    )
    size = len(header + body) / 1e6
    parse = best_of(lambda: parse_foam_file(header + body, "force.dat"))
    split = best_of(lambda: (header + body).split())
    print(
        f"parser: {size:.1f} MB OpenFOAM force.dat: parse_foam_file {size / parse:.1f} MB/s, "
        f"str.split {size / split:.1f} MB/s, ratio {parse / split:.1f}x slower than str.split"
    )

    su2_history()


def su2_history() -> None:
    """MB/s of the SU2 history parser (rows renumbered so the iterations increase)."""
    header, _, rows = case_history(example_cases()[-1]).partition("\n")
    lines = rows.splitlines()
    count = TARGET_BYTES // len(rows) + 1
    body = "\n".join(
        f"{0:>11},{0:>11},{n:>11}," + line.split(",", 3)[3] for n, line in enumerate(lines * count)
    )
    text = header + "\n" + body + "\n"
    size = len(text) / 1e6
    parse = best_of(lambda: parse_history(text, "history.csv"))
    split = best_of(lambda: text.split())
    print(
        f"parser: {size:.1f} MB SU2 history, {len(lines) * count} rows: parse_history "
        f"{size / parse:.1f} MB/s, str.split {size / split:.1f} MB/s, ratio "
        f"{parse / split:.1f}x slower than str.split"
    )


if __name__ == "__main__":
    main()

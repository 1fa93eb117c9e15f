"""Tests of the Fluent report-file reader (`tvcaero.cases.readers.fluent_reports`) against the
genuine samples in tests/data/fluent-samples/, edits of their text, and round trips through
`tvcaero.example.fluent_format.format_report_file`.

Every expected number below was typed in from the sample text (or FORMATS.md), never taken from
the parser's output. Broken or restarted inputs are made by editing genuine text in memory.
"""

from __future__ import annotations

import re
from pathlib import Path
from typing import NamedTuple

import numpy as np
import pytest
from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st

from tvcaero.cases.readers.fluent_reports import is_report_file, parse_report_file, read_report_file
from tvcaero.errors import FluentParseError
from tvcaero.example.fluent_format import format_report_file

DATA = Path(__file__).parent / "data" / "fluent-samples"

STEADY2 = "report-file-fluent2019-cfdconvwatch-Steady2-drag-coeff.out"
STEADY3 = "report-file-fluent2019-cfdconvwatch-Steady3-coeff-stabaxis.out"
UNSTEADY1 = "report-file-fluent2019-cfdconvwatch-Unsteady1-all-report.out"
DRL_DRAG = "report-file-fluent2019R3-DRLFluent-env1-drag-rfile.out"
DRL_LIFT = "report-file-fluent2019R3-DRLFluent-env1-lift-rfile.out"
AIRFOIL_DRAG = "report-file-fluent2022R2-adipatel28-airfoil-drag-rfile.out"
AIRFOIL_LIFT = "report-file-fluent2022R2-adipatel28-airfoil-lift-rfile.out"
FINTUBE = "report-file-fluent2022R2-adipatel28-fintube-report-def-0-rfile.out"
TRN_2022 = "transcript-excerpt-fluent2022R2-adipatel28-airfoil-forces.txt"


class Sample(NamedTuple):
    """What the file's text says: title, index name, columns, row count, first and last row
    (index first)."""

    title: str
    index_name: str
    columns: tuple[str, ...]
    rows: int
    first: tuple[float, ...]
    last: tuple[float, ...]


SAMPLES = {
    STEADY2: Sample(
        "drag-coeff-file-0",
        "Iteration",
        ("cd-1-stabaxis", "cd-2-bodyaxis"),
        200,
        (1, 0.1781647, 0.1781647),
        (200, 0.01051324, 0.01051324),
    ),
    STEADY3: Sample(
        "coeff-stabaxis-file-0",
        "Iteration",
        ("cl-1", "cd-1", "cy-1", "cmxs-1", "cmys-1", "cmzs-1"),
        200,
        (1, 0.08851702, 0.0128794, 1.282793e-05, 9.296439e-05, 0.2009143, -3.417368e-06),
        (200, 0.2112652, 0.01156814, 1.73341e-07, -2.899934e-08, 0.4546424, -1.137288e-07),
    ),
    UNSTEADY1: Sample(
        "all-report",
        "Time Step",
        (
            "cd-1-stabaxis",
            "cl-1-stabaxis",
            "cm-1",
            "fx-1-stabaxis",
            "fz-1-stabaxis",
            "max-mach",
            "my-1",
            "flow-time",
        ),
        232,  # time steps 3 … 234
        (3, 0.3799527, -1.617255, 2.533694, 721.2094, -3069.802, 0.5187558, 4809.347, 3e-06),
        (234, -2.117048, -17.03431, 7.4949, -4018.487, -32333.78, 7.393771, 14226.49, 21.04001),
    ),
    DRL_DRAG: Sample(
        "drag-rfile",
        "Time Step",
        ("drag", "flow-time"),
        100,  # time steps 20241 … 20340
        (20241, 0.1576155897492945, 20.24100076293945),
        (20340, 0.1588022864933865, 20.34000076293945),
    ),
    DRL_LIFT: Sample(
        "lift-rfile",
        "Time Step",
        ("lift", "flow-time"),
        100,
        (20241, -0.01908837623974841, 20.24100076293945),
        (20340, 0.04476693931310335, 20.34000076293945),
    ),
    AIRFOIL_DRAG: Sample(
        "drag-rfile", "Iteration", ("drag",), 663, (1, 0.3308057), (663, 0.0440721)
    ),
    AIRFOIL_LIFT: Sample("lift-rfile", "Iteration", ("lift",), 663, (1, 1.420163), (663, 2.036193)),
    FINTUBE: Sample(
        "report-def-0-rfile",
        "Iteration",
        ("report-def-0",),
        400,
        (1, 341.0332),
        (400, 334.3007),
    ),
}

NOT_REPORT_FILES = sorted(
    p.name for p in DATA.iterdir() if p.suffix == ".txt" and not p.name.startswith("report-file")
)


def _text(name: str) -> str:
    return (DATA / name).read_bytes().decode("utf-8")


def _row(report, position: int) -> tuple[float, ...]:
    return (float(report.index[position]), *map(float, report.values[position]))


def test_every_genuine_report_file_is_covered():
    """The table below names every `*.out` sample (8), so none is left untested."""
    assert sorted(p.name for p in DATA.glob("*.out")) == sorted(SAMPLES)
    assert len(SAMPLES) == 8
    assert len(NOT_REPORT_FILES) == 12


@pytest.mark.parametrize("name", sorted(SAMPLES))
def test_genuine_report_file_parses(name):
    """Title, index name, columns, row count, and the first and last rows as typed in the file."""
    expected = SAMPLES[name]
    report = read_report_file(DATA / name)
    assert report.path == str(DATA / name)
    assert report.title == expected.title
    assert report.index_name == expected.index_name
    assert report.columns == expected.columns
    assert len(report.index) == expected.rows
    assert report.values.shape == (expected.rows, len(expected.columns))
    assert _row(report, 0) == expected.first
    assert _row(report, -1) == expected.last
    # no restart in these files: the index runs by one from the first row to the last
    assert np.array_equal(report.index, np.arange(expected.first[0], expected.last[0] + 1))


@pytest.mark.parametrize("name", sorted(SAMPLES))
def test_genuine_report_file_is_detected(name):
    """Every genuine report file is recognised by its first two lines."""
    assert is_report_file(_text(name))


@pytest.mark.parametrize("name", NOT_REPORT_FILES)
def test_force_tables_and_transcripts_are_not_report_files(name):
    """Force/moment/CoP tables (their quoted "Force Report" title is followed by an empty line),
    the pasted console output and the transcripts are not taken for report files."""
    assert not is_report_file(_text(name))


def test_transient_files_keep_flow_time_as_a_column():
    """`flow-time` is a column like the others (last in the genuine files), not a definition."""
    report = read_report_file(DATA / UNSTEADY1)
    flow_time = report.series("flow-time")
    assert flow_time[0] == 3e-06 and flow_time[-1] == 21.04001
    assert report.definitions() == set(SAMPLES[UNSTEADY1].columns) - {"flow-time"}
    drl = read_report_file(DATA / DRL_DRAG)
    assert drl.index[0] == 20241 and drl.index[-1] == 20340
    assert drl.series("flow-time")[-1] == 20.34000076293945
    assert drl.series("drag")[0] == 0.1576155897492945
    assert drl.definitions() == {"drag"}


def _transcript_net_coefficient(title: str) -> float:
    """The Net row's Total coefficient (its last number) of the table titled `title`."""
    lines = _text(TRN_2022).splitlines()
    start = lines.index(title)
    net = next(line for line in lines[start:] if line.startswith("Net "))
    return float(net.split()[-1])


def test_airfoil_report_files_match_the_transcript_of_the_same_run():
    """2022 R2 airfoil run: the last rows of lift-rfile (2.036193) and drag-rfile (0.0440721)
    are the transcript's Net total coefficients (2.0361926, 0.04407208) to 7 digits."""
    lift = read_report_file(DATA / AIRFOIL_LIFT).series("lift")[-1]
    drag = read_report_file(DATA / AIRFOIL_DRAG).series("drag")[-1]
    lift_trn = _transcript_net_coefficient("Forces - Direction Vector (-0.0697564 0.997564 0)")
    drag_trn = _transcript_net_coefficient("Forces - Direction Vector (0.997564 0.0697564 0)")
    assert (lift, lift_trn) == (2.036193, 2.0361926)
    assert (drag, drag_trn) == (0.0440721, 0.04407208)
    assert lift == pytest.approx(lift_trn, abs=5e-7)
    assert drag == pytest.approx(drag_trn, abs=5e-8)


@pytest.mark.parametrize(
    ("text", "columns", "definitions", "first"),
    [
        (  # FORMATS.md 2G: a t = 0 row with a near-zero value
            '"cd-rfile"\n"Time Step" "cd etc.."\n("Time Step" "cd" "flow-time")\n'
            "0 2.766960540211561e-28 0\n9 0.1160721963744094 0.004500000000000001\n",
            ("cd", "flow-time"),
            {"cd"},
            (0, 2.766960540211561e-28, 0),
        ),
        (  # 2I: flow-time only, no value column at all
            '"report-file-0"\n"Time Step" "flow-time"\n("Time Step" "flow-time")\n0 0\n1 250\n',
            ("flow-time",),
            set(),
            (0, 0),
        ),
        (  # secondary: flow-time second, a column name with spaces
            '"Convergence history of Static Temperature on p1 (in SI units)"\n'
            '"Time Step" "flow-time etc.."\n'
            '("Time Step" "flow-time" "Vertex Average Static Temperature")\n'
            "0 0 293.1499938964844\n",
            ("flow-time", "Vertex Average Static Temperature"),
            {"Vertex Average Static Temperature"},
            (0, 0, 293.1499938964844),
        ),
        (  # secondary: underscores in the names
            '"forces-report"\n"Iteration" "drag_force etc.."\n'
            '("Iteration" "drag_force" "lift_force" "mom_y")\n'
            "1 -26.17225960857116 -51.62632600272732 -0.1449622009959197\n",
            ("drag_force", "lift_force", "mom_y"),
            {"drag_force", "lift_force", "mom_y"},
            (1, -26.17225960857116, -51.62632600272732, -0.1449622009959197),
        ),
    ],
    ids=["t0-row", "flow-time-only", "flow-time-second", "underscores"],
)
def test_layouts_quoted_in_formats_md(text, columns, definitions, first):
    """Report-file layouts FORMATS.md shows only as excerpts: columns by name, any order."""
    assert is_report_file(text)
    report = parse_report_file(text)
    assert report.columns == columns
    assert report.definitions() == definitions
    assert _row(report, 0) == first


# --- restarts ------------------------------------------------------------------------------


def test_restart_rows_replace_earlier_rows_and_the_index_is_sorted():
    """A restart from iteration 600 that rewrote 601–663 with other values (appended at the end
    of the genuine airfoil file): each iteration once, the appended row kept."""
    text = _text(AIRFOIL_DRAG)
    rewritten = "".join(f"{i} {1 + i / 1000:g}\n" for i in range(601, 664))
    report = parse_report_file(text + rewritten)
    assert len(report.index) == 663
    assert np.array_equal(report.index, np.arange(1, 664))
    drag = report.series("drag")
    assert drag[0] == 0.3308057  # row 1, untouched
    assert drag[599] == 0.04407231  # row 600, untouched
    assert drag[600] == 1.601  # row 601, from the restart
    assert drag[-1] == 1.663


def test_restart_that_goes_back_is_sorted():
    """A restart from iteration 4 appended after rows 1–8 and run to 10: 1–4 of the first run,
    5–10 of the restart, in order."""
    text = '"r"\n"Iteration" "cd"\n("Iteration" "cd")\n' + "".join(
        f"{i} {i}\n" for i in range(1, 9)
    )
    report = parse_report_file(text + "".join(f"{i} {10 * i}\n" for i in range(5, 11)))
    assert report.index.tolist() == [1, 2, 3, 4, 5, 6, 7, 8, 9, 10]
    assert report.series("cd").tolist() == [1, 2, 3, 4, 50, 60, 70, 80, 90, 100]


def test_restart_shorter_than_the_abandoned_run_drops_the_abandoned_tail():
    """A run went to iteration 8, was restarted from the data of iteration 4 and ran to 6: the
    history is 1–4 of the first run, then 5–6 of the restart. Iterations 7–8 belong to the
    abandoned run (they would become the averaging window) and should not survive.

    This is a Fluent restart from an earlier data file appending to the same report file."""
    text = '"r"\n"Iteration" "cd"\n("Iteration" "cd")\n' + "".join(
        f"{i} {i}\n" for i in range(1, 9)
    )
    report = parse_report_file(text + "5 50\n6 60\n")
    assert report.index.tolist() == [1, 2, 3, 4, 5, 6]
    assert report.series("cd").tolist() == [1, 2, 3, 4, 50, 60]


# --- per-zone columns, legacy histories, line endings --------------------------------------

PER_ZONE = (
    '"sqvelx"\n'
    '"Time Step" "sqvelx etc.."\n'
    '("Time Step" "sqvelx(circle_0)" "sqvelx(circle_1)" "sqvelx(circle_10)" "drag" "flow-time")\n'
    "20260 -0.1196056231856346 -0.2724964618682861 0.4002214968204498 0.5 20.26\n"
    "20261 1.5 2.25 -0.125 0.25 20.261\n"
)


def test_per_zone_columns_are_summed_by_their_name():
    """`sqvelx(circle_0)` + `sqvelx(circle_1)` + `sqvelx(circle_10)` is series('sqvelx')."""
    report = parse_report_file(PER_ZONE)
    assert report.columns[:3] == ("sqvelx(circle_0)", "sqvelx(circle_1)", "sqvelx(circle_10)")
    total = report.series("sqvelx")
    assert total[0] == pytest.approx(
        -0.1196056231856346 - 0.2724964618682861 + 0.4002214968204498, abs=1e-15
    )
    assert total[1] == 3.625  # 1.5 + 2.25 - 0.125, exact in binary
    assert report.series("drag").tolist() == [0.5, 0.25]
    assert report.series("circle_0") is None
    assert report.series("sqvelx(circle_0)").tolist() == [-0.1196056231856346, 1.5]
    assert report.series("missing") is None
    assert report.definitions() == {"sqvelx", "drag"}


# FORMATS.md sample 2L (cd-1-history, CRLF) and the lift history row it quotes
LEGACY_DRAG = (
    '"Drag Convergence"\r\n'
    '"Flow Time" "cd"\r\n'
    "5.00000e-03     7.61066e-02\r\n"
    "1.00000e-02     2.74378e-03\r\n"
    "1.50000e-02     2.96228e-03\r\n"
    "2.00000e-02     4.09002e-03\r\n"
)


def test_legacy_monitor_history_parses():
    """No parenthesised line: the quoted header names the columns; %.5e values, 5 spaces."""
    assert is_report_file(LEGACY_DRAG)
    report = parse_report_file(LEGACY_DRAG, "cd-1-history")
    assert report.title == "Drag Convergence"
    assert report.index_name == "Flow Time"
    assert report.columns == ("cd",)
    assert report.index.tolist() == [0.005, 0.01, 0.015, 0.02]
    assert report.series("cd").tolist() == [0.0761066, 0.00274378, 0.00296228, 0.00409002]


def test_legacy_history_with_negative_values():
    """The 5-space separator ignores the sign (`1.66650e+01     -1.44459e-02`)."""
    text = '"Lift Convergence"\r\n"Flow Time" "cl"\r\n1.66650e+01     -1.44459e-02\r\n'
    report = parse_report_file(text)
    assert report.index.tolist() == [16.665]
    assert report.series("cl").tolist() == [-0.0144459]


def _endings(text: str, kind: str) -> str:
    lines = text.split("\n")
    if kind == "mixed":  # LF header lines, then CRLF and CR rows in turn, as in FFT_1
        ends = ["\n"] * 3 + ["\r\n", "\r"] * len(lines)
        return "".join(line + end for line, end in zip(lines[:-1], ends, strict=False))
    return text.replace("\n", {"crlf": "\r\n", "cr": "\r"}[kind])


@pytest.mark.parametrize("kind", ["crlf", "cr", "mixed"])
@pytest.mark.parametrize("name", [UNSTEADY1, AIRFOIL_DRAG, DRL_DRAG])
def test_line_endings_give_identical_results(name, kind):
    """CRLF, CR and mixed LF/CRLF/CR endings parse exactly as the LF original."""
    text = _text(name)
    reference = parse_report_file(text)
    changed = _endings(text, kind)
    assert changed != text
    assert is_report_file(changed)
    report = parse_report_file(changed)
    assert (report.title, report.index_name, report.columns) == (
        reference.title,
        reference.index_name,
        reference.columns,
    )
    assert np.array_equal(report.index, reference.index)
    assert np.array_equal(report.values, reference.values)


def test_byte_order_mark_is_ignored():
    """A UTF-8 byte-order mark before the title is not part of it."""
    report = parse_report_file("\ufeff" + _text(FINTUBE))
    assert report.title == "report-def-0-rfile"
    assert is_report_file("\ufeff" + _text(FINTUBE))


# --- bad input -----------------------------------------------------------------------------


def _airfoil_with(old: str, new: str) -> str:
    text = _text(AIRFOIL_DRAG)
    assert old in text
    return text.replace(old, new, 1)


@pytest.mark.parametrize(
    ("text", "line", "words"),
    [
        # row of iteration 5 is line 8 (3 header lines, then iteration 1 on line 4)
        (_airfoil_with("\n5 0.1072307\n", "\n5 0.1072307 7\n"), 8, "3 values, expected 2"),
        (_airfoil_with("\n5 0.1072307\n", "\n5\n"), 8, "1 values, expected 2"),
        (_airfoil_with("\n5 0.1072307\n", "\n5 nan\n"), 8, "non-finite"),
        (_airfoil_with("\n5 0.1072307\n", "\n5 inf\n"), 8, "non-finite"),
        (_airfoil_with("\n5 0.1072307\n", "\n5 0.10723O7\n"), 8, "not a number"),
        (_airfoil_with("\n5 0.1072307\n", "\n5 0,1072307\n"), 8, "not a number"),
        (_airfoil_with("\n663 0.0440721\n", "\n663 0.04407\n664\n"), 667, "1 values"),
        ('"drag-rfile"\n"Iteration" "drag"\n("Iteration" "drag")\n', 4, "no rows"),
        ('"drag-rfile"\n"Iteration" "drag"\n("Iteration" "drag")\n\n  \n', 4, "no rows"),
        ('"drag-rfile"\n"Iteration" "drag"\n("Iteration" "drag"\n1 2\n', 3, "')'"),
        ('"drag-rfile"\n"Iteration" "drag"\n()\n1 2\n', 3, "no columns"),
        ('drag-rfile\n"Iteration" "drag"\n("Iteration" "drag")\n1 2\n', 1, "outside quotes"),
        ('"drag" "rfile"\n"Iteration" "drag"\n("Iteration" "drag")\n1 2\n', 1, "one quoted"),
        ('"drag-rfile"\nIteration drag\n("Iteration" "drag")\n1 2\n', 2, "outside quotes"),
    ],
    ids=[
        "extra-value",
        "missing-value",
        "nan",
        "inf",
        "letter-O",
        "decimal-comma",
        "cut-last-row",
        "no-rows",
        "only-blank-rows",
        "unclosed-column-list",
        "empty-column-list",
        "unquoted-title",
        "two-titles",
        "unquoted-header",
    ],
)
def test_bad_report_file_names_its_line(text, line, words):
    """Each broken input raises FluentParseError with the file, the 1-based line and why."""
    with pytest.raises(FluentParseError) as caught:
        parse_report_file(text, "case/drag-rfile.out")
    assert caught.value.line == line
    assert caught.value.path == "case/drag-rfile.out"
    assert f"case/drag-rfile.out, line {line}: " in str(caught.value)
    assert words in str(caught.value)


@pytest.mark.parametrize("text", ['"drag-rfile"\n', '"drag-rfile"', "", "\ufeff"])
def test_title_only_or_empty_is_too_short(text):
    """A file with at most its title cannot be a report file; the error points at its top."""
    with pytest.raises(FluentParseError, match="too short") as caught:
        parse_report_file(text, "x.out")
    assert caught.value.line in (1, 2)


@pytest.mark.parametrize("token", ["1_0", "١٢"])
def test_tokens_fluent_never_writes_are_not_numbers(token):
    """Python's float() also reads '1_0' (10) and Arabic-Indic digits; Fluent writes neither,
    so such a token is a broken file, as tvcaero.cases.readers.fluent_tables already treat it."""
    text = _airfoil_with("\n5 0.1072307\n", f"\n5 {token}\n")
    with pytest.raises(FluentParseError, match="not a number") as caught:
        parse_report_file(text)
    assert caught.value.line == 8


# --- the writer ----------------------------------------------------------------------------


def test_writer_reproduces_a_genuine_single_column_file():
    """format_report_file with 7 digits writes the 2022 R2 fintube file byte for byte."""
    text = _text(FINTUBE)
    rows = [line.split() for line in text.splitlines()[3:]]
    index = [int(r[0]) for r in rows]
    values = [[float(r[1])] for r in rows]
    written = format_report_file(
        "report-def-0-rfile", "Iteration", ["report-def-0"], index, values, digits=7
    )
    assert written == text


def test_writer_keeps_large_step_numbers():
    """Fluent prints iteration and time-step numbers as integers; a run past one million steps
    must not be written as 1.23457e+06."""
    text = format_report_file("r", "Time Step", ["cd"], [1234567, 1234568], [[1.0], [2.0]])
    assert text.splitlines()[3:] == ["1234567 1", "1234568 2"]
    assert parse_report_file(text).index.tolist() == [1234567, 1234568]


# --- properties ----------------------------------------------------------------------------

_BASE = st.from_regex(r"[A-Za-z0-9][A-Za-z0-9-]{0,11}", fullmatch=True)
_ZONE = st.from_regex(r"[A-Za-z0-9_-]{1,10}", fullmatch=True)
_COLUMN = st.tuples(_BASE, st.none() | _ZONE).map(
    lambda pair: pair[0] if pair[1] is None else f"{pair[0]}({pair[1]})"
)
_VALUE = st.floats(-1e300, 1e300, allow_nan=False)


@st.composite
def _histories(draw):
    """Columns, then an index with restarts: the first run, then blocks that go back to an
    earlier step and run at least as far as every earlier row (so every semantics of a restart
    gives the same history), rows of random values."""
    columns = draw(st.lists(_COLUMN, min_size=1, max_size=6, unique=True))
    start = draw(st.integers(0, 500_000))
    first = draw(st.integers(1, 30))
    steps = list(range(start, start + first))
    for _ in range(draw(st.integers(0, 3))):
        top = max(steps)
        back = draw(st.integers(start, top))
        length = draw(st.integers(top - back + 1, top - back + 10))
        steps += range(back, back + length)
    rows = [draw(st.lists(_VALUE, min_size=len(columns), max_size=len(columns))) for _ in steps]
    index_name = draw(st.sampled_from(["Iteration", "Time Step"]))
    return columns, index_name, steps, rows


@settings(max_examples=150, deadline=None, suppress_health_check=[HealthCheck.too_slow])
@given(_histories(), st.lists(st.sampled_from(["\n", "\r\n", "\r"]), min_size=1, max_size=5))
def test_round_trip_with_restarts_and_line_endings(history, endings):
    """Written by format_report_file, line endings changed: the same columns, each step once in
    order with the last values written for it (to %.16g)."""
    columns, index_name, steps, rows = history
    text = format_report_file("report-rfile", index_name, columns, steps, rows)
    lines = text.split("\n")[:-1]
    text = "".join(line + endings[i % len(endings)] for i, line in enumerate(lines))
    last_written = {}
    for step, row in zip(steps, rows, strict=True):
        last_written[step] = [float(f"{v:.16g}") for v in row]
    report = parse_report_file(text)
    assert report.title == "report-rfile"
    assert report.index_name == index_name
    assert report.columns == tuple(columns)
    assert report.index.tolist() == sorted(last_written)
    assert report.values.tolist() == [last_written[s] for s in sorted(last_written)]
    for base in {re.sub(r"\([^()]*\)$", "", c) for c in columns} - set(columns):
        zones = [i for i, c in enumerate(columns) if re.fullmatch(rf"{re.escape(base)}\(.*\)", c)]
        expected = [sum(last_written[s][i] for i in zones) for s in sorted(last_written)]
        assert report.series(base).tolist() == pytest.approx(expected, nan_ok=True)


_REPORT_ALPHABET = st.sampled_from([*' "()\n\r\t0123456789.e-+Einfa_x,', "etc..", "nan"])


def _parses_or_fails_cleanly(text: str) -> None:
    assert is_report_file(text) in (True, False)
    try:
        report = parse_report_file(text)
    except FluentParseError as e:
        assert e.line is not None and e.line >= 1
    else:
        assert report.values.shape == (len(report.index), len(report.columns))
        assert np.all(np.isfinite(report.values))
        assert np.all(np.diff(report.index) > 0)


@settings(max_examples=150, deadline=None)
@given(st.text())
def test_arbitrary_text_parses_or_raises_parse_error(text):
    """Any text either parses or raises FluentParseError, never another exception."""
    _parses_or_fails_cleanly(text)


@settings(max_examples=150, deadline=None)
@given(
    st.sampled_from(['"t"\n"Iteration" "a"\n', '"t"\n"Iteration" "a"\n("Iteration" "a")\n', ""]),
    st.lists(_REPORT_ALPHABET, max_size=60).map("".join),
)
def test_report_like_text_parses_or_raises_parse_error(head, tail):
    """Text made of a report file's own characters after a plausible header."""
    _parses_or_fails_cleanly(head + tail)


@settings(max_examples=150, deadline=None)
@given(st.data())
def test_edited_genuine_file_parses_or_raises_parse_error(data):
    """A genuine file with a few characters deleted, replaced or inserted anywhere."""
    text = _text(STEADY3)[:600]
    for _ in range(data.draw(st.integers(1, 4))):
        position = data.draw(st.integers(0, len(text)))
        insert = data.draw(st.text(alphabet=' "()\n\r.e-+0123456789xn', max_size=3))
        cut = data.draw(st.integers(0, 3))
        text = text[:position] + insert + text[position + cut :]
    _parses_or_fails_cleanly(text)

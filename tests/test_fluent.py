"""Tests of the Fluent force/moment table reader (`tvcaero.cases.readers.fluent_tables`) and its
writer (`tvcaero.example.fluent_format`), against the genuine samples in tests/data/fluent-samples/.

Every expected number below was typed in from the sample text itself, not taken from the
parser. Broken inputs are made by editing genuine sample text in memory.
"""

from __future__ import annotations

import dataclasses
import hashlib
import math
import re
import subprocess
import sys
from pathlib import Path
from typing import NamedTuple

import pytest
from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st

from tvcaero.cases.readers.fluent_tables import Block, parse_blocks, read_blocks
from tvcaero.errors import FluentParseError
from tvcaero.example.fluent_format import force_title, format_table, moment_title
from tvcaero.settings import units

DATA = Path(__file__).parent / "data" / "fluent-samples"

FX = "frp-fluent15-wgryglas-FX.txt"
FY = "frp-fluent15-wgryglas-FY.txt"
FZ = "frp-fluent15-wgryglas-FZ.txt"
MX = "frp-fluent15-wgryglas-MX.txt"
MY = "frp-fluent15-wgryglas-MY.txt"
MZ = "frp-fluent15-wgryglas-MZ.txt"
COPY = "frp-fluent15-wgryglas-CoPy.txt"
COPZ = "frp-fluent15-wgryglas-CoPz.txt"
PASTED = "pasted-report-multiblock-fluent15-wgryglas-CRLF-annotated.txt"
TRN_2022 = "transcript-excerpt-fluent2022R2-adipatel28-airfoil-forces.txt"
TRN_REFVALS = "transcript-excerpt-fluent15-wgryglas-force-monitors-reference-values.txt"
TRN_COMMANDS = "transcript-excerpt-fluent15-wgryglas-iter-header-and-force-report-commands.txt"
REPORT_FILES = (
    "report-file-fluent2019-cfdconvwatch-Steady2-drag-coeff.out",
    "report-file-fluent2019-cfdconvwatch-Steady3-coeff-stabaxis.out",
    "report-file-fluent2019-cfdconvwatch-Unsteady1-all-report.out",
    "report-file-fluent2019R3-DRLFluent-env1-drag-rfile.out",
    "report-file-fluent2019R3-DRLFluent-env1-lift-rfile.out",
    "report-file-fluent2022R2-adipatel28-airfoil-drag-rfile.out",
    "report-file-fluent2022R2-adipatel28-airfoil-lift-rfile.out",
    "report-file-fluent2022R2-adipatel28-fintube-report-def-0-rfile.out",
)

#: SHA-256 of each copied sample, as copied from shared/fluent-samples/.
SHA256 = {
    COPY: "155f1eedf6e436fff246d4400d3dfcb8a5662a76db649c837e7f5e9bc62b8691",
    COPZ: "68be9df62dea5882bd63c90b139322ea9c2f83d7a52aeb61e9496d0e093d3b40",
    FX: "b99d29ceaf49b0725ef47123bf7f7da5da6863b50e49f81cf12038b9a46058ac",
    FY: "1a8f4059424815eee7f0331823f04d0f3fb4ffdbe45e2e820175a105099c7784",
    FZ: "38d8139b6fcf089505cd13e4102699dfa0a18feb45ad9e07e9839bea270b4b9e",
    MX: "31489de9da76ec98a6ee272784b43bb94b9dacc7a9ab0c625e76fb8e5046bff2",
    MY: "6e5db7f0d368b7dfc134bc206e082cca7b716983cf98ec2f15cba5e0cb06a590",
    MZ: "e97152da87c6532a811eda772ac1efcffbdadc1a1566f4916d9281b0f7d6a308",
    PASTED: "299f306794fa8f2638aa02d15f4d17e5a3a1d6301813011d4d38d2825640c2f8",
    TRN_REFVALS: "8ce80bf71a3823ca0a3787b808a293b2ad5f9c81b73fbb184e31ec2960fed309",
    TRN_COMMANDS: "b0329febaaa934e07a5de6804a2074566801ef2e95549d9affae7f13e21027c0",
    TRN_2022: "f4ad7d9370252785fc9de500e22a61f9193b4cfabfa1e36a479ff19ec17f943d",
    REPORT_FILES[0]: "e4b1c58232c788fc38319f7470eacda0ca08264450358cfabb6ad6b91e016fc5",
    REPORT_FILES[1]: "aa8cd1fb593404d1ffea98267e5464ce7b1a844e3c5b324a16e586fa3b2e35ec",
    REPORT_FILES[2]: "0a597b6e67caf64b304b8ede83d8c0ed25d49ca80a18de999f5620448698f021",
    REPORT_FILES[3]: "679e5b55ffeb69a42911c67d838fbb9a30063882819463c015fd6f4e71632880",
    REPORT_FILES[4]: "25460ae3ee82384d86461194764107e6cd70e26ca37acb5afff98f4cab7375a5",
    REPORT_FILES[5]: "731012b277ed306dc0be9d17fe6195516bbb0c9f8cc004fd27abec97d57c68c7",
    REPORT_FILES[6]: "218a50022536b1716e3857bfff99315a859e166c04188aaf0b7aa6a9805f2a1b",
    REPORT_FILES[7]: "851017d847e009da0673e56cbb727d103fa0e692d734e6c27582c9eb6df8e043",
}


class Expected(NamedTuple):
    kind: str
    form: str
    total: tuple[float, ...]
    direction: tuple[float, float, float] | None
    center: tuple[float, float, float] | None
    unit_label: str
    line: int


def force_vector(line, total, unit="n"):
    return Expected("force", "vector", total, None, None, unit, line)


def force_scalar(line, direction, total, unit="n"):
    return Expected("force", "scalar", (total,), direction, None, unit, line)


def moment_vector(line, center, total, unit="n-m"):
    return Expected("moment", "vector", total, None, center, unit, line)


def moment_scalar(line, center, axis, total, unit="n-m"):
    return Expected("moment", "scalar", (total,), axis, center, unit, line)


# Net-row Total cells, typed from the sample text (Fluent 15 wgryglas run).
WG_FORCE = (-412.50603, 0.04946984, -0.4883945)  # Net (Total) of every `Forces` block, in n
WG_MOMENT = (-5.295065, -0.79799742, 0.31180349)  # Net (Total) of `Moments - ...`, in n-m
WG_CENTER = (-1.1323, 0.0, 0.0)  # `Moment Center (-1.1323 0 0)`, m
# Fluent 2022 R2 airfoil transcript.
AF_FORCE = (-193.77163, 4019.3729, 0.0)
AF_LIFT_DIR = (-0.0697564, 0.997564, 0.0)
AF_DRAG_DIR = (0.997564, 0.0697564, 0.0)

EXPECTED: dict[str, list[Expected]] = {
    FX: [force_vector(3, WG_FORCE), force_scalar(18, (1.0, 0.0, 0.0), -412.50603)],
    FY: [force_vector(3, WG_FORCE), force_scalar(18, (0.0, 1.0, 0.0), 0.04946984)],
    FZ: [force_vector(3, WG_FORCE), force_scalar(18, (0.0, 0.0, -1.0), 0.4883945)],
    MX: [
        moment_vector(3, WG_CENTER, WG_MOMENT),
        moment_scalar(18, WG_CENTER, (1.0, 0.0, 0.0), -5.295065),
    ],
    MY: [
        moment_vector(3, WG_CENTER, WG_MOMENT),
        moment_scalar(18, WG_CENTER, (0.0, 1.0, 0.0), -0.79799742),
    ],
    MZ: [
        moment_vector(3, WG_CENTER, WG_MOMENT),
        moment_scalar(18, WG_CENTER, (0.0, 0.0, 1.0), 0.31180349),
    ],
    PASTED: [
        force_scalar(3, (1.0, 0.0, 0.0), -412.50603),
        force_scalar(18, (0.0, 1.0, 0.0), 0.04946984),
        force_scalar(33, (0.0, 0.0, -1.0), 0.4883945),
        force_vector(48, WG_FORCE),
        moment_scalar(64, WG_CENTER, (1.0, 0.0, 0.0), -5.295065),
        moment_scalar(79, WG_CENTER, (0.0, 1.0, 0.0), -0.79799742),
        moment_scalar(94, WG_CENTER, (0.0, 0.0, 1.0), 0.31180349),
        moment_vector(109, WG_CENTER, WG_MOMENT),
    ],
    TRN_2022: [
        force_vector(3, AF_FORCE, "N"),
        force_scalar(15, AF_LIFT_DIR, 4023.0988, "N"),
        force_vector(30, AF_FORCE, "N"),
        force_scalar(42, AF_DRAG_DIR, 87.077385, "N"),
    ],
    # No force or moment table: centre-of-pressure tables, transcripts, report files.
    COPY: [],
    COPZ: [],
    TRN_REFVALS: [],
    TRN_COMMANDS: [],
    **{name: [] for name in REPORT_FILES},
}

TABLE_SAMPLES = (FX, FY, FZ, MX, MY, MZ, PASTED, TRN_2022)


def sample_text(name: str) -> str:
    """The sample decoded as-is (line endings kept)."""
    return (DATA / name).read_bytes().decode("utf-8")


def sample_lines(name: str) -> list[str]:
    """The sample split on LF after CRLF -> LF; the last element is '' if the file ends in LF."""
    return sample_text(name).replace("\r\n", "\n").split("\n")


def assert_block(block: Block, expected: Expected) -> None:
    assert block.kind == expected.kind
    assert block.form == expected.form
    assert block.unit_label == expected.unit_label
    assert block.line == expected.line
    assert block.direction == expected.direction
    assert block.center == expected.center
    assert len(block.total) == len(expected.total)
    assert block.total == pytest.approx(expected.total, rel=1e-12, abs=0)
    assert all(isinstance(v, float) for v in block.total)


def strip_source(block: Block) -> Block:
    return dataclasses.replace(block, path="", line=0, report=None)


# ---------------------------------------------------------------------------------------------
# The fixtures themselves


def test_every_sample_file_has_expectations():
    """Every file in tests/data/fluent-samples/ is covered by EXPECTED, and vice versa."""
    on_disk = {p.name for p in DATA.iterdir() if p.name not in ("README.md", ".gitattributes")}
    assert on_disk == set(EXPECTED) == set(SHA256)


@pytest.mark.parametrize("name", sorted(SHA256))
def test_samples_are_unchanged(name):
    """The copied samples are byte-identical to the genuine files (SHA-256 pinned)."""
    assert hashlib.sha256((DATA / name).read_bytes()).hexdigest() == SHA256[name]


def test_pasted_sample_is_still_crlf():
    """The pasted sample keeps its CRLF endings (no bare LF), so the CRLF tests mean something."""
    data = (DATA / PASTED).read_bytes()
    assert data.count(b"\r\n") == 216
    assert data.count(b"\n") == data.count(b"\r\n")
    assert (DATA / ".gitattributes").read_text() == "* -text\n"


# ---------------------------------------------------------------------------------------------
# Genuine samples


@pytest.mark.parametrize("name", sorted(EXPECTED))
def test_genuine_sample_blocks(name):
    """Each genuine sample gives exactly the expected blocks, values typed from its text."""
    blocks = read_blocks(DATA / name)
    expected = EXPECTED[name]
    assert len(blocks) == len(expected)
    for block, exp in zip(blocks, expected, strict=True):
        assert_block(block, exp)
        assert block.path == str(DATA / name)
        assert block.where == f"{DATA / name}, line {exp.line}"


def test_read_blocks_accepts_str_path():
    """`read_blocks` takes a str as well as a Path, and records the path as given."""
    blocks = read_blocks(str(DATA / FX))
    assert [b.path for b in blocks] == [str(DATA / FX)] * 2


def test_fx_scalar_block_spelled_out():
    """The brief's example: FX gives vector Total (-412.50603, 0.04946984, -0.4883945) N and the
    scalar -412.50603 N along (1 0 0)."""
    vector, scalar = read_blocks(DATA / FX)
    assert vector.total == (-412.50603, 0.04946984, -0.4883945)
    assert scalar.total == (-412.50603,)
    assert scalar.direction == (1.0, 0.0, 0.0)
    assert scalar.center is None and vector.center is None and vector.direction is None


@pytest.mark.parametrize("name", [COPY, COPZ, TRN_REFVALS, TRN_COMMANDS, *REPORT_FILES])
def test_files_without_force_tables_parse_to_nothing(name):
    """CoP tables, transcripts and report files hold no force table: an empty list, no error."""
    assert read_blocks(DATA / name) == []
    assert parse_blocks(sample_text(name), name) == []


def test_cop_and_surface_integral_tables_are_not_force_tables():
    """The pasted file's CoP (lines 125-151) and surface-integral tables (152-) give no block,
    and the user's decimal-comma notes at the end do not raise."""
    lines = sample_lines(PASTED)
    assert lines[124].startswith("Center of Pressure")
    assert lines[153].strip() == "Integral"
    assert parse_blocks("\n".join(lines[124:]), "tail") == []


_PASTED_TWINS = [  # (index in the pasted file's blocks, single file, index in that file)
    (0, FX, 1),
    (1, FY, 1),
    (2, FZ, 1),
    (3, FX, 0),
    (4, MX, 1),
    (5, MY, 1),
    (6, MZ, 1),
    (7, MX, 0),
]


@pytest.mark.parametrize(("index", "name", "twin"), _PASTED_TWINS)
def test_crlf_pasted_file_matches_lf_single_files(index, name, twin):
    """The CRLF pasted console output gives the same blocks as the LF FX..MZ files; its table
    text is identical to theirs once CR is stripped."""
    pasted = read_blocks(DATA / PASTED)[index]
    single = read_blocks(DATA / name)[twin]
    assert strip_source(pasted) == strip_source(single)
    p_lines, s_lines = sample_lines(PASTED), sample_lines(name)
    span = slice(pasted.line - 1, pasted.line + 13)
    assert p_lines[span] == s_lines[single.line - 1 : single.line + 13]


# ---------------------------------------------------------------------------------------------
# Only the dimensional Total column is used


def test_total_is_dimensional_not_coefficient():
    """FX's scalar total is the Total (-412.50603 N), not the coefficient (-0.46665592), nor the
    Pressure or Viscous column; same for the vector and the 2022 tables."""
    vector, scalar = read_blocks(DATA / FX)
    assert scalar.total == (-412.50603,)
    assert scalar.total[0] not in (-0.46665592, -253.20957, -159.29646)
    assert vector.total == WG_FORCE
    assert vector.total != (-0.46665592, 5.5963773e-05, -0.00055250631)
    lift = read_blocks(DATA / TRN_2022)[1]
    assert lift.total == (4023.0988,) and lift.total != (2.0361926,)


def test_coefficient_columns_do_not_affect_totals():
    """Editing the coefficient and Pressure/Viscous columns of the Net rows changes no total."""
    lines = sample_lines(FX)
    assert lines[30].startswith("Net ") and lines[15].startswith("Net ")
    edited = lines.copy()
    edited[30] = (
        edited[30]
        .replace("-0.46665592", "99.999")
        .replace("-0.28644853", "-1e+30")
        .replace("-253.20957", "7")
        .replace("-159.29646", "8")
    )
    edited[15] = (
        edited[15]
        .replace("(-0.46665592 5.5963773e-05 -0.00055250631)", "(1 2 3)")
        .replace("(-253.20957 -8.4580245e-05 -0.50083932)", "(4 5 6)")
    )
    assert edited != lines
    assert parse_blocks("\n".join(edited), "x") == parse_blocks("\n".join(lines), "x")


# ---------------------------------------------------------------------------------------------
# Unit labels


@pytest.mark.parametrize(
    ("label", "scale"),
    [("n", 1.0), ("N", 1.0), ("lbf", 4.4482216152605), ("kN", 1000.0), ("dyne", 1e-5)],
)
def test_force_unit_label_converts_to_si(label, scale):
    """`Forces (lbf)` etc. (edited from FX) give totals in N; brackets may be () or []."""
    for brackets in ("()", "[]"):
        lines = sample_lines(FX)
        header = f"Forces {brackets[0]}{label}{brackets[1]}"
        lines[18] = lines[18].replace("Forces (n)", header)
        [block] = parse_blocks("\n".join(lines[17:]), "x")
        assert block.unit_label == label
        assert block.total == pytest.approx((-412.50603 * scale,), rel=1e-12)


@pytest.mark.parametrize(
    ("label", "force", "length"),
    [
        ("n-m", 1.0, 1.0),
        ("N-m", 1.0, 1.0),
        ("lbf-ft", 4.4482216152605, 0.3048),
        ("lbf-in", 4.4482216152605, 0.0254),
        ("N-mm", 1.0, 0.001),
    ],
)
def test_moment_unit_label_converts_total_and_center(label, force, length):
    """`Moments (lbf-ft)` etc. (edited from MX) scale the total by force*length and the moment
    centre by length; the axis is a direction and is not scaled."""
    lines = sample_lines(MX)
    lines[3] = lines[3].replace("Moments (n-m)", f"Moments [{label}]")
    lines[18] = lines[18].replace("Moments (n-m)", f"Moments ({label})")
    vector, scalar = parse_blocks("\n".join(lines), "x")
    assert vector.total == pytest.approx([v * force * length for v in WG_MOMENT], rel=1e-12)
    assert scalar.total == pytest.approx((-5.295065 * force * length,), rel=1e-12)
    for block in (vector, scalar):
        assert block.center == pytest.approx((-1.1323 * length, 0.0, 0.0), rel=1e-12)
    assert scalar.direction == (1.0, 0.0, 0.0)


@pytest.mark.parametrize("label", ["n", "N", "n-m", "N-m", "N-M"])
def test_si_labels_read_without_pint_equal_pints_conversion(label):
    """The SI labels' factors (read without pint: tvcaero.settings.units.SI_LABELS) are pint's."""
    assert units.fluent_label_units(label) == units._pint_label_units(label) == (1.0, 1.0)


def test_genuine_si_tables_are_read_without_importing_pint():
    """The genuine FX and MX tables (labels ``n``, ``n-m``) are read in a new interpreter
    without importing pint: the premise of the reduction's saving (tvcaero.settings.units)."""
    code = (
        "import sys; from tvcaero.cases.readers.fluent_tables import read_blocks; "
        "[read_blocks(p) for p in sys.argv[1:]]; print('pint' in sys.modules)"
    )
    paths = [str(DATA / FX), str(DATA / MX)]
    result = subprocess.run([sys.executable, "-c", code, *paths], capture_output=True, text=True)
    assert result.returncode == 0, result.stderr
    assert result.stdout.strip() == "False"


# ---------------------------------------------------------------------------------------------
# Line endings

ENDINGS = ("\n", "\r\n", "\r")


def join_lines(lines: list[str], endings) -> str:
    """Join `lines` (as from str.split('\\n')) with the given terminators, one per line break.

    A CR ending followed by an empty line ending in LF would read as one CRLF, so that LF is
    written as CRLF instead: the text keeps exactly len(lines) lines for every reader.
    """
    out = []
    previous = ""
    for line, ending in zip(lines[:-1], endings, strict=True):
        if previous == "\r" and line == "" and ending == "\n":
            ending = "\r\n"
        out.append(line + ending)
        previous = ending
    out.append(lines[-1])
    return "".join(out)


@pytest.mark.parametrize("name", TABLE_SAMPLES)
def test_line_endings_give_identical_blocks(name):
    """LF, CRLF, CR-only and mixed endings of the same text give identical blocks."""
    lines = sample_lines(name)
    breaks = len(lines) - 1
    reference = parse_blocks("\n".join(lines), name)
    assert reference  # the sample has tables
    variants = {
        "lf": "\n".join(lines),
        "crlf": "\r\n".join(lines),
        "cr": "\r".join(lines),
        "mixed": join_lines(lines, [ENDINGS[i % 3] for i in range(breaks)]),
        "mixed2": join_lines(lines, [ENDINGS[(i * 7 + 1) % 3] for i in range(breaks)]),
        "as-is": sample_text(name),
    }
    for kind, text in variants.items():
        assert parse_blocks(text, name) == reference, kind


@pytest.mark.parametrize("name", TABLE_SAMPLES)
def test_read_blocks_on_converted_files(name, tmp_path):
    """`read_blocks` on CRLF and CR-only copies of a sample gives its blocks, path aside."""
    lines = sample_lines(name)
    reference = [strip_source(b) for b in read_blocks(DATA / name)]
    for label, sep in (("crlf", "\r\n"), ("cr", "\r"), ("lf", "\n")):
        path = tmp_path / f"{label}.txt"
        path.write_bytes(sep.join(lines).encode())
        blocks = read_blocks(path)
        assert [strip_source(b) for b in blocks] == reference
        assert [b.line for b in blocks] == [e.line for e in EXPECTED[name]]
        assert {b.path for b in blocks} == {str(path)}


@settings(max_examples=100, deadline=None)
@given(name=st.sampled_from(TABLE_SAMPLES), data=st.data())
def test_random_line_endings_give_identical_blocks(name, data):
    """Any per-line mix of LF, CRLF and CR gives the same blocks as LF."""
    lines = sample_lines(name)
    endings = data.draw(
        st.lists(st.sampled_from(ENDINGS), min_size=len(lines) - 1, max_size=len(lines) - 1)
    )
    assert parse_blocks(join_lines(lines, endings), name) == parse_blocks("\n".join(lines), name)


def test_latin1_zone_name_is_read(tmp_path):
    """A file that is not UTF-8 (a Windows-1252 zone name) is still read."""
    data = (DATA / FX).read_bytes().replace(b"zapalnik", b"zapalni\xe9")
    path = tmp_path / "latin1.txt"
    path.write_bytes(data)
    blocks = read_blocks(path)
    assert [strip_source(b) for b in blocks] == [strip_source(b) for b in read_blocks(DATA / FX)]


def test_utf8_bom_before_first_table_is_ignored(tmp_path):
    """A UTF-8 byte-order mark (Notepad's 'UTF-8 with BOM') before a table on line 1 must not
    hide that table. KNOWN BUG: the BOM stays in line 1, the title does not match and the table
    is silently dropped."""
    table = "\n".join(sample_lines(FX)[17:])  # the scalar table, title on line 1
    path = tmp_path / "bom.txt"
    path.write_bytes(b"\xef\xbb\xbf" + table.encode())
    blocks = read_blocks(path)
    assert len(blocks) == 1
    assert blocks[0].total == (-412.50603,)


# ---------------------------------------------------------------------------------------------
# Writer fidelity: fluent_format rebuilds the genuine tables byte for byte

_PAREN = re.compile(r"\(([^()]*)\)")


def genuine_tables(lines: list[str]) -> list[tuple[int, int]]:
    """(title index, Net index) of each force/moment table, found without the parser."""
    spans = []
    for index, line in enumerate(lines):
        if line.startswith(("Forces", "Moments")):
            end = next(i for i in range(index, len(lines)) if lines[i].startswith("Net "))
            spans.append((index, end))
    return spans


def rebuild(table: list[str]) -> str:
    """Re-create a table with fluent_format from the numbers read off its text."""
    title, header = table[0], table[1]
    title_vectors = [tuple(float(t) for t in g.split()) for g in _PAREN.findall(title)]
    if title.startswith("Forces"):
        new_title = force_title(title_vectors[0] if title_vectors else None)
    else:
        new_title = moment_title(*title_vectors)
    assert new_title == title
    unit = re.search(r"(Forces|Moments) ([(\[])([^()\[\]]*)([)\]])", header)
    brackets = unit.group(2) + unit.group(4)
    vector = title == "Forces" or (title.startswith("Moments") and "Moment Axis" not in title)
    rows = []
    for line in table[3:]:
        if line.startswith("-----"):
            continue
        name = line.split()[0]
        if vector:
            cells = [tuple(float(t) for t in g.split()) for g in _PAREN.findall(line)]
        else:
            cells = [float(t) for t in line.split()[1:]]
        assert len(cells) == 6
        rows.append((name, cells))
    assert rows[-1][0] == "Net"
    return format_table(new_title, unit.group(3), rows, brackets=brackets)


@pytest.mark.parametrize(
    ("name", "count"),
    [(FX, 2), (FY, 2), (FZ, 2), (MX, 2), (MY, 2), (MZ, 2), (TRN_2022, 4), (PASTED, 8)],
)
def test_writer_reproduces_genuine_tables(name, count):
    """format_table/force_title/moment_title rebuild every genuine table byte for byte
    (column widths, 121/301-character padding, %.8g numbers, the 46-character overflow)."""
    lines = sample_lines(name)
    spans = genuine_tables(lines)
    assert len(spans) == count
    for start, end in spans:
        table = lines[start : end + 1]
        assert rebuild(table) == "\n".join(table) + "\n"


def test_mx_sample_exercises_vector_overflow():
    """MX really holds overflowing rows (302 and 303 characters), so the byte-for-byte writer
    test covers the one-space overflow rule."""
    lengths = {len(line) for line in sample_lines(MX)}
    assert {301, 302, 303} <= lengths


# ---------------------------------------------------------------------------------------------
# Bad input: FluentParseError naming the file and the line


def write_lines(tmp_path: Path, lines: list[str], name: str = "broken.txt") -> Path:
    path = tmp_path / name
    path.write_bytes("\n".join(lines).encode())
    return path


def assert_parse_error(path: Path, line: int, *words: str) -> FluentParseError:
    with pytest.raises(FluentParseError) as info:
        read_blocks(path)
    err = info.value
    assert err.path == str(path)
    assert err.line == line
    assert str(err).startswith(f"{path}, line {line}: ")
    for word in words:
        assert word in str(err)
    return err


# FX line numbers (1-based): 3 `Forces`, 4 unit header, 5 column header, 6-14 zones, 15 rule,
# 16 Net, 17 empty, 18 `Forces - Direction Vector (1 0 0)`, 19, 20, 21-29 zones, 30 rule, 31 Net.


def fx(edit=None) -> list[str]:
    lines = sample_lines(FX)
    assert lines[-1] == "" and len(lines) == 32
    assert lines[2] == "Forces" and lines[17].startswith("Forces - ")
    assert lines[14].startswith("-----") and lines[29].startswith("-----")
    assert lines[15].startswith("Net ") and lines[30].startswith("Net ")
    return lines


def test_truncated_mid_row(tmp_path):
    """A file cut in the middle of a zone row (line 25): the short row is named."""
    lines = fx()
    path = write_lines(tmp_path, [*lines[:24], lines[24][:40]])
    assert_parse_error(path, 25, "cells")


def test_truncated_at_line_end_without_newline(tmp_path):
    """A file cut after zone row 25 (no final newline): error on line 25, the last line."""
    path = write_lines(tmp_path, fx()[:25])
    assert_parse_error(path, 25, "truncated")


def test_table_cut_before_rule_mid_file(tmp_path):
    """The vector table loses its rule and Net row: error on line 15, the empty line where it
    stops."""
    lines = fx()
    del lines[14:16]
    assert_parse_error(write_lines(tmp_path, lines), 15, "truncated")


def test_next_title_inside_table(tmp_path):
    """The next table's title follows the zone rows directly: error on that line (15)."""
    lines = fx()
    del lines[14:17]
    assert lines[14].startswith("Forces - ")
    assert_parse_error(write_lines(tmp_path, lines), 15, "truncated")


def test_missing_net_row(tmp_path):
    """The vector table's Net row (line 16) is deleted: error on line 16."""
    lines = fx()
    del lines[15]
    assert_parse_error(write_lines(tmp_path, lines), 16, "Net")


def test_net_row_replaced_by_other_text(tmp_path):
    """The Net row is replaced by a GUI journal line: error on line 31."""
    lines = fx()
    lines[30] = '(cx-gui-do cx-activate-item "Force Reports*PanelButtons*PushButton1(OK)")'
    assert_parse_error(write_lines(tmp_path, lines), 31, "Net")


@pytest.mark.parametrize("bad", ["nan", "NaN", "-nan", "inf", "-inf", "1.#INF", "-1.#IND"])
def test_net_row_not_finite(tmp_path, bad):
    """`nan`/`inf` in the Net row's Total, scalar (line 31) or vector (line 16), is an error."""
    lines = fx()
    lines[30] = lines[30].replace("-412.50603", bad)
    assert_parse_error(write_lines(tmp_path, lines, "scalar.txt"), 31, repr(bad), "finite")
    lines = fx()
    lines[15] = lines[15].replace("(-412.50603 ", f"({bad} ")
    assert_parse_error(write_lines(tmp_path, lines, "vector.txt"), 16, repr(bad))


@pytest.mark.parametrize("bad", ["1,5", "12.3.4", "1.5d+03", "\u2212412.5", "0x1p3", "1e", "--1"])
def test_net_row_unparsable_number(tmp_path, bad):
    """An unparsable number (`1,5`, `12.3.4`, a Unicode minus, ...) in a Net row is an error."""
    lines = fx()
    lines[30] = lines[30].replace("-412.50603", bad)
    assert_parse_error(write_lines(tmp_path, lines, "scalar.txt"), 31, repr(bad))
    lines = fx()
    lines[15] = lines[15].replace("(-412.50603 ", f"({bad} ")
    assert_parse_error(write_lines(tmp_path, lines, "vector.txt"), 16, repr(bad))


def test_zone_row_unparsable_number(tmp_path):
    """A bad number in a zone row (korpus, line 23) is reported on that row's line."""
    lines = fx()
    lines[22] = lines[22].replace("-101.8881", "-101,8881")
    assert_parse_error(write_lines(tmp_path, lines), 23, "'-101,8881'")


def test_row_with_five_cells(tmp_path):
    """A scalar zone row (23), the scalar Net row (31) or a vector row (8) with 5 cells."""
    lines = fx()
    lines[22] = lines[22].rsplit(None, 1)[0]
    assert_parse_error(write_lines(tmp_path, lines, "zone.txt"), 23, "5 cells")
    lines = fx()
    lines[30] = lines[30].rsplit(None, 1)[0]
    assert_parse_error(write_lines(tmp_path, lines, "net.txt"), 31, "5 cells")
    lines = fx()
    lines[7] = lines[7][: lines[7].rindex("(")]
    assert_parse_error(write_lines(tmp_path, lines, "vector.txt"), 8, "5 cells")


def test_row_with_seven_cells(tmp_path):
    """A zone row with an extra cell (line 21) is an error too."""
    lines = fx()
    lines[20] = lines[20] + " 1.0"
    assert_parse_error(write_lines(tmp_path, lines), 21, "7 cells")


def test_vector_row_text_outside_cells(tmp_path):
    """A vector row with text between its (x y z) cells (line 7) is an error."""
    lines = fx()
    lines[6] = re.sub(r"\)\s+\(", ") 1.5 (", lines[6], count=1)
    assert_parse_error(write_lines(tmp_path, lines), 7, "outside")


def test_vector_cell_with_two_components(tmp_path):
    """A vector Net cell with two numbers (line 16) is an error."""
    lines = fx()
    lines[15] = lines[15].replace("(-412.50603 0.04946984 -0.4883945)", "(-412.50603 0.04946984)")
    assert_parse_error(write_lines(tmp_path, lines), 16, "three components")


@pytest.mark.parametrize(("deleted", "line"), [(3, 4), (18, 19)])
def test_title_without_unit_header(tmp_path, deleted, line):
    """A title whose unit header line was deleted: error on the line after the title."""
    lines = fx()
    del lines[deleted]
    assert_parse_error(write_lines(tmp_path, lines), line, "header")


def test_title_followed_by_text(tmp_path):
    """A user note titled `Forces` followed by prose: error on line after the title."""
    lines = fx()
    lines[3] = "computed at 10000 iterations"
    assert_parse_error(write_lines(tmp_path, lines), 4, "header")


def test_missing_column_header(tmp_path):
    """The `Zone Pressure Viscous Total ...` line (20) is deleted: error on line 20."""
    lines = fx()
    del lines[19]
    assert_parse_error(write_lines(tmp_path, lines), 20, "column header")


@pytest.mark.parametrize(("row", "old", "new"), [(3, "(n-m)", "(n)"), (18, "(n-m)", "[N]")])
def test_moment_unit_label_not_force_length(tmp_path, row, old, new):
    """A moment table whose unit label is a plain force (`Moments (n)`): error on its header."""
    lines = sample_lines(MX)
    lines[row] = lines[row].replace(f"Moments {old}", f"Moments {new}")
    assert_parse_error(write_lines(tmp_path, lines), row + 1, "does not fit a moment table")


def test_force_unit_label_is_a_moment(tmp_path):
    """A force table labelled `Forces (n-m)`: error on its header (line 19)."""
    lines = fx()
    lines[18] = lines[18].replace("Forces (n)", "Forces (n-m)")
    assert_parse_error(write_lines(tmp_path, lines), 19, "does not fit a force table")


def test_header_word_does_not_match_title(tmp_path):
    """A moment title over a `Forces (n)` header: error on the header (line 19)."""
    lines = sample_lines(MX)
    lines[18] = lines[18].replace("Moments (n-m)", "Forces (n)   ")
    assert_parse_error(write_lines(tmp_path, lines), 19, "Moments (unit)")


@pytest.mark.parametrize("label", ["furlong", "m", "kg", "n-m-m", "", "n-", "-m", "m-n"])
def test_unreadable_unit_label(tmp_path, label):
    """A unit label that is not a force (or not a force-length) is an error on line 19."""
    lines = fx()
    lines[18] = lines[18].replace("Forces (n)", f"Forces ({label})")
    assert_parse_error(write_lines(tmp_path, lines), 19, "unit label")


@pytest.mark.parametrize("label", ["1/0", "n/0", "*", "?", "N**N", "N{", "'", "\\", "3+"])
def test_malformed_unit_label_raises_fluent_parse_error(tmp_path, label):
    """Any unit label text must give FluentParseError on its header line (19). KNOWN BUG:
    units.fluent_label_units lets pint's ZeroDivisionError, AssertionError, TypeError and
    tokenize.TokenError through, and fluent._parse_table only catches ValueError."""
    lines = fx()
    lines[18] = lines[18].replace("Forces (n)", f"Forces ({label})")
    assert_parse_error(write_lines(tmp_path, lines), 19, "unit label")


def test_scaled_total_overflow_is_an_error(tmp_path):
    """A total that is finite as printed but overflows when converted to SI (-1.7e308 lbf) must
    not come back as -inf. KNOWN BUG: finiteness is checked only before the unit scale is
    applied, so the block's total is -inf (contrived: no real report holds such numbers)."""
    lines = fx()
    lines[18] = lines[18].replace("Forces (n)", "Forces (lbf)")
    lines[30] = lines[30].replace("-412.50603", "-1.7e308")
    assert_parse_error(write_lines(tmp_path, lines), 31, "finite")


@pytest.mark.parametrize("vector", ["(1 0)", "(1 0 nan)", "(1 0 1,5)", "(1 0 0 0)"])
def test_bad_title_vector(tmp_path, vector):
    """A title vector without three finite numbers is an error on the title line (18)."""
    lines = fx()
    lines[17] = lines[17].replace("(1 0 0)", vector)
    assert_parse_error(write_lines(tmp_path, lines), 18)


def test_parse_blocks_default_path_in_message():
    """`parse_blocks` without a path names the source `<text>` in its errors."""
    lines = fx()
    del lines[15]
    with pytest.raises(FluentParseError) as info:
        parse_blocks("\n".join(lines))
    assert info.value.path == "<text>" and info.value.line == 16
    assert str(info.value).startswith("<text>, line 16: ")


def test_parse_error_is_a_value_error():
    """FluentParseError is a ValueError (bad input, not a bug)."""
    assert issubclass(FluentParseError, ValueError)


@pytest.mark.parametrize(
    ("case", "keep", "line"),
    [
        ("cut after zone row 25", 25, 25),
        ("Net row of the last table deleted", 30, 30),
        ("file ends on a title", 18, 18),
    ],
)
def test_error_line_at_end_of_file_is_a_line_of_the_file(tmp_path, case, keep, line):
    """A file cut at a line end, WITH its final newline, is reported on its last line, as it is
    without the newline. KNOWN BUG: the parser reports line N+1, a line the file does not have
    (the empty string after the final newline counts as a line)."""
    lines = fx()[:keep]
    path = tmp_path / "cut.txt"
    path.write_bytes(("\n".join(lines) + "\n").encode())
    with pytest.raises(FluentParseError) as info:
        read_blocks(path)
    n_lines = len(path.read_text().splitlines())
    assert n_lines == keep
    assert 1 <= info.value.line <= n_lines, case
    assert info.value.line == line


# ---------------------------------------------------------------------------------------------
# Property tests: fuzzing


def parses_or_fluent_error(text: str, path: str = "fuzz") -> None:
    try:
        blocks = parse_blocks(text, path)
    except FluentParseError as err:
        assert err.path == path
        assert isinstance(err.line, int) and err.line >= 1
        assert str(err).startswith(f"{path}, line {err.line}: ")
        return
    for block in blocks:
        values = [*block.total, *(block.direction or ()), *(block.center or ())]
        assert all(math.isfinite(v) for v in values)
        assert len(block.total) == (1 if block.form == "scalar" else 3)


@settings(max_examples=200, deadline=None)
@given(st.text())
def test_fuzz_arbitrary_text(text):
    """Arbitrary text parses or raises FluentParseError, nothing else."""
    parses_or_fluent_error(text)


_ALL_TABLE_LINES = sorted({line for name in TABLE_SAMPLES for line in sample_lines(name)})


@settings(max_examples=200, deadline=None)
@given(
    st.lists(st.one_of(st.sampled_from(_ALL_TABLE_LINES), st.text(max_size=30)), max_size=40),
    st.sampled_from(ENDINGS),
)
def test_fuzz_shuffled_genuine_lines(lines, ending):
    """Genuine table lines in random order parse or raise FluentParseError only."""
    parses_or_fluent_error(ending.join(lines))


@st.composite
def mutated_samples(draw):
    lines = sample_lines(draw(st.sampled_from(TABLE_SAMPLES)))
    for _ in range(draw(st.integers(1, 6))):
        op = draw(st.sampled_from(("delete", "duplicate", "replace", "cut")))
        index = draw(st.integers(0, len(lines) - 1))
        if op == "delete" and len(lines) > 1:
            del lines[index]
        elif op == "duplicate":
            lines.insert(index, lines[index])
        elif op == "replace" and lines[index]:
            pos = draw(st.integers(0, len(lines[index]) - 1))
            char = draw(st.one_of(st.sampled_from("0-.e+( )nN,[]"), st.characters()))
            lines[index] = lines[index][:pos] + char + lines[index][pos + 1 :]
        elif op == "cut":
            lines = lines[: index + 1]
    return "\n".join(lines)


@settings(max_examples=200, deadline=None, suppress_health_check=[HealthCheck.too_slow])
@given(mutated_samples())
def test_fuzz_mutated_samples(text):
    """Genuine samples with lines deleted, duplicated, cut or characters replaced parse or raise
    FluentParseError, nothing else."""
    parses_or_fluent_error(text)


@settings(max_examples=200, deadline=None)
@given(st.text(alphabet=st.characters(blacklist_characters="()[]\r\n"), max_size=12))
def test_fuzz_unit_label(label):
    """Any text in FX's unit label parses or raises FluentParseError. KNOWN BUG: fails on labels
    such as `*` or `1/0` (see test_malformed_unit_label_raises_fluent_parse_error)."""
    lines = sample_lines(FX)
    lines[18] = lines[18].replace("Forces (n)", f"Forces ({label})")
    parses_or_fluent_error("\n".join(lines))


# ---------------------------------------------------------------------------------------------
# Property tests: round trip through the writer

FORCE_UNITS = {"n": 1.0, "N": 1.0, "lbf": 4.4482216152605, "kN": 1000.0}
MOMENT_UNITS = {
    "n-m": (1.0, 1.0),
    "N-m": (1.0, 1.0),
    "lbf-ft": (4.4482216152605, 0.3048),
    "lbf-in": (4.4482216152605, 0.0254),
    "N-mm": (1.0, 0.001),
}
NUMBERS = st.floats(-1e300, 1e300, allow_nan=False, allow_infinity=False).filter(
    lambda v: v == 0 or abs(v) > 1e-290  # scaled subnormals could differ in the last ulp
)
ZONES = st.from_regex(r"[A-Za-z_][A-Za-z0-9_\-]{0,24}", fullmatch=True).filter(
    lambda name: name != "Net"
)
_JUNK_BLOCKS = [
    ['(cx-gui-do cx-activate-item "Force Reports*PanelButtons*PushButton1(OK)")'],
    ['(cx-gui-do cx-activate-item "x")'],
    ["> /report/forces/wall-forces", ""],
    ['> /report/forces/wall-forces yes 1 0 0 yes "FX" '],
    ['                                    "Force Report"', ""],
    [""],
    sample_lines(COPY)[2:15],  # a genuine centre-of-pressure table
    sample_lines(PASTED)[152:166],  # a genuine surface-integral table
    sample_lines(PASTED)[-4:],  # the user's decimal-comma notes
    sample_lines(TRN_REFVALS)[25:30],  # reference-values printout
]
JUNK_LINE = st.text(alphabet=st.characters(blacklist_characters="\r\n"), max_size=40).filter(
    lambda s: not s.rstrip().startswith(("Forces", "Moments"))
)
JUNK = st.lists(
    st.one_of(st.sampled_from(_JUNK_BLOCKS), JUNK_LINE.map(lambda s: [s])), max_size=3
).map(lambda blocks: [line for block in blocks for line in block])


def rounded(value: float, fmt: str) -> float:
    return float(fmt % value)


@st.composite
def tables(draw):
    """A random table written by fluent_format, with what the parser should read from it."""
    kind = draw(st.sampled_from(("force", "moment")))
    form = draw(st.sampled_from(("scalar", "vector")))
    brackets = draw(st.sampled_from(("()", "[]")))
    vec3 = st.tuples(NUMBERS, NUMBERS, NUMBERS)
    direction = draw(vec3) if form == "scalar" else None
    if kind == "force":
        label = draw(st.sampled_from(sorted(FORCE_UNITS)))
        scale, length = FORCE_UNITS[label], 1.0
        title = force_title(direction)
        center = None
    else:
        label = draw(st.sampled_from(sorted(MOMENT_UNITS)))
        force, length = MOMENT_UNITS[label]
        scale = force * length
        center = draw(vec3)
        title = moment_title(center, direction)
    cell = NUMBERS if form == "scalar" else vec3
    cells = st.lists(cell, min_size=6, max_size=6)
    rows = draw(st.lists(st.tuples(ZONES, cells), max_size=6))
    net = draw(cells)
    text = format_table(title, label, [*rows, ("Net", net)], brackets=brackets)
    total = (net[2],) if form == "scalar" else net[2]
    expected = Expected(
        kind,
        form,
        tuple(rounded(v, "%.8g") * scale for v in total),
        None if direction is None else tuple(rounded(v, "%g") for v in direction),
        None if center is None else tuple(rounded(v, "%g") * length for v in center),
        label,
        0,  # filled in by documents()
    )
    return text, expected


@st.composite
def documents(draw):
    """Several random tables with junk lines between them and random line endings."""
    lines: list[str] = []
    expected = []
    for text, exp in draw(st.lists(tables(), max_size=4)):
        lines += draw(JUNK)
        expected.append(exp._replace(line=len(lines) + 1))
        lines += text.split("\n")[:-1]
    lines += draw(JUNK)
    lines.append("")  # final line break, or none if the last ending is dropped below
    style = draw(st.sampled_from(("lf", "crlf", "cr", "mixed")))
    if style == "mixed":
        endings = draw(
            st.lists(st.sampled_from(ENDINGS), min_size=len(lines) - 1, max_size=len(lines) - 1)
        )
    else:
        endings = [{"lf": "\n", "crlf": "\r\n", "cr": "\r"}[style]] * (len(lines) - 1)
    text = join_lines(lines, endings)
    if draw(st.booleans()):
        text = text.rstrip("\r\n")  # only empty lines after the last table go
    return text, expected


@settings(max_examples=200, deadline=None, suppress_health_check=[HealthCheck.too_slow])
@given(documents())
def test_round_trip_random_tables(document):
    """Tables written by fluent_format between junk lines, with any line endings, parse back to
    their %.8g-rounded Net Totals times the unit scale, %g-rounded directions and centres, and
    the right title lines."""
    text, expected = document
    blocks = parse_blocks(text, "round-trip")
    assert len(blocks) == len(expected)
    for block, exp in zip(blocks, expected, strict=True):
        assert block.kind == exp.kind
        assert block.form == exp.form
        assert block.unit_label == exp.unit_label
        assert block.line == exp.line
        assert block.total == pytest.approx(exp.total, rel=1e-12, abs=0)
        assert block.direction == exp.direction
        if exp.center is None:
            assert block.center is None
        else:
            assert block.center == pytest.approx(exp.center, rel=1e-12, abs=0)

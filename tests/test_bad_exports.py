"""Exports that must stop the reduction with one message naming the file (issue 10).

Every bad input is a copy of a genuine sample (tests/data/fluent-samples) or of a bundled
export (cfd_exports/) made bad: truncated, blanked, re-encoded, given a NUL, concatenated, or
read with a wrong frame. Expected numbers are read from the files here, not from the code.
"""

from __future__ import annotations

import contextlib
import copy
import dataclasses
import math
import re
from pathlib import Path

import numpy as np
import pandas as pd
import pytest
import yaml
from hypothesis import HealthCheck, example, given, settings
from hypothesis import strategies as st

from conftest import reduced
from tvcaero.cases.readers.fluent_reports import parse_report_file
from tvcaero.cases.readers.fluent_tables import latest_tables, parse_blocks, read_blocks
from tvcaero.errors import FitError, FluentParseError, ReductionError, TvcaeroError
from tvcaero.fit.fitting import fit_coefficient
from tvcaero.settings.config import load_settings

ROOT = Path(__file__).resolve().parent.parent
SAMPLES = ROOT / "tests" / "data" / "fluent-samples"
EXPORTS = ROOT / "cfd_exports"
FX, FY, FZ = (SAMPLES / f"frp-fluent15-wgryglas-{n}.txt" for n in ("FX", "FY", "FZ"))
AIRFOIL = SAMPLES / "transcript-excerpt-fluent2022R2-adipatel28-airfoil-forces.txt"
LIFT_RFILE = SAMPLES / "report-file-fluent2022R2-adipatel28-airfoil-lift-rfile.out"
CONFIG = yaml.safe_load((ROOT / "config.yaml").read_text())
MANIFEST = pd.read_csv(EXPORTS / "cases.csv")


def _settings(**frame_changes):
    config = copy.deepcopy(CONFIG)
    config["exports"]["frame"].update(frame_changes)
    return load_settings(config)


def _state(alpha_deg: float, mach: float) -> dict:
    freestream = load_settings(copy.deepcopy(CONFIG)).freestream
    return {
        "alpha_deg": alpha_deg,
        "mach": mach,
        "pressure": freestream.pressure,
        "temperature": freestream.temperature,
        "gamma": freestream.gamma,
        "gas_constant": freestream.gas_constant,
    }


def _reduce(path: Path, alpha_deg: float = 2.5, mach: float = 0.5, cfg=None, reports=None):
    cfg = cfg or _settings()
    return reduced(
        [str(path)],
        case=path.name,
        file=path.name,
        state=_state(alpha_deg, mach),
        settings=reports or cfg.reduction,
    )


def _refused(path: Path, *words: str, **kwargs) -> str:
    """Reduce `path`; it must raise one TvcaeroError naming it and saying `words`."""
    with pytest.raises(TvcaeroError) as caught:
        _reduce(path, **kwargs)
    message = str(caught.value)
    assert str(path) in message
    for word in words:
        assert word in message
    return message


def _bad_copy(tmp_path: Path, source: Path, data: bytes, name: str | None = None) -> Path:
    target = tmp_path / (name or source.name)
    target.write_bytes(data)
    return target


# --- empty, blank, binary and UTF-16 files ----------------------------------------------------


def test_empty_export_says_empty(tmp_path):
    """A bundled export cut to 0 bytes: 'empty (0 bytes)', not 'no force table found'."""
    path = _bad_copy(tmp_path, EXPORTS / "alpha2.5_mach0.5.frp", b"")
    _refused(path, "empty (0 bytes)", "write the export again")


def test_blank_export_says_only_whitespace(tmp_path):
    """The FX sample with every non-blank byte removed: only its whitespace is left."""
    blank = re.sub(rb"\S", b"", FX.read_bytes())
    path = _bad_copy(tmp_path, FX, blank)
    _refused(path, f"only whitespace ({len(blank)} bytes)")


def test_nul_byte_says_binary_and_its_offset(tmp_path):
    """A NUL inserted at byte 1000 of a bundled export: binary, at byte 1000."""
    data = (EXPORTS / "alpha2.5_mach0.5.frp").read_bytes()
    path = _bad_copy(tmp_path, EXPORTS / "alpha2.5_mach0.5.frp", data[:1000] + b"\0" + data[1000:])
    _refused(path, "binary", "byte 1000 is NUL")


@pytest.mark.parametrize("order", ["LE", "BE"])
def test_utf16_without_bom_says_resave_as_utf8(tmp_path, order):
    """The FX sample re-encoded as UTF-16 without a byte-order mark is refused with the
    encoding it has and the command that re-saves it."""
    data = FX.read_text(encoding="ascii").encode(f"utf-16-{order.lower()}")
    path = _bad_copy(tmp_path, FX, data)
    _refused(path, f"UTF-16{order} text without a byte-order mark", "re-save it as UTF-8")


def test_utf16_with_bom_still_reads_as_the_original():
    """With its BOM (a PowerShell redirect) UTF-16 is decoded: the same tables as the file."""
    data = b"\xff\xfe" + FX.read_text(encoding="ascii").encode("utf-16-le")
    from tvcaero.cases.readers.fluent_tables import decode

    assert parse_blocks(decode(data, "fx"), str(FX)) == read_blocks(FX)


def test_utf16_with_bom_cut_mid_character_names_the_byte(tmp_path):
    """A UTF-16 file cut to an odd length: the byte where decoding stops, not a traceback."""
    data = (b"\xff\xfe" + FX.read_text(encoding="ascii").encode("utf-16-le"))[:1001]
    path = _bad_copy(tmp_path, FX, data)
    _refused(path, "byte 1000 is not UTF-16")


# --- empty report files -----------------------------------------------------------------------


def _lift_reports():
    config = copy.deepcopy(CONFIG)
    config["report_definitions"] = {"lift": {"kind": "force", "direction": "wind_lift"}}
    return load_settings(config).reduction


@pytest.mark.parametrize(
    ("lines", "words"),
    [
        (3, ["line 4: ", "only its header, no rows of values"]),
        (1, ["line 1: ", "too short for a report file: it ends after its title line"]),
        (0, ["empty (0 bytes)"]),
    ],
)
def test_empty_report_file_says_what_is_missing(tmp_path, lines, words):
    """The genuine lift-rfile.out cut to its header, its title or nothing."""
    kept = b"".join(LIFT_RFILE.read_bytes().splitlines(keepends=True)[:lines])
    path = _bad_copy(tmp_path, LIFT_RFILE, kept, "lift-rfile.out")
    _refused(path, *words, reports=_lift_reports())


# --- two cases' tables in one file ------------------------------------------------------------


def _title_lines(path: Path, title: str) -> list[int]:
    lines = path.read_text().splitlines()
    return [i + 1 for i, line in enumerate(lines) if line.strip() == title]


def test_two_cases_concatenated_are_refused_with_both_lines(tmp_path):
    """`cat alpha2.5_mach0.7.frp alpha5_mach0.7.frp`, listed once: refused, naming the line of
    each global Forces table and of the second "Force Report" title (before: the α = 5° tables
    replaced the α = 2.5° ones, exit 0)."""
    first, second = EXPORTS / "alpha2.5_mach0.7.frp", EXPORTS / "alpha5_mach0.7.frp"
    path = _bad_copy(tmp_path, first, first.read_bytes() + second.read_bytes())
    offset = len(first.read_text().splitlines())
    forces = _title_lines(first, "Forces")[0]
    report = _title_lines(second, '"Force Report"')[0] + offset
    message = _refused(path, alpha_deg=2.5, mach=0.7)
    assert f"table at line {forces + offset} differs from the one at line {forces}" in message, (
        message
    )
    assert f'"Force Report" title at line {report} starts a second report' in message
    assert "two exports of two solutions concatenated" in message


def test_one_solution_written_in_several_reports_is_kept(tmp_path):
    """Fluent's FX, FY and FZ files of one run, concatenated: their global Forces tables are
    equal, so the file gives the tables of the three files (the last global one kept)."""
    path = _bad_copy(tmp_path, FX, b"".join(p.read_bytes() for p in (FX, FY, FZ)))
    kept = latest_tables(read_blocks(path))
    separate = [read_blocks(p) for p in (FX, FY, FZ)]
    fx, fy, fz = ([b.total for b in blocks] for blocks in separate)
    assert [b.total for b in kept] == [
        fx[1],
        fy[1],
        *fz,
    ]  # FX, FY: along x, y; FZ: the last global table, along z


def test_transcript_history_keeps_its_last_table(tmp_path):
    """A transcript (no "Force Report" titles) may print a table at several iterations: the
    genuine airfoil transcript with its first global table's Net row altered still reduces,
    to its last table."""
    text = AIRFOIL.read_text()
    net = re.search(r"^Net .*$", text, re.MULTILINE)
    altered = (
        text[: net.start()] + net.group().replace("4019.3729", "3999.0001") + text[net.end() :]
    )
    blocks = latest_tables(parse_blocks(altered, "airfoil.trn"))
    assert [b.line for b in blocks if b.form == "vector"] == [_title_lines(AIRFOIL, "Forces")[1]]


# --- a lift axis the forces contradict --------------------------------------------------------


def _net_vector(path: Path) -> np.ndarray:
    """The Total of the first global table's Net row, read from the text."""
    net = re.search(r"^Net .*$", path.read_text(), re.MULTILINE).group()
    return np.array(re.findall(r"\(([^()]*)\)", net)[2].split(), float)


def test_lift_along_the_half_models_normal_is_refused(tmp_path):
    """The bundled half model (cut at y = 0) with lift_at_zero_alpha [0, 1, 0]: at α = 2.5° the
    'lift' is the half model's side force, −0.0436·Fx + 0.999·Fy < 0 (before: the fit failed
    in lmfit, naming no file)."""
    path = EXPORTS / "alpha2.5_mach0.5.frp"
    force = _net_vector(path)
    alpha = math.radians(2.5)
    lift = -math.sin(alpha) * force[0] + math.cos(alpha) * force[1]
    assert lift < 0
    message = _refused(path, cfg=_settings(lift_at_zero_alpha=[0, 1, 0]))
    assert f"is {lift:.6g} N (against the sign of α)" in message
    assert (
        f"along the pitch axis [0.0, 0.0, 1.0] (normal to the plane of exports.frame) is "
        f"{force[2]:.6g} N" in message
    )
    assert "lift_at_zero_alpha [0.0, 1.0, 0.0]" in message


def test_lift_out_of_the_plane_of_a_2d_case_is_negligible():
    """The genuine 2D airfoil transcript (lift along y, z = 0) read with lift along z: at α = 2°
    the lift, sin 2°·193.77 N, is under 1 % of the 4019 N force along the pitch axis."""
    cfg = _settings(lift_at_zero_alpha=[0, 0, 1])
    settings = dataclasses.replace(cfg.reduction, half_domain=False)
    with pytest.raises(ReductionError, match=r"is 6\.7\d+ N \(negligible\)") as caught:
        reduced(
            [str(AIRFOIL)],
            case="airfoil",
            file="airfoil",
            state=_state(2.0, 0.2),
            settings=settings,
        )
    assert str(AIRFOIL) in str(caught.value)
    assert math.sin(math.radians(2)) * 193.77163 == pytest.approx(6.76, abs=0.01)


def test_failed_fit_names_the_coefficient_and_the_files():
    """With lift_at_zero_alpha [0, -1, 0] the bundled cases pass the reduction (the side force
    has the sign of α) but C_M is the yaw moment, nonzero at α = 0, which the odd model cannot
    fit: lmfit's failure becomes a FitError naming C_M, each file and what to check."""
    cfg = _settings(lift_at_zero_alpha=[0, -1, 0])
    records = [
        _reduce(EXPORTS / row.file, row.alpha_deg, row.mach, cfg=cfg)
        for row in MANIFEST.itertuples()
    ]
    frame = pd.DataFrame(records)
    with pytest.raises(FitError) as caught:
        fit_coefficient("CM", frame["alpha_deg"], frame["mach"], frame["CM"], frame["file"])
    message = str(caught.value)
    assert message.startswith("CM: the least-squares fit to 18 cases failed")
    for row in MANIFEST.itertuples():
        assert f"{row.file} (α = {row.alpha_deg:g}°, M = {row.mach:g}, CM = " in message
    assert "exports.frame" in message


# --- no input gives anything but a parsed result or a FluentParseError -----------------------


_SAMPLE = FX.read_bytes()


@st.composite
def _spoiled_sample(draw) -> bytes:
    """The FX sample cut and given arbitrary bytes at an arbitrary place."""
    cut = draw(st.integers(0, len(_SAMPLE)))
    where = draw(st.integers(0, cut))
    return _SAMPLE[:where] + draw(st.binary(max_size=40)) + _SAMPLE[where:cut]


@settings(
    max_examples=150, deadline=None, suppress_health_check=[HealthCheck.function_scoped_fixture]
)
@given(data=st.one_of(st.binary(max_size=400), _spoiled_sample()))
@example(data=b"\xff\xfeA")  # a UTF-16 BOM, then half a character (a UnicodeDecodeError before)
def test_any_bytes_reduce_or_raise_a_tvcaero_error(tmp_path, data):
    """Arbitrary bytes, or a genuine export spoiled by them, as the one export of a case:
    the reduction returns a record or raises a TvcaeroError, never another exception."""
    path = tmp_path / "case.frp"
    path.write_bytes(data)
    with contextlib.suppress(TvcaeroError):
        _reduce(path, alpha_deg=0.0)


@settings(max_examples=150, deadline=None)
@given(text=st.text(max_size=300))
def test_any_text_parses_or_raises_fluent_parse_error(text):
    """Any text, as a table file or as a report file: a result or a FluentParseError."""
    for parse in (parse_blocks, parse_report_file):
        with contextlib.suppress(FluentParseError):
            parse(text, "x")

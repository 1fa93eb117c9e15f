"""The SU2 reader (`tvcaero.cases.readers.su2`, `su2_config`, `su2_format`), the cfg found beside a
history by the manifest, the stated state checked against the manifest, and the SU2 form of the
bundled example.

Expected values are typed from the genuine samples in tests/data/cfd-samples/ (SOURCES.md), or
computed in the test by another route (Python's csv module and SU2's wind-axis formulas).
"""

from __future__ import annotations

import copy
import csv
import math
import shutil
from pathlib import Path

import numpy as np
import pytest
import yaml
from hypothesis import given, settings
from hypothesis import strategies as st

from conftest import ROOT, reduced
from tvcaero.cases.manifest import read_manifest
from tvcaero.cases.readers import su2
from tvcaero.cases.readers.dispatch import reader_of
from tvcaero.cases.readers.su2_config import parse_config
from tvcaero.errors import ManifestError, ReductionError, SU2ParseError
from tvcaero.example.su2 import write_su2_example
from tvcaero.example.su2_format import format_history
from tvcaero.example.table2 import example_cases
from tvcaero.settings.config import load_settings

DATA = Path(__file__).parent / "data" / "cfd-samples"
V8 = DATA / "su2-v8.3.0-nwyawka-history-TRIMMED.csv"
V8_CFG = DATA / "su2-v8.3.0-nwyawka-su2_config_cruise.cfg"
V7 = DATA / "su2-v7plus-farrasarira-history-AERO_COEFF-only-TRIMMED.csv"
V7_CFG = DATA / "su2-v7plus-farrasarira-SU2_config.cfg"
SHIPPED = yaml.safe_load((ROOT / "config.yaml").read_text())


def _settings(lift=(0, 1, 0), window=20, half=False, area="1 m^2", length="1 m", center="0.25 m"):
    """The shipped config as a 2-D SU2 case needs it (freestream +x, lift +y), SI."""
    config = copy.deepcopy(SHIPPED)
    config["exports"]["frame"] = {
        "freestream_at_zero_alpha": [1, 0, 0],
        "lift_at_zero_alpha": list(lift),
    }
    config["exports"]["half_domain"] = half
    config["reference"] = {"area": area, "length": length, "moment_center": [center, "0 m", "0 m"]}
    config["geometry"]["nose_tip"] = ["0 m", "0 m", "0 m"]
    config["convergence"]["window"] = window
    return load_settings(config).reduction


def _state(alpha, mach, pressure=101325.0, temperature=288.15):
    return {
        "alpha_deg": alpha,
        "mach": mach,
        "pressure": pressure,
        "temperature": temperature,
        "gamma": 1.4,
        "gas_constant": 287.05,
    }


def _case(tmp_path, history=V7, cfg=V7_CFG, edit=None, cfg_edit=None) -> list[str]:
    """Copies of a sample history and its cfg, optionally edited (text → text)."""
    h, c = tmp_path / "history.csv", tmp_path / "run.cfg"
    text = history.read_bytes().decode()
    h.write_bytes((edit(text) if edit else text).encode())
    cfg_text = cfg.read_bytes().decode()
    c.write_bytes((cfg_edit(cfg_text) if cfg_edit else cfg_text).encode())
    return [str(h), str(c)]


def _csv_rows(path: Path) -> tuple[list[str], list[list[float]]]:
    """The sample read with Python's csv module (another route than the reader's)."""
    with path.open(newline="") as handle:
        rows = list(csv.reader(handle))
    names = [n.strip().strip('"') for n in rows[0]]
    return names, [[float(v) for v in row] for row in rows[1:]]


# --- the genuine samples ---------------------------------------------------------------------


def test_v8_history_parses_with_its_values():
    """nwyawka (v8.3.0, LF, 33 columns): values typed from the file's first and last rows."""
    history = su2.parse_history(V8.read_text(), str(V8))
    assert len(history.columns) == 33 and history.values.shape == (80, 33)
    assert history.columns[:4] == ("Time_Iter", "Outer_Iter", "Inner_Iter", "rms[Rho]")
    assert "Secondary_Over_Uniformity" in history.columns and history.columns[-1] == "Buffet"
    assert history.index_name == "Inner_Iter"
    assert history.index[:2].tolist() == [0, 1] and history.index[-1] == 4999
    assert history.index[59] == 59 and history.index[60] == 4980  # the trimmed jump
    assert history.column("CD")[0] == 1.242282298 and history.column("CL")[0] == 3.478223888
    assert history.column("CMz")[-1] == 0.3921570932
    assert history.column("CFx")[-1] == -0.01081664249
    assert history.column("CFy")[-1] == 0.4814327202
    assert history.column("RefForce")[-1] == 401.9977987
    assert history.column("Buffet")[0] == 1.356845439e-05


def test_v7_crlf_history_without_iterations_parses_with_its_values():
    """farrasarira (CRLF, AERO_COEFF only): no iteration column, so the row number counts."""
    history = su2.parse_history(V7.read_bytes().decode(), str(V7))
    assert history.columns == (
        "RefForce", "CD", "CL", "CSF", "CMx", "CMy", "CMz", "CFx", "CFy", "CFz", "CEff", "Buffet",
    )  # fmt: skip
    assert history.index_name is None and history.index.tolist() == list(range(80))
    assert history.column("RefForce")[0] == 14525.13454
    assert history.column("CD")[0] == 0.1766532149 and history.column("CL")[-1] == 0.8303048237
    assert history.column("CMz")[-1] == 0.1020946759 and history.column("CEff")[-1] == 39.56392662


@pytest.mark.parametrize(
    ("path", "expected"),
    [
        (V8_CFG, {"AOA": (3.0, 16), "MACH_NUMBER": (0.075, 15), "REF_LENGTH": (0.142, 27),
                  "REF_AREA": (1.0, 28), "REF_ORIGIN_MOMENT_X": (0.25, 24),
                  "FREESTREAM_TEMPERATURE": (288.15, 19), "SIDESLIP_ANGLE": (0.0, 17),
                  "FREESTREAM_PRESSURE": (101325.0, None), "GAMMA_VALUE": (1.4, None)}),
        (V7_CFG, {"AOA": (2.79, 24), "MACH_NUMBER": (0.734, 19), "REF_LENGTH": (1.0, 45),
                  "REF_AREA": (1.0, 48), "REF_ORIGIN_MOMENT_X": (0.25, 40),
                  "REF_ORIGIN_MOMENT_Z": (0.0, 42), "FREESTREAM_TEMPERATURE": (288.15, 27)}),
    ],
)  # fmt: skip
def test_genuine_cfgs_give_their_reference_values_and_lines(path, expected):
    """Values and lines typed from the cfgs (V7's is CRLF with `NAME = value` spacing)."""
    cfg = parse_config(path.read_bytes().decode(), str(path))
    assert {name: cfg.number(name) for name in expected} == expected
    assert cfg.word("SOLVER") == "RANS" and cfg.word("TABULAR_FORMAT") == "CSV"


def test_samples_are_read_by_the_su2_reader():
    for path in (V8, V8_CFG, V7, V7_CFG):
        assert reader_of(str(path), path.read_bytes().decode(), _settings()) is su2


def test_genuine_2d_case_reduces_to_su2s_own_coefficients(tmp_path):
    """V7 at its AOA 2.79°, M 0.734, with the cfg's S = 1 m², d = 1 m and origin (0.25, 0, 0)
    as the config's reference: C_L, C_D, C_M are the means of the file's CL, CD, CMz over the
    last 20 rows (read with the csv module), to SU2's 10 printed digits. The body-axis
    columns are used, so this also checks SU2's wind-axis definitions on a genuine file."""
    record = reduced(
        _case(tmp_path), case="c", file="c", state=_state(2.79, 0.734), settings=_settings()
    )
    names, rows = _csv_rows(V7)
    means = {n: float(np.mean([r[names.index(n)] for r in rows[-20:]])) for n in names}
    assert record["CL"] == pytest.approx(means["CL"], rel=1e-8)
    assert record["CD"] == pytest.approx(means["CD"], rel=1e-8)
    assert record["CM"] == pytest.approx(means["CMz"], rel=1e-8)  # pitch axis x × y = +z
    assert sorted(record["convergence"]) == ["CFx", "CFy", "CMz"]
    q = 0.5 * 1.4 * 101325 * 0.734**2
    assert record["convergence"]["CFy"]["mean"] == pytest.approx(means["CFy"] * q, rel=1e-12)


def test_wind_axis_columns_are_used_when_the_body_axis_ones_are_missing(tmp_path):
    """V8 with CFx, CFy, CFz removed: CL and CD (at AOA 3°) give the same coefficients as the
    body-axis columns of the original, which are SU2's CD = CFx cos α + CFy sin α."""

    def drop_body(text):
        lines = text.split("\n")
        names = [n.strip().strip('"') for n in lines[0].split(",")]
        keep = [i for i, n in enumerate(names) if n not in ("CFx", "CFy", "CFz")]
        return "\n".join(
            ",".join(line.split(",")[i] for i in keep) if line else line for line in lines
        )

    settings_2d = _settings(length="0.142 m")
    state = _state(3.0, 0.075)
    wind = reduced(
        _case(tmp_path, V8, V8_CFG, drop_body), case="c", file="c", state=state,
        settings=settings_2d,
    )  # fmt: skip
    assert sorted(wind["convergence"]) == ["CD", "CL", "CMz"]
    names, rows = _csv_rows(V8)
    last = {n: float(np.mean([r[names.index(n)] for r in rows[-20:]])) for n in names}
    alpha = math.radians(3.0)
    assert wind["CD"] == pytest.approx(
        last["CFx"] * math.cos(alpha) + last["CFy"] * math.sin(alpha), rel=1e-7
    )
    assert wind["CL"] == pytest.approx(
        -last["CFx"] * math.sin(alpha) + last["CFy"] * math.cos(alpha), rel=1e-7
    )
    assert wind["CM"] == pytest.approx(last["CMz"], rel=1e-8)


# --- bad inputs: one message naming file and line --------------------------------------------


def test_a_truncated_row_is_named(tmp_path):
    """The last row cut in the middle (SU2 stopped while writing): line 81 of 81."""
    files = _case(tmp_path, edit=lambda t: t[: t.rindex(",") - 3] + "\r\n")
    with pytest.raises(
        SU2ParseError, match=r"history\.csv, line 81: the row has 11 values, the header names 12"
    ):
        reduced(files, case="c", file="c", state=_state(2.79, 0.734), settings=_settings())


def test_a_cfg_without_ref_area_is_refused(tmp_path):
    files = _case(tmp_path, cfg_edit=lambda t: t.replace("REF_AREA= 1.0", "% REF_AREA removed"))
    with pytest.raises(SU2ParseError, match=r"run\.cfg: the SU2 config does not set REF_AREA"):
        reduced(files, case="c", file="c", state=_state(2.79, 0.734), settings=_settings())


def test_missing_columns_are_listed(tmp_path):
    """Only CD of the force columns left: the message lists CFx, CFy and CL as missing."""

    def only_cd(text):
        lines = text.split("\r\n")
        names = [n.strip().strip('"') for n in lines[0].split(",")]
        keep = [i for i, n in enumerate(names) if n not in ("CFx", "CFy", "CL")]
        return "\r\n".join(
            ",".join(line.split(",")[i] for i in keep) if line else line for line in lines
        )

    with pytest.raises(
        SU2ParseError, match=r"history\.csv, line 1: .*lacks \['CFx', 'CFy', 'CL'\]"
    ):
        reduced(
            _case(tmp_path, edit=only_cd), case="c", file="c", state=_state(2.79, 0.734),
            settings=_settings(),
        )  # fmt: skip


_STATE_MESSAGES = [
    (
        _state(2.5, 0.734),
        r"run\.cfg, line 24: AOA = 2\.79, but the case's alpha_deg is 2\.5 "
        r"\(the manifest's alpha_deg\)",
    ),
    (_state(2.79, 0.7), r"run\.cfg, line 19: MACH_NUMBER = 0\.734, but the case's mach is 0\.7"),
    (
        _state(2.79, 0.734, pressure=90000.0),
        r"run\.cfg: FREESTREAM_PRESSURE is not set, so the solver used its default 101325",
    ),
]


@pytest.mark.parametrize(("state", "message"), _STATE_MESSAGES)
def test_a_manifest_state_other_than_the_cfgs_is_refused(tmp_path, state, message):
    with pytest.raises(ReductionError, match=message):
        reduced(_case(tmp_path), case="c", file="c", state=state, settings=_settings())


def test_a_frame_that_is_not_su2s_is_refused(tmp_path):
    config = copy.deepcopy(SHIPPED)
    config["exports"]["frame"]["freestream_at_zero_alpha"] = [-1, 0, 0]
    config["geometry"]["nose_tip"] = ["2 m", "0 m", "0 m"]  # the CG stays aft of the nose
    with pytest.raises(SU2ParseError, match=r"is not SU2's"):
        reduced(
            _case(tmp_path), case="c", file="c", state=_state(2.79, 0.734),
            settings=load_settings(config).reduction,
        )  # fmt: skip


# --- the layout written, and the cfg found beside the history --------------------------------


@pytest.mark.parametrize("path", [V8, V7])
def test_the_writer_reproduces_the_genuine_samples_byte_for_byte(path):
    raw = path.read_bytes().decode()
    history = su2.parse_history(raw, str(path))
    assert format_history(history.columns, history.values, "\r\n" if "\r\n" in raw else "\n") == raw


_NAMES = st.text(
    "ABCDEFGHIJKLMNOPQRSTUVWXYZabcdefghijklmnopqrstuvwxyz_[]0123456789", min_size=1, max_size=30
)


@settings(max_examples=60, deadline=None)
@given(
    names=st.lists(_NAMES, min_size=2, max_size=8, unique=True),
    rows=st.integers(1, 20),
    seed=st.integers(0, 2**32 - 1),
    newline=st.sampled_from(["\n", "\r\n"]),
)
def test_history_round_trip(names, rows, seed, newline):
    """Any columns (an iteration column among them) and finite values: parsed back as written,
    to the 10 significant digits SU2 prints."""
    columns = ["Inner_Iter", *names]
    rng = np.random.default_rng(seed)
    values = rng.normal(size=(rows, len(names))) * 10.0 ** rng.integers(-12, 12, size=len(names))
    table = np.column_stack([np.arange(rows), values])
    history = su2.parse_history(format_history(columns, table, newline), "h.csv")
    assert history.columns == tuple(columns)
    assert history.index.tolist() == list(range(rows))
    expected = np.vectorize(lambda v: float(f"{v:.10g}"))(values)
    assert np.array_equal(history.values[:, 1:], expected)


def test_the_manifest_adds_the_cfg_beside_the_history(tmp_path):
    """A row naming history.csv: its exports are the history and the one .cfg beside it (so a
    changed cfg reruns the case); two cfgs need exports.su2.config."""
    case = tmp_path / "run1"
    case.mkdir()
    shutil.copy(V7, case / "history.csv")
    shutil.copy(V7_CFG, case / "SU2_config.cfg")
    (tmp_path / "cases.csv").write_text("file,alpha_deg,mach\nrun1/history.csv,2.79,0.734\n")
    (row,) = read_manifest(tmp_path / "cases.csv")
    assert [p.name for p in row.exports] == ["SU2_config.cfg", "history.csv"]
    shutil.copy(V8_CFG, case / "other.cfg")
    with pytest.raises(
        ManifestError, match=r"cases\.csv, line 2: .*finds \['SU2_config\.cfg', 'other\.cfg'\]"
    ):
        read_manifest(tmp_path / "cases.csv")
    (row,) = read_manifest(tmp_path / "cases.csv", su2_config="SU2_config.cfg")
    assert [p.name for p in row.exports] == ["SU2_config.cfg", "history.csv"]


# --- the SU2 form of the bundled example -----------------------------------------------------


def test_su2_form_of_the_example_gives_the_force_table_coefficients(tmp_path):
    """Each case's C_L, C_D, C_M from its SU2 history and cfg equal those of its Forces report
    (cfd_exports/*.frp) to 1e-6 relative; read through the manifest, as the workflow does."""
    paths = write_su2_example(tmp_path)
    config = yaml.safe_load(paths[-1].read_text())
    assert config["exports"]["manifest"] == (tmp_path / "su2" / "cases.csv").as_posix()
    settings_ = load_settings(copy.deepcopy(SHIPPED))
    rows = read_manifest(tmp_path / "su2" / "cases.csv")
    by_state = {(c.alpha_deg, c.mach): c for c in example_cases()}
    assert len(rows) == len(by_state) == 18
    for row in rows:
        state = _state(row.alpha_deg, row.mach)
        su2_record = reduced(
            [str(p) for p in row.exports], case="s", file="s", state=state,
            settings=settings_.reduction,
        )  # fmt: skip
        frp = ROOT / "cfd_exports" / by_state[(row.alpha_deg, row.mach)].file
        table_record = reduced(
            [str(frp)], case="t", file="t", state=state, settings=settings_.reduction
        )
        for name in ("CL", "CD", "CM"):
            assert su2_record[name] == pytest.approx(table_record[name], rel=1e-6, abs=1e-12)
        assert su2_record["converged"] is True

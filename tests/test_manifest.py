"""cases.csv: columns, numbers, duplicates and missing files, each a clear error with its line."""

from __future__ import annotations

import pytest

from conftest import ROOT
from tvcaero.errors import ManifestError
from tvcaero.manifest import case_id, read_manifest


def _manifest(tmp_path, text, files=("a.frp", "b.frp")):
    for name in files:
        (tmp_path / name).parent.mkdir(parents=True, exist_ok=True)
        (tmp_path / name).write_text("x")
    path = tmp_path / "cases.csv"
    path.write_text(text)
    return path


def test_bundled_manifest_lists_the_18_cases():
    cases = read_manifest(ROOT / "cfd_exports" / "cases.csv")
    assert len(cases) == 18
    assert sorted({c.alpha_deg for c in cases}) == [0.0, 2.5, 5.0]
    assert sorted({c.mach for c in cases}) == [0.2, 0.3, 0.4, 0.5, 0.6, 0.7]
    assert all(c.path.is_file() and c.pressure is None for c in cases)


def test_optional_overrides_and_subfolders(tmp_path):
    path = _manifest(
        tmp_path,
        "file,alpha_deg,mach,pressure_pa,temperature_k\nrun1/a.frp,2.5,0.6,89875,\nb.frp,0,0.3,,281.65\n",
        files=("run1/a.frp", "b.frp"),
    )
    first, second = read_manifest(path)
    assert (first.id, first.pressure, first.temperature) == ("run1__a.frp", 89875.0, None)
    assert (second.pressure, second.temperature) == (None, 281.65)
    assert first.path == tmp_path / "run1" / "a.frp"


def test_case_id_keeps_folders_readable():
    assert case_id("sweep/alpha5/m0.7.frp") == "sweep__alpha5__m0.7.frp"


@pytest.mark.parametrize(
    ("text", "line", "message"),
    [
        ("file,alpha_deg\na.frp,0\n", 1, "missing columns ['mach']"),
        ("file,alpha_deg,mach,altitude\na.frp,0,0.3,1\n", 1, "unknown columns ['altitude']"),
        ("file,alpha_deg,mach\na.frp,zero,0.3\n", 2, "alpha_deg = 'zero' is not a finite number"),
        ("file,alpha_deg,mach\na.frp,0,nan\n", 2, "mach = 'nan' is not a finite number"),
        ("file,alpha_deg,mach\na.frp,0,1.2\n", 2, "outside (0, 1)"),
        ("file,alpha_deg,mach\nmissing.frp,0,0.3\n", 2, "file 'missing.frp' does not exist"),
        ("file,alpha_deg,mach\na.frp,0,0.3\na.frp,2.5,0.3\n", 3, "listed twice (also on line 2)"),
        ("file,alpha_deg,mach\na.frp,0,0.3\nb.frp,0,0.3\n", 3, "mach=0.3 is listed twice"),
        ("file,alpha_deg,mach,pressure_pa\na.frp,0,0.3,-5\n", 2, "-5.0 must be positive"),
        ("file,alpha_deg,mach\n,0,0.3\n", 2, "the 'file' column is empty"),
    ],
)
def test_bad_rows_name_their_line(tmp_path, text, line, message):
    path = _manifest(tmp_path, text)
    with pytest.raises(ManifestError) as error:
        read_manifest(path)
    assert error.value.line == line
    assert message in str(error.value)
    assert str(path) in str(error.value)


def test_missing_or_empty_manifest(tmp_path):
    with pytest.raises(ManifestError, match="does not exist"):
        read_manifest(tmp_path / "nope.csv")
    with pytest.raises(ManifestError, match="lists no cases"):
        read_manifest(_manifest(tmp_path, "file,alpha_deg,mach\n"))

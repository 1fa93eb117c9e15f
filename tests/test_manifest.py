"""cases.csv: columns, numbers, duplicates, missing or unreadable files and case folders, each a
clear error with its line. Exports are copies of the bundled example's genuine ones."""

from __future__ import annotations

import contextlib
import copy
import hashlib
import os
import shutil
import subprocess
import sys
import threading

import pytest
import yaml

from conftest import ROOT, copy_workflow, reduced, snakemake
from tvcaero.cases.manifest import case_id, read_manifest
from tvcaero.errors import ManifestError, TvcaeroError
from tvcaero.settings.config import load_settings

EXPORT = ROOT / "cfd_exports" / "alpha0_mach0.2.frp"
REPORT_CASE = ROOT / "cfd_exports" / "report_files" / "alpha0_mach0.4"


def _manifest(tmp_path, text, files=("a.frp", "b.frp")):
    for name in files:
        (tmp_path / name).parent.mkdir(parents=True, exist_ok=True)
        shutil.copyfile(EXPORT, tmp_path / name)
    path = tmp_path / "cases.csv"
    path.write_text(text)
    return path


def _error(path, **options) -> ManifestError:
    with pytest.raises(ManifestError) as error:
        read_manifest(path, **options)
    assert str(path) in str(error.value)
    return error.value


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
        ("file,alpha_deg,mach\na.frp,0,0.3\na.frp,2.5,0.3\n", 3, "listed twice (also on line 2 "),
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


# --- one file, one name, one state per row -------------------------------------------------


@pytest.mark.parametrize("spelling", ["./a.frp", "sub/../a.frp", "link.frp"])
def test_the_same_export_spelled_twice_is_refused_naming_both_lines(tmp_path, spelling):
    path = _manifest(tmp_path, f"file,alpha_deg,mach\na.frp,0,0.3\n{spelling},2.5,0.3\n")
    (tmp_path / "sub").mkdir()
    (tmp_path / "link.frp").symlink_to("a.frp")
    error = _error(path)
    assert error.line == 3
    written = os.path.normpath(spelling)  # as provenance names it
    assert f"file {written!r} is listed twice (also on line 2 as 'a.frp'" in str(error)


def test_a_folder_member_listed_on_its_own_row_is_refused(tmp_path):
    path = _manifest(
        tmp_path, "file,alpha_deg,mach\nrun,0,0.3\nrun/a.frp,2.5,0.3\n", files=["run/a.frp"]
    )
    error = _error(path)
    assert error.line == 3 and "also on line 2 as 'run'" in str(error)


def test_colliding_case_names_are_refused_naming_both_files(tmp_path):
    path = _manifest(
        tmp_path, "file,alpha_deg,mach\na/b.frp,0,0.3\na__b.frp,2.5,0.3\n", ("a/b.frp", "a__b.frp")
    )
    error = _error(path)
    assert error.line == 3
    assert "files 'a__b.frp' and 'a/b.frp' (line 2) get the same case name 'a__b.frp'" in str(error)


def test_explicit_default_state_equals_a_blank_one(tmp_path):
    """p = 101325 Pa and T = 288.15 K written out are the state the blank row gets from the
    config (the shipped config.yaml: sea level, converted by pint)."""
    freestream = load_settings(yaml.safe_load((ROOT / "config.yaml").read_text())).freestream
    text = (
        "file,alpha_deg,mach,pressure_pa,temperature_k\na.frp,0,0.3,,\nb.frp,0,0.3,101325,288.15\n"
    )
    path = _manifest(tmp_path, text)
    error = _error(
        path,
        default_pressure=freestream.pressure,
        default_temperature=freestream.temperature,
    )
    assert error.line == 3
    assert "alpha_deg=0, mach=0.3, pressure_pa=101325, temperature_k=288.15 is listed twice" in (
        str(error)
    )
    path.write_text(text.replace("288.15\n", "288.16\n"))  # another temperature: two states
    assert len(read_manifest(path, default_pressure=101325.0, default_temperature=288.15)) == 2


# --- only regular files inside the manifest's folder ------------------------------------------


@contextlib.contextmanager
def _fifo(pipe):
    """A FIFO at `pipe` with a writer waiting on it, so that a reader that opens it gets end of
    file instead of blocking the suite (the error, not this, is what is tested)."""
    os.mkfifo(pipe)
    writer = threading.Thread(target=lambda: os.close(os.open(pipe, os.O_WRONLY)), daemon=True)
    writer.start()
    try:
        yield pipe
    finally:
        os.close(os.open(pipe, os.O_RDONLY | os.O_NONBLOCK))  # lets a writer still waiting go


def test_fifo_is_refused_before_it_is_opened(tmp_path):
    path = _manifest(tmp_path, "file,alpha_deg,mach\npipe.frp,0,0.3\n", files=())
    with _fifo(tmp_path / "pipe.frp"):
        error = _error(path)
    assert error.line == 2
    assert "'pipe.frp' is a FIFO (named pipe), not a regular file" in str(error)


def test_fifo_in_a_case_folder_is_refused(tmp_path):
    shutil.copytree(REPORT_CASE, tmp_path / "case")
    path = _manifest(tmp_path, "file,alpha_deg,mach\ncase,0,0.4\n", files=())
    with _fifo(tmp_path / "case" / "lift-rfile.out.new"):
        error = _error(path)
    assert error.line == 2
    assert "lift-rfile.out.new in case folder 'case' is a FIFO (named pipe)" in str(error)


def test_device_is_refused_even_where_outside_paths_are_allowed(tmp_path):
    path = _manifest(tmp_path, "file,alpha_deg,mach\n/dev/zero,0,0.3\n", files=())
    assert "outside the manifest's folder" in str(_error(path))
    error = _error(path, allow_outside=True)
    assert error.line == 2 and "'/dev/zero' is a character device" in str(error)


def test_subfolder_and_empty_folder_are_refused_naming_line_and_folder(tmp_path):
    shutil.copytree(REPORT_CASE, tmp_path / "case")
    (tmp_path / "case" / "old").mkdir()
    (tmp_path / "empty").mkdir()
    (tmp_path / "empty" / ".DS_Store").write_bytes(b"")  # hidden: not an export
    path = _manifest(tmp_path, "file,alpha_deg,mach\ncase,0,0.4\n", files=())
    assert "case folder 'case' is a folder, not a regular file" in str(_error(path))
    path.write_text("file,alpha_deg,mach\nb.frp,0,0.3\nempty,0,0.4\n")
    shutil.copyfile(EXPORT, tmp_path / "b.frp")
    error = _error(path)
    assert error.line == 3
    assert f"case folder 'empty' ({tmp_path / 'empty'}) holds no export files" in str(error)


def test_case_folder_exports_leave_hidden_files_out(tmp_path):
    shutil.copytree(REPORT_CASE, tmp_path / "case")
    (tmp_path / "case" / ".lift-rfile.out.swp").write_bytes(b"")
    path = _manifest(tmp_path, "file,alpha_deg,mach\ncase/,0,0.4\n", files=())
    (case,) = read_manifest(path)
    assert (case.id, case.file) == ("case", "case")
    assert [p.name for p in case.exports] == [
        "drag-rfile.out",
        "lift-rfile.out",
        "moment-rfile.out",
    ]


def test_paths_out_of_the_manifest_folder_are_refused_unless_allowed(tmp_path):
    """../, an absolute path, a symbolic link out and a folder member linking out; with
    allow_outside the case is read and named relative to the manifest."""
    (tmp_path / "elsewhere").mkdir()
    shutil.copyfile(EXPORT, tmp_path / "elsewhere" / "x.frp")
    exports = tmp_path / "exports"
    shutil.copytree(REPORT_CASE, exports / "case")
    (exports / "out.frp").symlink_to(tmp_path / "elsewhere" / "x.frp")
    (exports / "case" / "x.frp").symlink_to(tmp_path / "elsewhere" / "x.frp")
    path = exports / "cases.csv"
    for file in ("../elsewhere/x.frp", str(tmp_path / "elsewhere" / "x.frp"), "out.frp"):
        path.write_text(f"file,alpha_deg,mach\n{file},0,0.3\n")
        error = _error(path)
        assert error.line == 2
        assert f"file {file!r} is outside the manifest's folder {exports}" in str(error)
        assert "exports.allow_outside: true" in str(error)
        (case,) = read_manifest(path, allow_outside=True)
        assert case.file == ("out.frp" if file == "out.frp" else "../elsewhere/x.frp")
    path.write_text("file,alpha_deg,mach\ncase,0,0.4\n")
    assert "x.frp in case folder 'case' links outside the manifest's folder" in str(_error(path))
    (case,) = read_manifest(path, allow_outside=True)
    assert len(case.exports) == 4


def test_sha256_reads_in_chunks(tmp_path):
    """A 256 MiB file hashed with the address space limited to 128 MiB above the interpreter's
    own (whole-file reading raised MemoryError); the digest is that of 256 MiB of zero bytes."""
    big = tmp_path / "big.frp"
    with big.open("wb") as stream:
        stream.truncate(256 << 20)  # sparse: no disk used
    expected = hashlib.sha256()
    for _ in range(256):
        expected.update(bytes(1 << 20))
    script = (
        "import resource, sys\n"
        "from tvcaero.files import sha256\n"
        "size = int(open('/proc/self/status').read().split('VmSize:')[1].split()[0]) * 1024\n"
        "resource.setrlimit(resource.RLIMIT_AS, (size + (128 << 20),) * 2)\n"
        "print(sha256(sys.argv[1]))\n"
    )
    result = subprocess.run(
        [sys.executable, "-c", script, str(big)], capture_output=True, text=True, check=False
    )
    assert result.returncode == 0, result.stderr[-2000:]
    assert result.stdout.strip() == expected.hexdigest()


# --- the form of the rows ----------------------------------------------------------------


@pytest.mark.parametrize(
    ("text", "line", "message"),
    [
        ("file,alpha_deg,mach\na.frp,0,0.3,7\n", 2, "the row has 4 fields but the header only 3"),
        ("file;alpha_deg;mach\na.frp;0;0.3\n", 1, "separated by semicolons; use commas"),
        ("file\talpha_deg\tmach\na.frp\t0\t0.3\n", 1, "separated by tabs; use commas"),
        (
            "file,alpha_deg,mach\na.frp,4 deg,0.3\n",
            2,
            "alpha_deg = '4 deg' is not a number: the column's unit is fixed by its name (degrees)",
        ),
        (
            "file,alpha_deg,mach,temperature_k\na.frp,4,0.3,15degC\n",
            2,
            "temperature_k = '15degC' is not a number: the column's unit is fixed by its name "
            "(kelvins)",
        ),
        ("file,alpha_deg,mach\na.frp,,0.3\n", 2, "alpha_deg is empty"),
        ("file,alpha_deg,mach\na.frp,0\n", 2, "mach is empty"),
        ("file,mach,alpha_deg,mach\na.frp,0.3,0,0.3\n", 1, "repeated columns ['mach']"),
    ],
)
def test_malformed_rows_name_file_and_line(tmp_path, text, line, message):
    error = _error(_manifest(tmp_path, text))
    assert error.line == line
    assert message in str(error)


def test_short_row_leaves_optional_columns_blank(tmp_path):
    path = _manifest(tmp_path, "file,alpha_deg,mach,pressure_pa\na.frp,0,0.3\nb.frp,0,0.3,9e4\n")
    assert [c.pressure for c in read_manifest(path)] == [None, 90000.0]


# --- which files of a case folder are report files -------------------------------------------


def _report_settings(**exports):
    """The shipped config with the report-file example's keys, and `exports` added."""
    config = yaml.safe_load((ROOT / "config.yaml").read_text())
    extra = yaml.safe_load((ROOT / "cfd_exports/report_files/config.yaml").read_text())
    config["exports"].update(extra.pop("exports"), **exports)
    config.update(copy.deepcopy(extra))
    return load_settings(config)


def _reduce_folder(folder, settings):
    (case,) = read_manifest(
        _manifest(folder.parent, f"file,alpha_deg,mach\n{folder.name},0,0.4\n", ())
    )
    return reduced(
        [str(p) for p in case.exports],
        case=case.id,
        file=case.file,
        state={
            "alpha_deg": 0.0,
            "mach": 0.4,
            "pressure": 101325.0,
            "temperature": 288.15,
            "gamma": 1.4,
            "gas_constant": 287.05,
        },
        settings=settings.reduction,
    )


def test_report_file_not_matching_the_pattern_stops_the_case(tmp_path):
    """A lift-rfile.out.bak beside the real one (it doubled the lift) names itself and the
    pattern; renamed so that no file matches *.out but all match *.rfile (pattern set), the
    case gives the same lift as the genuine folder."""
    settings = _report_settings()
    folder = tmp_path / "alpha0_mach0.4"
    shutil.copytree(REPORT_CASE, folder)
    lift = _reduce_folder(folder, settings)["lift"]
    shutil.copyfile(folder / "lift-rfile.out", folder / "lift-rfile.out.bak")
    with pytest.raises(TvcaeroError) as error:
        _reduce_folder(folder, settings)
    assert (
        f"{folder / 'lift-rfile.out.bak'}: a Fluent report file whose name does not match "
        in str(error.value)
    )
    assert "exports.report_files.pattern '*.out'" in str(error.value)
    (folder / "lift-rfile.out.bak").unlink()
    for report in folder.iterdir():
        report.rename(folder / report.name.replace(".out", ".rfile"))
    renamed = _reduce_folder(folder, _report_settings(report_files={"pattern": "*.rfile"}))
    assert renamed["lift"] == lift


def test_file_matching_the_pattern_must_be_a_report_file(tmp_path):
    """The case's own Forces report saved as forces.out (it agrees with the report files, so
    it was read silently) is read as a report file: an error naming it, not a hidden table."""
    folder = tmp_path / "alpha0_mach0.4"
    shutil.copytree(REPORT_CASE, folder)
    shutil.copyfile(ROOT / "cfd_exports" / "alpha0_mach0.4.frp", folder / "forces.out")
    with pytest.raises(TvcaeroError) as error:
        _reduce_folder(folder, _report_settings())
    # line 1 is the example's "# reconstructed CFD" mark, line 2 the report's title
    assert str(error.value).startswith(f"{folder / 'forces.out'}, line 3: the report file")


# --- in the workflow ----------------------------------------------------------------------


def test_workflow_passes_defaults_and_allow_outside_to_the_manifest(tmp_path):
    """A dry run refuses a row that repeats a case's state with the config's pressure and
    temperature written out, and one outside the manifest's folder until allow_outside."""
    directory = copy_workflow(tmp_path)
    (directory / "outside.yaml").write_text("exports:\n  allow_outside: true\n")
    manifest = directory / "cfd_exports" / "cases.csv"
    genuine = manifest.read_text()
    shutil.copyfile(EXPORT, directory / "copy.frp")  # beside cfd_exports/
    manifest.write_text(
        genuine.replace("file,alpha_deg,mach", "file,alpha_deg,mach,pressure_pa,temperature_k")
        + "../copy.frp,0,0.2,101325,288.15\n"
    )
    result = snakemake(directory, "-n", "--configfile", "outside.yaml")
    assert result.returncode != 0
    state = "alpha_deg=0, mach=0.2, pressure_pa=101325, temperature_k=288.15"
    assert f"line 20: the state {state} is listed twice (also on line 2)" in result.stderr
    manifest.write_text(genuine + "../copy.frp,0,0.25\n")
    result = snakemake(directory, "-n")
    assert result.returncode != 0
    assert "line 20: file '../copy.frp' is outside the manifest's folder" in result.stderr
    result = snakemake(directory, "-n", "--configfile", "outside.yaml")
    assert result.returncode == 0, result.stderr[-3000:]


def test_reading_a_manifest_of_fluent_exports_imports_no_solver_module():
    """Snakemake reads the manifest while it parses the workflow: for the bundled example's
    Fluent reports, only the readers package itself is imported (its solver modules only for
    an export that can be theirs: an OpenFOAM folder or ``.dat`` file, an SU2 ``.csv``)."""
    code = (
        "import sys; from tvcaero.cases.manifest import read_manifest; "
        f"read_manifest({str(ROOT / 'cfd_exports' / 'cases.csv')!r}); "
        "print(sorted(m for m in sys.modules if m.startswith('tvcaero.cases.readers')))"
    )
    result = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True)
    assert result.returncode == 0, result.stderr
    assert result.stdout.split() == ["['tvcaero.cases.readers']"]

"""The OpenFOAM reader on the genuine samples of tests/data/cfd-samples (values typed from the
files), restarts and re-runs, reference values, and bad inputs named by file and line."""

from __future__ import annotations

import logging
import shutil
from pathlib import Path

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from conftest import reduced
from tvcaero.cases.manifest import read_manifest
from tvcaero.cases.readers import openfoam
from tvcaero.cases.readers.dispatch import read_case, reader_of
from tvcaero.cases.readers.openfoam_case import join
from tvcaero.cases.readers.openfoam_layouts import LAYOUTS, parse_foam_file
from tvcaero.errors import OpenFOAMParseError, ReductionError, TvcaeroError
from tvcaero.settings.config import (
    ConvergencePolicy,
    Frame,
    OpenFOAMReference,
    OpenFOAMSettings,
    ReductionSettings,
    Reference,
)

SAMPLES = Path(__file__).parent / "data" / "cfd-samples"


def sample(name: str):
    path = SAMPLES / name
    return parse_foam_file(path.read_text(), str(path))


# (file, layout, rows, first time, last time, {series: value in row 1}), typed from the files
GENUINE = [
    ("foam-extend-3.2-Philipp-Conen-forces.dat", "A", 80, 0.01, 0.8, {"Fx": 0.0, "Mz": 0.0}),
    ("openfoam-4.1-dhanvi97-forces.dat", "B", 281, 1, 281, {"Fx": 3.297788e02 + 6.854738e-01}),
    (
        "openfoam-10-joaofalcaoneves-forces-TRIMMED.dat",
        "C",
        80,
        0,
        75,
        {"Fy": -6.950796e06, "Mx": -3.475398e06},
    ),
    (
        "openfoam-11-mcieplok-forces.dat",
        "C",
        101,
        0,
        10000,
        {"Fx": 4.492263e-05 - 2.900414e00, "Mz": -3.468646e-01 - 1.145440e-01},
    ),
    (
        "openfoam-unknown-Saliyar-forces-porous-moments-TRIMMED.dat",
        "C",
        80,
        0.001,
        5,
        {"Fx": 4.4994308e02 + 3.6394895e-03},
    ),
    (
        "openfoam-13-scientific-dev-forceCoeffs.dat",
        "D",
        41,
        0,
        2000,
        {"Cm": -4.11734470e-03, "Cd": 4.26487688e-01},
    ),
    ("openfoam-4.1-dhanvi97-forceCoeffs.dat", "D", 281, 1, 281, {"Cm": 5.150718e00}),
    ("openfoam-4.1-dhanvi97-forceCoeffs_1.dat", "D", 117, 1, 117, {"Cl": 3.202491e01}),
    ("openfoam-8-Chukardogs-forceCoeffs_0.dat", "D", 501, 0, 500, {"Cm": 1.299906e-07}),
    (
        "openfoam-foundation-2.4to7-NAnand-TUD-forceCoeffs-12digits-TRIMMED.dat",
        "D",
        80,
        0.0022,
        64.9990000000194783,
        {"Cd": 1.451809236110e03, "Cm": -6.729092287774e-06},
    ),
    (
        "openfoam-v2006-Cranfield-Cerebros-coefficient.dat",
        "E",
        853,
        1,
        853,
        {"Cd": 1.166478e01, "CmPitch": -7.283788e00, "CmYaw": -5.832392e00},
    ),
    (
        "openfoam-v2312-chirag-kamani1-forceCoeffs-40-coefficient-TRIMMED.dat",
        "F",
        80,
        40.005,
        100,
        {"Cd": -1.521168e02, "CmPitch": 1.017298e03},
    ),
    (
        "openfoam-v2412-motokinakajima-coefficient_0.dat",
        "F",
        500,
        1,
        500,
        {"Cd": 2.111318e-03, "CmPitch": 5.002505e-05, "CmYaw": -5.877966e-05},
    ),
    (
        "openfoam-v2506-mukhtaromer-Cylinder-0-coefficient-TRIMMED.dat",
        "F",
        80,
        0.0012,
        50.00229049822,
        {"Cd": 1.239113e03, "CmPitch": -3.149168e-02},
    ),
    (
        "openfoam-v2506-mukhtaromer-Cylinder-50-coefficient-TRIMMED.dat",
        "F",
        80,
        50.06415355990895,
        99.978303268757969,
        {"Cd": 1.058547e00},
    ),
    ("openfoam-v2312-SanyaKor-force.dat", "G", 500, 1, 500, {"Fx": 5.345133e04}),
    ("openfoam-v2312-SanyaKor-moment.dat", "G", 500, 1, 500, {"Mz": 1.563035e05}),
    (
        "openfoam-v2312-chirag-kamani1-forces-40-force-TRIMMED.dat",
        "G",
        80,
        40.005,
        100,
        {"Fx": -1.863431e02, "Fy": -3.279910e02},
    ),
    (
        "openfoam-v2312-chirag-kamani1-forces-40-moment-TRIMMED.dat",
        "G",
        80,
        40.005,
        100,
        {"Mz": -1.246190e03},
    ),
]


def test_every_genuine_sample_is_in_the_table():
    assert sorted(g[0] for g in GENUINE) == sorted(p.name for p in SAMPLES.glob("*.dat"))


@pytest.mark.parametrize(("name", "layout", "rows", "first", "last", "row1"), GENUINE)
def test_genuine_sample_parses(name, layout, rows, first, last, row1):
    parsed = sample(name)
    assert parsed.layout == layout
    assert len(parsed.time) == rows
    assert parsed.time[0] == first and parsed.time[-1] == last
    for series, value in row1.items():
        assert parsed.series[series][0] == pytest.approx(value, rel=1e-12, abs=1e-300)


def test_headers_as_the_files_state_them():
    assert sample("openfoam-11-mcieplok-forces.dat").header["CofR"] == (3.25, 0.0, 0.2)
    esi = sample("openfoam-v2006-Cranfield-Cerebros-coefficient.dat").header
    assert esi["pitchAxis"] == (0.0, 0.0, -1.0)  # derived, the dictionary says (0 0 1)
    assert esi["dragDir"] == (9.961949e-01, 8.715319e-02, 0.0)
    assert "CofR" not in sample("foam-extend-3.2-Philipp-Conen-forces.dat").header


def _settings(function_object=None, **reference) -> ReductionSettings:
    return ReductionSettings(
        half_domain=False,
        frame=Frame((1.0, 0.0, 0.0), (0.0, 1.0, 0.0)),
        reference=Reference(1.0, 1.0, (0.0, 0.0, 0.0)),
        report_files_pattern="*.out",
        report_definitions={},
        fluent_reference=None,
        convergence=ConvergencePolicy(window=20, max_relative_drift=1.0, on_failure="warn"),
        openfoam=OpenFOAMSettings(function_object, OpenFOAMReference(**reference)),
    )


def _case(root: Path, files: dict[str, str], system: dict[str, str] | None = None) -> Path:
    """A case folder: `files` maps postProcessing/… paths to sample names."""
    for where, name in files.items():
        target = root / "postProcessing" / where
        target.parent.mkdir(parents=True, exist_ok=True)
        shutil.copy(SAMPLES / name, target)
    for where, name in (system or {}).items():
        target = root / where
        target.parent.mkdir(parents=True, exist_ok=True)
        shutil.copy(SAMPLES / name, target)
    return root


def _read(folder: Path, settings: ReductionSettings):
    (folder.parent / "cases.csv").write_text(f"file,alpha_deg,mach\n{folder.name},0,0.5\n")
    (case,) = read_manifest(folder.parent / "cases.csv")
    return read_case([str(p) for p in case.exports], settings, case.id), case


CHIRAG = {
    "forces/40/force.dat": "openfoam-v2312-chirag-kamani1-forces-40-force-TRIMMED.dat",
    "forces/40/moment.dat": "openfoam-v2312-chirag-kamani1-forces-40-moment-TRIMMED.dat",
    "forceCoeffs/40/coefficient.dat": "openfoam-v2312-chirag-kamani1-forceCoeffs-40-coefficient-TRIMMED.dat",  # noqa: E501
}
CHIRAG_DICT = {"system/controlDict": "openfoam-v2312-chirag-kamani1-system-controlDict"}


def test_coefficients_become_the_loads_the_force_files_state(tmp_path):
    """chirag's forceCoeffs and forces ran together: Cd·q·A = F_x and −CmPitch·q·A·l = M_z
    (the derived pitchAxis (0 0 −1)), q·A = ½·1.225·1²·2 with rhoInf from the dictionary."""
    folder = _case(tmp_path / "chirag", CHIRAG, CHIRAG_DICT)
    loads = {}
    for function in ("forces", "forceCoeffs"):
        record, _ = _read(folder, _settings(function))
        loads[function] = record.statistics
    forces, coefficients = loads["forces"], loads["forceCoeffs"]
    q_area = 0.5 * 1.225 * 1.0**2 * 2.0
    last_fx, last_mz = -5.138281e01, 3.469637e03  # the last row of force.dat, moment.dat
    assert forces["forces/Fx"].history[-1] == pytest.approx(last_fx)
    assert forces["forces/Mz"].history[-1] == pytest.approx(last_mz)
    assert coefficients["forceCoeffs/Cd"].history[-1] == pytest.approx(-4.194515e01 * q_area)
    for name, coefficient in (("Fx", "Cd"), ("Fy", "Cl")):
        assert coefficients[f"forceCoeffs/{coefficient}"].mean == pytest.approx(
            forces[f"forces/{name}"].mean, rel=2e-6
        )
    # CmPitch is about −z: the moment about +z is its negative
    assert -coefficients["forceCoeffs/CmPitch"].mean == pytest.approx(
        forces["forces/Mz"].mean, rel=2e-6
    )


def test_restart_directories_join_in_time_order(tmp_path):
    folder = _case(
        tmp_path / "cylinder",
        {
            "forceCoeffsIncompressible/50/coefficient.dat": "openfoam-v2506-mukhtaromer-Cylinder-50-coefficient-TRIMMED.dat",  # noqa: E501
            "forceCoeffsIncompressible/0/coefficient.dat": "openfoam-v2506-mukhtaromer-Cylinder-0-coefficient-TRIMMED.dat",  # noqa: E501
        },
    )
    record, _ = _read(folder, _settings(rhoInf=1.0))
    cd = record.statistics["forceCoeffsIncompressible/Cd"]
    assert cd.last == 99.978303268757969  # the last row of 50/
    assert cd.history[-1] == pytest.approx(1.565208 * 0.5)  # q·A = ½·1·1²·1 m² = 0.5 N
    files = [parse_foam_file(p.read_text(), str(p)) for p in sorted(folder.rglob("*.dat"))]
    time, _ = join(files)
    assert len(time) == 160 and time[0] == 0.0012 and time[79] == 50.00229049822
    assert time[80] == 50.06415355990895 and (np.diff(time) > 0).all()


def test_restart_replaces_the_tail_from_its_start(tmp_path):
    """A restart from t = 200 in dhanvi's forceCoeffs: the rows of 0/ from t = 201 on are
    dropped, the restart's rows follow."""
    folder = tmp_path / "airfoil"
    source = (SAMPLES / "openfoam-4.1-dhanvi97-forceCoeffs.dat").read_text().splitlines()
    header, rows = source[:9], source[9:]
    restart = [f"{201 + i}\t{r.split(chr(9), 1)[1]}" for i, r in enumerate(rows[:30])]
    for where, body in (("0", rows), ("200", restart)):
        target = folder / "postProcessing" / "forceCoeffs" / where / "forceCoeffs.dat"
        target.parent.mkdir(parents=True)
        target.write_text("\n".join(header + body) + "\n")
    parsed = sample("openfoam-4.1-dhanvi97-forceCoeffs.dat")
    files = [parse_foam_file(p.read_text(), str(p)) for p in sorted(folder.rglob("*.dat"))]
    time, series = join(files)
    assert list(time) == list(range(1, 201)) + list(range(201, 231))
    assert series["Cm"][199] == parsed.series["Cm"][199]  # t = 200 from 0/
    assert series["Cm"][200] == parsed.series["Cm"][0]  # t = 201 from the restart


def test_newest_run_of_a_time_directory_wins_and_is_logged(tmp_path, caplog):
    folder = _case(
        tmp_path / "dhanvi",
        {
            "forceCoeffs/0/forceCoeffs.dat": "openfoam-4.1-dhanvi97-forceCoeffs.dat",
            "forceCoeffs/0/forceCoeffs_1.dat": "openfoam-4.1-dhanvi97-forceCoeffs_1.dat",
        },
        {"system/forceCoeffs": "openfoam-4.1-dhanvi97-system-forceCoeffs"},
    )
    with caplog.at_level(logging.INFO):
        record, _ = _read(folder, _settings())
    cl = record.statistics["forceCoeffs/Cl"]
    assert cl.last == 117  # the _1 run (117 rows), not the older unsuffixed one (281)
    q_area = 0.5 * 1.0 * 40.0**2 * 1.0  # magUInf 40 from the _1 header, rhoInf 1 from system/
    assert cl.history[-1] == pytest.approx(-7.639810e26 * q_area)
    assert "forceCoeffs.dat: older run ignored (forceCoeffs_1.dat is the newer run" in caplog.text


def test_all_zero_file_is_reported_as_such(tmp_path):
    folder = tmp_path / "quad"
    target = folder / "forces" / "0" / "forces.dat"
    target.parent.mkdir(parents=True)
    shutil.copy(SAMPLES / "foam-extend-3.2-Philipp-Conen-forces.dat", target)
    (folder / "system").mkdir()
    shutil.copy(
        SAMPLES / "foam-extend-3.2-Philipp-Conen-system-controlDict", folder / "system/controlDict"
    )
    with pytest.raises(ReductionError, match="every value is 0"):
        _read(folder, _settings())


def _zeroed(line: str) -> str:
    """A data row with every number after its time set to 0 (header lines kept)."""
    if line.startswith("#"):
        return line
    time, *values = line.split()
    return " ".join([time] + ["0"] * len(values))


def test_all_zero_moment_file_beside_a_loaded_force_file_is_a_result(tmp_path):
    """An α = 0 case of a symmetric body: its moment file can be all zero while the force file
    of the same run carries the drag. chirag's genuine files, the moment file's numbers set
    to 0: the case reads, its moments are 0 and its forces are the force file's."""
    folder = _case(tmp_path / "chirag", CHIRAG, CHIRAG_DICT)
    moment = folder / "postProcessing/forces/40/moment.dat"
    lines = moment.read_text().splitlines()
    moment.write_text("\n".join(_zeroed(line) for line in lines) + "\n")
    record, _ = _read(folder, _settings("forces"))
    assert record.statistics["forces/Mz"].mean == 0
    assert record.statistics["forces/Fx"].history[-1] == pytest.approx(-5.138281e01)


def test_function_object_all_of_whose_files_are_zero_is_refused(tmp_path):
    forces = {k: v for k, v in CHIRAG.items() if "forces/" in k}
    folder = _case(tmp_path / "chirag", forces, CHIRAG_DICT)
    for name in ("force.dat", "moment.dat"):
        path = folder / "postProcessing/forces/40" / name
        path.write_text("\n".join(_zeroed(line) for line in path.read_text().splitlines()) + "\n")
    with pytest.raises(ReductionError, match="every value is 0"):
        _read(folder, _settings("forces"))


def test_dictionary_include_resolved_and_calc_never_run(tmp_path):
    """Cranfield: rhoInf 1 from system/include/forceCoefficients (which #includes
    ../../parameters and computes its directions with #calc); the rest from the header."""
    folder = _case(
        tmp_path / "naca",
        {"forceCoeffs/0/coefficient.dat": "openfoam-v2006-Cranfield-Cerebros-coefficient.dat"},
        {
            "system/include/forceCoefficients": "openfoam-v2006-Cranfield-Cerebros-system-include-forceCoefficients",  # noqa: E501
            "parameters": "openfoam-v2006-Cranfield-Cerebros-parameters",
        },
    )
    record, case = _read(folder, _settings())
    assert folder / "parameters" in case.exports  # the #include'd file is an input
    cd = record.statistics["forceCoeffs/Cd"]
    assert cd.history[-1] == pytest.approx(4.429983e-02 * 0.5)  # q·A = ½·1·1²·1


def test_coefficient_file_without_rho_inf_names_file_and_line(tmp_path):
    folder = _case(
        tmp_path / "car",
        {"forceCoeffs1/0/coefficient_0.dat": "openfoam-v2412-motokinakajima-coefficient_0.dat"},
    )
    with pytest.raises(
        OpenFOAMParseError, match=r"coefficient_0.dat, line 13: no rhoInf .*incompressible"
    ):
        _read(folder, _settings())


def test_truncated_row_names_file_and_line(tmp_path):
    text = (SAMPLES / "openfoam-v2312-SanyaKor-force.dat").read_text()
    cut = text[: text.index("\n3 ")].rsplit(" ", 1)[0] + "\n"  # row 2 loses its last number
    with pytest.raises(OpenFOAMParseError, match=r"x.dat, line 6: the row has 9 numbers"):
        parse_foam_file(cut, "x.dat")


def test_time_directory_going_backwards_is_an_error(tmp_path):
    folder = _case(
        tmp_path / "cylinder",
        {
            "f/0/coefficient.dat": "openfoam-v2506-mukhtaromer-Cylinder-0-coefficient-TRIMMED.dat",
            "f/60/coefficient.dat": "openfoam-v2506-mukhtaromer-Cylinder-50-coefficient-TRIMMED.dat",  # noqa: E501
        },
    )
    with pytest.raises(
        OpenFOAMParseError, match=r"60/coefficient.dat, line 14: the first time 50.06"
    ):
        _read(folder, _settings(rhoInf=1.0))


def test_unknown_layout_names_the_known_ones():
    with pytest.raises(OpenFOAMParseError, match=r"x\.dat, line 1: not a layout") as error:
        parse_foam_file("# Force\n# Time\tfoo bar\n1 2 3\n", "x.dat")
    assert all(description in str(error.value) for description in LAYOUTS.values())


def test_reader_chosen_by_header_and_dictionaries_by_path(tmp_path):
    settings = _settings()
    text = (SAMPLES / "openfoam-v2312-SanyaKor-force.dat").read_text()
    assert reader_of("force.dat", text, settings) is openfoam
    (tmp_path / "system").mkdir()
    assert reader_of(str(tmp_path / "system" / "controlDict"), "FoamFile {}", settings) is openfoam


def _force_file(times, values) -> str:
    """An ESI force.dat (layout G) as OpenFOAM writes it at writePrecision 6."""
    lines = ["# Force       ", "# CofR        : (0.000000e+00 0.000000e+00 0.000000e+00)", "#"]
    lines.append(
        "# Time        \ttotal_x total_y total_z\tpressure_x pressure_y pressure_z\tviscous_x viscous_y viscous_z"  # noqa: E501
    )
    for t, row in zip(times, values, strict=True):
        lines.append(f"{t:<14g} " + " ".join(f"{v:.6e}" for v in row))
    return "\n".join(lines) + "\n"


finite = st.floats(-1e12, 1e12, allow_nan=False)


@settings(max_examples=50, deadline=None)
@given(st.lists(st.tuples(*[finite] * 9), min_size=1, max_size=30))
def test_force_file_round_trip(rows):
    times = np.arange(1, len(rows) + 1)
    text = _force_file(times, rows)
    parsed = parse_foam_file(text, "force.dat")
    expected = np.array([[float(f"{v:.6e}") for v in row[:3]] for row in rows])
    assert parsed.layout == "G"
    np.testing.assert_array_equal(
        np.column_stack([parsed.series[k] for k in ("Fx", "Fy", "Fz")]), expected
    )
    np.testing.assert_array_equal(parsed.time, times)


@settings(max_examples=50, deadline=None)
@given(st.lists(st.tuples(*[finite] * 5), min_size=1, max_size=30))
def test_classic_coefficient_file_round_trip(rows):
    header = (SAMPLES / "openfoam-4.1-dhanvi97-forceCoeffs.dat").read_text().splitlines()[:9]
    body = [f"{i + 1:<13d}\t" + "\t".join(f"{v:.6e}" for v in row) for i, row in enumerate(rows)]
    parsed = parse_foam_file("\n".join(header + body) + "\n", "forceCoeffs.dat")
    for index, name in enumerate(("Cm", "Cd", "Cl", "Cl(f)", "Cl(r)")):
        assert list(parsed.series[name]) == [float(f"{row[index]:.6e}") for row in rows]


def test_errors_are_tvcaero_errors():
    assert issubclass(OpenFOAMParseError, TvcaeroError)


def test_openfoam_form_of_the_example_equals_the_force_tables(tmp_path):
    """`tvcaero example --form openfoam`: every case's C_L, C_D, C_M equal those of its Fluent
    force tables (the first form) to 1e-6, through the manifest (case folders with a restart
    directory), the reader and the window means. (The join itself is tested above.)"""
    import copy

    import yaml

    from conftest import ROOT
    from tvcaero.example.openfoam import write_openfoam_example
    from tvcaero.example.table2 import example_cases, half_model_tables
    from tvcaero.settings.config import load_settings

    shipped = yaml.safe_load((ROOT / "config.yaml").read_text())
    folder = tmp_path / "openfoam"
    written = write_openfoam_example(tmp_path)
    extra = yaml.safe_load((folder / "config.yaml").read_text())
    merged = copy.deepcopy(shipped)
    merged["exports"].update(extra["exports"])
    merged["convergence"].update(extra["convergence"])
    openfoam_settings = load_settings(merged)
    tables = load_settings(copy.deepcopy(shipped))
    assert folder / "cases.csv" in written
    cases = {c.file: c for c in read_manifest(folder / "cases.csv")}
    freestream = tables.freestream
    for example in example_cases():
        case = cases[example.file.removesuffix(".frp")]
        assert any("/300/force.dat" in str(p) for p in case.exports)
        state = {
            "alpha_deg": case.alpha_deg,
            "mach": case.mach,
            "pressure": freestream.pressure,
            "temperature": freestream.temperature,
            "gamma": freestream.gamma,
            "gas_constant": freestream.gas_constant,
        }
        frp = tmp_path / example.file
        frp.write_text(half_model_tables(example))
        expected = reduced([str(frp)], case="t", file="t", state=state, settings=tables.reduction)
        got = reduced(
            [str(p) for p in case.exports],
            case="o",
            file="o",
            state=state,
            settings=openfoam_settings.reduction,
        )
        assert got["converged"]
        for name in ("CL", "CD", "CM"):
            assert got[name] == pytest.approx(expected[name], rel=1e-6, abs=1e-9), name

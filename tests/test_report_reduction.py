"""Cases reduced from report files and transcripts (`tvcaero.pipeline.steps.reduce_case_record`),
and the config of report definitions (`tvcaero.settings.config`).

Inputs are written to tmp_path with `tvcaero.example.fluent_format.format_report_file`, edited from
the genuine 2022 R2 transcript, or taken from the bundled example's two forms. Expected values
are computed by hand from the numbers written (and from FORMATS.md's reference values).
"""

from __future__ import annotations

import copy
import csv
import dataclasses
import logging
import math
import re
from pathlib import Path

import numpy as np
import pytest
import yaml

from conftest import ROOT, reduced
from tvcaero.errors import ConfigError, ConvergenceError, ReductionError
from tvcaero.example.fluent_format import format_report_file
from tvcaero.settings.config import (
    ConvergencePolicy,
    FluentReference,
    Frame,
    ReductionSettings,
    Reference,
    ReportDefinition,
    load_settings,
)
from tvcaero.settings.params import from_plain

DATA = Path(__file__).parent / "data" / "fluent-samples"
TRN_2022 = DATA / "transcript-excerpt-fluent2022R2-adipatel28-airfoil-forces.txt"
SHIPPED = yaml.safe_load((ROOT / "config.yaml").read_text())
REPORT_FILES_CONFIG = yaml.safe_load((ROOT / "cfd_exports/report_files/config.yaml").read_text())

#: α = 0, M = 0.5 at sea level: q = ½·1.4·101325·0.5² = 17731.875 Pa
STATE = {
    "alpha_deg": 0.0,
    "mach": 0.5,
    "pressure": 101325.0,
    "temperature": 288.15,
    "gamma": 1.4,
    "gas_constant": 287.05,
}
Q = 17731.875
#: full model, x the flow and z the lift at α = 0 (pitch axis x × z = −y), S = 0.05 m², d = 0.15 m
REDUCTION = {
    "half_domain": False,
    "frame": {"freestream": [1.0, 0.0, 0.0], "lift": [0.0, 0.0, 1.0]},
    "reference": {"area": 0.05, "length": 0.15, "moment_center": [0.0, 0.0, 0.0]},
}
FORCES = {
    "drag": {"kind": "force", "direction": "wind_drag"},
    "lift": {"kind": "force", "direction": "wind_lift"},
    "pitch": {"kind": "moment", "axis": [0, -1, 0], "center": ["0 m", "0 m", "0 m"]},
}
#: FORMATS.md sample 3A (Fluent 15): ½·1.1117059·370.04819²·0.011613337 = 883.962 N
FLUENT_15_REFERENCE = {
    "area": "0.011613337 m^2",
    "length": "2.6712999 m",
    "density": "1.1117059 kg/m^3",
    "velocity": "370.04819 m/s",
}


def _merged(base: dict, override: dict) -> dict:
    """`override` merged into a copy of `base`, key by key (as Snakemake merges configfiles)."""
    merged = copy.deepcopy(base)
    for key, value in override.items():
        if isinstance(value, dict) and isinstance(merged.get(key), dict):
            merged[key] = _merged(merged[key], value)
        else:
            merged[key] = copy.deepcopy(value)
    return merged


def _reports(
    definitions: dict, fluent_reference: dict | None = None, **convergence
) -> ReductionSettings:
    """The reduction settings of the shipped config with these definitions (checked, in SI)."""
    config = copy.deepcopy(SHIPPED)
    config["report_definitions"] = definitions
    if fluent_reference is not None:
        config["fluent_reference_values"] = fluent_reference
    config["convergence"].update(convergence)
    return load_settings(config).reduction


def _write(path: Path, columns, rows, index=None, index_name="Iteration") -> str:
    index = range(1, len(rows) + 1) if index is None else index
    path.write_text(format_report_file(path.stem, index_name, columns, index, rows))
    return str(path)


def _reduce(exports, settings, *, tmp_path, state=STATE, reduction=REDUCTION, case="c") -> dict:
    """The record of a case; `reduction` (plain half_domain, frame and reference, as
    :data:`REDUCTION`) replaces those of `settings` unless it is None."""
    if reduction is not None:
        settings = dataclasses.replace(
            settings,
            half_domain=reduction["half_domain"],
            frame=from_plain(Frame, reduction["frame"]),
            reference=from_plain(Reference, reduction["reference"]),
        )
    return reduced([str(p) for p in exports], case=case, file=case, state=state, settings=settings)


def _steady_case(tmp_path, drag=40.0, lift=20.0, pitch=-3.0, n=300, extra=()):
    """drag-rfile, lift-rfile, moment-rfile with constant values (N, N·m) over n iterations."""
    files = [
        _write(tmp_path / "drag-rfile.out", ["drag"], [[drag]] * n),
        _write(tmp_path / "lift-rfile.out", ["lift"], [[lift]] * n),
        _write(
            tmp_path / "moment-rfile.out", ["pitch", *extra], [[pitch] + [1.0] * len(extra)] * n
        ),
    ]
    return files


# --- the bundled example ---------------------------------------------------------------------


def _example_cases():
    with (ROOT / "cfd_exports/cases.csv").open() as handle:
        return list(csv.DictReader(handle))


def test_both_forms_of_the_bundled_example_give_the_same_coefficients(tmp_path):
    """cfd_exports/*.frp and cfd_exports/report_files/<case>/ (config.yaml merged with
    report_files/config.yaml): CL, CD, CM agree to 1e-6 relative in all 18 cases."""
    tables = load_settings(copy.deepcopy(SHIPPED))
    histories = load_settings(_merged(SHIPPED, REPORT_FILES_CONFIG))
    assert histories.manifest == "cfd_exports/report_files/cases.csv"
    with (ROOT / histories.manifest).open() as handle:
        folders = {row["file"]: row for row in csv.DictReader(handle)}
    cases = _example_cases()
    assert len(cases) == 18
    for row in cases:
        folder = row["file"].removesuffix(".frp")
        assert (folders[folder]["alpha_deg"], folders[folder]["mach"]) == (
            row["alpha_deg"],
            row["mach"],
        )
        freestream = tables.freestream
        state = {
            "alpha_deg": float(row["alpha_deg"]),
            "mach": float(row["mach"]),
            "pressure": freestream.pressure,
            "temperature": freestream.temperature,
            "gamma": freestream.gamma,
            "gas_constant": freestream.gas_constant,
        }
        from_tables = _reduce(
            [ROOT / "cfd_exports" / row["file"]],
            tables.reduction,
            tmp_path=tmp_path,
            state=state,
            reduction=None,
            case="frp",
        )
        files = sorted((ROOT / "cfd_exports/report_files" / folder).iterdir())
        assert [p.name for p in files] == ["drag-rfile.out", "lift-rfile.out", "moment-rfile.out"]
        from_histories = _reduce(
            files,
            histories.reduction,
            tmp_path=tmp_path,
            state=state,
            reduction=None,
            case="out",
        )
        for name in ("CL", "CD", "CM"):
            assert from_histories[name] == pytest.approx(from_tables[name], rel=1e-6), (
                row["file"],
                name,
            )
        assert from_tables["convergence"] == {} and from_tables["converged"] is True
        assert from_histories["converged"] is True
        assert sorted(from_histories["convergence"]) == ["cm-pitch", "drag-force", "lift-force"]
        # the restart at iteration 300 rewrote 301–350: 600 iterations, the window is 401–600
        drag = from_histories["convergence"]["drag-force"]
        assert (drag["first"], drag["last"], drag["samples"]) == (401, 600, 200)


# --- coefficients, missing and unmapped definitions ------------------------------------------


def test_coefficients_are_turned_back_into_loads(tmp_path):
    """cd 0.5, cl 0.25, cm −0.1 at the Fluent 15 reference values of FORMATS.md 3A:
    q_ref·A_ref = ½·1.1117059·370.04819²·0.011613337 = 883.962 N and ·L_ref = 2361.33 N·m."""
    qa = 0.5 * 1.1117059 * 370.04819**2 * 0.011613337
    assert qa == pytest.approx(883.962, rel=1e-6)
    assert qa * 2.6712999 == pytest.approx(2361.33, rel=3e-6)  # 6 digits in FORMATS.md
    path = _write(tmp_path / "coeff-rfile.out", ["cd", "cl", "cm"], [[0.5, 0.25, -0.1]] * 300)
    reports = _reports(
        {
            "cd": {"kind": "force_coefficient", "direction": "wind_drag"},
            "cl": {"kind": "force_coefficient", "direction": "wind_lift"},
            "cm": {"kind": "moment_coefficient", "axis": [0, -1, 0], "center": ["0 m"] * 3},
        },
        FLUENT_15_REFERENCE,
    )
    record = _reduce([path], reports, tmp_path=tmp_path)
    assert record["convergence"]["cd"]["mean"] == pytest.approx(0.5 * qa, rel=1e-12)
    assert record["convergence"]["cl"]["mean"] == pytest.approx(0.25 * qa, rel=1e-12)
    assert record["convergence"]["cm"]["mean"] == pytest.approx(-0.1 * qa * 2.6712999, rel=1e-12)
    # full model at α = 0 and moment centre at the report's centre: the loads are the means
    assert record["drag"] == pytest.approx(441.981, rel=1e-6)
    assert record["lift"] == pytest.approx(220.9905, rel=1e-6)
    assert record["pitching_moment"] == pytest.approx(-236.133, rel=1e-5)
    assert record["CD"] == pytest.approx(0.5 * qa / (Q * 0.05), rel=1e-9)
    assert record["CM"] == pytest.approx(-0.1 * qa * 2.6712999 / (Q * 0.05 * 0.15), rel=1e-9)


def test_dimensional_loads_and_moment_transfer(tmp_path):
    """Drag 40 N, lift 20 N, pitch −3 N·m about −y through c = (1, 0, 0) m, reference centre
    P = (0.4, 0, 0) m: (c − P) × F = (0.6, 0, 0) × (40, 0, 20) = (0, −12, 0), i.e. +12 N·m about
    −y, so M_P = −3 + 12 = 9 N·m."""
    files = _steady_case(tmp_path)
    definitions = copy.deepcopy(FORCES)
    definitions["pitch"]["center"] = ["1 m", "0 m", "0 m"]
    reduction = copy.deepcopy(REDUCTION)
    reduction["reference"]["moment_center"] = [0.4, 0.0, 0.0]
    record = _reduce(files, _reports(definitions), tmp_path=tmp_path, reduction=reduction)
    assert record["drag"] == pytest.approx(40.0, rel=1e-12)
    assert record["lift"] == pytest.approx(20.0, rel=1e-12)
    assert record["pitching_moment"] == pytest.approx(9.0, rel=1e-12)
    assert record["CL"] == pytest.approx(20.0 / (Q * 0.05), rel=1e-12)
    assert record["CM"] == pytest.approx(9.0 / (Q * 0.05 * 0.15), rel=1e-12)


def test_wind_axes_at_alpha_and_half_domain(tmp_path):
    """At α = 5° the wind-axis forces are the case's drag and lift whatever the frame; a half
    model doubles them: 2·40 N and 2·20 N."""
    files = _steady_case(tmp_path)
    reduction = copy.deepcopy(REDUCTION)
    reduction["half_domain"] = True
    state = {**STATE, "alpha_deg": 5.0}
    record = _reduce(files, _reports(FORCES), tmp_path=tmp_path, state=state, reduction=reduction)
    assert record["drag"] == pytest.approx(80.0, rel=1e-12)
    assert record["lift"] == pytest.approx(40.0, rel=1e-12)


def test_per_zone_columns_are_summed_in_the_reduction(tmp_path):
    """drag(body) 30 N + drag(fins) 10 N is the drag of 40 N."""
    files = _steady_case(tmp_path)
    Path(files[0]).unlink()
    files[0] = _write(
        tmp_path / "drag-rfile.out", ["drag(body)", "drag(fins)"], [[30.0, 10.0]] * 300
    )
    record = _reduce(files, _reports(FORCES), tmp_path=tmp_path)
    assert record["drag"] == pytest.approx(40.0, rel=1e-12)
    assert record["convergence"]["drag"]["mean"] == pytest.approx(40.0, rel=1e-12)


def test_definition_missing_from_every_file_is_an_error_naming_it(tmp_path):
    """A definition in config but in no file of the case: ReductionError naming it and the case."""
    files = _steady_case(tmp_path)
    definitions = {**FORCES, "side-force": {"kind": "force", "direction": [0, 1, 0]}}
    with pytest.raises(ReductionError) as caught:
        _reduce(files, _reports(definitions), tmp_path=tmp_path, case="alpha0_mach0.5")
    message = str(caught.value)
    assert "side-force" in message
    assert "alpha0_mach0.5" in message
    assert "drag-rfile.out" in message


def test_unmapped_column_is_ignored_and_logged(tmp_path, caplog):
    """A `max-mach` column that report_definitions does not name: listed in the log, unused."""
    files = _steady_case(tmp_path, extra=("max-mach",))
    with caplog.at_level(logging.INFO, logger="tvcaero"):
        record = _reduce(files, _reports(FORCES), tmp_path=tmp_path)
    assert sorted(record["convergence"]) == ["drag", "lift", "pitch"]
    assert record["drag"] == pytest.approx(40.0, rel=1e-12)
    ignored = [r.getMessage() for r in caplog.records if "max-mach" in r.getMessage()]
    assert len(ignored) == 1
    assert "moment-rfile.out" in ignored[0] and "ignored" in ignored[0]


def test_log_counts_the_report_files_read(tmp_path, caplog):
    """The case's summary log line counts its report files: 1 for one file holding every
    column, 0 for a Forces report (it counted the report settings instead)."""
    single = _write(
        tmp_path / "all-rfile.out", ["drag", "lift", "pitch"], [[40.0, 20.0, -3.0]] * 300
    )
    with caplog.at_level(logging.INFO, logger="tvcaero"):
        _reduce([single], _reports(FORCES), tmp_path=tmp_path)
    assert re.search(r"\b1 report files", caplog.text), caplog.text
    caplog.clear()
    settings = load_settings(copy.deepcopy(SHIPPED))
    with caplog.at_level(logging.INFO, logger="tvcaero"):
        _reduce(
            [ROOT / "cfd_exports/alpha2.5_mach0.4.frp"],
            settings.reduction,
            tmp_path=tmp_path,
            reduction=None,
        )
    assert re.search(r"\b0 report files", caplog.text), caplog.text


# --- transcripts -----------------------------------------------------------------------------

_NUMBER = re.compile(r"-?\d+(?:\.\d*)?(?:e[-+]?\d+)?")


def _scaled_printing(text: str, factor: float) -> str:
    """The transcript with every number of its zone and Net rows times `factor` (titles, GUI
    lines and headers unchanged), as another solution of the same case would print."""
    lines = []
    for line in text.split("\n"):
        if re.match(r"(airfoil|flap|slat)_\w+ |Net ", line):
            rest = _NUMBER.sub(lambda m: "%.8g" % (float(m.group()) * factor), line[26:])
            line = line[:26] + rest
        lines.append(line)
    return "\n".join(lines)


def test_transcript_with_a_table_printed_three_times_uses_the_last(tmp_path):
    """The 2022 R2 airfoil transcript printed three times (numbers ×1.1, ×0.9, then as
    written), with a moment report file of 10 N·m about z. At α = 4° (the transcript's
    direction vectors are cos/sin 4°) drag and lift are the last printing's Net totals,
    87.077385 N and 4023.0988 N, not 10 % more or less."""
    genuine = TRN_2022.read_text()
    assert "87.077385" in genuine and "4023.0988" in genuine
    transcript = tmp_path / "forces.trn"
    transcript.write_text(_scaled_printing(genuine, 1.1) + _scaled_printing(genuine, 0.9) + genuine)
    assert "95.785124" in transcript.read_text()  # 87.077385 × 1.1, the first printing's drag
    moment = _write(tmp_path / "moment-rfile.out", ["mz"], [[10.0]] * 250)
    reports = _reports({"mz": {"kind": "moment", "axis": [0, 0, 1], "center": ["0 m"] * 3}})
    reduction = copy.deepcopy(REDUCTION)
    reduction["frame"] = {"freestream": [1.0, 0.0, 0.0], "lift": [0.0, 1.0, 0.0]}
    state = {**STATE, "alpha_deg": 4.0}
    record = _reduce(
        [transcript, moment], reports, tmp_path=tmp_path, state=state, reduction=reduction
    )
    assert record["drag"] == pytest.approx(87.077385, rel=1e-5)
    assert record["lift"] == pytest.approx(4023.0988, rel=1e-5)
    assert record["pitching_moment"] == pytest.approx(10.0, rel=1e-12)
    # every force table used is in the third printing (lines 107–159 of the file)
    force_lines = [
        int(used.rsplit("line ", 1)[1]) for used in record["tables_used"] if "forces.trn" in used
    ]
    assert len(force_lines) == 3
    assert all(line > 2 * 53 for line in force_lines)


# --- the convergence check -------------------------------------------------------------------


def _drifting_case(tmp_path):
    """Drag 100 + 0.01·i N over 300 iterations (window 101–300: mean 102.005 N, halves 1 N
    apart, drift 1/102.005 ≈ 0.0098 > 0.005), steady lift 20 N and moment −3 N·m."""
    files = _steady_case(tmp_path)
    steps = np.arange(1, 301)
    files[0] = _write(tmp_path / "drag-rfile.out", ["drag"], [[100 + 0.01 * i] for i in steps])
    return files


def test_unconverged_history_stops_naming_file_quantity_and_drift(tmp_path):
    """on_failure stop: ConvergenceError starting with the file, naming 'drag' and drift 0.0098."""
    files = _drifting_case(tmp_path)
    with pytest.raises(ConvergenceError) as caught:
        _reduce(files, _reports(FORCES, on_failure="stop"), tmp_path=tmp_path)
    message = str(caught.value)
    assert message.startswith(files[0] + ": ")
    assert "'drag'" in message
    assert f"{1 / 102.005:.3g}" in message  # 0.0098
    assert "0.005" in message and "on_failure: warn" in message
    assert not (tmp_path / "c.json").exists()


def test_unconverged_history_with_warn_is_kept_and_flagged(tmp_path, caplog):
    """on_failure warn: the record is written with converged False and one warning logged."""
    files = _drifting_case(tmp_path)
    with caplog.at_level(logging.WARNING, logger="tvcaero"):
        record = _reduce(files, _reports(FORCES, on_failure="warn"), tmp_path=tmp_path)
    assert record["converged"] is False
    assert record["convergence"]["drag"]["drift"] == pytest.approx(1 / 102.005, rel=1e-6)
    assert record["convergence"]["lift"]["drift"] == 0.0
    assert record["drag"] == pytest.approx(102.005, rel=1e-9)  # the window mean is still used
    warnings = [r.getMessage() for r in caplog.records if r.levelno == logging.WARNING]
    assert len(warnings) == 1 and "'drag'" in warnings[0] and "warn" in warnings[0]


def test_window_setting_is_used(tmp_path):
    """Window 50 (iterations 251–300): drag mean 100 + 0.01·275.5, halves 0.25 N apart."""
    files = _drifting_case(tmp_path)
    record = _reduce(files, _reports(FORCES, window=50), tmp_path=tmp_path)
    drag = record["convergence"]["drag"]
    assert (drag["first"], drag["last"], drag["samples"]) == (251, 300, 50)
    assert drag["mean"] == pytest.approx(102.755, rel=1e-12)
    assert drag["drift"] == pytest.approx(0.25 / 102.755, rel=1e-9)
    assert record["converged"] is True


# --- config ----------------------------------------------------------------------------------


def _load(definitions: dict, drop_reference: bool = False):
    config = copy.deepcopy(SHIPPED)
    config["report_definitions"] = definitions
    if drop_reference:
        del config["fluent_reference_values"]
    return load_settings(config)


@pytest.mark.parametrize(
    ("definitions", "message"),
    [
        ({"d": {"kind": "force"}}, "report_definitions.d: a force definition needs direction"),
        (
            {"c": {"kind": "force_coefficient"}},
            "report_definitions.c: a force_coefficient definition needs direction",
        ),
        (
            {"m": {"kind": "moment", "axis": [0, 1, 0]}},
            "report_definitions.m: a moment definition needs axis and center",
        ),
        (
            {"m": {"kind": "moment_coefficient", "center": ["0 m", "0 m", "0 m"]}},
            "report_definitions.m: a moment_coefficient definition needs axis and center",
        ),
        (
            {"d": {"kind": "force", "direction": [1, 0, 0], "center": ["0 m"] * 3}},
            "takes no center",
        ),
        ({"t": {"kind": "torque"}}, "report_definitions.t.kind: 'torque' is not one of"),
        (
            {"d": {"kind": "force", "direction": [1, 1, 0]}},
            "report_definitions.d.direction: [1, 1, 0] is not a unit vector",
        ),
        (
            {"m": {"kind": "moment", "axis": [0, 2, 0], "center": ["0 m"] * 3}},
            "report_definitions.m.axis: [0, 2, 0] is not a unit vector",
        ),
        ({"d": {"kind": "force", "direction": "wind_side"}}, "report_definitions.d.direction"),
        (
            {"m": {"kind": "moment", "axis": [0, 1, 0], "center": ["1 kg", "0 m", "0 m"]}},
            "report_definitions.m.center[0]: '1 kg' is not a length",
        ),
    ],
    ids=[
        "force-no-direction",
        "force-coefficient-no-direction",
        "moment-no-center",
        "moment-no-axis",
        "force-with-center",
        "unknown-kind",
        "non-unit-direction",
        "non-unit-axis",
        "unknown-wind-axis",
        "center-not-a-length",
    ],
)
def test_bad_report_definition_is_a_config_error(definitions, message):
    """Each malformed report definition raises ConfigError naming the key and the problem."""
    with pytest.raises(ConfigError) as caught:
        _load(definitions)
    assert message in str(caught.value)


@pytest.mark.parametrize("kind", ["force_coefficient", "moment_coefficient"])
def test_coefficient_without_fluent_reference_values_is_a_config_error(kind):
    """A coefficient kind needs fluent_reference_values; the error lists the definitions."""
    definition = (
        {"kind": kind, "direction": "wind_drag"}
        if kind.startswith("force")
        else {"kind": kind, "axis": [0, 1, 0], "center": ["0 m"] * 3}
    )
    with pytest.raises(ConfigError) as caught:
        _load({"cx": definition}, drop_reference=True)
    assert "['cx']" in str(caught.value)
    assert "fluent_reference_values" in str(caught.value)


def test_dimensional_definitions_need_no_fluent_reference_values():
    """Force/moment kinds alone load without fluent_reference_values."""
    settings = _load({"d": {"kind": "force", "direction": "wind_drag"}}, drop_reference=True)
    assert settings.fluent_reference is None
    assert settings.report_definitions == {
        "d": ReportDefinition("force", coefficient=False, wind_axis="wind_drag")
    }


def test_report_definitions_in_si():
    """Centre 5 ft, 0 m, 2 in = (1.524, 0, 0.0508) m; axis and direction kept as unit vectors;
    the bundled report-file config's Fluent defaults: 1 m², 1 m, 1.225 kg/m³, 1 m/s."""
    settings = _load(
        {
            "cm": {
                "kind": "moment_coefficient",
                "axis": [0, -1, 0],
                "center": ["5 ft", "0 m", "2 in"],
            },
            "fx": {"kind": "force", "direction": [0.6, 0, 0.8]},
        }
    )
    cm, fx = settings.report_definitions["cm"], settings.report_definitions["fx"]
    assert cm.kind == "moment" and cm.coefficient is True
    assert cm.axis == (0.0, -1.0, 0.0)
    assert cm.center == pytest.approx((1.524, 0.0, 0.0508), rel=1e-12)
    assert fx == ReportDefinition("force", coefficient=False, direction=(0.6, 0.0, 0.8))
    bundled = load_settings(_merged(SHIPPED, REPORT_FILES_CONFIG))
    assert bundled.fluent_reference == FluentReference(
        area=1.0, length=1.0, density=1.225, velocity=1.0
    )
    assert bundled.convergence == ConvergencePolicy(
        window=200, max_relative_drift=0.005, on_failure="stop"
    )
    assert math.isclose(bundled.reference.area, 0.5 * 0.3048**2, rel_tol=1e-12)

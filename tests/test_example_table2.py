"""The bundled example reproduces the paper's Table 2, and says it is reconstructed data.

Table 2 is typed here from the paper (/work/shared/reference/paper.md, Section III.F), and so
are the model formulas (Eqs 3, 4, 6), the Jacobian (central finite differences, computed here)
and the mean relative error; nothing is taken from the package but the readers, the reduction
and the fit under test. The data are the committed exports of cfd_exports/ (both forms), read
and reduced as the pipeline does.
"""

from __future__ import annotations

import copy
import csv
import dataclasses
import json
import math
from pathlib import Path

import matplotlib.pyplot as plt
import numpy as np
import pytest
import yaml
from hypothesis import given, settings
from hypothesis import strategies as st

from conftest import ROOT, reduced
from tvcaero.cases.caserecord import CaseRecord
from tvcaero.cases.readers.dispatch import read_case
from tvcaero.cases.readers.fluent_reports import is_report_file, parse_report_file
from tvcaero.cases.readers.fluent_tables import parse_blocks
from tvcaero.errors import FluentParseError
from tvcaero.example.table2 import example_cases
from tvcaero.fit.document import example_data_block
from tvcaero.fit.fitting import fit_coefficient
from tvcaero.fit.view import FittedView
from tvcaero.pipeline.steps import fit_step, regression_tables
from tvcaero.products import figures
from tvcaero.settings.config import load_settings

#: Paper Table 2, typed from the paper, and the unit of the last digit it prints of each.
PAPER = {
    "CL": {"A": 0.33592, "B": 2.7509},
    "CD": {"A": 0.01383, "B": 0.14023},
    "CM": {"A": 0.21441, "B": 0.57737, "C": 0.00030, "D": -0.03344},
}
LAST_DIGIT = {
    "CL": {"A": 1e-5, "B": 1e-4},
    "CD": {"A": 1e-5, "B": 1e-5},
    "CM": {"A": 1e-5, "B": 1e-5, "C": 1e-5, "D": 1e-5},
}
PAPER_MRE = {"CL": 0.801, "CD": 1.384, "CM": 0.758}
#: Table 2 as the paper prints it (rows A, B, C, D, MRE %; columns C_L, C_D, C_M).
PRINTED = [
    ("A", ["0.33592", "0.01383", "0.21441"]),
    ("B", ["2.7509", "0.14023", "0.57737"]),
    ("C", ["-", "-", "0.00030"]),
    ("D", ["-", "-", "-0.03344"]),
    ("MRE (%)", ["0.801", "1.384", "0.758"]),
]
MARK = "# reconstructed CFD"
SHIPPED = yaml.safe_load((ROOT / "config.yaml").read_text())
REPORT_FILES_CONFIG = yaml.safe_load((ROOT / "cfd_exports/report_files/config.yaml").read_text())
FORMS = {"tables": "cfd_exports/cases.csv", "report_files": "cfd_exports/report_files/cases.csv"}
SAMPLES = ROOT / "tests" / "data" / "fluent-samples"


def model(name: str, p: dict, alpha, mach):
    """Paper Eqs 3, 4 and 6 (α in degrees; |α| keeps C_M odd)."""
    root = np.sqrt(1.0 - mach**2)
    if name == "CL":
        return p["A"] * alpha / (p["B"] + root)
    if name == "CD":
        return p["A"] * np.abs(alpha) + p["B"]
    return alpha * (p["A"] / (p["B"] + root) + p["C"] * np.abs(alpha) + p["D"])


def jacobian(name: str, alpha, mach) -> np.ndarray:
    """∂model/∂θ at Table 2 by central differences, one column per parameter."""
    columns = []
    for p, value in PAPER[name].items():
        h = 1e-6 * max(abs(value), 1e-2)
        up, down = dict(PAPER[name]), dict(PAPER[name])
        up[p], down[p] = value + h, value - h
        columns.append((model(name, up, alpha, mach) - model(name, down, alpha, mach)) / (2 * h))
    return np.column_stack(columns)


def counted(name: str, alpha) -> np.ndarray:
    """The cases the MRE counts: C_L and C_M are zero by symmetry at α = 0, so not there."""
    return np.ones(len(alpha), bool) if name == "CD" else alpha != 0


def _merged(base: dict, override: dict) -> dict:
    merged = copy.deepcopy(base)
    for key, value in override.items():
        both = isinstance(value, dict) and isinstance(merged.get(key), dict)
        merged[key] = _merged(merged[key], value) if both else value
    return merged


def _settings(form: str):
    return load_settings(SHIPPED if form == "tables" else _merged(SHIPPED, REPORT_FILES_CONFIG))


def _records(form: str) -> list[dict]:
    """Every case of one form of the committed example, read and reduced as the pipeline does."""
    config = _settings(form)
    manifest = ROOT / FORMS[form]
    fs = config.freestream
    records = []
    with manifest.open() as handle:
        for row in csv.DictReader(handle):
            path = manifest.parent / row["file"]
            exports = sorted(map(str, path.iterdir())) if path.is_dir() else [str(path)]
            state = {
                "alpha_deg": float(row["alpha_deg"]),
                "mach": float(row["mach"]),
                "pressure": fs.pressure,
                "temperature": fs.temperature,
                "gamma": fs.gamma,
                "gas_constant": fs.gas_constant,
            }
            records.append(
                reduced(
                    exports,
                    case=row["file"],
                    file=row["file"],
                    state=state,
                    settings=config.reduction,
                )
            )
    return records


@pytest.fixture(scope="module", params=list(FORMS))
def exported(request) -> dict[str, np.ndarray]:
    """α, Mach, C_L, C_D, C_M of the 18 committed cases of one form."""
    records = _records(request.param)
    assert len(records) == 18
    return {k: np.array([r[k] for r in records]) for k in ("alpha_deg", "mach", *PAPER)}


# --- Table 2 is the exact least-squares optimum of the exports --------------------------------


@pytest.mark.parametrize("name", list(PAPER))
def test_residuals_at_table2_are_orthogonal_to_the_jacobian(exported, name):
    """r = data − model(Table 2) is orthogonal to every column of the Jacobian at Table 2 (the
    normal equations of the unweighted least squares), and the Gauss–Newton step from Table 2,
    (JᵀJ)⁻¹Jᵀr, moves no parameter by a tenth of a unit in its last printed digit. Scatter not
    projected, a wrong derivative, or exports at Fluent's 8 digits (C_M's B moves by 0.6 of a
    unit) fail it."""
    alpha, mach = exported["alpha_deg"], exported["mach"]
    residual = exported[name] - model(name, PAPER[name], alpha, mach)
    columns = jacobian(name, alpha, mach)
    cosines = np.abs(columns.T @ residual) / (
        np.linalg.norm(columns, axis=0) * np.linalg.norm(residual)
    )
    assert np.all(cosines < 1e-5), cosines
    step, *_ = np.linalg.lstsq(columns, residual, rcond=None)
    for (p, unit), move in zip(LAST_DIGIT[name].items(), step, strict=True):
        assert abs(move) < 0.1 * unit, (name, p, move)


@pytest.mark.parametrize("name", list(PAPER))
def test_mre_at_table2_is_the_papers_to_its_digits(exported, name):
    """The mean of |model − data| / |data| over the counted cases, in %, is Table 2's MRE to
    its three decimals, and not near a rounding edge (within 1e-4 %)."""
    alpha, mach = exported["alpha_deg"], exported["mach"]
    keep = counted(name, alpha)
    data = exported[name][keep]
    fitted = model(name, PAPER[name], alpha[keep], mach[keep])
    mre = float(np.mean(np.abs(fitted - data) / np.abs(data)) * 100)
    assert f"{mre:.3f}" == f"{PAPER_MRE[name]:.3f}"
    assert mre == pytest.approx(PAPER_MRE[name], abs=1e-4)


def test_the_fit_of_the_committed_exports_is_table2(exported):
    """The project's fit (lmfit, from start values found in the data) of the committed exports
    lands on Table 2 to better than half a unit in every printed digit; B > 0 (no pole) and the
    MRE far below a 5 % gate."""
    for name, paper in PAPER.items():
        fit = fit_coefficient(name, exported["alpha_deg"], exported["mach"], exported[name])
        for p, value in paper.items():
            assert abs(fit.values[p] - value) < 0.5 * LAST_DIGIT[name][p], (name, p, fit.values)
        assert fit.values["B"] > 0
        assert f"{fit.mre_percent:.3f}" == f"{PAPER_MRE[name]:.3f}"


def test_other_grids_keep_the_optimum_and_the_mre():
    """`tvcaero example DIR --alphas 0 1 2 3 4 5` builds its scatter on that grid: Table 2
    stays the optimum, the MRE Table 2's; one case alone has no scatter (too few to fit)."""
    cases = example_cases([0, 1, 2, 3, 4, 5], [0.2, 0.3, 0.4, 0.5, 0.6, 0.7])
    alpha = np.array([c.alpha_deg for c in cases])
    mach = np.array([c.mach for c in cases])
    for name in PAPER:
        data = np.array([getattr(c, name) for c in cases])
        residual = data - model(name, PAPER[name], alpha, mach)
        step, *_ = np.linalg.lstsq(jacobian(name, alpha, mach), residual, rcond=None)
        assert np.all(np.abs(step) < 1e-7), (name, step)  # a hundredth of the last digit
        keep = counted(name, alpha)
        mre = np.mean(np.abs(residual[keep]) / np.abs(data[keep])) * 100
        assert mre == pytest.approx(PAPER_MRE[name], rel=1e-9)
    (single,) = example_cases([2.5], [0.5])
    for name in ("CL", "CD"):
        exact = model(name, PAPER[name], 2.5, 0.5)
        assert getattr(single, name) == pytest.approx(exact, rel=1e-15)


# --- snakemake's products: the regression table prints Table 2 ----------------------------


@pytest.fixture(scope="module")
def fitted(tmp_path_factory) -> dict[str, Path]:
    """fit_step and regression_tables (what rules fit and tables run) on the records of the
    committed force tables, with the paper's forms kept whatever the comparison says
    (fit.selection.min_delta_aicc infinite: this checks the fit of Eqs 3, 4 and 6, which the
    selection rule may replace)."""
    directory = tmp_path_factory.mktemp("fits")
    config = _settings("tables")
    config = dataclasses.replace(
        config, fit=dataclasses.replace(config.fit, min_delta_aicc=math.inf)
    )
    outputs = {
        "coefficients": directory / "coefficients.json",
        "cases": directory / "cases.csv",
        "table_csv": directory / "regression_table.csv",
        "table_md": directory / "regression_table.md",
        "table_tex": directory / "regression_table.tex",
    }
    model_, frame, _ = fit_step(
        [CaseRecord.from_json(r) for r in _records("tables")],
        {k: str(v) for k, v in outputs.items()},
        config.products,
    )
    regression_tables(FittedView.of(model_.document), {k: str(v) for k, v in outputs.items()})
    return {**outputs, "document": model_.document, "frame": frame}


def test_regression_table_prints_table2(fitted):
    """fits/regression_table.md, .csv and .tex show every parameter and MRE of Table 2 with the
    paper's printed digits (5 decimals below 1, 5 significant digits from 1 up: "2.7509",
    "0.00030")."""
    markdown = fitted["table_md"].read_text().splitlines()
    assert markdown[2:7] == [f"| {label} | " + " | ".join(cells) + " |" for label, cells in PRINTED]
    with fitted["table_csv"].open() as handle:
        rows = list(csv.reader(handle))
    assert rows[1:6] == [
        [label, *("" if c == "-" else c for c in cells)] for label, cells in PRINTED
    ]
    latex = fitted["table_tex"].read_text()
    for label, cells in PRINTED:
        assert f"{label.replace('%', chr(92) + '%')} & " + " & ".join(cells) + r" \\" in latex


def test_coefficients_file_says_the_data_are_reconstructed(fitted):
    """provenance.example_data: reconstructed, every manifest file of the example listed."""
    document = json.loads(fitted["coefficients"].read_text())
    example = document["provenance"]["example_data"]
    with (ROOT / FORMS["tables"]).open() as handle:
        files = sorted(row["file"] for row in csv.DictReader(handle))
    assert example["reconstructed"] is True
    assert sorted(example["cases"]) == files
    assert "not CFD results" in example["note"]


def test_example_data_block_lists_only_marked_cases():
    """Cases whose files carry no mark (or records written before the field) are CFD."""
    cases = [
        {"file": "a.frp", "reconstructed": True},
        {"file": "b.frp", "reconstructed": False},
        {"file": "c.frp"},
    ]
    assert example_data_block(cases)["cases"] == ["a.frp"]
    assert example_data_block(cases)["reconstructed"] is True
    unmarked = example_data_block(cases[1:])
    assert unmarked["reconstructed"] is False and unmarked["cases"] == []


# --- the mark: a comment line in every export, skipped by the readers ---------------------


def _committed_exports() -> list[Path]:
    exports = ROOT / "cfd_exports"
    return sorted(p for p in exports.rglob("*") if p.suffix in (".frp", ".out"))


def test_every_committed_export_starts_with_the_mark():
    """All 18 force reports and 54 report files start with the '# reconstructed CFD' line."""
    exports = _committed_exports()
    assert len(exports) == 18 + 3 * 18
    for path in exports:
        assert path.read_text().startswith(MARK + ": not a CFD result"), path


@pytest.mark.parametrize("form", list(FORMS))
def test_the_reader_reports_every_example_case_as_reconstructed(form):
    """read_case sees the mark in each case of both forms; the records carry it."""
    assert all(record["reconstructed"] is True for record in _records(form))


def test_a_genuine_export_is_not_reconstructed(tmp_path):
    """A genuine Fluent force file has no mark: its case is read as CFD."""
    config = _settings("tables").reduction
    files = [str(SAMPLES / f"frp-fluent15-wgryglas-F{axis}.txt") for axis in "XYZ"]
    assert read_case(files, config, "genuine").reconstructed is False


def test_force_table_reader_skips_the_mark():
    """A committed force report and the same text without its first line give the same tables,
    each one line further down."""
    text = (ROOT / "cfd_exports" / "alpha5_mach0.5.frp").read_text()
    assert text.startswith(MARK)
    with_mark = parse_blocks(text)
    without = parse_blocks(text.split("\n", 1)[1])
    assert len(with_mark) == len(without) == 5
    for a, b in zip(with_mark, without, strict=True):
        assert (a.kind, a.form, a.total, a.direction, a.center) == (
            b.kind,
            b.form,
            b.total,
            b.direction,
            b.center,
        )
        assert a.line == b.line + 1


GENUINE_REPORT = SAMPLES / "report-file-fluent2022R2-adipatel28-airfoil-drag-rfile.out"


@settings(max_examples=50, deadline=None)
@given(
    comments=st.lists(
        st.text(
            st.characters(
                blacklist_categories=("Cs",),
                blacklist_characters="\r\n",  # the line ends the reader splits on
            )
        ),
        max_size=4,
    )
)
def test_report_file_reader_skips_leading_comment_lines(comments):
    """Any number of '#' lines before a genuine report file: the same columns and rows, the
    column list named one line further down for each."""
    text = GENUINE_REPORT.read_text()
    commented = "".join(f"#{c}\n" for c in comments) + text
    assert is_report_file(commented)
    plain, marked = parse_report_file(text), parse_report_file(commented)
    assert (marked.title, marked.index_name, marked.columns) == (
        plain.title,
        plain.index_name,
        plain.columns,
    )
    np.testing.assert_array_equal(marked.index, plain.index)
    np.testing.assert_array_equal(marked.values, plain.values)
    assert marked.column_line == plain.column_line + len(comments)


def test_report_file_errors_name_the_line_after_the_mark():
    """A bad row in a marked report file is named at its line in the file as it is."""
    lines = GENUINE_REPORT.read_text().splitlines()
    lines[5] = "12 not-a-number"  # line 6 of the genuine file
    text = "\n".join([MARK + ": test", *lines]) + "\n"
    with pytest.raises(FluentParseError) as error:
        parse_report_file(text, "marked.out")
    assert error.value.line == 7


# --- figure legends --------------------------------------------------------------------------


def _legend_texts(figure: plt.Figure) -> list[str]:
    legends = [*figure.legends, *(a.get_legend() for a in figure.axes if a.get_legend())]
    texts = [t.get_text() for legend in legends for t in legend.get_texts()]
    titles = [legend.get_title().get_text() for legend in legends]
    return texts + titles + [line.get_label() for a in figure.axes for line in a.lines]


@pytest.mark.parametrize("reconstructed", [True, False])
def test_legends_say_reconstructed_cfd_for_the_example(fitted, reconstructed):
    """Figs 5–8 call the points "reconstructed CFD" when provenance.example_data says so (the
    example's fit does), else "CFD"."""
    document = copy.deepcopy(fitted["document"])
    document["provenance"]["example_data"]["reconstructed"] = reconstructed
    expected = {
        "fig5_lift_vs_mach": "model: lines\n{}: markers",
        "fig6_moment_vs_mach": "model: lines\n{}: markers",
        "fig7_drag_vs_alpha": "{}, M = 0.5",
        "fig8_lift_moment_surfaces": "{} at or above the model",
    }
    label = "reconstructed CFD" if reconstructed else "CFD"
    drawn = {d.name: d for d in figures.drawings(FittedView.of(document), fitted["frame"], {})}
    for name, text in expected.items():
        figure = drawn[name].draw()
        try:
            texts = _legend_texts(figure)
        finally:
            plt.close(figure)
        assert text.format(label) in texts, (name, texts)
        assert any("reconstructed" in t for t in texts) is reconstructed, (name, texts)

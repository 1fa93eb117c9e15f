"""The regression table (the layout of the paper's Table 2) as CSV, Markdown and LaTeX.

The document is built with :func:`tvcaero.fit.document.coefficients_document` from fit results whose
parameter values are chosen here, so every expected cell is the chosen value rounded by hand as
the paper's Table 2 prints them: 5 decimals, 5 significant digits from 1 up (MRE rows to 3
decimals).
"""

from __future__ import annotations

import numpy as np
import pytest
import yaml

from conftest import ROOT
from tvcaero.aero.models import MODELS
from tvcaero.fit import projection
from tvcaero.fit.document import coefficients_document, validate_coefficients
from tvcaero.fit.fitting import FitResult
from tvcaero.fit.uncertainty import Ensemble
from tvcaero.fit.view import FittedCoefficient, FittedView
from tvcaero.products import tables
from tvcaero.settings.config import Reference, load_settings

VALUES = {
    "CL": {"A": 0.335921234, "B": 2.750949},  # → 0.33592, 2.7509
    "CD": {"A": 0.0138312, "B": 0.1402349},  # → 0.01383, 0.14023
    "CM": {"A": 0.2144149, "B": 0.5773651, "C": 0.000304, "D": -0.0334449},
    # CM → 0.21441, 0.57737, 0.00030, -0.03344
}
ERRORS = {  # (MRE %, max %, points in MRE)
    "CL": (0.8012, 1.42251, 12),  # → 0.801, 1.423
    "CD": (1.3844, 2.18, 18),  # → 1.384, 2.180
    "CM": (0.7576, 1.4164, 12),  # → 0.758, 1.416
}

ROWS = [
    ("A", ["0.33592", "0.01383", "0.21441"]),
    ("B", ["2.7509", "0.14023", "0.57737"]),
    ("C", ["-", "-", "0.00030"]),
    ("D", ["-", "-", "-0.03344"]),
    ("MRE (%)", ["0.801", "1.384", "0.758"]),
    ("Max. RE (%)", ["1.423", "2.180", "1.416"]),
    ("Points in MRE", ["12", "18", "12"]),
]


def _fit(name: str) -> FitResult:
    mre, worst, points = ERRORS[name]
    n = len(VALUES[name])
    return FitResult(
        name=name,
        values=VALUES[name],
        stderr={p: 1e-4 for p in VALUES[name]},
        covariance=[[1e-8 if i == j else 0.0 for j in range(n)] for i in range(n)],
        correlation=[[1.0 if i == j else 0.0 for j in range(n)] for i in range(n)],
        n_points=18,
        n_fit_points=points,
        n_error_points=points,
        mre_percent=mre,
        max_relative_error_percent=worst,
        error_excludes=(
            f"alpha = 0 ({name} is zero there by symmetry)" if MODELS[name].odd_in_alpha else None
        ),
        nfev=12,
        model="paper",
        formula=MODELS[name].formula,
        fitted=(),
        loo=(),
        sse=1e-4,
        at_bound={p: False for p in VALUES[name]},
        interval_95={p: (v - 2e-4, v + 2e-4) for p, v in VALUES[name].items()},
        interval_method="profile likelihood",
        identifiable={p: True for p in VALUES[name]},
        significant={p: True for p in VALUES[name]},
        convergence=projection.Convergence(refits=1, not_converged=0, largest_gap=0.0),
        ensemble=Ensemble(tuple(VALUES[name]), np.tile(list(VALUES[name].values()), (200, 1))),
    )


@pytest.fixture(scope="module")
def document():
    cases = [
        {
            "case": f"c{i}",
            "file": f"c{i}.frp",
            "sha256": "0" * 64,
            "alpha_deg": a,
            "mach": m,
            "converged": True,
            "convergence": {},
        }
        for i, (a, m) in enumerate([(0.0, 0.2), (2.5, 0.45), (5.0, 0.7)])
    ]
    reference = Reference(area=0.04645152, length=0.1524, moment_center=(1.524, 0.0, 0.0))
    fits = {name: _fit(name) for name in ("CL", "CD", "CM")}
    settings = load_settings(yaml.safe_load((ROOT / "config.yaml").read_text()))
    doc = coefficients_document(
        fits,
        cases,
        reference=reference,
        geometry=settings.geometry,
        damping=settings.damping,
        half_domain=True,
        convergence=settings.convergence,
        model=settings.model,
    )
    validate_coefficients(doc)
    return doc


def test_regression_rows(document):
    """Rows A, B, C, D, MRE, max RE, points; "-" where a model has no such term."""
    assert tables.regression_rows(FittedView.of(document)) == ROWS


def test_csv(document):
    """CSV: a header row then one row per line of Table 2; no such term: an empty field."""
    expected = (
        "Coefficient,CL,CD,CM\n"
        "A,0.33592,0.01383,0.21441\n"
        "B,2.7509,0.14023,0.57737\n"
        "C,,,0.00030\n"
        "D,,,-0.03344\n"
        "MRE (%),0.801,1.384,0.758\n"
        "Max. RE (%),1.423,2.180,1.416\n"
        "Points in MRE,12,18,12\n"
    )
    assert tables.to_csv(FittedView.of(document)) == expected


def test_markdown(document):
    """Markdown: a pipe table, right-aligned numbers, then the note on what the MRE leaves out."""
    lines = tables.to_markdown(FittedView.of(document)).splitlines()
    assert lines[:9] == [
        "| Coefficient | C_L | C_D | C_M |",
        "| --- | ---: | ---: | ---: |",
        "| A | 0.33592 | 0.01383 | 0.21441 |",
        "| B | 2.7509 | 0.14023 | 0.57737 |",
        "| C | - | - | 0.00030 |",
        "| D | - | - | -0.03344 |",
        "| MRE (%) | 0.801 | 1.384 | 0.758 |",
        "| Max. RE (%) | 1.423 | 2.180 | 1.416 |",
        "| Points in MRE | 12 | 18 | 12 |",
    ]
    assert lines[9] == ""
    note = lines[10]
    assert "CL leaves out alpha = 0" in note and "CM leaves out alpha = 0" in note
    assert "CD leaves out" not in note
    assert len(lines) == 11


def test_latex(document):
    """LaTeX: a tabular with $C_L$ … headers, rows ending in \\\\, % escaped in labels and note."""
    text = tables.to_latex(FittedView.of(document))
    lines = text.splitlines()
    assert lines[:7] == [
        r"\begin{table}[htbp]",
        r"\centering",
        r"\caption{Regression model coefficients and MRE.}",
        r"\begin{tabular}{lrrr}",
        r"\hline",
        r"Coefficient & $C_L$ & $C_D$ & $C_M$ \\",
        r"\hline",
    ]
    assert lines[7:14] == [
        r"A & 0.33592 & 0.01383 & 0.21441 \\",
        r"B & 2.7509 & 0.14023 & 0.57737 \\",
        r"C & - & - & 0.00030 \\",
        r"D & - & - & -0.03344 \\",
        r"MRE (\%) & 0.801 & 1.384 & 0.758 \\",
        r"Max. RE (\%) & 1.423 & 2.180 & 1.416 \\",
        r"Points in MRE & 12 & 18 & 12 \\",
    ]
    assert lines[14:16] == [r"\hline", r"\end{tabular}"]
    assert lines[-1] == r"\end{table}" and text.endswith("\n")
    note = next(line for line in lines if line.startswith(r"{\footnotesize"))
    assert "$|$fit - CFD$|$" in note  # bare | is not text in LaTeX
    assert "%" not in note.replace(r"\%", "")


def test_table2_values_print_as_in_the_paper():
    """Parameters with 5 significant digits print as Table 2 does (0.33592, 2.7509, …)."""
    view = FittedView(
        coefficients={
            name: FittedCoefficient(name, "paper", values, None, None, 0.0, 0.0, 1, None)
            for name, values in {
                "CL": {"A": 0.33592, "B": 2.7509},
                "CD": {"A": 0.01383, "B": 0.14023},
                "CM": {"A": 0.21441, "B": 0.57737, "D": -0.03344},
            }.items()
        },
        mach_range=(0.2, 0.7),
        alpha_range=(0.0, 5.0),
        max_relative_drift=0.005,
        reconstructed=False,
    )
    rows = dict(tables.regression_rows(view))
    assert rows["A"] == ["0.33592", "0.01383", "0.21441"]
    assert rows["B"] == ["2.7509", "0.14023", "0.57737"]
    assert rows["C"] == ["-", "-", "-"]  # a parameter missing from the document prints "-"
    assert rows["D"] == ["-", "-", "-0.03344"]

"""The tables of ``fits/``: the case table (``cases.csv``) and the regression table in the
layout of the paper's Table 2, as CSV, Markdown and LaTeX.

The regression table has rows A, B, C, D, then the mean and maximum relative errors; columns
C_L, C_D, C_M. Its values come from the coefficients document, so the table always shows what
consumers read.
"""

from __future__ import annotations

import csv
import io
from collections.abc import Mapping, Sequence
from typing import TYPE_CHECKING

if TYPE_CHECKING:
    import pandas as pd

    from tvcaero.fit.comparison import Comparison, Selection
    from tvcaero.fit.quality import CaseErrors
    from tvcaero.fit.view import FittedView

COLUMNS = ("CL", "CD", "CM")
_LATEX_NAMES = {"CL": "$C_L$", "CD": "$C_D$", "CM": "$C_M$"}
_PARAMETERS = ("A", "B", "C", "D")


def _table_number(value: float) -> str:
    """A parameter as Table 2 prints them: 5 decimals (0.01383, 0.00030), or 5 significant
    digits from 1 up (2.7509); scientific notation below 1e-5, where decimals would hide it."""
    if value == 0:
        return "0"  # a parameter held at its bound 0
    if abs(value) >= 1:
        return f"{value:#.5g}"
    return f"{value:.5f}" if abs(value) >= 1e-5 else f"{value:.4e}"


def regression_rows(view: FittedView) -> list[tuple[str, list[str]]]:
    """(row label, one cell per coefficient) for the table; "-" where a model has no such term."""
    fitted = view.coefficients
    rows = []
    for p in _PARAMETERS:
        cells = []
        for name in COLUMNS:
            value = fitted[name].values.get(p)
            cells.append("-" if value is None else _table_number(value))
        rows.append((p, cells))
    rows.append(("MRE (%)", [f"{fitted[n].mre_percent:.3f}" for n in COLUMNS]))
    rows.append(("Max. RE (%)", [f"{fitted[n].max_relative_error_percent:.3f}" for n in COLUMNS]))
    rows.append(("Points in MRE", [str(fitted[n].n_error_points) for n in COLUMNS]))
    return rows


def _note(view: FittedView) -> str:
    excluded = [
        f"{n} leaves out {view.coefficients[n].error_excludes}"
        for n in COLUMNS
        if view.coefficients[n].error_excludes
    ]
    return (
        "MRE: mean of |fit - CFD| / |CFD| over the cases; "
        + "; ".join(excluded)
        + ". Alpha in degrees; parameters rounded as in the paper's Table 2 (full precision in "
        "coefficients.json)."
    )


def to_csv(view: FittedView) -> str:
    """The table as CSV; a term a model does not have is an empty field (a missing value to
    CSV readers, and an empty cell where the HTML report shows the table)."""
    buffer = io.StringIO()
    writer = csv.writer(buffer, lineterminator="\n")
    writer.writerow(["Coefficient", *COLUMNS])
    rows = regression_rows(view)
    writer.writerows([label, *("" if c == "-" else c for c in cells)] for label, cells in rows)
    return buffer.getvalue()


def to_markdown(view: FittedView) -> str:
    lines = [
        "| Coefficient | C_L | C_D | C_M |",
        "| --- | ---: | ---: | ---: |",
        *(f"| {label} | " + " | ".join(cells) + " |" for label, cells in regression_rows(view)),
        "",
        _note(view),
    ]
    return "\n".join(lines) + "\n"


def to_latex(view: FittedView) -> str:
    body = [
        f"{label.replace('%', chr(92) + '%')} & " + " & ".join(cells) + r" \\"
        for label, cells in regression_rows(view)
    ]
    return (
        "\n".join(
            [
                r"\begin{table}[htbp]",
                r"\centering",
                r"\caption{Regression model coefficients and MRE.}",
                r"\begin{tabular}{lrrr}",
                r"\hline",
                "Coefficient & " + " & ".join(_LATEX_NAMES[n] for n in COLUMNS) + r" \\",
                r"\hline",
                *body,
                r"\hline",
                r"\end{tabular}",
                "",
                r"\smallskip",
                r"{\footnotesize " + _note(view).replace("%", r"\%").replace("|", "$|$") + "}",
                r"\end{table}",
            ]
        )
        + "\n"
    )


#: Columns of ``fits/cases.csv`` and their names there (units in the names).
CASE_COLUMNS = {
    "case": "case",
    "file": "file",
    "alpha_deg": "alpha_deg",
    "mach": "mach",
    "pressure": "pressure_pa",
    "temperature": "temperature_k",
    "density": "density_kg_m3",
    "velocity": "velocity_m_s",
    "dynamic_pressure": "dynamic_pressure_pa",
    "lift": "lift_n",
    "drag": "drag_n",
    "pitching_moment": "pitching_moment_nm",
    "CL": "CL",
    "CD": "CD",
    "CM": "CM",
}


def case_table(frame: pd.DataFrame, errors: Mapping[str, CaseErrors]) -> pd.DataFrame:
    """The per-case table of ``fits/cases.csv`` from the case records `frame`: state,
    dimensional loads, coefficients, each coefficient's fit at the case and its residual and
    leave-one-out errors in percent (`errors`, in the order of `frame`; empty where no
    relative error is measured, :mod:`tvcaero.fit.quality`), and for report-file cases the window
    statistics of each quantity (SI: N or N·m)."""
    import pandas as pd

    table = frame[list(CASE_COLUMNS)].rename(columns=CASE_COLUMNS).reset_index(drop=True)
    for name in COLUMNS:
        table[f"{name}_fit"] = errors[name].fitted
        table[f"{name}_residual_percent"] = errors[name].residual_percent
        table[f"{name}_loo_percent"] = errors[name].loo_percent
    statistics = [
        {
            f"{name}_{key}": value
            for name, stat in record.items()
            for key, value in stat.items()
            if key not in ("name", "kind")
        }
        for record in frame["convergence"]
    ]
    drifts = [
        max((s["drift"] for s in record.values()), default=float("nan"))
        for record in frame["convergence"]
    ]
    table["converged"] = list(frame["converged"])
    table["max_drift"] = drifts
    return pd.concat([table, pd.DataFrame(statistics, index=table.index)], axis=1)


#: The columns of ``fits/model_comparison.csv`` and ``.md``.
COMPARISON_COLUMNS = (
    "coefficient",
    "model",
    "n_params",
    "mre_percent",
    "loo_mre_percent",
    "aicc",
    "bic",
    "selected",
)


def _comparison_cells(row: Comparison, number) -> list[str]:
    """One row's cells; `number` formats a float (None: a candidate that did not fit)."""
    fit = row.fit
    values = (
        (None, None, None, None)
        if fit is None
        else (fit.mre_percent, row.loo_mre_percent, row.aicc, row.bic)
    )
    return [
        row.coefficient,
        row.label,
        str(row.n_params),
        *(number(v) for v in values),
        "yes" if row.selected else "no",
    ]


def comparison_csv(rows: list[Comparison]) -> str:
    """The model comparison as CSV, numbers in full precision; a candidate that did not fit
    has empty number fields (its reason is in the Markdown table and the log)."""
    buffer = io.StringIO()
    writer = csv.writer(buffer, lineterminator="\n")
    writer.writerow(COMPARISON_COLUMNS)
    writer.writerows(_comparison_cells(r, lambda v: "" if v is None else repr(v)) for r in rows)
    return buffer.getvalue()


def comparison_markdown(rows: list[Comparison], selections: Sequence[Selection] = ()) -> str:
    """The model comparison as a Markdown table, with what the columns mean, why a candidate
    did not fit, and which model each coefficient publishes and why (`selections`)."""
    lines = [
        "| " + " | ".join(COMPARISON_COLUMNS) + " |",
        "| --- | --- | ---: | ---: | ---: | ---: | ---: | --- |",
    ]
    for row in rows:
        cells = _comparison_cells(row, lambda v: "n/a" if v is None else f"{v:.3f}")
        if row.fit is None:
            cells[3:7] = ["fit failed", "", "", ""]
        lines.append("| " + " | ".join(cells) + " |")
    failures = [f"- {r.coefficient} {r.model}: {r.error}" for r in rows if r.error]
    lines += [
        "",
        "Every candidate fitted to the same cases. mre_percent: mean |fit - CFD|/|CFD| [%]; "
        "loo_mre_percent: the same for the leave-one-out predictions (each case predicted by "
        "the model fitted without it); aicc, bic: corrected Akaike and Bayesian information "
        "criteria of the least-squares fit with Gaussian errors (lower is better; only "
        "differences within one coefficient mean anything). n is the informative cases (alpha "
        "= 0 left out for CL and CM, zero there whatever the parameters); n_params counts the "
        "free parameters (one held at its bound is not); candidates that end as the same model "
        "are one row, their names joined by =. selected: the model written to "
        "coefficients.json, by the rule of config fit.selection.",
        *(
            ["", "Selected:", *(f"- {s.coefficient}: {s.reason}" for s in selections)]
            if selections
            else []
        ),
        *(["", "Candidates that did not fit or cannot be tested:", *failures] if failures else []),
    ]
    return "\n".join(lines) + "\n"

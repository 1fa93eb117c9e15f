"""What Figures 5–7 plot, checked against the model and the cases of a real run, both computed
here from the run's files: every model line lies on the paper's equation with the parameters of
coefficients.json, spans exactly the fitted range (the cases' range), and the markers are the
cases, each once. The figures are caught as write_figures saves them, so the check reads the
drawn artists, whatever builds them."""

from __future__ import annotations

import json
from pathlib import Path

import matplotlib.figure
import matplotlib.pyplot as plt
import numpy as np
import pandas as pd
import pytest
from test_lookup_values import model_of

from tvcaero.fit.view import FittedView
from tvcaero.products import figures


def _drawn_figures(run: Path, directory: Path, monkeypatch) -> dict[tuple[str, str], plt.Figure]:
    """The 2-D one-axes figures write_figures draws from the run's coefficients.json and case
    records, by the text of their (x, y) axis labels; nothing is rendered."""
    document = json.loads((run / "fits" / "coefficients.json").read_text())
    records = pd.DataFrame(json.loads((run / "build" / "cases.json").read_text()))
    saved: list[plt.Figure] = []

    def keep(figure, *args, **kwargs):
        if figure not in saved:
            saved.append(figure)

    monkeypatch.setattr(matplotlib.figure.Figure, "savefig", keep)
    figures.write_figures(FittedView.of(document), records, {}, directory)
    return {
        (f.axes[0].get_xlabel(), f.axes[0].get_ylabel()): f
        for f in saved
        if len(f.axes) == 1 and f.axes[0].name == "rectilinear"
    }


def _cases(run: Path) -> pd.DataFrame:
    return pd.read_csv(run / "fits" / "cases.csv")


def _split(figure: plt.Figure) -> tuple[list, list]:
    """The figure's model lines (drawn with a solid line), its markers (no line) and not the
    dotted edges of the prediction band."""
    lines = figure.axes[0].get_lines()
    model = [line for line in lines if line.get_linestyle() == "-"]
    markers = [line for line in lines if line.get_linestyle() in ("None", "none", "")]
    return model, markers


def _points(lines) -> set[tuple[float, float]]:
    return {(float(x), float(y)) for line in lines for x, y in line.get_xydata()}


@pytest.fixture(scope="module")
def drawn(finished_run, tmp_path_factory):
    with pytest.MonkeyPatch.context() as monkeypatch:
        found = _drawn_figures(finished_run, tmp_path_factory.mktemp("figures"), monkeypatch)
    yield found
    for figure in found.values():
        plt.close(figure)


def _figure(drawn, x_word: str, symbol: str) -> plt.Figure:
    matches = [f for (x, y), f in drawn.items() if x_word in x and f"${symbol}$" in y]
    assert len(matches) == 1, sorted(drawn)
    return matches[0]


@pytest.mark.parametrize("name", ["CL", "CM"])
def test_figs_5_and_6_draw_the_model_against_mach_at_each_alpha_of_the_cases(
    finished_run, drawn, name
):
    fits = finished_run / "fits"
    model, markers = _split(_figure(drawn, "Mach", f"{name[0]}_{name[1]}"))
    cases = _cases(fits.parent)
    alphas = sorted(set(cases["alpha_deg"]) - {0.0})
    mach_range = (cases["mach"].min(), cases["mach"].max())
    equation = model_of(fits, name)
    at = []
    for line in model:
        x, y = line.get_xdata(), line.get_ydata()
        assert (x[0], x[-1]) == mach_range and len(x) > 50  # the fitted Mach range, finely
        matching = [a for a in alphas if np.allclose(y, equation(a, x), rtol=1e-12, atol=0)]
        assert len(matching) == 1, f"{name}: a line on no α of the cases (or on several)"
        at += matching
    assert sorted(at) == alphas  # one line per α ≠ 0 of the cases
    rows = zip(cases["alpha_deg"], cases["mach"], cases[name], strict=True)
    expected = {(m, v) for a, m, v in rows if a}
    assert _points(markers) == expected
    assert sum(len(line.get_xdata()) for line in markers) == len(expected)  # each case once


def test_fig_7_draws_the_drag_model_over_the_fitted_alphas_and_every_case(finished_run, drawn):
    fits = finished_run / "fits"
    model, markers = _split(_figure(drawn, "Angle of attack", "C_D"))
    cases = _cases(fits.parent)
    (line,) = model  # C_D has no Mach term: one line for every Mach
    x, y = line.get_xdata(), line.get_ydata()
    assert (x[0], x[-1]) == (cases["alpha_deg"].min(), cases["alpha_deg"].max())
    np.testing.assert_allclose(y, model_of(fits, "CD")(x, 0.5), rtol=1e-12, atol=0)
    assert _points(markers) == set(zip(cases["alpha_deg"], cases["CD"], strict=True))
    assert sum(len(line.get_xdata()) for line in markers) == len(cases)

"""Figures: the same bytes whether drawn in one process or several, a convergence figure that
stays readable for a sweep of many cases, legends clear of the data, series styles fixed by
value and visible on white, TrueType fonts in the PDFs, and Fig 8's points all in view."""

import json
import re

import matplotlib.pyplot as plt
import numpy as np
import pandas as pd
import pytest
from matplotlib.colors import to_rgb
from mpl_toolkits.mplot3d import proj3d

from conftest import ROOT
from tvcaero.aero.models import MODELS
from tvcaero.fit.fitting import evaluate
from tvcaero.fit.view import FittedView
from tvcaero.products import figures
from tvcaero.products.drawer import figure_pool
from tvcaero.products.names import FIGURES
from tvcaero.products.tables import CASE_COLUMNS

DATA_FIGURES = [n for n in FIGURES if n.startswith("fig")]


def _published_inputs():
    document = json.loads((ROOT / "fits" / "coefficients.json").read_text())
    cases = pd.read_csv(ROOT / "fits" / "cases.csv").rename(
        columns={v: k for k, v in CASE_COLUMNS.items()}
    )
    return document, cases


def test_figures_drawn_in_parallel_are_byte_identical_to_drawn_in_one_process(tmp_path):
    document, cases = _published_inputs()
    histories = {"alpha5_mach0.5": {"lift": _history(1e-3)}}
    written = []
    for processes in (1, 2):
        with figure_pool(processes) as pool:
            assert (pool is None) == (processes == 1)
            written.append(
                figures.write_figures(
                    FittedView.of(document), cases, histories, tmp_path / str(processes), pool=pool
                )
            )
    one, two = written
    assert [p.name for p in one] == [p.name for p in two]
    assert sorted(p.name for p in (tmp_path / "2").iterdir()) == sorted(p.name for p in two)
    assert {p.stem for p in one} == set(FIGURES) - {"model_comparison_loo"}  # no comparison
    for single, parallel in zip(one, two, strict=True):
        assert single.read_bytes() == parallel.read_bytes(), single.name


def test_no_convergence_figure_when_no_case_has_histories(tmp_path):
    """Cases from force tables only: Figures 5–8 are drawn and no convergence figure (it was an
    empty figure saying "no report-file histories"); one case with histories brings it back."""
    document, cases = _published_inputs()
    assert [d.name for d in figures.drawings(FittedView.of(document), cases, {})] == DATA_FIGURES
    assert [
        d.name
        for d in figures.drawings(FittedView.of(document), cases, {c: {} for c in cases["case"]})
    ] == (DATA_FIGURES)
    written = figures.write_figures(FittedView.of(document), cases, {}, tmp_path)
    expected = [f"{name}.{ext}" for name in DATA_FIGURES for ext in ("png", "pdf")]
    assert [p.name for p in written] == expected
    assert sorted(p.name for p in tmp_path.iterdir()) == sorted(expected)
    with_history = {"alpha5_mach0.5": {"lift": _history(1e-3)}}
    assert figures.drawings(FittedView.of(document), cases, with_history)[-1].name == "convergence"


def _history(drift: float) -> dict:
    return {"history": [1.0, 1.1, 0.9], "first": 1, "last": 3, "mean": 1.0, "drift": drift}


def test_the_convergence_figure_of_a_large_sweep_shows_the_largest_drifts_first():
    histories = {f"case{i:04d}": {"lift": _history(1e-6 * (i % 97 + 1))} for i in range(1800)}
    histories["case0007"]["drag"] = _history(0.2)  # a failed case: its worst quantity counts
    figure = figures.convergence_drawing(histories, failed={"case0007"}, limit=0.01).draw()
    try:
        history_axes, drift_axes = figure.axes
        bars = drift_axes.patches
        assert len(bars) == figures.CONVERGENCE_CASES_SHOWN
        widths = [bar.get_width() for bar in bars]
        assert widths[0] == 0.2 and widths == sorted(widths, reverse=True)
        names = [label.get_text() for label in drift_axes.get_yticklabels()]
        assert names[0] == "case0007"
        assert len(history_axes.lines) == figures.CONVERGENCE_CASES_SHOWN + 1  # two for case0007
        assert "40 of 1800 cases" in history_axes.get_title()
        assert "1 of 1800 failed" in drift_axes.get_title()
    finally:
        plt.close(figure)


def _with_added(cases: pd.DataFrame, column: str, value: float, scale: float) -> pd.DataFrame:
    """`cases` with a copy of its α = 5° rows (or M = 0.5 rows) at `value`, the coefficients
    scaled by `scale` (as a new CFD case there would give them about)."""
    source = cases[cases[column] == {"alpha_deg": 5.0, "mach": 0.5}[column]].copy()
    source[column] = value
    source[["CL", "CD", "CM"]] *= scale
    source["case"] = [f"added_{i}" for i in range(len(source))]
    return pd.concat([cases, source], ignore_index=True)


def _drawn(document, cases, name: str) -> plt.Figure:
    """Figure `name` drawn with the pipeline's style and laid out."""
    with plt.style.context(figures.STYLE):
        (drawing,) = (
            d for d in figures.drawings(FittedView.of(document), cases, {}) if d.name == name
        )
        figure = drawing.draw()
        figure.draw_without_rendering()
    return figure


@pytest.mark.parametrize("name", DATA_FIGURES)
def test_legends_lie_outside_the_data_even_with_an_added_alpha_case(name):
    """No legend overlaps an axes (where the data are), so no curve or point can fall under it;
    the added α = 4° case ran its curve through Fig 5's legend (issue 10)."""
    document, cases = _published_inputs()
    figure = _drawn(document, _with_added(cases, "alpha_deg", 4.0, 0.8), name)
    try:
        legends = [a.get_legend() for a in figure.axes if a.get_legend()] + figure.legends
        assert legends, "no legend"
        for legend in legends:
            box = legend.get_window_extent()
            for axes in figure.axes:
                assert not box.overlaps(axes.get_window_extent()), (name, axes.get_title())
                for line in axes.lines:  # every data vertex, in pixels
                    pixels = line.get_transform().transform(line.get_xydata())
                    assert not box.count_contains(pixels), (name, line)
    finally:
        plt.close(figure)


def _series(figure: plt.Figure) -> dict[str, tuple[tuple, str]]:
    """CFD series label -> (RGB colour, marker) of the points drawn in a one-axes figure
    ("CFD, …", or "reconstructed CFD, …" for the bundled example)."""
    return {
        line.get_label(): (to_rgb(line.get_color()), line.get_marker())
        for line in figure.axes[0].lines
        if line.get_label().startswith(("CFD", "reconstructed CFD"))
    }


@pytest.mark.parametrize(
    ("name", "column", "added", "label"),
    [
        ("fig7_drag_vs_alpha", "mach", 0.45, "M = 0.5"),
        ("fig7_drag_vs_alpha", "mach", 0.9, "M = 0.5"),
        ("fig5_lift_vs_mach", "alpha_deg", 1.0, r"$\alpha$ = 2.5°"),
        ("fig6_moment_vs_mach", "alpha_deg", 1.0, r"$\alpha$ = 2.5°"),
    ],
)
def test_a_series_keeps_its_colour_and_marker_when_another_is_added(name, column, added, label):
    """Colour and marker follow the value, not the rank among the values present (adding a
    Mach moved every shape of Fig 7), and every series present has its own pair."""
    document, cases = _published_inputs()
    label = f"{FittedView.of(document).data_label}, {label}"
    looks = []
    for frame in (cases, _with_added(cases, column, added, 1.0)):
        figure = _drawn(document, frame, name)
        looks.append(_series(figure))
        plt.close(figure)
    before, after = looks
    assert label in before and before[label] == after[label]
    assert len(set(after.values())) == len(after), after


def _contrast_against_white(color) -> float:
    """WCAG 2.1 contrast ratio (L_white + 0.05)/(L + 0.05), with the relative luminance L of
    the sRGB colour (WCAG 2.1, definitions of contrast ratio and relative luminance)."""
    channels = [c / 12.92 if c <= 0.04045 else ((c + 0.055) / 1.055) ** 2.4 for c in to_rgb(color)]
    luminance = 0.2126 * channels[0] + 0.7152 * channels[1] + 0.0722 * channels[2]
    return 1.05 / (luminance + 0.05)


@pytest.mark.parametrize("name", ["fig5_lift_vs_mach", "fig6_moment_vs_mach", "fig7_drag_vs_alpha"])
def test_every_series_colour_stands_out_against_white(name):
    """Every line and marker colour has at least the 3:1 contrast that WCAG 2.1 asks of
    graphical objects (SC 1.4.11); Fig 7's M = 0.7 was viridis yellow-green, 1.6:1. Checked
    with a sweep of Mach numbers and angles so that every colour of the palette is used."""
    document, cases = _published_inputs()
    for mach in (0.25, 0.35, 0.45, 0.55, 0.65):
        cases = _with_added(cases, "mach", mach, 1.0)
    for alpha in (1.0, 1.5, 2.0, 3.0, 4.0):
        cases = _with_added(cases, "alpha_deg", alpha, alpha / 5)
    figure = _drawn(document, cases, name)
    try:
        colors = {line.get_color() for line in figure.axes[0].lines}
        colors |= {line.get_markeredgecolor() for line in figure.axes[0].lines}
        assert len(colors) >= 5  # Figs 5 and 6 show at most 6 angles, one of them α = 5°
        for color in colors | set(figures.SERIES_COLORS):
            assert _contrast_against_white(color) >= 3.0, (name, color)
    finally:
        plt.close(figure)


def test_pdfs_embed_truetype_fonts_not_type3(tmp_path):
    """Every PDF embeds its fonts as TrueType (Type 42: matplotlib writes a Type0 font whose
    CIDFontType2 descendant carries a /FontFile2 stream), so text stays selectable and
    searchable; none is a Type 3 font of glyph drawings (issue 10)."""
    document, cases = _published_inputs()
    with figure_pool(2) as pool:
        figures.write_figures(FittedView.of(document), cases, {}, tmp_path, pool=pool)
    for path in sorted(tmp_path.glob("*.pdf")):
        pdf = path.read_bytes()
        fonts = re.findall(rb"/Type /Font\b.*?/Subtype /(\w+)", pdf, flags=re.S)
        assert fonts and set(fonts) <= {b"Type0", b"CIDFontType2", b"TrueType"}, (path, fonts)
        assert b"/FontFile2" in pdf and b"/Type3" not in pdf, path.name


def test_fig8_draws_every_cfd_point_in_front_of_the_surface():
    """mplot3d sorted the points behind one surface and in front of the other, so some were
    blended into the surface: at the centre of every point the pixel is now the point's own
    face colour (black at or above the model, white below it)."""
    document, cases = _published_inputs()
    figure = _drawn(document, cases, "fig8_lift_moment_surfaces")
    try:
        figure.canvas.draw()
        image = np.asarray(figure.canvas.buffer_rgba())[..., :3].astype(float) / 255
        height = image.shape[0]
        for axes, name in zip(figure.axes, ("CL", "CM"), strict=True):
            model = evaluate(
                MODELS[name], _parameters(document, name), cases["alpha_deg"], cases["mach"]
            )
            x, y, _ = proj3d.proj_transform(
                cases["mach"].to_numpy(),
                cases["alpha_deg"].to_numpy(),
                cases[name].to_numpy(),
                axes.get_proj(),
            )
            pixels = axes.transData.transform(np.column_stack([x, y]))
            for (px, py), above, case in zip(
                pixels, cases[name] >= model, cases["case"], strict=True
            ):
                centre = image[height - 1 - round(py), round(px)]
                expected = 0.0 if above else 1.0
                assert np.abs(centre - expected).max() < 0.15, (name, case, centre)
    finally:
        plt.close(figure)


def _parameters(document, name: str) -> dict:
    return {p: v["value"] for p, v in document["coefficients"][name]["parameters"].items()}


def test_loo_figure_draws_each_candidates_signed_loo_error(tmp_path):
    """The comparison figure's points are (ŷ_(i) − y_i)/|y_i|·100 of each candidate, NaN at
    α = 0 for C_L (left out of its MRE): computed here from the rows' LOO predictions, and
    drawn from the errors as the fit step's file (build/loo_errors.json) hands them over, in
    their order and with their NaN."""
    from tvcaero.fit.comparison import compare_models, loo_errors
    from tvcaero.fit.fitting import fit_coefficient
    from tvcaero.pipeline.steps import read_loo_errors, write_loo_errors

    _, cases = _published_inputs()
    alpha, mach, data = cases["alpha_deg"], cases["mach"], cases["CL"].to_numpy()
    rows = compare_models("CL", alpha, mach, data, fit_coefficient("CL", alpha, mach, data))
    write_loo_errors(str(tmp_path / "loo.json"), loo_errors(rows, cases))
    drawing = figures.loo_drawing(read_loo_errors(str(tmp_path / "loo.json")))
    (errors,) = drawing.arguments
    assert list(errors["CL"]) == ["paper (selected)", "karman_tsien", "laitone"]
    figure = drawing.draw()
    try:
        lines = [line for line in figure.axes[0].get_lines() if line.get_label() == "laitone"]
        (line,) = lines
        laitone = rows[2].fit
        expected = (np.asarray(laitone.loo) - data) / np.abs(data) * 100
        expected[alpha.to_numpy() == 0] = np.nan
        np.testing.assert_allclose(line.get_ydata(), expected, rtol=1e-12)
        assert np.isnan(line.get_ydata()).sum() == (alpha == 0).sum() > 0
    finally:
        plt.close(figure)

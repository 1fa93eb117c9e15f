"""Figures: the same bytes whether drawn in one process or several, and a convergence figure
that stays readable for a sweep of many cases."""

import json

import matplotlib.pyplot as plt
import pandas as pd

from conftest import ROOT
from tvcaero import figures
from tvcaero.steps import CASE_COLUMNS


def _published_inputs():
    document = json.loads((ROOT / "fits" / "coefficients.json").read_text())
    cases = pd.read_csv(ROOT / "fits" / "cases.csv").rename(
        columns={v: k for k, v in CASE_COLUMNS.items()}
    )
    return document, cases


def test_figures_drawn_in_parallel_are_byte_identical_to_drawn_in_one_process(tmp_path):
    document, cases = _published_inputs()
    for processes in (1, 2):
        figures.write_figures(document, cases, {}, tmp_path / str(processes), processes=processes)
    one, two = (figures.figure_paths(tmp_path / name) for name in ("1", "2"))
    assert [p.name for p in one] == [p.name for p in two]
    for single, parallel in zip(one, two, strict=True):
        assert single.read_bytes() == parallel.read_bytes(), single.name


def _history(drift: float) -> dict:
    return {"history": [1.0, 1.1, 0.9], "first": 1, "last": 3, "mean": 1.0, "drift": drift}


def test_the_convergence_figure_of_a_large_sweep_shows_the_largest_drifts_first():
    histories = {f"case{i:04d}": {"lift": _history(1e-6 * (i % 97 + 1))} for i in range(1800)}
    histories["case0007"]["drag"] = _history(0.2)  # a failed case: its worst quantity counts
    figure = figures._convergence(histories, failed={"case0007"}, limit=0.01)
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

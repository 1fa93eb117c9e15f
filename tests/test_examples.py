"""examples/fly_rocketpy.py: without RocketPy it says how to install it, and its figure shows
the angle of attack and marks where the flight leaves the model's fitted range."""

from __future__ import annotations

import importlib.util
import os
import subprocess
import sys

import matplotlib

matplotlib.use("Agg")

import matplotlib.pyplot as plt
import numpy as np

from conftest import ROOT

SCRIPT = ROOT / "examples" / "fly_rocketpy.py"
VALIDITY = {"mach": {"min": 0.2, "max": 0.7}, "alpha_deg": {"min": 0.0, "max": 5.0}}


def _example():
    spec = importlib.util.spec_from_file_location("fly_rocketpy", SCRIPT)
    module = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(module)
    return module


def test_without_rocketpy_the_example_says_how_to_install_it(tmp_path):
    """A `rocketpy` module that fails to import (as when the extra is missing) ends the run
    with the install command as its last line, not an ImportError traceback (issue 10)."""
    (tmp_path / "rocketpy.py").write_text("raise ImportError(\"No module named 'rocketpy'\")\n")
    environment = {**os.environ, "PYTHONPATH": str(tmp_path)}
    result = subprocess.run(
        [sys.executable, str(SCRIPT), str(tmp_path / "trajectory.png")],
        capture_output=True,
        text=True,
        env=environment,
        check=False,
    )
    assert result.returncode == 1
    assert "Traceback" not in result.stderr
    assert result.stderr.splitlines()[0].startswith("error: this example needs RocketPy")
    assert result.stderr.splitlines()[-1].strip() == "pip install -e '.[rocketpy]'"
    assert not (tmp_path / "trajectory.png").exists()


def _flight():
    """A made-up flight sampled every 0.5 s: Mach up to 0.6 and down to 0.1, α above 5° at the
    end. Outside the fitted range: t < 1 (M < 0.2), t = 8 … 9.5 (M < 0.2) and from α > 5°."""
    time = np.arange(0.0, 10.01, 0.5)
    mach = np.interp(time, [0, 2, 4, 10], [0.0, 0.4, 0.6, 0.1])
    alpha = np.where(time >= 9.0, 6.0, 1.0)
    alpha[0] = np.nan  # on the pad
    return time, mach, alpha


def test_outside_intervals_are_where_mach_or_alpha_leave_the_fitted_range():
    time, mach, alpha = _flight()
    # M < 0.2 at t < 1 (M = 0.2 t); M = 0.6 - (t - 4)/12 < 0.2 for t > 8.8, i.e. from 9.0
    assert _example().outside_intervals(time, mach, alpha, VALIDITY) == [(0.0, 1.0), (9.0, 10.0)]


def test_trajectory_figure_shows_alpha_and_marks_the_extrapolated_stretches():
    time, mach, alpha = _flight()
    series = {"altitude": 100 * time, "mach": mach, "alpha": alpha}
    figure = _example().draw_trajectory(time, series, 3.0, "test", VALIDITY)
    try:
        assert len(figure.axes) == 3
        bottom = figure.axes[-1]
        assert "Angle of attack" in bottom.get_ylabel()
        np.testing.assert_array_equal(bottom.lines[0].get_ydata(), alpha)
        for axes in figure.axes:
            red = [
                p
                for p in axes.patches
                if p.get_facecolor()[:3]
                == (0.8392156862745098, 0.15294117647058825, 0.1568627450980392)
            ]
            spans = sorted((p.get_x(), p.get_x() + p.get_width()) for p in red)
            np.testing.assert_allclose(spans, [(0.0, 1.0), (9.0, 10.0)])
        labels = [t.get_text() for t in figure.legends[0].texts]
        assert "outside it: model extrapolated" in labels
    finally:
        plt.close(figure)

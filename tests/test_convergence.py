"""Iteration-window statistics and the convergence check (`tvcaero.cases.convergence`), by hand.

The drift of a quantity is |mean(second half of the window) − mean(first half)| divided by the
case's scale: for forces the largest |window mean| among the case's forces; for moments the
larger of the largest |moment mean| and the largest force × the reference length. For a
linear ramp of slope s over a window of N samples the halves differ by s·N/2 (for an odd
N = 2h + 1 too: the second half has the extra sample, and the half means are s·(h − 1)/2 and
s·3h/2 past the start).
"""

from __future__ import annotations

import math

import numpy as np
import pytest

from tvcaero.cases.convergence import unconverged, window_statistics

STEPS = np.arange(1.0, 301.0)  # iterations 1 … 300


def _force(values, index=STEPS):
    return ("force", index, np.asarray(values, float))


def _moment(values, index=STEPS):
    return ("moment", index, np.asarray(values, float))


def test_constant_history_has_no_drift_and_no_spread():
    """42 N throughout: mean 42, std 0, drift 0; the window is iterations 101–300."""
    stats = window_statistics({"drag": _force(np.full(300, 42.0))}, 200, 0.15)["drag"]
    assert (stats.mean, stats.std, stats.drift) == (42.0, 0.0, 0.0)
    assert (stats.first, stats.last, stats.samples) == (101.0, 300.0, 200)
    assert stats.kind == "force" and stats.name == "drag"
    assert stats.history == (42.0,) * 200


def test_linear_ramp_even_window():
    """drag = 100 + 0.01·i, window = iterations 101–300: mean = 100 + 0.01·200.5 = 102.005,
    halves differ by 0.01·200/2 = 1, so drift = 1/102.005; std of a ramp = s·√((N²−1)/12)."""
    stats = window_statistics({"drag": _force(100 + 0.01 * STEPS)}, 200, 0.15)["drag"]
    assert stats.mean == pytest.approx(102.005, rel=1e-12)
    assert stats.drift == pytest.approx(1 / 102.005, rel=1e-9)
    assert stats.std == pytest.approx(0.01 * math.sqrt((200**2 - 1) / 12), rel=1e-9)
    assert (stats.first, stats.last, stats.samples) == (101.0, 300.0, 200)
    assert stats.history[0] == pytest.approx(101.01) and stats.history[-1] == pytest.approx(103.0)


def test_linear_ramp_odd_window():
    """Window of 201 (iterations 100–300): halves of 100 and 101 samples, means 100 + 0.01·149.5
    and 100 + 0.01·250, so they differ by 0.01·100.5 = 1.005 (= s·N/2); the mean is 102.0."""
    stats = window_statistics({"drag": _force(100 + 0.01 * STEPS)}, 201, 0.15)["drag"]
    assert stats.mean == pytest.approx(102.0, rel=1e-12)
    assert stats.drift == pytest.approx(1.005 / 102.0, rel=1e-9)


def test_falling_ramp_drift_is_positive():
    """drag = 100 − 0.01·i: mean 97.995, drift |−1|/97.995 (a magnitude)."""
    stats = window_statistics({"drag": _force(100 - 0.01 * STEPS)}, 200, 0.15)["drag"]
    assert stats.mean == pytest.approx(97.995, rel=1e-12)
    assert stats.drift == pytest.approx(1 / 97.995, rel=1e-9)


def test_zero_mean_quantity_is_judged_against_the_drag():
    """Lift at α = 0 ramping through zero (0.02·(i − 200.5), mean 0 over the window): its halves
    differ by 0.02·100 = 2, judged against the drag of 50 N: drift 0.04, not 2/0."""
    series = {
        "drag": _force(np.full(300, 50.0)),
        "lift": _force(0.02 * (STEPS - 200.5)),
    }
    stats = window_statistics(series, 200, 0.15)
    assert stats["lift"].mean == pytest.approx(0.0, abs=1e-12)
    assert stats["lift"].drift == pytest.approx(2 / 50, rel=1e-9)
    assert stats["drag"].drift == 0.0


def test_force_scale_is_the_largest_force_mean_magnitude():
    """Drag ramp 10 + 0.001·i (halves differ by 0.1) in a case whose lift is −400 N: 0.1/400."""
    series = {"drag": _force(10 + 0.001 * STEPS), "lift": _force(np.full(300, -400.0))}
    stats = window_statistics(series, 200, 0.15)
    assert stats["drag"].drift == pytest.approx(0.1 / 400, rel=1e-9)


def test_moment_scale_is_the_largest_force_times_the_reference_length():
    """Moment 2 + 0.001·(i − 200.5) (halves differ by 0.1), forces of 50 N, d = 0.1 m: the
    scale is max(|2|, 50·0.1 = 5) = 5, so drift = 0.02."""
    series = {
        "drag": _force(np.full(300, 50.0)),
        "pitch": _moment(2 + 0.001 * (STEPS - 200.5)),
    }
    stats = window_statistics(series, 200, 0.1)["pitch"]
    assert stats.mean == pytest.approx(2.0, rel=1e-12)
    assert stats.drift == pytest.approx(0.1 / 5, rel=1e-9)
    assert stats.kind == "moment"


def test_moment_scale_is_the_largest_moment_when_that_is_larger():
    """Moments of 20 and −80 N·m, forces of 50 N, d = 0.1 m: scale max(80, 5) = 80."""
    series = {
        "drag": _force(np.full(300, 50.0)),
        "pitch": _moment(20 + 0.001 * (STEPS - 200.5)),
        "roll": _moment(np.full(300, -80.0)),
    }
    stats = window_statistics(series, 200, 0.1)
    assert stats["pitch"].drift == pytest.approx(0.1 / 80, rel=1e-9)
    assert stats["roll"].drift == 0.0


def test_forces_are_not_scaled_by_moments():
    """A moment of 1e6 N·m does not hide a drifting force: drag 10 + 0.001·i, mean 10.2005."""
    series = {"drag": _force(10 + 0.001 * STEPS), "pitch": _moment(np.full(300, 1e6))}
    assert window_statistics(series, 200, 0.1)["drag"].drift == pytest.approx(
        0.1 / 10.2005, rel=1e-9
    )


def test_window_larger_than_the_history_uses_every_sample():
    """50 samples at iterations 11–60, window 200: all 50; ramp 1 + 0.5·k, halves differ by
    0.5·25 = 12.5; mean 1 + 0.5·24.5 = 13.25."""
    index = np.arange(11.0, 61.0)
    values = 1 + 0.5 * np.arange(50.0)
    stats = window_statistics({"drag": _force(values, index)}, 200, 0.15)["drag"]
    assert (stats.samples, stats.first, stats.last) == (50, 11.0, 60.0)
    assert stats.mean == pytest.approx(13.25, rel=1e-12)
    assert stats.drift == pytest.approx(12.5 / 13.25, rel=1e-12)


def test_each_quantity_keeps_its_own_index():
    """Files of one case may have different lengths and starts (a transient file at 20241)."""
    series = {
        "drag": _force(np.full(100, 3.0), np.arange(20241.0, 20341.0)),
        "lift": _force(np.full(300, 1.0)),
    }
    stats = window_statistics(series, 200, 0.15)
    assert (stats["drag"].first, stats["drag"].last, stats["drag"].samples) == (20241, 20340, 100)
    assert (stats["lift"].first, stats["lift"].last, stats["lift"].samples) == (101, 300, 200)


def test_single_sample_has_no_drift():
    """One sample has no halves to compare: drift 0."""
    stats = window_statistics({"drag": _force([5.0], np.array([7.0]))}, 200, 0.15)["drag"]
    assert (stats.mean, stats.std, stats.drift, stats.samples) == (5.0, 0.0, 0.0, 1)


def test_unconverged_lists_the_quantities_above_the_limit():
    """Window [1, 1, 3, 3]: halves 1 and 3, mean 2, drift exactly 1; a steady 2 N lift adds
    nothing. The limit is exclusive: a drift equal to it passes."""
    index = np.arange(1.0, 5.0)
    series = {"drag": _force([1, 1, 3, 3], index), "lift": _force([2, 2, 2, 2], index)}
    stats = window_statistics(series, 4, 0.15)
    assert stats["drag"].drift == 1.0
    assert unconverged(stats, 1.0) == []
    assert [s.name for s in unconverged(stats, 0.999)] == ["drag"]
    assert unconverged(stats, 0.5)[0].drift == 1.0


def test_unconverged_picks_only_the_drifting_ones():
    """Only the ramping drag (drift ≈ 0.0098) fails a limit of 0.005; none fails 0.01."""
    series = {
        "drag": _force(100 + 0.01 * STEPS),  # drift 1/102.005 ≈ 0.0098
        "lift": _force(np.full(300, 30.0)),
        "pitch": _moment(np.full(300, 4.0)),
    }
    stats = window_statistics(series, 200, 0.15)
    assert [s.name for s in unconverged(stats, 0.005)] == ["drag"]
    assert [s.name for s in unconverged(stats, 0.01)] == []


def test_as_dict_is_plain_data():
    """as_dict gives JSON-ready plain values (the window's history as a list)."""
    stats = window_statistics({"drag": _force(np.full(300, 2.5))}, 4, 0.15)["drag"]
    assert stats.as_dict() == {
        "name": "drag",
        "kind": "force",
        "mean": 2.5,
        "std": 0.0,
        "drift": 0.0,
        "first": 297.0,
        "last": 300.0,
        "samples": 4,
        "history": [2.5, 2.5, 2.5, 2.5],
    }

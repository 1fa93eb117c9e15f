"""The regression models (paper Eqs 3, 4, 6) and their lmfit fits.

Expected values are worked out by hand in the comments; Table 2 is typed from the paper
(/work/shared/reference/paper.md, Section III.F), not taken from the package.
"""

from __future__ import annotations

import math

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from tvcaero.aero.models import MODELS, drag_coefficient, lift_coefficient, moment_coefficient
from tvcaero.errors import FitError
from tvcaero.example.table2 import example_cases
from tvcaero.fit.fitting import fit_coefficient

#: Paper Table 2, typed from the paper.
PAPER = {
    "CL": {"A": 0.33592, "B": 2.7509},
    "CD": {"A": 0.01383, "B": 0.14023},
    "CM": {"A": 0.21441, "B": 0.57737, "C": 0.00030, "D": -0.03344},
}
PAPER_MRE = {"CL": 0.801, "CD": 1.384, "CM": 0.758}
FUNCTIONS = {"CL": lift_coefficient, "CD": drag_coefficient, "CM": moment_coefficient}


def paper_cl(alpha, mach):
    return 0.33592 * alpha / (2.7509 + np.sqrt(1 - mach**2))


def paper_cd(alpha):
    return 0.01383 * np.abs(alpha) + 0.14023


def paper_cm(alpha, mach):
    return alpha * (0.21441 / (0.57737 + np.sqrt(1 - mach**2)) + 0.00030 * np.abs(alpha) - 0.03344)


PAPER_CURVES = {"CL": paper_cl, "CD": lambda a, m: paper_cd(a), "CM": paper_cm}

#: The paper's 18-case grid: α ∈ {0, 2.5, 5}°, M ∈ {0.2, …, 0.7}.
GRID_ALPHA = np.repeat([0.0, 2.5, 5.0], 6)
GRID_MACH = np.tile([0.2, 0.3, 0.4, 0.5, 0.6, 0.7], 3)


# --- the model functions --------------------------------------------------------------------


def test_lift_model_hand_value():
    """Eq 3 at α = 5°, M = 0.6: √(1 − 0.36) = 0.8; 0.33592·5 / (2.7509 + 0.8) = 1.6796 / 3.5509
    = 0.47300684."""
    assert lift_coefficient(5.0, 0.6, **PAPER["CL"]) == pytest.approx(1.6796 / 3.5509, rel=1e-14)
    assert lift_coefficient(5.0, 0.6, **PAPER["CL"]) == pytest.approx(0.47300684, rel=1e-8)


def test_drag_model_hand_value():
    """Eq 4 at α = 5°: 0.01383·5 + 0.14023 = 0.06915 + 0.14023 = 0.20938, for any Mach."""
    assert drag_coefficient(5.0, **PAPER["CD"]) == pytest.approx(0.20938, rel=1e-14)
    assert drag_coefficient(0.0, **PAPER["CD"]) == pytest.approx(0.14023, rel=1e-14)


def test_moment_model_hand_value():
    """Eq 6 at α = 5°, M = 0.6: 0.21441/(0.57737 + 0.8) = 0.21441/1.37737 = 0.15566623;
    5·(0.15566623 + 0.00030·5 − 0.03344) = 5·0.12372623 = 0.61863117."""
    value = moment_coefficient(5.0, 0.6, **PAPER["CM"])
    assert value == pytest.approx(5 * (0.21441 / 1.37737 + 0.0015 - 0.03344), rel=1e-14)
    assert value == pytest.approx(0.61863117, rel=1e-8)


def test_models_at_zero_mach():
    """At M = 0 the root is 1: Eq 3 at α = 2.5° is 0.33592·2.5/3.7509 = 0.83980/3.7509."""
    assert lift_coefficient(2.5, 0.0, **PAPER["CL"]) == pytest.approx(0.8398 / 3.7509, rel=1e-14)
    # Eq 6: 2.5·(0.21441/1.57737 + 0.00030·2.5 − 0.03344)
    expected = 2.5 * (0.21441 / 1.57737 + 0.00075 - 0.03344)
    assert moment_coefficient(2.5, 0.0, **PAPER["CM"]) == pytest.approx(expected, rel=1e-14)


def test_model_specs():
    """The registry: parameter names and which coefficients are odd in α."""
    assert MODELS["CL"].parameters == ("A", "B")
    assert MODELS["CD"].parameters == ("A", "B")
    assert MODELS["CM"].parameters == ("A", "B", "C", "D")
    assert {n: s.odd_in_alpha for n, s in MODELS.items()} == {"CL": True, "CD": False, "CM": True}


@settings(max_examples=100, deadline=None)
@given(
    alpha=st.floats(-20, 20, allow_nan=False),
    mach=st.floats(0, 0.95, exclude_max=True, allow_nan=False),
)
def test_models_symmetry_in_alpha(alpha, mach):
    """C_L and C_M are odd in α, C_D even; at α = 0 C_L = C_M = 0."""
    cl, cd, cm = (PAPER[n] for n in ("CL", "CD", "CM"))
    assert lift_coefficient(-alpha, mach, **cl) == -lift_coefficient(alpha, mach, **cl)
    assert moment_coefficient(-alpha, mach, **cm) == -moment_coefficient(alpha, mach, **cm)
    assert drag_coefficient(-alpha, **cd) == drag_coefficient(alpha, **cd)
    assert lift_coefficient(0.0, mach, **cl) == 0.0
    assert moment_coefficient(0.0, mach, **cm) == 0.0
    # and they agree with the formulas typed from the paper
    assert lift_coefficient(alpha, mach, **cl) == pytest.approx(paper_cl(alpha, mach), rel=1e-12)
    assert moment_coefficient(alpha, mach, **cm) == pytest.approx(
        paper_cm(alpha, mach), rel=1e-12, abs=1e-15
    )


# --- noiseless recovery ---------------------------------------------------------------------


@pytest.mark.parametrize("name", ["CL", "CD", "CM"])
def test_noiseless_table2_is_recovered(name):
    """Data computed from Table 2 on the 18-case grid give back Table 2, with MRE ≈ 0."""
    data = PAPER_CURVES[name](GRID_ALPHA, GRID_MACH)
    fit = fit_coefficient(name, GRID_ALPHA, GRID_MACH, data)
    assert fit.values == pytest.approx(PAPER[name], rel=1e-6)
    assert fit.mre_percent < 1e-6
    assert fit.max_relative_error_percent < 1e-6
    assert fit.n_points == 18
    assert fit.predict(2.5, 0.45) == pytest.approx(PAPER_CURVES[name](2.5, 0.45), rel=1e-6)


def test_error_points_exclude_zero_alpha_for_odd_models_only():
    """C_L and C_M skip the six α = 0 cases (zero by symmetry); C_D keeps all 18."""
    points = {}
    for name in ("CL", "CD", "CM"):
        data = PAPER_CURVES[name](GRID_ALPHA, GRID_MACH)
        fit = fit_coefficient(name, GRID_ALPHA, GRID_MACH, data)
        points[name] = (fit.n_error_points, fit.error_excludes is None)
    assert points == {"CL": (12, False), "CD": (18, True), "CM": (12, False)}


# --- MRE definition -------------------------------------------------------------------------
#
# Each state appears twice, once with the model value ×1.01 and once ×0.99. The two residuals
# are ±0.01·v at the same (α, M), so they are orthogonal to every column of the Jacobian and the
# least-squares fit is exactly the model. The relative errors are then
#   |v − 1.01 v| / (1.01 v) = 0.01/1.01 = 0.99009901 %   and   0.01/0.99 = 1.01010101 %,
# so MRE = (0.99009901 + 1.01010101)/2 = 1.00010001 % and the maximum is 1.01010101 %.
# α = 0 points of C_L and C_M carry an arbitrary non-zero residual (a CFD solution is never
# exactly zero there); α multiplies every column there, so it cannot change the fit, and it
# must not count in the error (it would count as 100 % or more).

MRE_HAND = (0.01 / 1.01 + 0.01 / 0.99) / 2 * 100  # 1.00010001 %
MAX_HAND = 0.01 / 0.99 * 100  # 1.01010101 %


def _perturbed(name, alphas, machs, residual_at_zero):
    alpha = np.repeat(np.asarray(alphas, float), 2)
    mach = np.repeat(np.asarray(machs, float), 2)
    exact = PAPER_CURVES[name](alpha, mach)
    data = exact * np.tile([1.01, 0.99], len(alphas))
    if residual_at_zero is not None:
        data = np.where(alpha == 0, residual_at_zero, data)
    return alpha, mach, data


@pytest.mark.parametrize(
    ("name", "states", "n_error"),
    [
        # (2.5, 0.3), (2.5, 0.6), (5, 0.3), (5, 0.6) twice, plus α = 0 at M = 0.3 twice
        ("CL", [(2.5, 0.3), (2.5, 0.6), (5, 0.3), (5, 0.6), (0, 0.3)], 8),
        # three Mach numbers are needed for A, B, D; two α for C
        ("CM", [(a, m) for a in (2.5, 5) for m in (0.2, 0.5, 0.7)] + [(0, 0.5)], 12),
        # C_D: α = 0 counts (C_D = 0.14023 there), so all 6 points are in the error
        ("CD", [(0, 0.3), (2.5, 0.4), (5, 0.5)], 6),
    ],
)
def test_mre_and_max_relative_error(name, states, n_error):
    """MRE and maximum relative error are means and maxima of |fit − data|/|data| in %."""
    alphas, machs = zip(*states, strict=True)
    residual = None if name == "CD" else 3e-4  # C_D keeps its perturbed α = 0 values
    alpha, mach, data = _perturbed(name, alphas, machs, residual_at_zero=residual)
    fit = fit_coefficient(name, alpha, mach, data)
    assert fit.values == pytest.approx(PAPER[name], rel=1e-6)
    assert fit.n_points == 2 * len(states)
    assert fit.n_error_points == n_error
    assert fit.mre_percent == pytest.approx(MRE_HAND, rel=1e-6)
    assert fit.mre_percent == pytest.approx(1.00010001, rel=1e-8)
    assert fit.max_relative_error_percent == pytest.approx(MAX_HAND, rel=1e-6)


def test_mre_of_drag_counts_zero_alpha():
    """C_D with an α = 0 pair ±2 % (0.14023·1.02 and ·0.98) and an exact α = 5° pair
    (0.20938): the fit is exactly Table 2, and the α = 0 errors count in the MRE."""
    alpha = np.array([0.0, 0.0, 5.0, 5.0])
    mach = np.array([0.3, 0.3, 0.5, 0.5])
    data = np.array([0.14023 * 1.02, 0.14023 * 0.98, 0.20938, 0.20938])
    fit = fit_coefficient("CD", alpha, mach, data)
    assert fit.values == pytest.approx(PAPER["CD"], rel=1e-9)
    # errors: 1.9607843, 2.0408163, 0, 0 → mean 4.0016006/4 = 1.00040016 %
    assert fit.n_error_points == 4
    assert fit.mre_percent == pytest.approx((2 / 1.02 + 2 / 0.98) / 4, rel=1e-8)
    assert fit.max_relative_error_percent == pytest.approx(2 / 0.98, rel=1e-8)


# --- too little data ------------------------------------------------------------------------


@pytest.mark.parametrize(("name", "n"), [("CL", 2), ("CD", 2), ("CM", 4), ("CL", 0)])
def test_too_few_points_raise(name, n):
    """Fewer cases than parameters + 1 leave no error estimate: FitError."""
    alpha = np.linspace(1, 5, n)
    mach = np.linspace(0.2, 0.6, n)
    with pytest.raises(FitError, match=f"{n} cases( at alpha != 0)? cannot fit"):
        fit_coefficient(name, alpha, mach, PAPER_CURVES[name](alpha, mach))


def test_parameters_plus_one_points_are_enough():
    """Three points are enough for the two-parameter C_D (exact data: exact fit)."""
    alpha = np.array([0.0, 2.5, 5.0])
    fit = fit_coefficient("CD", alpha, np.full(3, 0.4), paper_cd(alpha))
    assert fit.values == pytest.approx(PAPER["CD"], rel=1e-9)


# --- the bundled example --------------------------------------------------------------------


@pytest.fixture(scope="module")
def example_fits():
    cases = example_cases()
    alpha = np.array([c.alpha_deg for c in cases])
    mach = np.array([c.mach for c in cases])
    return {
        name: fit_coefficient(name, alpha, mach, [getattr(c, name) for c in cases])
        for name in ("CL", "CD", "CM")
    }


@pytest.mark.parametrize("name", ["CL", "CD", "CM"])
def test_example_fit_follows_table2(example_fits, name):
    """Fitted to the example cases, each curve stays within 1.5 % of the Table 2 curve over
    α ∈ [0.5°, 5°], M ∈ [0.2, 0.7]."""
    alpha, mach = np.meshgrid(np.linspace(0.5, 5, 10), np.linspace(0.2, 0.7, 11))
    fitted = example_fits[name].predict(alpha, mach)
    paper = PAPER_CURVES[name](alpha, mach)
    assert np.max(np.abs(fitted / paper - 1)) < 0.015


@pytest.mark.parametrize("name", ["CL", "CD", "CM"])
def test_example_fit_mre_close_to_paper(example_fits, name):
    """The example's MREs are within 0.3 percentage points of the paper's 0.801, 1.384, 0.758 %."""
    assert example_fits[name].mre_percent == pytest.approx(PAPER_MRE[name], abs=0.3)
    assert example_fits[name].n_points == 18
    assert example_fits[name].n_error_points == (18 if name == "CD" else 12)


def test_example_fit_uncertainties_are_reported(example_fits):
    """With scatter in the data every parameter not held at a bound gets a finite, positive
    standard error (a held one none, and zero rows in the covariance and correlation)."""
    for fit in example_fits.values():
        for p, err in fit.stderr.items():
            if fit.at_bound[p]:
                assert err is None, (fit.name, p)
                continue
            assert err is not None and math.isfinite(err) and err > 0, (fit.name, p)
        assert fit.correlation is not None
        free = [not fit.at_bound[p] for p in fit.values]
        np.testing.assert_allclose(np.diag(fit.correlation)[free], 1.0, rtol=1e-12)

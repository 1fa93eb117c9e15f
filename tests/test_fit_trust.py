"""Fits that mean what they say (issue 21): the degrees of freedom, a C_M fit that cannot blow
up, every refit converged, the per-case outlier gate, the Mach-coverage gate and the model
comparison counting only free parameters.

The data are re-simulated from the paper's Table 2 (the truth) with Gaussian relative scatter
of the example's size: σ = MRE·√(π/2), the σ whose mean |error| is the Table 2 MRE. Expected
values come from other routes: scipy's least_squares at tight tolerances, closed-form linear
least squares, counts typed from the models' formulas.
"""

from __future__ import annotations

import math

import numpy as np
import pandas as pd
import pytest
from scipy import optimize

from tvcaero.aero.models import CANDIDATES, MODELS
from tvcaero.errors import FitError
from tvcaero.example.table2 import TABLE2, TABLE2_MRE_PERCENT
from tvcaero.fit import projection
from tvcaero.fit.comparison import compare_models, select
from tvcaero.fit.fitting import evaluate, fit_coefficient
from tvcaero.fit.quality import case_errors, check_mach_coverage, judge, mach_parameters
from tvcaero.settings.config import QualityPolicy

ALPHA = np.repeat([0.0, 2.5, 5.0], 6)
MACH = np.tile([0.2, 0.3, 0.4, 0.5, 0.6, 0.7], 3)
SIGMA = {name: mre / 100 * math.sqrt(math.pi / 2) for name, mre in TABLE2_MRE_PERCENT.items()}
POLICY = QualityPolicy(max_mre_percent=5.0, on_failure="stop", outlier_false_alarm=0.005)


def _truth(name, alpha=ALPHA, mach=MACH):
    return evaluate(MODELS[name], TABLE2[name], alpha, mach) + 0.0 * alpha


def _resimulated(name, count, seed, alpha=ALPHA, mach=MACH):
    noise = np.random.default_rng(seed).normal(0.0, SIGMA[name], (count, np.size(alpha)))
    return _truth(name, alpha, mach) * (1.0 + noise)


def _frame(alpha=ALPHA, mach=MACH):
    names = [f"a{a:g}_m{m:g}_{i}.frp" for i, (a, m) in enumerate(zip(alpha, mach, strict=True))]
    return pd.DataFrame({"case": names, "file": names, "alpha_deg": alpha, "mach": mach})


def _judge(data, alpha=ALPHA, mach=MACH):
    """The quality gates on fits of the three coefficients to `data` (name → values)."""
    fits = {n: fit_coefficient(n, alpha, mach, d, uncertain=False) for n, d in data.items()}
    errors = {n: case_errors(f.spec, alpha, data[n], f.fitted, f.loo) for n, f in fits.items()}
    return judge(fits, errors, _frame(alpha, mach), POLICY)


# --- degrees of freedom -----------------------------------------------------------------------


def test_zero_alpha_is_not_counted_for_the_odd_models():
    """C_L and C_M are 0 at α = 0 whatever their parameters: the 6 such cases leave n, so the
    residual variance of C_L has 12 − 2 = 10 degrees of freedom; C_D keeps all 18. The
    standard error of C_L's A equals √(s²·[(JᵀJ)⁻¹]_AA) computed here from the 12 cases with
    the analytic Jacobian of Eq 3."""
    data = {n: _resimulated(n, 1, 3)[0] for n in ("CL", "CD")}
    lift = fit_coefficient("CL", ALPHA, MACH, data["CL"])
    drag = fit_coefficient("CD", ALPHA, MACH, data["CD"])
    assert (lift.n_points, lift.n_fit_points, drag.n_fit_points) == (18, 12, 18)
    a, m, y = ALPHA[ALPHA != 0], MACH[ALPHA != 0], data["CL"][ALPHA != 0]
    A, B = lift.values["A"], lift.values["B"]
    root = np.sqrt(1 - m**2)
    jacobian = np.column_stack([a / (B + root), -A * a / (B + root) ** 2])
    residual = y - A * a / (B + root)
    covariance = residual @ residual / (12 - 2) * np.linalg.inv(jacobian.T @ jacobian)
    assert lift.stderr["A"] == pytest.approx(math.sqrt(covariance[0, 0]), rel=1e-5)
    assert lift.stderr["B"] == pytest.approx(math.sqrt(covariance[1, 1]), rel=1e-5)


# --- a C_M fit that cannot blow up ---------------------------------------------------------------


def test_cm_solver_succeeds_on_1000_clean_resimulations():
    """1,000 clean C_M data sets like the example's (seeded): every solve ends inside
    0 ≤ B ≤ B_MAX, converged (its sum of squares within 1e-8 of a tight re-solve), and no sum of
    squares is above that of scipy's bounded least_squares (trf, tolerances 1e-15) from the
    true parameters, checked on every 50th set."""
    spec = MODELS["CM"]
    acting = ALPHA != 0
    targets = _resimulated("CM", 1000, 21)[:, acting]
    independent = {"alpha": ALPHA[acting], "mach": MACH[acting]}
    solution = projection.solve(spec, independent, targets)
    assert np.all(np.isfinite(solution.sets))
    b = solution.sets[:, spec.parameters.index("B")]
    assert np.all((b >= 0) & (b <= projection.B_MAX))
    assert solution.not_converged == 0 and solution.gap.max() <= projection.GAP_TOLERANCE
    # the valley toward B → ∞ that Levenberg–Marquardt walked down before: 10.8 % here
    assert np.mean(b > 100) > 0.05
    truth = [TABLE2["CM"][p] for p in spec.parameters]
    for row in range(0, 1000, 50):

        def residual(x, row=row):
            return spec.function(independent["alpha"], independent["mach"], *x) - targets[row]

        found = optimize.least_squares(
            residual, truth, bounds=([-np.inf, 0, -np.inf, -np.inf], [np.inf, projection.B_MAX,
            np.inf, np.inf]), method="trf", xtol=1e-15, ftol=1e-15, gtol=1e-15, max_nfev=20000,
        )  # fmt: skip
        assert solution.sse[row] <= 2 * found.cost * (1 + 1e-9) + 1e-30


def test_cm_fit_never_raises_on_clean_data():
    """The whole C_M fit (intervals, bootstrap, exact leave-one-out) on 10 of the clean data
    sets, those of the previous test's seed with the largest B (the B → ∞ valley, where the old
    fit raised FitError): no FitError, every refit converged. A reduced count: each full fit
    runs about 210 refits; the solver itself is checked on 1,000 above."""
    sets = _resimulated("CM", 1000, 21)
    acting = ALPHA != 0
    independent = {"alpha": ALPHA[acting], "mach": MACH[acting]}
    b = projection.solve(MODELS["CM"], independent, sets[:, acting], check=False).sets[:, 1]
    order = np.argsort(-b, kind="stable")[:10]
    for row in order:
        fit = fit_coefficient("CM", ALPHA, MACH, sets[row])
        assert fit.convergence.not_converged == 0
        assert fit.convergence.largest_gap <= projection.GAP_TOLERANCE
        assert all(np.isfinite(v) for v in fit.values.values())
        assert fit.ensemble.values.shape[0] >= 200


def test_the_example_refits_converge(example_fits):
    """The committed example: every refit of every coefficient within 1e-8 of its tight
    re-solve."""
    for fit in example_fits.values():
        assert fit.convergence.not_converged == 0, fit.name
        assert fit.convergence.largest_gap <= projection.GAP_TOLERANCE


# --- the per-case outlier gate -------------------------------------------------------------------


@pytest.mark.parametrize("position", [1, 5, 8, 10, 16])
def test_one_case_20_percent_off_stops_the_run_naming_it(position):
    """The example's grid, clean Table 2 data with the example's scatter, one case's three
    coefficients 20 % high: the gate names that case's file, its α and Mach."""
    data = {n: _resimulated(n, 1, 40 + position)[0] for n in ("CL", "CD", "CM")}
    for values in data.values():
        values[position] *= 1.2
    with pytest.raises(FitError) as caught:
        _judge(data)
    message = str(caught.value)
    bad = _frame()["file"][position]
    assert "externally studentised relative residual" in message
    assert f"{bad} (alpha = {ALPHA[position]:g} deg, M = {MACH[position]:g})" in message


def test_one_case_at_10x_among_1800_stops_the_run():
    """A 1,800-case sweep (α 0.5–5°, Mach 0.2–0.7) with one case at 10× loads: its mean
    relative error barely moves (under 1 %), the per-case gate names the case."""
    alpha = np.repeat(np.linspace(0.5, 5.0, 30), 60)
    mach = np.tile(np.linspace(0.2, 0.7, 60), 30)
    data = {n: _resimulated(n, 1, 77, alpha, mach)[0] for n in ("CL", "CD", "CM")}
    position = 1234
    for values in data.values():
        values[position] *= 10.0
    with pytest.raises(FitError) as caught:
        _judge(data, alpha, mach)
    bad = _frame(alpha, mach)["file"][position]
    assert f"    {bad} (alpha = {alpha[position]:g} deg" in str(caught.value)


def test_clean_data_raise_no_alarm_in_99_percent():
    """100 clean re-simulated example data sets (seeded): at most one stops at the gate. The
    default nominal rate is 0.5 %: the Student-t reference is exact only for a linear model
    fitted with weights 1/f², and at a nominal 1 % two of these 100 sets stopped (t = 4.99 for
    C_D, 7.04 for C_M)."""
    alarms = 0
    for seed in range(100):
        data = {n: _resimulated(n, 1, 1000 + seed)[0] for n in ("CL", "CD", "CM")}
        try:
            _judge(data)
        except FitError as e:
            assert "studentised" in str(e)
            alarms += 1
    assert alarms <= 1


# --- the Mach-coverage gate ----------------------------------------------------------------------


def test_mach_parameters_of_the_candidates():
    """Typed from the formulas: Eq 3 A, B; Eq 6 A, B and the constant C|α| + D at one α; Eq 4
    none; pg_mach the constant A|α| + B and C."""
    counts = {(n, k): mach_parameters(s) for n, c in CANDIDATES.items() for k, s in c.items()}
    assert counts == {
        ("CL", "paper"): 2, ("CL", "karman_tsien"): 2, ("CL", "laitone"): 2,
        ("CD", "paper"): 0, ("CD", "quadratic"): 0, ("CD", "pg_mach"): 2,
        ("CM", "paper"): 3, ("CM", "karman_tsien"): 3, ("CM", "laitone"): 3,
    }  # fmt: skip


def test_three_mach_numbers_do_not_test_eq6():
    """At M = 0.2, 0.4, 0.6 Eq 6 is a free slope per Mach number: refused; a fourth passes."""
    three = pd.DataFrame({"alpha_deg": [2.5, 5.0] * 3, "mach": np.repeat([0.2, 0.4, 0.6], 2)})
    with pytest.raises(FitError, match=r"CM \(paper Eq \(6\).*through 3 parameters") as caught:
        check_mach_coverage(three, {"CL": MODELS["CL"], "CM": MODELS["CM"]})
    assert "CL (" not in str(caught.value)
    four = pd.DataFrame({"alpha_deg": [2.5] * 4, "mach": [0.2, 0.4, 0.6, 0.7]})
    check_mach_coverage(four, {"CL": MODELS["CL"], "CM": MODELS["CM"]})


# --- the model comparison ------------------------------------------------------------------------


def test_candidates_at_their_bound_are_one_model_counted_without_it(example_fits, example_frame):
    """The example's C_M: Kármán–Tsien and Laitone both end at B = 0, where both are
    α(A/√(1 − M²) + C|α| + D): one row named for both, with 3 free parameters, its AICc that
    of 3 parameters on the 12 informative cases (typed here: n ln(SSE/n) + 2K + 2K(K+1)/(n − K
    − 1), K = 4)."""
    frame = example_frame
    rows = compare_models(
        "CM", frame["alpha_deg"], frame["mach"], frame["CM"], example_fits["CM"], frame["file"]
    )
    merged = [r for r in rows if r.same_as]
    assert [(r.model, r.same_as, r.n_params) for r in merged] == [("karman_tsien", ("laitone",), 3)]
    fit = merged[0].fit
    assert fit.values["B"] == 0.0 and fit.at_bound["B"]
    n, K = 12, 4
    expected = n * math.log(fit.sse / n) + 2 * K + 2 * K * (K + 1) / (n - K - 1)
    assert merged[0].aicc == pytest.approx(expected, rel=1e-12)
    paper = next(r for r in rows if r.model == "paper")
    assert paper.n_params == 4
    chosen = select(rows, 2.0)
    better = paper.aicc - merged[0].aicc > 2 and merged[0].loo_mre_percent < paper.loo_mre_percent
    assert chosen.model == ("karman_tsien" if better else "paper")
    assert "karman_tsien = laitone" in chosen.reason
    assert select(rows, math.inf).model == "paper"


@pytest.fixture(scope="module")
def example_frame():
    from conftest import ROOT

    return pd.read_csv(ROOT / "fits/cases.csv")


@pytest.fixture(scope="module")
def example_fits(example_frame):
    frame = example_frame
    return {
        n: fit_coefficient(n, frame["alpha_deg"], frame["mach"], frame[n], frame["file"])
        for n in ("CL", "CD", "CM")
    }


# --- joint draws and the prediction level --------------------------------------------------------


def test_drag_ensemble_rows_are_the_joint_draws_refitted(example_frame):
    """C_D (linear): row r of its ensemble is the least squares (numpy lstsq) of the fitted
    values times 1 + the relative residuals, leverage-adjusted and centred, of the cases at
    α ≠ 0 drawn by joint_draws(12, 18): the draws every coefficient shares, so row r of C_L,
    C_D and C_M resamples the same cases."""
    from tvcaero.fit.uncertainty import joint_draws

    frame = example_frame
    alpha, data = frame["alpha_deg"].to_numpy(), frame["CD"].to_numpy()
    fit = fit_coefficient("CD", alpha, frame["mach"], data)
    x = np.column_stack([np.abs(alpha), np.ones_like(alpha)])
    fitted = x @ np.linalg.lstsq(x, data, rcond=None)[0]
    leverage = np.diag(x @ np.linalg.solve(x.T @ x, x.T))
    pool = alpha != 0
    residual = ((data - fitted) / fitted)[pool] / np.sqrt(1 - leverage[pool])
    residual -= residual.mean()
    draws = joint_draws(12, 18)
    assert np.array_equal(draws, np.random.default_rng(12).integers(0, 12, size=(200, 18)))
    targets = fitted * (1 + residual[draws])
    expected = np.linalg.lstsq(x, targets.T, rcond=None)[0].T
    np.testing.assert_allclose(fit.ensemble.values, expected, rtol=1e-9)


def test_prediction_sample_and_half_width_follow_the_file():
    """AeroModel.sample(kind="prediction") on the committed file: the relative spread of C_L at
    α = 2.5°, M = 0.5 over 4,000 draws is √(s_est² + σ²·ν/(ν − 2))/f (σ, ν from the file's
    prediction block, s_est the ensemble's spread there: a Student-t scatter on top of the
    ensemble) to 8 %; prediction_half_width is t_95·√(s_est² + (σ·f)²) computed here."""
    from conftest import ROOT
    from tvcaero.model.evaluator import AeroModel

    model = AeroModel.from_json(ROOT / "fits/coefficients.json")
    block = model.document["coefficients"]["CL"]
    sigma, dof, t95 = (block["prediction"][k] for k in ("relative_scatter", "dof", "t_95"))
    rows = np.asarray(block["ensemble"]["values"])
    curves = rows[:, 0] * 2.5 / (rows[:, 1] + math.sqrt(1 - 0.25))
    f = model.coefficients(2.5, 0.5)["CL"]
    s_est = curves.std(ddof=1)
    drawn = np.array([m.coefficients(2.5, 0.5)["CL"] for m in model.sample(4000, 5, "prediction")])
    expected = math.sqrt(s_est**2 + (sigma * f) ** 2 * dof / (dof - 2))
    assert drawn.std() == pytest.approx(expected, rel=0.08)
    width = model.prediction_half_width(2.5, 0.5)["CL"]
    assert float(width) == pytest.approx(t95 * math.sqrt(s_est**2 + (sigma * f) ** 2), rel=1e-9)
    estimation = np.array([m.coefficients(2.5, 0.5)["CL"] for m in model.sample(500, 5)])
    assert set(np.round(estimation, 15)) <= set(np.round(curves, 15))  # ensemble rows only

"""Physical bounds, profile-likelihood intervals, the bootstrap ensemble and AeroModel.sample.

Every expected number is computed here by another route: closed-form least squares for the
constrained optima, a brute-force profile (scipy's least_squares at tight tolerances on a grid
of held values, then brentq on the F-test threshold) for the intervals, lmfit's own
conf_interval, the linear-regression standard errors for the bootstrap spread, and the
formulas typed from the paper for the bands.
"""

from __future__ import annotations

import copy
import json
import logging
import math

import lmfit
import matplotlib.pyplot as plt
import numpy as np
import pandas as pd
import pytest
import yaml
from scipy import optimize, stats

from conftest import ROOT
from tvcaero.aero.models import MODELS
from tvcaero.errors import CoefficientsFileError
from tvcaero.fit import uncertainty
from tvcaero.fit.document import coefficients_document
from tvcaero.fit.fitting import fit_coefficient, parameter_bounds
from tvcaero.fit.projection import B_MAX
from tvcaero.fit.uncertainty import (
    BOOTSTRAP_SEED,
    ENSEMBLE_SIZE,
    Prediction,
    boundary_factors,
    evaluate_many,
    refit_many,
)
from tvcaero.fit.view import FittedCoefficient
from tvcaero.model.evaluator import AeroModel
from tvcaero.products import figures
from tvcaero.settings.config import Reference, load_settings

ALPHA = np.repeat([0.0, 2.5, 5.0], 6)
MACH = np.tile([0.2, 0.3, 0.4, 0.5, 0.6, 0.7], 3)
#: Paper Table 2, typed from the paper.
TABLE2 = {
    "CL": {"A": 0.33592, "B": 2.7509},
    "CD": {"A": 0.01383, "B": 0.14023},
    "CM": {"A": 0.21441, "B": 0.57737, "C": 0.00030, "D": -0.03344},
}


def paper_cl(alpha, mach, A, B):
    return A * alpha / (B + np.sqrt(1 - mach**2))


def paper_cd(alpha, A, B):
    return A * np.abs(alpha) + B


def paper_cm(alpha, mach, A, B, C, D):
    return alpha * (A / (B + np.sqrt(1 - mach**2)) + C * np.abs(alpha) + D)


def kt_cm(alpha, mach, A, B, C, D):
    """Eq 6 with the Kármán–Tsien denominator (the committed C_M, by the selection rule)."""
    root = np.sqrt(1 - mach**2)
    return alpha * (A / (root + B * np.abs(alpha) * mach**2 / (1 + root)) + C * np.abs(alpha) + D)


TYPED = {"CL": paper_cl, "CD": lambda alpha, mach, A, B: paper_cd(alpha, A, B), "CM": paper_cm}


def noisy(name: str, scale: float = 0.008) -> np.ndarray:
    """Table 2 on the 18-case grid with a fixed relative deviation of about `scale`."""
    return TYPED[name](ALPHA, MACH, **TABLE2[name]) * (
        1 + scale * 1.57 * np.sin(np.arange(18) * 2.39996)
    )


# --- physical bounds ------------------------------------------------------------------------


def test_lift_with_negative_b_ends_at_b_zero_without_a_pole(caplog):
    """C_L data of Eq 3 with A = 0.3, B = −0.3, exact: the unbounded optimum is B = −0.3, a pole
    at M = √(1 − 0.09) = 0.9539 (beyond the data, below Mach 1). Bounded, B ends at 0 exactly,
    flagged, and A is then the least-squares slope of C_L on x = α/√(1 − M²): Σxy/Σx²."""
    data = paper_cl(ALPHA, MACH, 0.3, -0.3)
    with caplog.at_level(logging.WARNING, logger="tvcaero"):
        fit = fit_coefficient("CL", ALPHA, MACH, data)
    x = ALPHA / np.sqrt(1 - MACH**2)
    assert fit.values["B"] == 0.0
    assert fit.at_bound == {"A": False, "B": True}
    assert fit.values["A"] == pytest.approx(x @ data / (x @ x), rel=1e-9)
    assert fit.stderr["B"] is None and fit.stderr["A"] > 0
    assert fit.values["B"] == 0.0  # B + √(1 − M²) is then zero only at Mach 1
    mach = np.linspace(0, 0.9, 901)
    assert np.all(np.isfinite(fit.predict(5.0, mach))) and np.all(fit.predict(5.0, mach) > 0)
    assert np.all(fit.ensemble.values[:, 1] >= 0)  # every draw keeps the bound too
    assert "0.9539" in caplog.text and "pole" in caplog.text and "bound 0" in caplog.text


def test_moment_with_negative_b_ends_at_b_zero():
    """C_M data of Eq 6 with B = −0.2 (A, C, D of Table 2), exact: bounded, B = 0 and the other
    three are the linear least squares of the columns α/√(1 − M²), α|α|, α (numpy lstsq)."""
    true = TABLE2["CM"] | {"B": -0.2}
    data = paper_cm(ALPHA, MACH, **true)
    fit = fit_coefficient("CM", ALPHA, MACH, data)
    columns = np.column_stack([ALPHA / np.sqrt(1 - MACH**2), ALPHA * np.abs(ALPHA), ALPHA])
    expected, *_ = np.linalg.lstsq(columns, data, rcond=None)
    assert fit.values["B"] == 0.0 and fit.at_bound["B"] and not fit.at_bound["A"]
    got = [fit.values[p] for p in ("A", "C", "D")]
    np.testing.assert_allclose(got, expected, rtol=1e-7)
    assert fit.identifiable["B"] is False  # at the bound: its profile does not close


def test_at_bound_fit_in_the_json_and_the_evaluator():
    """The B = −0.3 lift data of the first test, through coefficients.json: B is 0 with
    at_bound true and a null stderr, its interval starts at the bound, and AeroModel (which
    validates the file, ensemble rows included) gives finite, positive C_L up to max_mach."""
    data = {"CL": paper_cl(ALPHA, MACH, 0.3, -0.3), "CD": noisy("CD"), "CM": noisy("CM")}
    fits = {name: fit_coefficient(name, ALPHA, MACH, d) for name, d in data.items()}
    cases = [
        {"case": f"c{i}", "file": f"c{i}.frp", "sha256": "0" * 64, "alpha_deg": a, "mach": m,
         "converged": True, "convergence": {}}
        for i, (a, m) in enumerate(zip(ALPHA, MACH, strict=True))
    ]  # fmt: skip
    settings = load_settings(yaml.safe_load((ROOT / "config.yaml").read_text()))
    document = coefficients_document(
        fits,
        cases,
        reference=Reference(area=0.04645152, length=0.1524, moment_center=(1.524, 0.0, 0.0)),
        geometry=settings.geometry,
        damping=settings.damping,
        half_domain=True,
        convergence=settings.convergence,
        model=settings.model,
    )
    b = json.loads(json.dumps(document))["coefficients"]["CL"]["parameters"]["B"]
    assert b["value"] == 0.0 and b["at_bound"] is True and b["stderr"] is None
    assert b["interval_95"][0] == 0.0 and b["identifiable"] is False and "determined" not in b
    model = AeroModel(document)
    with pytest.warns(UserWarning, match="Mach"):  # beyond the fitted 0.7: extrapolated
        lift = model.coefficients(np.full(91, 5.0), np.linspace(0, 0.9, 91))["CL"]
    assert np.all(np.isfinite(lift)) and np.all(lift > 0)


def test_bounds_come_from_the_spec():
    """The bound follows ModelSpec.denominator (and a spec's own bounds), not the names."""
    # B ≥ 0 keeps the denominator positive; B ≤ B_MAX is B → ∞ as a finite end (projection)
    assert parameter_bounds(MODELS["CL"]) == {"A": (-math.inf, math.inf), "B": (0.0, B_MAX)}
    free = (-math.inf, math.inf)
    assert parameter_bounds(MODELS["CD"]) == {"A": free, "B": free}
    renamed = copy.copy(MODELS["CM"])
    object.__setattr__(renamed, "name", "Cm_other")
    assert parameter_bounds(renamed)["B"] == (0.0, B_MAX)


def test_interior_fit_is_not_at_a_bound():
    """Table 2 data (B = 2.75 and 0.577, far from 0) leave every parameter free."""
    for name in ("CL", "CM"):
        fit = fit_coefficient(name, ALPHA, MACH, noisy(name, 0.002))
        assert not any(fit.at_bound.values())


# --- intervals against a brute-force profile -------------------------------------------------


def _sse(name, values, data):
    return float(np.sum((TYPED[name](ALPHA, MACH, **values) - data) ** 2))


def _profile(name, fit, data, p, value):
    """The least sum of squares with `p` held at `value`, the rest refitted by scipy's
    least_squares (B ≥ 0) from the fit, at tight tolerances."""
    others = [q for q in MODELS[name].parameters if q != p]

    def residual(x):
        return TYPED[name](ALPHA, MACH, **{p: value}, **dict(zip(others, x, strict=True))) - data

    lower = [0.0 if q == "B" and name != "CD" else -np.inf for q in others]
    start = [max(fit.values[q], lo + 1e-9) for q, lo in zip(others, lower, strict=True)]
    found = optimize.least_squares(
        residual, start, bounds=(lower, np.inf), xtol=1e-15, ftol=1e-15, gtol=1e-15, max_nfev=20000
    )
    return 2 * found.cost


def _variance_ratio(name, values, data):
    """Per parameter, the variance of the unweighted estimate under relative errors (Var y =
    σ²f², σ² from the relative residuals) over the constant-variance s²·(JᵀJ)⁻¹, with J by
    central differences of the model typed here, over the informative cases."""
    keep = ALPHA != 0 if name != "CD" else np.ones(18, bool)
    names = MODELS[name].parameters
    f = TYPED[name](ALPHA, MACH, **values)[keep]
    columns = []
    for p in names:
        h = 1e-6 * max(abs(values[p]), 1e-3)
        up = TYPED[name](ALPHA, MACH, **(values | {p: values[p] + h}))[keep]
        down = TYPED[name](ALPHA, MACH, **(values | {p: values[p] - h}))[keep]
        columns.append((up - down) / (2 * h))
    j = np.column_stack(columns)
    r = data[keep] - f
    inverse = np.linalg.inv(j.T @ j)
    relative = inverse @ j.T @ np.diag(f**2) @ j @ inverse * np.sum((r / f) ** 2)
    return dict(zip(names, np.diag(relative) / (np.diag(inverse) * (r @ r)), strict=True))


def _brute_force_end(name, fit, data, p, direction, factor=1.0):
    """Where the profile of `p` crosses the threshold going `direction` from the optimum: the
    F-test's rise scaled by the variance ratio of `p` under relative errors (and by `factor`,
    the bound's); a grid of 0.25 σ steps to bracket it, brentq inside; the bound if the
    profile stays below it down to the bound, None if it stays below it for 50 σ."""
    # n: the informative cases (α = 0 carries nothing for the odd C_L and C_M)
    n = int(np.count_nonzero(ALPHA)) if name != "CD" else len(data)
    k = len(MODELS[name].parameters)
    rise = _variance_ratio(name, fit.values, data)[p] * stats.f.ppf(0.95, 1, n - k) / (n - k)
    rise *= factor
    threshold = _sse(name, fit.values, data) * (1 + rise)
    sigma = fit.stderr[p] or 0.2 * abs(fit.values[p])
    low = 0.0 if p == "B" and name != "CD" else -np.inf
    previous = fit.values[p]
    for t in np.arange(0.25, 50.01, 0.25):
        value = max(fit.values[p] + direction * t * sigma, low)
        if _profile(name, fit, data, p, value) > threshold:
            return optimize.brentq(
                lambda v: _profile(name, fit, data, p, v) - threshold, previous, value, xtol=1e-12
            )
        if value == low:
            return low
        previous = value
    return None


def _jacobian_typed(model, values, keep):
    """The Jacobian (informative cases × parameters) of a model typed here, central differences."""
    names = list(values)
    columns = []
    for p in names:
        h = 1e-6 * max(abs(values[p]), 1e-3)
        up = model(ALPHA, MACH, **(values | {p: values[p] + h}))[keep]
        down = model(ALPHA, MACH, **(values | {p: values[p] - h}))[keep]
        columns.append((up - down) / (2 * h))
    return np.column_stack(columns)


def _cm_factors(fit, data):
    """C_M's factors of the bound (tvcaero.fit.uncertainty.boundary_factors, checked against a
    bounded solver below) at B = 0, the lower end of B's interval here, from the Jacobian and
    the relative scatter computed here."""
    keep = ALPHA != 0
    f = paper_cm(ALPHA, MACH, **fit.values)[keep]
    scatter = math.sqrt(np.sum(((data[keep] - f) / f) ** 2) / (12 - 4))
    jacobian = _jacobian_typed(paper_cm, fit.values, keep)
    return dict(zip("ABCD", boundary_factors(jacobian, f, 1, 0.0, scatter), strict=True))


@pytest.mark.parametrize("name", ["CL", "CD", "CM"])
def test_intervals_match_a_brute_force_profile(name):
    """Each end of interval_95 is where the brute-force profile crosses the threshold (to 1e-4
    of the standard error), is the bound where the profile never does, open where it never
    does within 50 σ. C_M's B interval reaches its bound 0 here, so its A, C, D thresholds are
    calibrated for it (c·F₀.₉₅(1, n − k)/(n − k) times the bound's factor; 1 for C_L, whose B
    lies far above 0) and B's lower end is the bound because the profile at 0 lies below the
    Self–Liang threshold (the rise times F₀.₉₀/F₀.₉₅ of ½χ²₀ + ½χ²₁)."""
    data = noisy(name)
    fit = fit_coefficient(name, ALPHA, MACH, data)
    factors = _cm_factors(fit, data) if name == "CM" else {}
    if name == "CM":
        assert fit.interval_95["B"][0] == 0.0 and factors["A"] > 1.0
        rise = _variance_ratio(name, fit.values, data)["B"] * stats.f.ppf(0.90, 1, 8) / 8
        assert _profile(name, fit, data, "B", 0.0) <= _sse(name, fit.values, data) * (1 + rise)
    for p in MODELS[name].parameters:
        sigma = fit.stderr[p] or 0.2 * abs(fit.values[p])
        for end, direction in zip(fit.interval_95[p], (-1, 1), strict=True):
            if name == "CM" and p == "B" and direction < 0:
                continue  # the bound, checked above
            expected = _brute_force_end(name, fit, data, p, direction, factors.get(p, 1.0))
            if expected is None:
                assert end is None, (p, direction, end)
            else:
                assert end == pytest.approx(expected, abs=1e-4 * sigma), (p, direction)


def test_boundary_factors_match_a_bounded_solver(monkeypatch):
    """The Kármán–Tsien C_M at its published fit (B = 0, typed here), linearised: per draw of
    relative errors (the code's seeded draws, 1,000 of them here), the likelihood ratio of A,
    C, D at the truth with B ≥ 0 solved by scipy's lsq_linear (bounded least squares) and
    without the bound by lstsq; the factor is the ratio of their 95 % quantiles (at least 1).
    Also with B's truth 1.5 standard errors above the bound (the bound is then B ≥ −1.5 se in
    the deviations). A and D, correlated 0.95 with B, get about 1.6 and 1.5; none is below 1."""
    monkeypatch.setattr(uncertainty, "BOUNDARY_DRAWS", 1000)
    keep = ALPHA != 0
    truth = {"A": 0.074622, "B": 0.0, "C": 0.00030, "D": 0.028514}
    f = kt_cm(ALPHA, MACH, **truth)[keep]
    jacobian = _jacobian_typed(kt_cm, truth, keep)
    scatter = 0.0095
    errors = np.random.default_rng(uncertainty.BOUNDARY_SEED).standard_normal((1000, 12))
    errors *= scatter * f
    inverse = np.linalg.inv(jacobian.T @ jacobian)
    se_b = math.sqrt(
        (inverse @ jacobian.T @ np.diag((scatter * f) ** 2) @ jacobian @ inverse)[1, 1]
    )

    def sse(x, y, lower):
        if lower is None:
            solution = np.linalg.lstsq(x, y, rcond=None)[0]
        else:
            solution = optimize.lsq_linear(x, y, bounds=(lower, np.inf), tol=1e-14).x
        return float(np.sum((y - x @ solution) ** 2))

    for lowest in (0.0, 1.5 * se_b):
        factors = boundary_factors(jacobian, f, 1, lowest, scatter)
        assert factors[1] == 1.0 and np.all(factors >= 1.0)
        for j, p in ((0, "A"), (2, "C"), (3, "D")):
            rest = [i for i in range(4) if i != j]
            bounded, plain = [], []
            for e in errors:
                low_all = np.array([-np.inf, -lowest, -np.inf, -np.inf])
                bounded.append(sse(jacobian[:, rest], e, low_all[rest]) / sse(jacobian, e, low_all))
                plain.append(sse(jacobian[:, rest], e, None) / sse(jacobian, e, None))
            expected = np.quantile(np.array(bounded) - 1, 0.95) / np.quantile(
                np.array(plain) - 1, 0.95
            )
            assert factors[j] == pytest.approx(max(expected, 1.0), rel=1e-6), (p, lowest)
        if lowest == 0.0:
            assert factors[0] > 1.4 and factors[3] > 1.3


def test_chunked_normal_draws_are_the_one_call_stream():
    """The premise of boundary_factors' chunks: numpy's Generator.standard_normal over chunks
    of rows (uneven, the last one short) continues one stream, equal to a single call of the
    whole matrix (the same numbers, bit for bit)."""
    whole = np.random.default_rng(uncertainty.BOUNDARY_SEED).standard_normal((1000, 37))
    for rows in (1, 7, 333, 1000):
        rng = np.random.default_rng(uncertainty.BOUNDARY_SEED)
        chunks = [rng.standard_normal((min(rows, 1000 - s), 37)) for s in range(0, 1000, rows)]
        assert np.array_equal(np.concatenate(chunks), whole), rows


def test_boundary_factors_equal_explicit_residuals(monkeypatch):
    """boundary_factors works on the draws' k-dimensional projection (QR of the scaled
    Jacobian) in chunks; here the same factors from the whole error matrix at once, each sum of
    squares an explicit residual of lstsq on the unscaled columns: a random problem of 40 cases
    and 5 parameters (columns of norms 1e-3 to 1e3, B the third, its estimate correlated −0.98
    with the first's),
    chunks of 7 draws, B's truth at 0 and at 0.8 of its standard error. The factors agree to
    1e-9 relative, and four of the eight differ from 1 (the comparison can fail)."""
    draws, n, k, b = 3000, 40, 5, 2
    monkeypatch.setattr(uncertainty, "BOUNDARY_DRAWS", draws)
    monkeypatch.setattr(uncertainty, "BOUNDARY_CHUNK", 7 * n + 3)
    rng = np.random.default_rng(3)
    mixing = np.eye(k) + 2.0 * rng.standard_normal((k, k))
    jacobian = rng.standard_normal((n, k)) @ mixing * np.logspace(-3, 3, k)
    fitted = 1.0 + rng.uniform(0.0, 2.0, n)
    scatter = 0.02
    errors = np.random.default_rng(uncertainty.BOUNDARY_SEED).standard_normal((draws, n))
    errors *= scatter * fitted
    inverse = np.linalg.inv(jacobian.T @ jacobian)
    se_b = math.sqrt((inverse @ (jacobian.T * (scatter * fitted) ** 2) @ jacobian @ inverse)[b, b])

    def residual(columns, y):
        x = jacobian[:, columns]
        coefficients = np.linalg.lstsq(x, y.T, rcond=None)[0] if columns else np.zeros((0, draws))
        return np.sum((y.T - x @ coefficients) ** 2, axis=0), coefficients

    def sse(columns, bounded, lowest):
        plain, coefficients = residual(columns, errors)
        if not bounded:
            return plain
        below = coefficients[columns.index(b)] < -lowest
        at_zero = residual([j for j in columns if j != b], errors + lowest * jacobian[:, b])[0]
        return np.where(below, at_zero, plain)

    moved = 0
    for lowest in (0.0, 0.8 * se_b):
        every = list(range(k))
        expected = np.ones(k)
        for p in (j for j in every if j != b):
            rest = [j for j in every if j != p]
            plain = sse(rest, False, lowest) / sse(every, False, lowest) - 1
            ratio = sse(rest, True, lowest) / sse(every, True, lowest) - 1
            expected[p] = np.quantile(ratio, 0.95) / np.quantile(plain, 0.95)
        factors = boundary_factors(jacobian, fitted, b, lowest, scatter)
        assert factors == pytest.approx(np.maximum(expected, 1.0), rel=1e-9, abs=0), lowest
        moved += int(np.sum(factors > 1.0))
    assert moved >= 3


def test_bound_factor_is_the_mixture_at_the_bound_and_one_far_from_it():
    """At δ = 0 the factor is F₀.₉₀(1, ν)/F₀.₉₅(1, ν) (the ½χ²₀ + ½χ²₁ of Self & Liang 1987 on
    Student-t errors), 1 from δ = t₀.₉₇₅(ν) on; between, the 95 % quantile of the ratio
    (z² for z ≥ −δ, else −δ² − 2δz, z Student-t) simulated here over c₀, to 0.01."""
    nu = 8
    c0 = stats.f.ppf(0.95, 1, nu)
    assert uncertainty._bound_factor(0.0, nu) == pytest.approx(stats.f.ppf(0.90, 1, nu) / c0)
    assert uncertainty._bound_factor(math.sqrt(c0), nu) == 1.0
    assert uncertainty._bound_factor(3.0, nu) == 1.0
    z = stats.t(nu).rvs(size=1_000_000, random_state=np.random.default_rng(5))
    for delta in (0.5, 1.0, 1.5):
        ratio = np.where(z >= -delta, z**2, -(delta**2) - 2 * delta * z)
        expected = np.quantile(ratio, 0.95) / c0
        assert uncertainty._bound_factor(delta, nu) == pytest.approx(expected, abs=0.01), delta


def _valley_data() -> np.ndarray:
    """C_M data of tests/test_coverage.py's simulation 0: Table 2 with relative Gaussian errors
    of σ = 0.758 %·√(π/2) (seed [21, 0]), whose optimum is in the B → ∞ valley."""
    errors = np.random.default_rng([21, 0]).standard_normal((2, 18))[0]
    return paper_cm(ALPHA, MACH, **TABLE2["CM"]) * (1 + 0.00758 * math.sqrt(math.pi / 2) * errors)


def _free_ratio(values, data):
    """The variance ratio of A, C, D with B fixed at its value (Eq 6 linear in them there):
    the sandwich of the linear least squares under relative errors over s²·(XᵀX)⁻¹."""
    keep = ALPHA != 0
    a, m = ALPHA[keep], MACH[keep]
    x = np.column_stack([a / (values["B"] + np.sqrt(1 - m**2)), a * np.abs(a), a])
    f = paper_cm(a, m, **values)
    r = data[keep] - f
    inverse = np.linalg.inv(x.T @ x)
    sandwich = inverse @ x.T @ np.diag(f**2) @ x @ inverse * np.sum((r / f) ** 2)
    return np.diag(sandwich) / (np.diag(inverse) * (r @ r))


def test_valley_intervals_are_exact_profile_ends():
    """C_M with its optimum at B = B_MAX (JᵀJ singular): the threshold's variance ratios are
    those of A, C, D with B held (B takes the largest), computed here from Eq 6 typed; B's
    interval is open above (B → ∞), A's above and D's below (they grow without limit along the
    valley), C's closes; at each finite end the brute-force profile (scipy, B ≥ 0 unbounded
    above) is at the threshold, and it is below the threshold inside. To 1e-5 of the threshold:
    at B = 9999 the columns of A and D differ by β/B ~ 1e-4, so (XᵀX)⁻¹ has a condition near
    1e10 and the ratios, computed here and in the code in different ways, agree to about 1e-6
    (measured 1.3e-6 on NumPy 2.4 and 2.5; with the forward-difference Jacobian the code used
    before, 4e-5 and 1.2e-4, moving by 4e-5 when A moved by 1e-13 relative)."""
    data = _valley_data()
    fit = fit_coefficient("CM", ALPHA, MACH, data)
    assert fit.at_bound["B"] and fit.values["B"] == B_MAX
    ratio = _free_ratio(fit.values, data)
    ratio = dict(zip("ACDB", [*ratio, max(ratio)], strict=True))
    rise = stats.f.ppf(0.95, 1, 9) / 9  # 12 cases, 3 free parameters (B at its bound)
    s0 = _sse("CM", fit.values, data)
    assert fit.interval_95["B"][1] is None and fit.interval_95["A"][1] is None
    assert fit.interval_95["D"][0] is None and None not in fit.interval_95["C"]
    assert not fit.identifiable["B"] and not fit.identifiable["A"]
    for p in "ABCD":
        threshold = s0 * (1 + ratio[p] * rise)
        for end in fit.interval_95[p]:
            if end is None:
                continue
            assert _profile("CM", fit, data, p, end) == pytest.approx(threshold, rel=1e-5), p
            inside = end + 0.01 * (fit.values[p] - end)
            assert _profile("CM", fit, data, p, inside) < threshold, p


def test_intervals_agree_with_lmfit_conf_interval():
    """The well-determined C_L: lmfit's conf_interval (its F-test, its refits) on the 12
    informative cases (α ≠ 0) gives the same ends to its root tolerance, at the probability
    whose F-threshold is the scaled one, F.cdf(c·F⁻¹(0.95; 1, 10); 1, 10), c the parameter's
    variance ratio under relative errors (computed here from Eq 3 typed)."""
    data = noisy("CL")
    fit = fit_coefficient("CL", ALPHA, MACH, data)
    assert fit.n_fit_points == 12 and fit.n_points == 18
    model = lmfit.Model(paper_cl, independent_vars=["alpha", "mach"])
    acting = ALPHA != 0
    result = model.fit(
        data[acting], model.make_params(**fit.values), alpha=ALPHA[acting], mach=MACH[acting]
    )
    for p in ("A", "B"):  # lmfit's standard errors, on n − k = 10 degrees of freedom
        assert fit.stderr[p] == pytest.approx(result.params[p].stderr, rel=1e-4)
    ratio = _variance_ratio("CL", fit.values, data)
    for p in ("A", "B"):
        level = stats.f.cdf(ratio[p] * stats.f.ppf(0.95, 1, 10), 1, 10)
        ci = result.conf_interval(p_names=[p], sigmas=[level])
        assert fit.interval_95[p][0] == pytest.approx(ci[p][0][1], rel=1e-4)
        assert fit.interval_95[p][1] == pytest.approx(ci[p][-1][1], rel=1e-4)
        assert fit.identifiable[p] and fit.significant[p]


def test_identifiable_and_significant_are_two_questions(caplog):
    """C_M from 18 cases with 0.8 % scatter: B's interval reaches its bound and stays open above
    (the A–B valley), so B is not identifiable, and the log says so; C (a linear term the
    data bound on both sides) is identifiable, and significant exactly when its interval,
    checked here, excludes 0."""
    with caplog.at_level(logging.WARNING, logger="tvcaero"):
        fit = fit_coefficient("CM", ALPHA, MACH, noisy("CM"))
    assert fit.interval_95["B"] == (0.0, None)
    assert fit.identifiable["B"] is False
    assert "parameter B" in caplog.text and "not identifiable" in caplog.text
    low, high = fit.interval_95["C"]
    assert low is not None and high is not None and fit.identifiable["C"] is True
    assert fit.significant["C"] is (low > 0 or high < 0)


# --- the bootstrap ensemble -----------------------------------------------------------------


def test_ensemble_is_reproducible():
    """Same inputs, same ensemble, bit for bit; the size, seed and method are recorded."""
    first = fit_coefficient("CM", ALPHA, MACH, noisy("CM"))
    second = fit_coefficient("CM", ALPHA, MACH, noisy("CM"))
    assert first.ensemble.values.shape == (ENSEMBLE_SIZE, 4) and ENSEMBLE_SIZE >= 200
    assert np.array_equal(first.ensemble.values, second.ensemble.values)
    assert json.dumps(first.ensemble.as_dict()) == json.dumps(second.ensemble.as_dict())
    assert first.ensemble.as_dict()["seed"] == BOOTSTRAP_SEED
    assert "residual bootstrap" in first.ensemble.as_dict()["method"]


def test_ensemble_spread_matches_standard_errors_on_a_linear_model():
    """C_D (linear in A and B) on 60 cases with Gaussian relative scatter (1.2 %, the scale of
    the models' errors): the bootstrap's standard deviations are the linear-regression standard
    errors (within the 5 % scatter of a 200-draw estimate, to 15 %), its mean the fit."""
    alpha = np.linspace(0, 5, 60)
    data = paper_cd(alpha, **TABLE2["CD"]) * (1 + np.random.default_rng(7).normal(0, 0.012, 60))
    fit = fit_coefficient("CD", alpha, np.full(60, 0.4), data)
    design = np.column_stack([alpha, np.ones(60)])
    coefficients, sse, *_ = np.linalg.lstsq(design, data, rcond=None)
    errors = np.sqrt(np.diag(np.linalg.inv(design.T @ design)) * sse[0] / 58)
    spread = fit.ensemble.values.std(axis=0, ddof=1)
    np.testing.assert_allclose(spread / errors, 1.0, atol=0.15)
    assert np.all(np.abs(fit.ensemble.values.mean(axis=0) - coefficients) < 0.3 * errors)


def test_batched_refits_agree_with_scipy():
    """refit_many on 20 resampled C_L and C_M data sets against scipy's least_squares on each
    (B ≥ 0, tight tolerances): the same C_L parameters; for C_M a sum of squares as low."""
    rng = np.random.default_rng(3)
    for name in ("CL", "CM"):
        spec, data = MODELS[name], noisy(name)
        fit = fit_coefficient(name, ALPHA, MACH, data)
        start = np.array(list(fit.values.values()))
        targets = data + rng.normal(0, 0.004 * np.abs(data).max(), (20, 18))
        independent = {"alpha": ALPHA, "mach": MACH}
        sets, _ = refit_many(spec, independent, targets, start, parameter_bounds(spec), 400)
        ours = np.sum((evaluate_many(spec, independent, sets) - targets) ** 2, axis=1)
        lower = [0.0 if p == "B" else -np.inf for p in spec.parameters]
        for row, target in enumerate(targets):
            found = optimize.least_squares(
                lambda x, y=target, f=TYPED[name]: f(ALPHA, MACH, *x) - y,
                np.maximum(start, np.array(lower) + 1e-9),
                bounds=(lower, np.inf),
                xtol=1e-15, ftol=1e-15, gtol=1e-15, max_nfev=20000,
            )  # fmt: skip
            assert ours[row] <= 2 * found.cost * (1 + 1e-6) + 1e-18
            if name == "CL":
                np.testing.assert_allclose(sets[row], found.x, rtol=1e-6)


# --- AeroModel.sample -----------------------------------------------------------------------


def _document(version="1.3.0"):
    """The committed coefficients file as a schema-1.3.0 document with 200 ensemble rows built
    here: row i scales each fitted parameter by 1 + 0.001 (i − 100) (B: 0.5 + 0.001 i)."""
    document = json.loads((ROOT / "fits" / "coefficients.json").read_text())
    document["schema_version"] = version
    document["validity"].setdefault("max_mach", 0.9)
    rows = {}
    for name, coefficient in document["coefficients"].items():
        names = list(coefficient["parameter_order"])
        values = [
            [
                0.5 + 0.001 * i
                if p == MODELS[name].denominator
                else coefficient["parameters"][p]["value"] * (1 + 0.001 * (i - 100))
                for p in names
            ]
            for i in range(200)
        ]
        rows[name] = [dict(zip(names, v, strict=True)) for v in values]
        coefficient["interval_method"] = "profile likelihood"
        for p in names:
            coefficient["parameters"][p] |= {
                "interval_95": [None, None], "at_bound": False, "determined": False,
            }  # fmt: skip
        coefficient["ensemble"] = {
            "parameters": names, "method": "test rows", "seed": 0, "values": values,
        }  # fmt: skip
    return document, rows


def test_sample_draws_exactly_ensemble_rows():
    """Each drawn model evaluates one row i of every coefficient's ensemble (the same i for all
    three, the i of numpy's default_rng(seed).integers), with the parent's damping."""
    document, rows = _document()
    model = AeroModel(document, "c.json")
    drawn = model.sample(40, seed=5)
    indices = np.random.default_rng(5).integers(0, 200, 40)
    assert len(drawn) == 40
    for index, sampled in zip(indices, drawn, strict=True):
        assert sampled.parameters == {name: rows[name][index] for name in rows}
        values = sampled.coefficients(2.0, 0.5, pitch_rate=0.3, velocity=150.0)
        assert values["CL"] == pytest.approx(paper_cl(2.0, 0.5, **rows["CL"][index]), rel=1e-14)
        moment = paper_cm if document["coefficients"]["CM"]["model"] == "paper" else kt_cm
        assert values["CM"] == pytest.approx(moment(2.0, 0.5, **rows["CM"][index]), rel=1e-14)
        parent = model.coefficients(2.0, 0.5, pitch_rate=0.3, velocity=150.0)
        assert values["CL_q"] == parent["CL_q"] and values["CM_q"] == parent["CM_q"]
    again = [m.parameters for m in model.sample(40, seed=5)]
    assert again == [m.parameters for m in drawn]
    assert model.parameters["CL"]["A"] == document["coefficients"]["CL"]["parameters"]["A"]["value"]


def test_sample_needs_a_1_3_file():
    """A 1.2.0 file (no ensemble) still evaluates, but sample() says it needs 1.3.0."""
    document = json.loads((ROOT / "fits" / "coefficients.json").read_text())
    document["schema_version"] = "1.2.0"
    for coefficient in document["coefficients"].values():
        coefficient.pop("ensemble", None)
    model = AeroModel(document, "old.json")
    assert math.isfinite(model.coefficients(2.0, 0.5)["CL"])
    with pytest.raises(CoefficientsFileError, match=r"old\.json.*1\.3\.0"):
        model.sample(3)


def test_ensemble_rows_with_a_pole_are_refused():
    """An ensemble row with B = −0.5 (pole at M = √0.75 = 0.866 < 0.9) makes the file invalid,
    the message naming the row; a 1.3.0 file without an ensemble does not match the schema."""
    document, _ = _document()
    document["coefficients"]["CL"]["ensemble"]["values"][17][1] = -0.5
    with pytest.raises(CoefficientsFileError, match=r"Mach 0\.866025.*ensemble row 17"):
        AeroModel(document)
    document, _ = _document()
    del document["coefficients"]["CM"]["ensemble"]
    with pytest.raises(CoefficientsFileError, match="'ensemble' is a required property"):
        AeroModel(document)


# --- the bands of Figs 5 and 7 --------------------------------------------------------------


def _band_of(collection, x):
    """The lower and upper edge of a fill_between polygon at each of `x`."""
    vertices = collection.get_paths()[0].vertices
    edges = [vertices[np.isclose(vertices[:, 0], v, rtol=0, atol=1e-12), 1] for v in x]
    return np.array([e.min() for e in edges]), np.array([e.max() for e in edges])


def _cases(name, data):
    return pd.DataFrame(
        {"case": [f"c{i}" for i in range(18)], "alpha_deg": ALPHA, "mach": MACH, name: data,
         "converged": True}
    )  # fmt: skip


def _prediction(fit):
    t_95 = stats.t.ppf(0.975, fit.scatter_dof)
    return Prediction(fit.relative_scatter, fit.scatter_dof, t_95, 0.0, 5.0, 0.2, 0.7)


def _fitted(fit, sets) -> FittedCoefficient:
    """The fit as the figures read it from a coefficients document."""
    return FittedCoefficient(
        fit.name, "paper", fit.values, sets, _prediction(fit), fit.mre_percent,
        fit.max_relative_error_percent, fit.n_error_points, fit.error_excludes,
    )  # fmt: skip


def test_figure5_band_is_the_fitted_curve_plus_t_ensemble_spreads():
    """Fig 5's darker shading at each α is Eq 3 typed here ± t_95 (on the fit's 10 degrees of
    freedom) times the standard deviation of the ensemble rows' curves, at each of the 200 Mach
    numbers of the curve; the lighter one, drawn first, is the prediction band."""
    fit = fit_coefficient("CL", ALPHA, MACH, noisy("CL"))
    sets = fit.ensemble.values
    fitted = _fitted(fit, sets)
    figure = figures._versus_mach("CL", fitted, _cases("CL", noisy("CL")), (0.2, 0.7), "CFD")
    mach = np.linspace(0.2, 0.7, 200)
    bands = figure.axes[0].collections
    assert len(bands) == 4  # α = 2.5° and 5°, each the prediction and the confidence band
    t_95 = stats.t.ppf(0.975, 10)
    for alpha, collection in zip((2.5, 5.0), bands[1::2], strict=True):
        curves = np.array([paper_cl(alpha, mach, a, b) for a, b in sets])
        centre = paper_cl(alpha, mach, **fit.values)
        spread = curves.std(axis=0, ddof=1)
        low, high = centre - t_95 * spread, centre + t_95 * spread
        drawn_low, drawn_high = _band_of(collection, mach)
        np.testing.assert_allclose(drawn_low, low, rtol=1e-12)
        np.testing.assert_allclose(drawn_high, high, rtol=1e-12)
        curve = fit.predict(alpha, mach)
        assert np.all(drawn_low < curve) and np.all(drawn_high > curve)
    plt.close(figure)


def test_figure7_band_is_the_fitted_curve_plus_t_ensemble_spreads():
    """Fig 7's darker shading is Eq 4 ± t_95 (16 degrees of freedom) times the spread of the
    C_D ensemble's curves at each α."""
    fit = fit_coefficient("CD", ALPHA, MACH, noisy("CD"))
    sets = fit.ensemble.values
    fitted = _fitted(fit, sets)
    figure = figures._drag_versus_alpha(fitted, _cases("CD", noisy("CD")), (0.0, 5.0), "CFD")
    alpha = np.linspace(0.0, 5.0, 100)
    _, collection = figure.axes[0].collections
    spread = np.std([paper_cd(alpha, a, b) for a, b in sets], axis=0, ddof=1)
    centre = paper_cd(alpha, **fit.values)
    t_95 = stats.t.ppf(0.975, 16)
    low, high = centre - t_95 * spread, centre + t_95 * spread
    drawn_low, drawn_high = _band_of(collection, alpha)
    np.testing.assert_allclose(drawn_low, low, rtol=1e-12)
    np.testing.assert_allclose(drawn_high, high, rtol=1e-12)
    plt.close(figure)

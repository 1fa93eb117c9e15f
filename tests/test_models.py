"""Candidate models, user expressions, leave-one-out predictions and the model comparison.

Every expected number is computed here by another route: data generated in the test from known
parameters, brute-force refits, AICc/BIC typed from their formulas, the paper form written out
by hand.
"""

from __future__ import annotations

import csv
import dataclasses
import io
import json
import math

import numpy as np
import pytest

from conftest import ROOT
from tvcaero.aero import expression
from tvcaero.aero.models import CANDIDATES, denominator_zero, symmetry
from tvcaero.errors import CoefficientsFileError, ConfigError, FitError
from tvcaero.fit.comparison import compare_models
from tvcaero.fit.fitting import fit_coefficient, information_criteria
from tvcaero.model.evaluator import AeroModel
from tvcaero.products.tables import comparison_csv, comparison_markdown
from tvcaero.settings.config import load_settings
from tvcaero.settings.configfile import read_config

ALPHA = np.repeat([0.0, 1.0, 2.5, 4.0, 5.0], 6)
MACH = np.tile([0.2, 0.3, 0.4, 0.5, 0.6, 0.7], 5)

#: Known parameters of each candidate, away from any special value.
TRUE = {
    ("CL", "paper"): {"A": 0.34, "B": 2.8},
    ("CL", "karman_tsien"): {"A": 0.09, "B": 0.35},
    ("CL", "laitone"): {"A": 0.088, "B": 0.21},
    ("CD", "paper"): {"A": 0.0138, "B": 0.14},
    ("CD", "quadratic"): {"A": 0.0026, "B": 0.148},
    ("CD", "pg_mach"): {"A": 0.0139, "B": 0.09, "C": 0.05},
    ("CM", "paper"): {"A": 0.21, "B": 0.58, "C": 0.0003, "D": -0.033},
    ("CM", "karman_tsien"): {"A": 0.07, "B": 0.12, "C": 0.0004, "D": 0.034},
    ("CM", "laitone"): {"A": 0.07, "B": 0.08, "C": 0.0004, "D": 0.032},
}


def _hand(name: str, key: str, p: dict, a, m):
    """Each candidate written out again, independently of tvcaero.aero.models."""
    a, m = np.asarray(a, float), np.asarray(m, float)
    root = np.sqrt(1 - m**2)
    kt = root + p["B"] * np.abs(a) * m**2 / (1 + root)
    laitone = root + p["B"] * np.abs(a) * m**2 * (1 + 0.2 * m**2) / (2 * root)
    paper = p["B"] + root
    if name == "CD":
        return {
            "paper": p["A"] * np.abs(a) + p["B"],
            "quadratic": p["A"] * a**2 + p["B"],
            "pg_mach": p["A"] * np.abs(a) + p["B"] + p.get("C", 0) / root,
        }[key]
    denominator = {"paper": paper, "karman_tsien": kt, "laitone": laitone}[key]
    if name == "CL":
        return p["A"] * a / denominator
    return a * (p["A"] / denominator + p["C"] * np.abs(a) + p["D"])


@pytest.mark.parametrize(("name", "key"), sorted(TRUE))
def test_candidate_matches_its_formula_and_recovers_its_parameters(name, key):
    """Data generated in the test from known parameters: the registry's function equals the
    hand-written formula, and the fit returns those parameters (to 1e-6 relative)."""
    spec = CANDIDATES[name][key]
    p = TRUE[(name, key)]
    data = _hand(name, key, p, ALPHA, MACH)
    arguments = {"alpha": ALPHA, "mach": MACH}
    np.testing.assert_allclose(
        spec.function(**{k: arguments[k] for k in spec.independent}, **p), data, rtol=1e-14
    )
    fit = fit_coefficient(name, ALPHA, MACH, data, model=key)
    assert fit.model == key and fit.formula == spec.formula
    for parameter, value in p.items():
        assert fit.values[parameter] == pytest.approx(value, rel=1e-6, abs=1e-12)
    np.testing.assert_allclose(fit.fitted, data, rtol=1e-7, atol=1e-12)
    # the formula text is the same model: the user-expression route evaluates it alike
    text = expression.parse(spec.formula)
    np.testing.assert_allclose(text(ALPHA, MACH, **p), data, rtol=1e-13, atol=1e-15)


def test_candidate_symmetry_as_declared():
    """f(−α) = −f(α) for the lift and moment candidates, f(−α) = f(α) for drag."""
    for (name, key), p in TRUE.items():
        sign = -1.0 if symmetry(CANDIDATES[name][key]) == "odd in alpha" else 1.0
        assert sign == (-1.0 if name != "CD" else 1.0)
        np.testing.assert_allclose(
            _hand(name, key, p, -ALPHA, MACH), sign * _hand(name, key, p, ALPHA, MACH)
        )


def test_denominators_have_no_zero_for_nonnegative_b_and_one_for_negative():
    """B ≥ 0: the denominators stay ≥ √(1 − M²). Eq 3 with B = −0.5: zero at √(1 − 0.25) =
    0.866025; Kármán–Tsien with B = −0.1 at M = 0.9: √0.19 = 0.435890, M²/(1 + √0.19) =
    0.81/1.435890 = 0.564110, zero at |α| = 0.435890/(0.1·0.564110) = 7.72704°."""
    for (name, key), _ in TRUE.items():
        assert denominator_zero(CANDIDATES[name][key], 0.0, 0.99) is None
    assert denominator_zero(CANDIDATES["CL"]["paper"], -0.5, 0.9) == "Mach 0.866025"
    assert denominator_zero(CANDIDATES["CL"]["paper"], -0.5, 0.8) is None
    kt = denominator_zero(CANDIDATES["CL"]["karman_tsien"], -0.1, 0.9)
    assert kt == "|alpha| = 7.72704 deg at Mach 0.9"


# --- leave-one-out ---------------------------------------------------------------------------


def _noisy(name: str, key: str, scale: float = 0.01):
    rng = np.random.default_rng(12)
    exact = _hand(name, key, TRUE[(name, key)], ALPHA, MACH)
    return exact * (1 + scale * rng.standard_normal(exact.shape)) + 1e-5 * rng.standard_normal(
        exact.shape
    )


def _brute_force_loo(name: str, key: str, data) -> np.ndarray:
    out = []
    for i in range(len(data)):
        keep = np.arange(len(data)) != i
        fit = fit_coefficient(name, ALPHA[keep], MACH[keep], data[keep], model=key)
        out.append(float(fit.predict(ALPHA[i], MACH[i])))
    return np.array(out)


@pytest.mark.parametrize("key", ["paper", "quadratic", "pg_mach"])
def test_loo_of_linear_models_equals_brute_force_refits(key):
    """The drag candidates are linear in their parameters: r_i/(1 − h_ii) is exact, so the
    LOO predictions equal the refits without each case to 1e-9 (relative to C_D)."""
    data = _noisy("CD", key)
    fit = fit_coefficient("CD", ALPHA, MACH, data, model=key)
    np.testing.assert_allclose(fit.loo, _brute_force_loo("CD", key, data), rtol=1e-9)
    assert not np.allclose(fit.loo, fit.fitted, rtol=1e-6)  # not the fit itself


@pytest.mark.parametrize(("name", "key"), [(n, k) for n, k in sorted(TRUE) if n != "CD"])
def test_loo_of_nonlinear_models_within_a_tenth_of_the_loo_error(name, key):
    """For a nonlinear model the hat-matrix LOO is the first Gauss–Newton step of the refit
    from the full optimum. On 1 % scatter it agrees with brute-force refits to within 10 %
    of each LOO error |ŷ_(i) − y_i| (measured at most 3 %; on the example's C_M, whose B is
    barely determined, up to 14 %: see the README), and is never the fitted value itself."""
    data = _noisy(name, key)
    fit = fit_coefficient(name, ALPHA, MACH, data, model=key)
    exact = _brute_force_loo(name, key, data)
    loo = np.asarray(fit.loo)
    used = ALPHA != 0  # at α = 0 these models are 0 whatever the parameters
    error = np.abs(exact - data)[used]
    assert np.all(np.abs(loo - exact)[used] <= 0.1 * error + 1e-12)
    np.testing.assert_allclose(loo[~used], 0.0, atol=1e-15)


# --- the comparison -------------------------------------------------------------------------


def test_comparison_rows_and_written_numbers_match_a_hand_computation():
    """Every built-in candidate, the configured one marked; the CSV holds MRE, LOO MRE, AICc
    and BIC as computed here from the residuals: for paper C_L (k = 2, K = 3, n = 24: the 30
    cases less the six at α = 0, where C_L is 0 whatever A and B) AICc = 24 ln(SSE/24) + 6 +
    2·3·4/20, BIC = 24 ln(SSE/24) + 3 ln 24."""
    data = _noisy("CL", "paper")
    selected = fit_coefficient("CL", ALPHA, MACH, data)
    rows = compare_models("CL", ALPHA, MACH, data, selected)
    assert [(r.model, r.selected) for r in rows] == [
        ("paper", True),
        ("karman_tsien", False),
        ("laitone", False),
    ]
    table = list(csv.DictReader(io.StringIO(comparison_csv(rows))))
    assert list(table[0]) == [
        "coefficient",
        "model",
        "n_params",
        "mre_percent",
        "loo_mre_percent",
        "aicc",
        "bic",
        "selected",
    ]
    for row, written in zip(rows, table, strict=True):
        fitted = _hand("CL", row.model, row.fit.values, ALPHA, MACH)
        keep = ALPHA != 0  # the informative cases: n = 24 in every variance and criterion
        sse = float(np.sum((data - fitted)[keep] ** 2))
        mre = np.mean(np.abs(fitted - data)[keep] / np.abs(data[keep])) * 100
        loo = np.mean(np.abs(np.asarray(row.fit.loo) - data)[keep] / np.abs(data[keep])) * 100
        assert float(written["mre_percent"]) == pytest.approx(mre, rel=1e-9)
        assert float(written["loo_mre_percent"]) == pytest.approx(loo, rel=1e-12)
        assert float(written["aicc"]) == pytest.approx(
            24 * math.log(sse / 24) + 6 + 24 / 20, rel=1e-9
        )
        assert float(written["bic"]) == pytest.approx(
            24 * math.log(sse / 24) + 3 * math.log(24), rel=1e-9
        )
        assert written["n_params"] == "2"
        assert written["selected"] == ("yes" if row.model == "paper" else "no")
    markdown = comparison_markdown(rows)
    assert f"| CL | paper | 2 | {rows[0].fit.mre_percent:.3f} |" in markdown


def test_information_criteria_by_hand():
    """n = 18, k = 4 (K = 5), SSE = 1.8e-4: n ln(SSE/n) = 18 ln(1e-5) = −207.2326;
    AICc = −207.2326 + 10 + 60/12 = −192.2326; BIC = −207.2326 + 5 ln 18 = −192.7807."""
    aicc, bic = information_criteria(1.8e-4, 18, 4)
    assert aicc == pytest.approx(18 * math.log(1e-5) + 10 + 5.0, rel=1e-12)
    assert aicc == pytest.approx(-192.2326, abs=1e-4)
    assert bic == pytest.approx(-192.7807, abs=1e-4)


def test_a_candidate_that_cannot_fit_is_a_row_that_says_so():
    """Three cases fit Eq 4 (2 parameters) but not pg_mach (3 parameters need 4 cases for an
    error estimate): its row carries the error, empty numbers in the CSV, 'fit failed' in the
    Markdown."""
    alpha, mach = np.array([0.0, 2.5, 5.0]), np.array([0.3, 0.5, 0.7])
    data = np.array([0.14, 0.175, 0.209])
    selected = fit_coefficient("CD", alpha, mach, data)
    rows = compare_models("CD", alpha, mach, data, selected)
    failed = [r for r in rows if r.fit is None]
    assert [r.model for r in failed] == ["pg_mach"] and "add cases" in failed[0].error
    written = list(csv.DictReader(io.StringIO(comparison_csv(rows))))[2]
    assert written["model"] == "pg_mach" and written["mre_percent"] == written["aicc"] == ""
    assert "| CD | pg_mach | 3 | fit failed |" in comparison_markdown(rows)


# --- user expressions -----------------------------------------------------------------------


@pytest.mark.parametrize(
    ("text", "reason"),
    [
        ("A*alpha.real", "attribute access"),
        ("__import__('os').system('true')", "only one-argument calls"),
        ("A*alpha if mach else B", "if/else"),
        ("(lambda: A)()*alpha", "only one-argument calls"),
        ("A*alpha[0]", "indexing"),
        ("A*alpha + 'x'", "is not a number"),
        ("A*alpha +", "not a valid expression"),
        ("mach*2", "no parameter"),
        ("A*mach", "does not use alpha"),
        ("A*sqrt*alpha", "is a function"),
    ],
)
def test_expression_refuses_what_is_not_arithmetic(text, reason):
    with pytest.raises(ValueError, match=reason):
        expression.parse(text)


def test_expression_scalar_and_array_paths_agree_with_math():
    """k·α/(c + √(1 − M²)) + d·|α|·exp(−M) at α = 3, M = 0.55 with k, c, d = 0.4, 2.5, 1e-3:
    √(1 − 0.3025) = 0.835165; 1.2/3.335165 = 0.359802; 3e-3·e^−0.55 = 0.0017308."""
    parsed = expression.parse("k*alpha/(c + sqrt(1 - mach**2)) + d*abs(alpha)*exp(-mach)")
    assert parsed.parameters == ("k", "c", "d")
    values = {"k": 0.4, "c": 2.5, "d": 1e-3}
    hand = 1.2 / (2.5 + math.sqrt(1 - 0.55**2)) + 3e-3 * math.exp(-0.55)
    assert parsed.bind(values, scalar=True)(3.0, 0.55) == pytest.approx(hand, rel=1e-15)
    array = parsed.bind(values, scalar=False)(np.array([3.0, -3.0]), np.array([0.55, 0.55]))
    np.testing.assert_allclose(array, [hand, -1.2 / 3.3351646 + 3e-3 * math.exp(-0.55)], 1e-7)
    assert hand == pytest.approx(0.359802 + 0.0017308, abs=2e-6)


def _config(tmp_path, models: str):
    """The shipped config with `models` as fit.models, published as configured whatever the
    comparison says (fit.selection.min_delta_aicc)."""
    extra = tmp_path / "models.yaml"
    extra.write_text("fit:\n  models:\n" + models + "  selection:\n    min_delta_aicc: 1.0e+300\n")
    merged, locator = read_config(ROOT / "config.yaml", [extra])
    return load_settings(merged, locator), extra


def test_config_names_the_file_and_line_of_a_bad_model(tmp_path):
    """An unknown key, a refused construct, and a parameter asteval would read as its own
    constant (e: Euler's number) each name the file, its line and the key."""
    for line, reason in (
        ("    CD: parabolic\n", "neither a built-in model of CD (paper, quadratic, pg_mach)"),
        ('    CD: "A*alpha.real + B"\n', "attribute access"),
        ('    CD: "A*abs(alpha) + e"\n', "predefined by the fit's expression evaluator"),
    ):
        with pytest.raises(ConfigError) as caught:
            _config(tmp_path, line)
        message = str(caught.value)
        assert f"{tmp_path / 'models.yaml'}, line 3: fit.models.CD" in message
        assert reason in message


def test_custom_expression_round_trips_config_fit_json_evaluator(finished_run, tmp_path):
    """The paper's Eq 3 written as a user expression with other names: the fit (asteval via
    lmfit's ExpressionModel) finds the paper fit's A, B; coefficients.json names it custom
    with its formula; AeroModel evaluates it as the hand formula, floats and arrays."""
    from tvcaero.cases.caserecord import read_records
    from tvcaero.pipeline.steps import fit_step

    text = "k*alpha/(c + sqrt(1 - mach**2))"
    settings, _ = _config(tmp_path, f'    CL: "{text}"\n    CD: quadratic\n')
    chosen = settings.fit.models
    assert dataclasses.astuple(chosen) == (text, "quadratic", "paper")
    outputs = {
        name: str(tmp_path / f"{name}.out")
        for name in ("coefficients", "cases", "table_csv", "table_md", "table_tex")
    }
    records = read_records(finished_run / "build" / "cases.json")
    evaluator, _, comparison = fit_step(records, outputs, settings.products)
    document = json.loads((tmp_path / "coefficients.out").read_text())
    cl = document["coefficients"]["CL"]
    assert (cl["model"], cl["formula"], cl["symmetry"]) == ("custom", text, "odd in alpha")
    assert document["coefficients"]["CD"]["model"] == "quadratic"
    paper = fit_coefficient(
        "CL",
        np.array([r.state.alpha_deg for r in records]),
        np.array([r.state.mach for r in records]),
        np.array([r.loads.CL for r in records]),
    )
    # The comparison has the paper candidate: its own row, or the custom row's twin when other
    # library versions end the two fits within the merge tolerance.
    assert any("paper" in (r.model, *r.same_as) for r in comparison if r.coefficient == "CL")
    k, c = cl["parameters"]["k"]["value"], cl["parameters"]["c"]["value"]
    assert k == pytest.approx(paper.values["A"], rel=1e-6)
    assert c == pytest.approx(paper.values["B"], rel=1e-6)
    model = AeroModel.from_json(tmp_path / "coefficients.out")
    hand = k * 3.0 / (c + math.sqrt(1 - 0.55**2))
    assert model.coefficients(alpha_deg=3.0, mach=0.55)["CL"] == pytest.approx(hand, rel=1e-15)
    arrays = model.coefficients(alpha_deg=np.array([3.0, -3.0]), mach=np.array([0.55, 0.55]))
    np.testing.assert_allclose(arrays["CL"], [hand, -hand], rtol=1e-15)
    a = document["coefficients"]["CD"]["parameters"]
    assert model.coefficients(alpha_deg=3.0, mach=0.55)["CD"] == pytest.approx(
        a["A"]["value"] * 9 + a["B"]["value"], rel=1e-15
    )
    assert evaluator.coefficients(alpha_deg=3.0, mach=0.55)["CL"] == pytest.approx(hand)
    assert next(r for r in comparison if r.coefficient == "CL" and r.selected).model == "custom"


def test_evaluator_refuses_a_formula_that_is_not_arithmetic(tmp_path):
    """A coefficients file is data: a formula with a call that is not whitelisted is refused
    when the file is read, naming the coefficient, never executed."""
    document = json.loads((ROOT / "fits" / "coefficients.json").read_text())
    block = document["coefficients"]["CL"]
    block["model"] = "custom"
    block["formula"] = "__import__('os').system('touch pwned') + A*alpha + B"
    (tmp_path / "bad.json").write_text(json.dumps(document))
    with pytest.raises(CoefficientsFileError, match="coefficients/CL: model 'custom'"):
        AeroModel.from_json(tmp_path / "bad.json")
    assert not (tmp_path / "pwned").exists()


def test_fit_error_for_too_few_cases_names_the_candidate():
    with pytest.raises(FitError, match=r"CM \(laitone\): 3 cases at alpha != 0 cannot fit 4"):
        fit_coefficient("CM", [1.0, 2.0, 3.0], [0.2, 0.3, 0.4], [0.1, 0.2, 0.3], model="laitone")

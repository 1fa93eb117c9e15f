"""Coverage shipped as evidence (issue 21): the 95 % parameter intervals, the 95 % confidence band
of the fitted curve and the 95 % prediction band of a new CFD case, measured by re-simulating
data of known truth, and the leave-one-out probability integral transform (PIT) of the
prediction distribution.

The truth is the paper's forms (Eqs 3, 4, 6) with the parameters of Table 2, and the C_M the
example publishes (Eq 6 with the Kármán–Tsien denominator, :data:`KT_TRUTH`, fitted with that
candidate: key CM_karman_tsien), at the bundled example's 18 cases (α = 0, 2.5, 5° × M =
0.2–0.7); each data set is that truth times 1 + a Gaussian relative error of σ = MRE·√(π/2)
(the σ whose mean |error| is the Table 2 MRE, as in tests/test_fit_trust.py). Simulation i
draws its errors from numpy.random.default_rng([21, i]): 18 for the data, 18 for a new CFD case
at the same points (which the prediction band should hold). Each data set is fitted by
fit_coefficient as the pipeline fits it (profile intervals, joint bootstrap, prediction block)
and checked against the truth:

- a parameter's interval covers when its true value lies in interval_95 (an open end reaches);
- the confidence band (tvcaero.fit.uncertainty.band) covers at a case when the true curve lies in
  it, the prediction band (tvcaero.fit.uncertainty.prediction_band) when the new case does; both at
  the informative cases (α ≠ 0 for C_L and C_M, where the curve is 0 whatever the fit);
- the PIT of simulation i is that of its informative case i mod n under the prediction
  distribution of the fit to the others (tvcaero.fit.fitting.leave_one_out_pit): one case per data
  set, so the 500 values are independent, and uniform on (0, 1) when the band is right.

The full run, 500 data sets per key (fewer where the file says so), is
tests/data/coverage.json, written by ``python tests/test_coverage.py`` (its cost:
cpu_seconds_per_simulation). In CI the first :data:`CHECKED` simulations of each key are re-run
and must reproduce the file's indicators (a few may flip between library versions: the check
allows 2 %), and the coverage is asserted on all the file's simulations. Set
TVCAERO_COVERAGE_SIMULATIONS=500 to re-run all of them.

Tolerance: 95 ± 2.5 %, which for 500 simulations is the two-sided 99 % acceptance region of the
binomial count of a correct 95 % interval (2.576·√(0.95·0.05/500) = 2.51 %): a calibrated
method fails one quantity with probability 1 %. A band's coverage is pooled over its 12 (C_D
18) points: the points of one data set are positively correlated, so the pooled estimate is no
noisier than one point's, and the binomial bound of 500 is conservative for it.
"""

from __future__ import annotations

import json
import logging
import math
import os
import sys
import time
from pathlib import Path

import numpy as np
import pytest
from scipy import stats

from tvcaero.aero.models import informative, resolve
from tvcaero.example.table2 import TABLE2, TABLE2_MRE_PERCENT
from tvcaero.fit import projection
from tvcaero.fit.fitting import evaluate, fit_coefficient, leave_one_out_pit
from tvcaero.fit.uncertainty import Prediction, band, prediction_band

ALPHA = np.repeat([0.0, 2.5, 5.0], 6)
MACH = np.tile([0.2, 0.3, 0.4, 0.5, 0.6, 0.7], 3)
SIGMA = {name: mre / 100 * math.sqrt(math.pi / 2) for name, mre in TABLE2_MRE_PERCENT.items()}
SEED = 21
SIMULATIONS = 500
#: The simulations of C_L and both C_M re-run in CI (all of them with
#: TVCAERO_COVERAGE_SIMULATIONS=500): each costs about 0.5 (C_L) and 2 (each C_M) CPU seconds
#: (the file's cpu_seconds_per_simulation), so the full 500 of the three take about 35 CPU
#: minutes.
CHECKED = int(os.environ.get("TVCAERO_COVERAGE_SIMULATIONS", "20"))
FILE = Path(__file__).parent / "data" / "coverage.json"
NAMES = ("CL", "CD", "CM")
#: The C_M the example publishes (fits/coefficients.json, chosen by the selection rule): Eq 6
#: with the Kármán–Tsien denominator, its B at the bound 0; its fitted values (rounded to five
#: digits) are the truth of its simulations.
KT_TRUTH = {"A": 0.074622, "B": 0.0, "C": 0.00030, "D": 0.028514}
#: What is simulated: per key of the file, the coefficient, its candidate and the truth.
SIMULATED = {
    **{name: (name, "paper", TABLE2[name]) for name in NAMES},
    "CM_karman_tsien": ("CM", "karman_tsien", KT_TRUTH),
}
KEYS = tuple(SIMULATED)
TRUTH = (
    "paper Eqs 3, 4, 6 with Table 2, and the published Karman-Tsien C_M (CM_karman_tsien, its "
    "rounded fit); relative Gaussian errors of sigma = MRE*sqrt(pi/2), Table 2's MRE"
)


def simulate(key: str, index: int) -> dict:
    """Simulation `index` of `key` of :data:`SIMULATED` (module docstring): per parameter
    whether its interval covers the truth, per informative case whether each band covers, the
    PIT of one left-out case, and whether every refit converged."""
    name, model, true = SIMULATED[key]
    spec = resolve(name, model)
    truth = evaluate(spec, true, ALPHA, MACH) + 0.0 * ALPHA
    errors = np.random.default_rng([SEED, index]).standard_normal((2, ALPHA.size))
    data, new = truth * (1.0 + SIGMA[name] * errors)
    fit = fit_coefficient(name, ALPHA, MACH, data, model=model)
    acting = informative(spec, ALPHA)
    points = {"alpha": ALPHA[acting], "mach": MACH[acting]}
    independent = {k: points[k] for k in spec.independent}
    t_95 = float(stats.t.ppf(0.975, fit.scatter_dof))
    prediction = Prediction(fit.relative_scatter, fit.scatter_dof, t_95, 0.0, 5.0, 0.2, 0.7)
    sets = fit.ensemble.values
    low, high = band(spec, sets, fit.values, independent, t_95)
    p_low, p_high = prediction_band(spec, sets, fit.values, points, prediction)
    inside = [
        (lo is None or lo <= true[p]) and (hi is None or true[p] <= hi)
        for p, (lo, hi) in fit.interval_95.items()
    ]
    case = np.flatnonzero(acting)[index % int(acting.sum())]
    (pit,) = leave_one_out_pit(name, ALPHA, MACH, data, model, cases=[case])
    return {
        "intervals": [int(v) for v in inside],
        "confidence": [int(v) for v in (low <= truth[acting]) & (truth[acting] <= high)],
        "prediction": [int(v) for v in (p_low <= new[acting]) & (new[acting] <= p_high)],
        "pit": round(float(pit), 6),
        "converged": int(
            fit.convergence.not_converged == 0
            and fit.convergence.largest_gap <= projection.GAP_TOLERANCE
        ),
    }


def _spec(key: str):
    name, model, _ = SIMULATED[key]
    return resolve(name, model)


def summary(runs: list[dict], key: str) -> dict:
    """The coverages [%] of a coefficient's simulations, and the PIT's Kolmogorov–Smirnov test."""
    intervals = np.array([r["intervals"] for r in runs]).mean(axis=0)
    pit = np.array([r["pit"] for r in runs])
    return {
        "intervals": dict(
            zip(_spec(key).parameters, (100 * intervals).round(1).tolist(), strict=True)
        ),
        "confidence": round(100 * float(np.mean([r["confidence"] for r in runs])), 1),
        "prediction": round(100 * float(np.mean([r["prediction"] for r in runs])), 1),
        "pit_central_95": round(100 * float(np.mean((pit >= 0.025) & (pit <= 0.975))), 1),
        "pit_ks_pvalue": round(float(stats.kstest(pit, "uniform").pvalue), 3),
        "converged": int(sum(r["converged"] for r in runs)),
    }


def tolerance(count: int) -> float:
    """The allowed distance of a measured coverage from 95 %: the two-sided 99 % acceptance
    region of the binomial count of a correct 95 % interval over `count` data sets,
    2.576·√(0.95·0.05/count), which is 2.51 % for 500 (the issue's 95 ± 2.5 %)."""
    return 2.576 * math.sqrt(0.95 * 0.05 / count)


def coverage_table(recorded: dict) -> str:
    """The Markdown table of docs/uncertainty.md: the measured coverages [%] of the file."""
    lines = [
        "| coefficient | data sets | parameters' interval_95 | confidence band | prediction band "
        "| LOO PIT in [0.025, 0.975] | PIT KS p |",
        "| --- | ---: | --- | ---: | ---: | ---: | ---: |",
    ]
    for key in KEYS:
        block = recorded["coefficients"][key]
        s = block["summary"]
        intervals = ", ".join(f"{p} {v:.1f}" for p, v in s["intervals"].items())
        lines.append(
            f"| {key} | {len(block['runs'])} | {intervals} | {s['confidence']:.1f} | "
            f"{s['prediction']:.1f} | {s['pit_central_95']:.1f} | {s['pit_ks_pvalue']:.3f} |"
        )
    return "\n".join(lines)


@pytest.fixture(scope="module")
def recorded() -> dict:
    return json.loads(FILE.read_text())


def _flags(runs: list[dict]) -> np.ndarray:
    keys = ("intervals", "confidence", "prediction")
    return np.concatenate([np.concatenate([*(r[k] for k in keys), [r["converged"]]]) for r in runs])


@pytest.mark.parametrize("name", KEYS)
def test_the_recorded_simulations_are_reproduced(recorded, name):
    """The file's first CHECKED simulations of each coefficient (C_D: all, a second), re-run,
    give its indicators (at most 2 % of them flipped: a borderline case may move with the
    library versions) and its PITs: most (the median difference) within 1e-4, every one within
    0.05. A C_M Eq 6 leave-one-out refit can end elsewhere along its nearly flat A-B-D valley
    with other library versions: 3 of the first 20 PITs moved by up to 0.028 from NumPy
    2.4/SciPy 1.17 (Python 3.11) to NumPy 2.5/SciPy 1.18 (Python 3.13); 0.05 is below the
    KS test's 1 % critical distance for 500 values (0.073), and a change of the method moves
    them all."""
    block = recorded["coefficients"][name]
    count = len(block["runs"]) if name == "CD" else min(CHECKED, len(block["runs"]))
    runs = [simulate(name, i) for i in block["indices"][:count]]
    kept = block["runs"][:count]
    ours, theirs = _flags(runs), _flags(kept)
    assert np.count_nonzero(ours != theirs) <= max(1, 0.02 * ours.size)
    moved = np.abs(np.array([r["pit"] for r in runs]) - np.array([r["pit"] for r in kept]))
    assert np.median(moved) <= 1e-4 and moved.max() <= 0.05, moved


@pytest.mark.parametrize("name", KEYS)
def test_the_summary_is_that_of_the_runs(recorded, name):
    block = recorded["coefficients"][name]
    assert len(block["runs"]) == len(block["indices"]) == len(set(block["indices"]))
    assert summary(block["runs"], name) == block["summary"]


@pytest.mark.parametrize(("name", "parameter"), [(k, p) for k in KEYS for p in _spec(k).parameters])
def test_95_percent_intervals_cover_95_percent(recorded, name, parameter):
    """Every parameter's interval_95, the published Kármán–Tsien C_M's among them, whose truth
    is at the bound B = 0 (its thresholds are calibrated for the bound: docs/uncertainty.md;
    the F-test's covered its A, B, D 89.0, 98.0, 90.8 %)."""
    block = recorded["coefficients"][name]
    coverage = block["summary"]["intervals"][parameter] / 100
    assert abs(coverage - 0.95) <= tolerance(len(block["runs"])), (name, parameter, coverage)


@pytest.mark.parametrize(
    ("name", "kind"), [(n, k) for n in KEYS for k in ("confidence", "prediction")]
)
def test_95_percent_bands_cover_95_percent(recorded, name, kind):
    block = recorded["coefficients"][name]
    coverage = block["summary"][kind] / 100
    assert abs(coverage - 0.95) <= tolerance(len(block["runs"])), (name, kind, coverage)


@pytest.mark.parametrize("name", KEYS)
def test_leave_one_out_pit_is_uniform(recorded, name):
    """The independent PITs (one per data set): a Kolmogorov–Smirnov test against the uniform
    does not reject at 1 %, and their central 95 % (PIT in [0.025, 0.975], the leave-one-out
    prediction band) holds 95 % within the binomial tolerance."""
    block = recorded["coefficients"][name]
    assert block["summary"]["pit_ks_pvalue"] > 0.01
    coverage = block["summary"]["pit_central_95"] / 100
    assert abs(coverage - 0.95) <= tolerance(len(block["runs"]))


def test_every_full_fit_converged(recorded):
    """Every full fit of the file (C_M's among them, on clean data like the example's): no
    FitError (it would have stopped the run) and every refit within 1e-8 of its optimum."""
    for key in KEYS:
        block = recorded["coefficients"][key]
        assert block["summary"]["converged"] == len(block["runs"])


def test_the_docs_quote_the_measured_coverage(recorded):
    """docs/uncertainty.md's coverage table is the one :func:`coverage_table` makes of the file,
    and the README's coverage sentence quotes its range."""
    from conftest import ROOT

    assert coverage_table(recorded) in (ROOT / "docs/uncertainty.md").read_text()
    assert readme_sentence(recorded) in " ".join((ROOT / "README.md").read_text().split())


def example_pit_table() -> str:
    """The leave-one-out PIT of the bundled example's cases (fits/cases.csv) under the published
    models (fits/coefficients.json): per coefficient the number of cases, the range of the PIT,
    how many fall outside the central 95 %, and the Kolmogorov–Smirnov p-value against the
    uniform (a check of the real fit, on 12–18 values: weak, and the example's data are built
    to give Table 2, not drawn at random)."""
    import pandas as pd

    from conftest import ROOT

    cases = pd.read_csv(ROOT / "fits/cases.csv")
    document = json.loads((ROOT / "fits/coefficients.json").read_text())
    lines = [
        "| coefficient | model | cases | PIT range | outside [0.025, 0.975] | KS p |",
        "| --- | --- | ---: | --- | ---: | ---: |",
    ]
    for name in NAMES:
        model = document["coefficients"][name]["model"]
        pit = leave_one_out_pit(name, cases["alpha_deg"], cases["mach"], cases[name], model)
        outside = int(np.count_nonzero((pit < 0.025) | (pit > 0.975)))
        lines.append(
            f"| {name} | {model} | {pit.size} | {pit.min():.2f}–{pit.max():.2f} | {outside} | "
            f"{stats.kstest(pit, 'uniform').pvalue:.2f} |"
        )
    return "\n".join(lines)


def test_the_docs_quote_the_example_pit():
    """docs/uncertainty.md's table of the example's leave-one-out PIT is what the published fits
    give (:func:`example_pit_table`)."""
    from conftest import ROOT

    assert example_pit_table() in (ROOT / "docs/uncertainty.md").read_text()


def cost_sentence(recorded: dict) -> str:
    """docs/uncertainty.md's sentence on what the simulations cost (from the file)."""
    cost = {k: recorded["coefficients"][k]["cpu_seconds_per_simulation"] for k in KEYS}
    return (
        f"Measured cost (CPU seconds per data set, with its leave-one-out PIT, on the "
        f"development machine): C_L {cost['CL']:.3f}, C_D {cost['CD']:.3f}, C_M "
        f"{cost['CM']:.3f}, C_M Kármán–Tsien {cost['CM_karman_tsien']:.3f}. CI re-runs the "
        f"first {CHECKED} data sets of C_L and both C_M and all of C_D, and checks them against "
        "the file (`TVCAERO_COVERAGE_SIMULATIONS` sets how many; `python tests/test_coverage.py "
        "[KEY ...]` rewrites it)."
    )


def ensemble_sentence(document: dict) -> str:
    """docs/uncertainty.md's comparison of the ensemble's 2.5–97.5 percentiles with the profile
    intervals on the example, from fits/coefficients.json."""
    parts = []
    for name, parameters in (("CL", "AB"), ("CD", "A"), ("CM", "A")):
        block = document["coefficients"][name]
        rows = np.asarray(block["ensemble"]["values"], float)
        texts = []
        for p in parameters:
            column = rows[:, block["ensemble"]["parameters"].index(p)]
            low, high = np.percentile(column, [2.5, 97.5])
            a, b = block["parameters"][p]["interval_95"]
            texts.append(f"{p} [{low:.4g}, {high:.4g}] against [{a:.4g}, {b:.4g}]")
        parts.append(f"{name[0]}_{name[1]} " + ", ".join(texts))
    return "; ".join(parts) + "."


def test_the_docs_quote_the_ensemble_and_the_intervals(recorded):
    """docs/uncertainty.md's numbers on the ensemble against the intervals and on the cost are
    the committed files' (:func:`ensemble_sentence`, :func:`cost_sentence`)."""
    from conftest import ROOT, committed_bytes

    text = " ".join((ROOT / "docs/uncertainty.md").read_text().split())
    document = json.loads(committed_bytes("fits/coefficients.json"))
    assert ensemble_sentence(document) in text
    assert cost_sentence(recorded) in text


def readme_sentence(recorded: dict) -> str:
    """The README's sentence on the measured coverage (the range over coefficients and kinds)."""
    values = [
        v
        for block in recorded["coefficients"].values()
        for v in (*block["summary"]["intervals"].values(), block["summary"]["confidence"],
                  block["summary"]["prediction"])
    ]  # fmt: skip
    counts = sorted({len(b["runs"]) for b in recorded["coefficients"].values()})
    return (
        f"re-simulated from Table 2 and from the published Kármán–Tsien C_M "
        f"({'–'.join(map(str, counts))} data sets per fit), the 95 % intervals and bands cover "
        f"{min(values):.1f}–{max(values):.1f} %"
    )


def main() -> None:
    """Write tests/data/coverage.json: SIMULATIONS data sets of each key of :data:`SIMULATED`
    named on the command line (default all), in one process."""
    logging.getLogger("tvcaero").setLevel(logging.ERROR)
    for name in sys.argv[1:] or KEYS:
        start = time.process_time()
        runs = [simulate(name, i) for i in range(SIMULATIONS)]
        record(name, list(range(SIMULATIONS)), runs, time.process_time() - start)


def record(name: str, indices: list[int], runs: list[dict], cpu_seconds: float) -> None:
    """Put the `runs` of simulations `indices` of key `name` into tests/data/coverage.json."""
    document = json.loads(FILE.read_text()) if FILE.exists() else {"coefficients": {}}
    document |= {"seed": SEED, "truth": TRUTH}
    coefficient, model, truth = SIMULATED[name]
    document["coefficients"][name] = {
        "model": model,
        "truth": truth,
        "sigma": SIGMA[coefficient],
        "cpu_seconds_per_simulation": round(cpu_seconds / len(runs), 3),
        "summary": summary(runs, name),
        "indices": indices,
        "runs": runs,
    }
    FILE.write_text(json.dumps(document, separators=(",", ":")) + "\n")
    print(name, document["coefficients"][name]["summary"], flush=True)


if __name__ == "__main__":
    main()

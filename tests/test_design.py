"""tvcaero.design (issue 24): the envelope, the expected-error criterion against a simulation,
the suggestions' bookkeeping, and the known-truth loop against the paper's 18-case grid."""

from __future__ import annotations

import json
import logging
from pathlib import Path

import numpy as np
import pytest

from conftest import ROOT
from tvcaero.design import loop
from tvcaero.design.envelope import (
    envelope_csv,
    from_box,
    from_trace,
    read_envelope,
    write_envelope,
)
from tvcaero.design.suggest import (
    Candidate,
    DesignSettings,
    Region,
    _expected_errors,
    _Load,
    _Points,
    envelope_weights,
    fit_candidates,
    suggest,
)
from tvcaero.errors import ConfigError
from tvcaero.fit.fitting import fit_coefficient, jacobian

FLIGHT = ROOT / "tests" / "data" / "design" / "crosswind_envelope.csv"


def test_trace_weights_by_time_and_dynamic_pressure():
    # four steps of 0.1 s; the first unpowered, the last below the Mach floor
    time = np.array([0.0, 0.1, 0.2, 0.3, 0.4, 0.5])
    alpha = np.array([30.0, 1.1, 1.2, 3.1, 3.2, 2.0])
    mach = np.array([0.01, 0.52, 0.53, 0.62, 0.63, 0.05])
    q = np.array([1.0, 100.0, 300.0, 200.0, 200.0, 10.0])
    thrust = np.array([0.0, 1000.0, 1000.0, 900.0, 800.0, 700.0])
    by_time = from_trace(time, alpha, mach, q, thrust, "time", bins=(1.0, 0.1))
    # two cells, (1.1, 1.2) at M 0.5x and (3.1, 3.2) at M 0.6x, 2 steps of 0.1 s each
    np.testing.assert_allclose(by_time.weight, [0.5, 0.5])
    np.testing.assert_allclose(by_time.alpha_deg, [1.15, 3.15])
    by_q = from_trace(time, alpha, mach, q, thrust, "dynamic_pressure", bins=(1.0, 0.1))
    np.testing.assert_allclose(by_q.weight, [400 / 800, 400 / 800])
    np.testing.assert_allclose(by_q.alpha_deg, [(1.1 * 100 + 1.2 * 300) / 400, 3.15])
    assert by_q.fraction_near(1.2, 0.53, (0.1, 0.02)) == pytest.approx(0.5)


def test_envelope_file_round_trip_and_bad_row(tmp_path):
    box = from_box((0.0, 4.0), (0.2, 0.6), points=3)
    assert box.weight.sum() == pytest.approx(1.0) and len(box.weight) == 9
    write_envelope(box, tmp_path / "e.csv")
    back = read_envelope(tmp_path / "e.csv")
    np.testing.assert_allclose(back.alpha_deg, box.alpha_deg)
    np.testing.assert_allclose(back.weight, box.weight)
    text = envelope_csv(box).splitlines()
    text[4] = "1.0,oops,0.1"
    (tmp_path / "bad.csv").write_text("\n".join(text))
    with pytest.raises(ConfigError, match=r"bad\.csv:5: expected alpha_deg,mach,weight"):
        read_envelope(tmp_path / "bad.csv")


def test_committed_envelope_is_the_flight():
    flown = read_envelope(FLIGHT)
    assert "crosswind" in flown.source
    # the crosswind flight: most of the dynamic pressure at small alpha, a tail to 16 deg
    assert flown.alpha_deg.max() == pytest.approx(16.3, abs=0.1)
    assert flown.weight[flown.alpha_deg > 5].sum() < 0.01


def _linear_load(seed: int):
    """A C_D-like load linear in its parameters (paper Eq 4) on six cases, its points."""
    rng = np.random.default_rng(seed)
    alpha = np.array([1.0, 2.0, 3.0, 4.0, 5.0, 2.5])
    mach = np.array([0.3, 0.4, 0.5, 0.6, 0.3, 0.7])
    data = 0.02 * alpha + 0.14 + 0.001 * rng.standard_normal(6)
    fit = fit_coefficient("CD", alpha, mach, data, uncertain=False)
    envelope = from_box((0.0, 6.0), (0.2, 0.7), points=5)
    ca = np.array([0.5, 6.0, 9.0])
    cm = np.array([0.5, 0.5, 0.8])
    points = _Points(
        np.concatenate([alpha, envelope.alpha_deg, ca]),
        np.concatenate([mach, envelope.mach, cm]),
        6,
        len(envelope.weight),
        envelope.weight,
    )
    mean = fit.predict(points.alpha, points.mach) + 0.0 * points.alpha
    load = _Load(
        "CD", (Candidate("paper", fit, 1.0),), (mean,), mean, 0.05 * np.abs(mean),
        0.01 * np.abs(mean), float(envelope.weight @ mean[points.block("E")] ** 2),
    )  # fmt: skip
    return load, points, fit


def _simulated_error(load, points, fit, rows, rng, weights=None) -> float:
    """The envelope-weighted squared error of least squares (weighted by `weights`, or not)
    refitted to 20000 simulated truths at the cases `rows`: discrepancy drawn from the
    Gaussian process (correlation lengths 2 deg and 0.15 Mach), the cases' scatter added,
    the linear model refitted by numpy's lstsq; in units of the load's scale."""
    e = points.block("E")
    every = np.r_[rows, np.arange(e.start, e.stop)]
    a, m, sd = points.alpha[every], points.mach[every], load.discrepancy_sd[every]
    k = np.outer(sd, sd) * np.exp(
        -0.5 * (((a[:, None] - a) / 2.0) ** 2 + ((m[:, None] - m) / 0.15) ** 2)
    )
    draws = rng.multivariate_normal(np.zeros(len(every)), k, 20000, method="cholesky")
    n = len(rows)
    noise = load.scatter_sd[rows] * rng.standard_normal((20000, n))
    j = jacobian(fit.spec, fit.values, fit.spec.parameters, a, m)
    root = np.ones(n) if weights is None else np.sqrt(weights)
    shift = np.linalg.lstsq(j[:n] * root[:, None], root[:, None] * (draws[:, :n] + noise).T,
                            rcond=None)[0]  # fmt: skip
    miss = (j[n:] @ shift).T - draws[:, n:]
    return float(np.mean(miss**2 @ points.weight)) / load.scale


def test_expected_error_matches_a_simulation_of_the_fit():
    """e(x) of the module docstring against least squares refitted to simulated truths:
    discrepancy drawn from the Gaussian process, scatter added, the linear model refitted by
    numpy's lstsq, its squared error at the envelope averaged over 20000 draws."""
    settings = DesignSettings()
    load, points, fit = _linear_load(0)
    closed = _expected_errors(load, points, [], settings)  # per candidate, last: none added
    rng = np.random.default_rng(1)
    for extra in (None, 1):  # the cases as run; and with the candidate at alpha 6 added
        rows = np.arange(6) if extra is None else np.r_[np.arange(6), points.block("C").start
                                                        + extra]  # fmt: skip
        simulated = _simulated_error(load, points, fit, rows, rng)
        expected = closed[-1] if extra is None else closed[extra]
        assert expected == pytest.approx(simulated, rel=0.03)


def test_expected_error_of_the_envelope_weighted_fit_matches_a_simulation():
    """fit_weighting envelope: e(x) against weighted least squares refitted to simulated
    truths, with the weights computed separately by envelope_weights (the nearest-case shares
    of the cases, and of the cases with the candidate at alpha 6 or 9 added)."""
    settings = DesignSettings(fit_weighting="envelope")
    load, points, fit = _linear_load(0)
    closed = _expected_errors(load, points, [], settings)
    flown = from_box((0.0, 6.0), (0.2, 0.7), points=5)
    rng = np.random.default_rng(2)
    for extra in (None, 1, 2):
        rows = np.arange(6) if extra is None else np.r_[np.arange(6), points.block("C").start
                                                        + extra]  # fmt: skip
        weights = envelope_weights(points.alpha[rows], points.mach[rows], np.ones(len(rows),
                                   bool), flown, settings.correlation)  # fmt: skip
        assert weights.sum() == pytest.approx(1.0) and weights.min() > 0
        simulated = _simulated_error(load, points, fit, rows, rng, weights)
        expected = closed[-1] if extra is None else closed[extra]
        assert expected == pytest.approx(simulated, rel=0.03)
    unweighted = _expected_errors(load, points, [], DesignSettings())
    assert not np.allclose(closed, unweighted)


def test_envelope_weights_by_hand():
    """Three envelope points, weights 0.5, 0.3, 0.2; cases at alpha 0 (unusable: an odd
    model's), 1 and 4 deg at Mach 0.5: the points at alpha 0.5 and 2 are nearer the 1 deg
    case, the one at 3.5 deg the 4 deg case; 5 % is spread over the two usable cases."""
    from tvcaero.design.envelope import Envelope

    flown = Envelope(np.array([0.5, 2.0, 3.5]), np.full(3, 0.5), np.array([0.5, 0.3, 0.2]), "")
    alpha, mach = np.array([0.0, 1.0, 4.0]), np.full(3, 0.5)
    weights = envelope_weights(alpha, mach, alpha != 0, flown, (2.0, 0.15))
    np.testing.assert_allclose(weights, [0.0, 0.95 * 0.8 + 0.025, 0.95 * 0.2 + 0.025])


@pytest.fixture(scope="module")
def quiet():
    logging.getLogger("tvcaero").setLevel(logging.ERROR)
    yield
    logging.getLogger("tvcaero").setLevel(logging.NOTSET)


def test_suggestions_say_why_and_skip_cases_run(quiet):
    truth = loop.nonlinear_truth()
    cases = loop.grid_cases(truth, np.random.default_rng(3))
    flown = read_envelope(FLIGHT)
    # the grid's alpha 2.5 and 5 are run: of alpha 2.5, 5, 7.5 at M 0.2 only 7.5 is left
    region = Region(alpha_deg=(2.5, 7.5), mach=(0.2, 0.2), alpha_step_deg=2.5, mach_step=0.1)
    design = suggest(cases, flown, region, 1)
    (only,) = design.suggestions
    assert (only.alpha_deg, only.mach) == (7.5, 0.2)
    near = (np.abs(flown.alpha_deg - 7.5) <= 1.0) & (np.abs(flown.mach - 0.2) <= 0.05)
    assert only.flight_fraction_near == pytest.approx(flown.weight[near].sum())
    assert only.error_removed_percent > 0
    assert sum(h**2 for h in design.half_width_after_percent) < sum(
        h**2 for h in design.half_width_percent
    )
    assert {key for _, key, _ in only.discriminates} <= {"paper", "karman_tsien", "laitone"}
    with pytest.raises(ConfigError, match="1 feasible candidates not run yet"):
        suggest(cases, flown, region, 2)


def test_model_average_weights_sum_to_one(quiet):
    truth = loop.nonlinear_truth()
    cases = loop.grid_cases(truth, np.random.default_rng(0))
    for load in ("CL", "CM"):
        weights = [c.weight for c in fit_candidates(load, cases)]
        assert sum(weights) == pytest.approx(1.0)


def test_known_truth_reaches_the_grid_with_at_most_nine_cases(quiet):
    """The issue's criterion: from a 6-case seed, the suggested sequence's envelope-weighted
    error (mean over 20 seeds) reaches the paper's 18-case grid's with at most 9 cases."""
    curves = loop.run(loop.nonlinear_truth(), read_envelope(FLIGHT), Region(), seeds=20,
                      budget=9, with_random=False)  # fmt: skip
    suggested = curves.suggested.mean(axis=0)
    assert min(suggested) <= curves.grid.mean()


def test_known_truth_envelope_weighted_design_is_twice_as_accurate_as_the_grid(quiet):
    """fit_weighting envelope, 4 seeds: at 18 cases the suggested sequence's error (its fits
    weighted as it was designed for) is at most half the paper's grid's with the paper's
    unweighted fit, and the grid gains nothing from the same weighting (bench_design: 20)."""
    settings = DesignSettings(fit_weighting="envelope")
    curves = loop.run(loop.nonlinear_truth(), read_envelope(FLIGHT), Region(), seeds=4,
                      settings=settings, with_random=False)  # fmt: skip
    assert curves.suggested.mean(axis=0)[-1] <= 0.5 * curves.grid.mean()
    assert curves.grid_same_fit.mean() > curves.grid.mean()


def test_suggest_command_writes_the_cases_and_report(tmp_path, quiet):
    from tvcaero.cli import main

    write_envelope(from_box((0.0, 6.0), (0.3, 0.6), points=4), tmp_path / "envelope.csv")
    cases = ROOT / "fits" / "cases.csv"
    assert main(["suggest", "--n", "2", "--config", "", "--cases", str(cases), "--envelope",
                 str(tmp_path / "envelope.csv"), "--output", str(tmp_path)]) == 0  # fmt: skip
    rows = (tmp_path / "suggested.csv").read_text().splitlines()
    assert rows[0].startswith("case,alpha_deg,mach,error_removed_percent")
    assert len(rows) == 3
    assert (
        "**Continue**" in (tmp_path / "suggested.md").read_text()
        or "**Stop**" in (tmp_path / "suggested.md").read_text()
    )
    assert (tmp_path / "envelope.png").stat().st_size > 0


def test_a_reversed_feasible_range_names_its_file_and_line(tmp_path):
    from tvcaero.design.command import design_config

    text = (ROOT / "config.yaml").read_text()
    text = text.replace("    alpha_deg: [0.5, 15]       # at most", "    alpha_deg: [10, 5]  #")
    (tmp_path / "config.yaml").write_text(text)
    line = 1 + next(i for i, t in enumerate(text.splitlines()) if "[10, 5]" in t)
    with pytest.raises(
        ConfigError, match=rf"config\.yaml, line {line}: design.feasible.alpha_deg.*not a range"
    ):
        design_config(str(tmp_path / "config.yaml"))


def test_openfoam_cases_of_a_suggestion_are_the_run_matrix_dictionaries(tmp_path, monkeypatch):
    """A suggestion at a point of the Basic Finner's matrix (alpha 5, Mach 0.4) gets the
    dictionaries the matrix's case was run with (committed beside its solver output)."""
    from tvcaero.design.command import openfoam_cases
    from tvcaero.design.suggest import Design, Suggestion

    finner = ROOT / "examples" / "basic_finner"
    monkeypatch.chdir(finner)
    design = Design((Suggestion(5.0, 0.4, 1.0, 0.1, ()),), ("CL",), (1.0,), (1.0,), 2.0,
                    ("paper",), ("laitone",))  # fmt: skip
    (folder,) = openfoam_cases("config.yaml", design, tmp_path)
    written = sorted(p.relative_to(folder) for p in Path(folder).rglob("*") if p.is_file())
    assert written
    for path in written:
        committed = finner / "openfoam" / "alpha5_mach0.4" / path
        assert (Path(folder) / path).read_text() == committed.read_text(), path


def test_accepted_suggestions_join_the_matrix_with_the_dictionaries_suggest_wrote(
    tmp_path, monkeypatch
):
    """The lines tvcaero suggest prints (accept_lines), pasted into the Basic Finner's cfd
    block in place of its points, make the suggestions cases of the run matrix, after the
    product's 21, in the example's openfoam/ folder, with exactly the dictionaries suggest
    wrote for them; and the committed refit's manifest lists every case the config plans."""
    import yaml

    from tvcaero.cfd.case import Setup, case_files, manifest_text, plan
    from tvcaero.design.command import accept_lines, openfoam_cases
    from tvcaero.design.suggest import Design, Suggestion
    from tvcaero.settings.config import load_settings
    from tvcaero.settings.configfile import read_config

    finner = ROOT / "examples" / "basic_finner"
    monkeypatch.chdir(finner)
    design = Design((Suggestion(7.0, 0.25, 1.0, 0.1, ()), Suggestion(6.5, 0.5, 1.0, 0.1, ())),
                    ("CL",), (1.0,), (1.0,), 2.0, ("paper",), ("laitone",))  # fmt: skip
    folders = openfoam_cases("config.yaml", design, tmp_path)
    config = read_config("config.yaml")[0]
    config["cfd"]["points"] = yaml.safe_load("\n".join(accept_lines(design)))["points"]
    setup = Setup.of(load_settings(config))
    added = plan(setup)[21:]
    assert [(c.alpha_deg, c.mach, c.folder) for c in added] == [
        (7.0, 0.25, "openfoam/alpha7_mach0.25"),
        (6.5, 0.5, "openfoam/alpha6.5_mach0.5"),
    ]
    for case, folder in zip(added, folders, strict=True):
        for path, text in case_files(case, setup).items():
            assert (Path(folder) / path).read_text() == text, path
    committed = Setup.of(load_settings(read_config("config.yaml")[0]))
    assert (finner / "cases.csv").read_text() == manifest_text(committed)


def test_basic_finner_readme_states_what_the_refit_changed():
    """examples/basic_finner/README.md's refit tables are the committed files': the 21-case fit
    (design/before/coefficients.json) and the 24-case fit (fits/coefficients.json) at the
    three suggested cases against their CFD (fits/cases.csv), with the 21-case fit's 95 %
    prediction half-width, and both fits' parameters with their 95 % intervals; and the
    half-widths it quotes are the two suggest reports'."""
    import csv
    import re
    import warnings

    from tvcaero.model.evaluator import AeroModel

    finner = ROOT / "examples" / "basic_finner"
    readme = (finner / "README.md").read_text()
    with warnings.catch_warnings():
        warnings.simplefilter("ignore")  # the 21-case fit beyond its fitted alpha
        before = AeroModel.from_json(finner / "design/before/coefficients.json")
        after = AeroModel.from_json(finner / "fits/coefficients.json")
        added = [r for r in csv.DictReader((finner / "fits/cases.csv").open())
                 if float(r["alpha_deg"]) > 5]  # fmt: skip
        assert len(added) == 3
        for r in added:
            a, m = float(r["alpha_deg"]), float(r["mach"])
            old, new = before.coefficients(alpha_deg=a, mach=m), after.coefficients(a, m)
            half = before.prediction_half_width(a, m)
            for k in ("CL", "CM", "CD"):
                y, fo, fn = float(r[k]), float(old[k]), float(new[k])
                row = (f"| {a:g} | {m:g} | {k} | {y:.4f} | {fo:.4f} | {100 * (fo - y) / y:+.1f} "
                       f"| {100 * float(half[k]) / abs(fo):.1f} | {fn:.4f} | "
                       f"{100 * (fn - y) / y:+.1f} |")  # fmt: skip
                assert row in readme, row

    def bound(x):
        return "open" if x is None else f"{x:.4g}"

    def parameters(path):
        fits = json.loads(path.read_text())["coefficients"]
        return {(k, p): f"{v['value']:.4g} [{bound(v['interval_95'][0])}, "
                f"{bound(v['interval_95'][1])}]" for k in ("CL", "CM", "CD")
                for p, v in fits[k]["parameters"].items()}  # fmt: skip

    old, new = (parameters(finner / f) for f in ("design/before/coefficients.json",
                                                   "fits/coefficients.json"))  # fmt: skip
    for key in old:
        assert f"| {key[0]} | {key[1]} | {old[key]} | {new[key]} |" in readme, key
    widths = []
    for report in ("design/before/suggested.md", "design/suggested.md"):
        text = (finner / report).read_text()
        widths.append([re.search(rf"^\| {load} \|.*\| ([\d.]+) \| ([\d.]+) \|$", text, re.M)
                       .groups() for load in ("CL", "CM")])  # fmt: skip
    (cl0, cl1), (cm0, cm1) = widths[0]
    (cl2, cl3), (cm2, cm3) = widths[1]
    flat = " ".join(readme.split())
    assert f"{cl0} / {cm0} % with 21 cases" in flat and f"{cl1} / {cm1} % after the three" in flat
    assert f"the refit gives {cl2} / {cm2} %" in flat and f"half-widths of {cl3} / {cm3} %" in flat


def test_design_page_quotes_the_recorded_known_truth_curves():
    """The design page's sentences on the known-truth loop quote bench/results/bench_design.json
    (written by `python -m bench.bench_design`, whose table the page renders): the count that
    reaches the grid, the ratio at 18 cases, the per-seed spread and random's error at 18."""
    values = json.loads((ROOT / "bench/results/bench_design.json").read_text())["values"]
    page = " ".join((ROOT / "docs/design.md").read_text().split())
    assert values["counts"][-1] == 18
    for sentence in (
        f"reaches the grid's 18-case error with {values['reach']} cases",
        f"{values['grid'] / values['suggested'][-1]:.2f}× more accurate than the grid",
        f"per-seed spread {100 * values['spread_at_18']:.2f} %",
        f"({100 * values['random'][-1]:.2f} % at 18)",
    ):
        assert sentence in page, sentence
    weighted = values["envelope"]
    assert weighted["grid"] == values["grid"]  # the same grid cases, the paper's fit
    for sentence in (
        f"reaches the paper's grid with {weighted['reach']} cases",
        f"{100 * weighted['suggested'][-1]:.2f} % at 18 cases, "
        f"{weighted['grid'] / weighted['suggested'][-1]:.2f}× more accurate than the grid",
        f"per-seed spread {100 * weighted['spread_at_18']:.2f} %",
        f"the grid fitted the same way is worse, {100 * weighted['grid_same_fit']:.2f} %",
        f"random cases {100 * weighted['random'][-1]:.2f} % at 18",
    ):
        assert sentence in page, sentence


def _montecarlo_config(tmp_path, runs: Path, flights: str = "2") -> Path:
    """config.yaml with the Monte Carlo's envelope: `flights` rows of `runs`."""
    text = (ROOT / "config.yaml").read_text()
    for old, new in (
        ("    source: flight ", "    source: montecarlo "),
        ("    flights: 5 ", f"    flights: {flights} "),
        ("    runs: fits/montecarlo/runs.csv ", f"    runs: {runs} "),
    ):
        assert text.count(old) == 1, old
        text = text.replace(old, new)
    (tmp_path / "config.yaml").write_text(text)
    return tmp_path / "config.yaml"


def test_montecarlo_envelope_config_keys_and_a_missing_runs_file(tmp_path):
    """source: montecarlo reads flights, runs and the Monte Carlo's roughness (config.yaml's
    0.15 ft); flights: 0 is refused naming its line; a missing runs.csv names the file and the
    command that writes it."""
    from tvcaero.design.command import design_config, make_envelope

    missing = tmp_path / "nothing" / "runs.csv"
    config = design_config(str(_montecarlo_config(tmp_path, missing, "3")))
    spec = config.envelope
    assert (spec.source, spec.flights, spec.runs) == ("montecarlo", 3, str(missing))
    assert spec.roughness == pytest.approx(0.15 * 0.3048)
    assert design_config("").envelope.source == "flight"  # the default is unchanged
    with pytest.raises(ConfigError, match=r"nothing/runs\.csv: .*run `snakemake montecarlo`"):
        make_envelope(config, str(ROOT / "fits" / "coefficients.json"), "unused.yaml")
    path = _montecarlo_config(tmp_path, missing, "0")
    line = 1 + next(i for i, t in enumerate(path.read_text().splitlines()) if "flights: 0" in t)
    with pytest.raises(ConfigError, match=rf"line {line}.*design\.envelope\.flights"):
        design_config(str(path))


def test_montecarlo_envelope_pools_the_first_rows_flights(tmp_path, monkeypatch):
    """N = 2: the pooled envelope is the union of the two committed rows' flights, flown here
    directly from the rows (their outcomes the committed ones, to 1e-6, so the traces are
    the Monte Carlo's flights): as many points as the two traces' occupied (0.25 deg, 0.02)
    cells, each flight's points a total weight 1/2, and the q-weighted mean alpha and Mach of
    the pool the average of the two flights' means over their powered steps above Mach 0.1
    (binning keeps weighted means; trapezoid step weights by hand)."""
    pytest.importorskip("jsbsim")
    pytest.importorskip("control")
    from tvcaero.control import montecarlo
    from tvcaero.control.closed_loop import plan
    from tvcaero.design.command import design_config, make_envelope
    from tvcaero.export.vehicle import read_vehicle
    from tvcaero.model.evaluator import AeroModel

    coefficients = ROOT / "fits" / "coefficients.json"
    vehicle = ROOT / "examples" / "data" / "vehicle.yaml"
    runs = ROOT / "fits" / "montecarlo" / "runs.csv"
    pooled = make_envelope(
        design_config(str(_montecarlo_config(tmp_path, runs))), str(coefficients), str(vehicle)
    )
    assert "first 2 Monte Carlo flights" in pooled.source
    records = []
    fly = montecarlo.fly
    monkeypatch.setattr(montecarlo, "fly", lambda s: records.append(fly(s)) or records[-1])
    p = plan(AeroModel.from_json(coefficients), read_vehicle(vehicle), tmp_path, str(coefficients))
    cells, means = [], []
    for row in montecarlo.read_runs(runs)[:2]:
        draws = {k: v for k, v in row.items() if k not in montecarlo.OUTCOMES}
        again = montecarlo.fly_row(p, draws, str(coefficients), 0.15 * 0.3048)
        for key in montecarlo.OUTCOMES:
            assert again[key] == pytest.approx(row[key], rel=1e-6, abs=1e-9), key
        r = records[-1]
        t, q, mach, thrust = r["time"], r["dynamic_pressure"], r["mach"], r["thrust"]
        alpha = np.degrees(r["alpha"])
        dt = np.concatenate([[t[1] - t[0]], (t[2:] - t[:-2]) / 2, [t[-1] - t[-2]]])
        keep = (thrust > 0.05 * thrust.max()) & (mach > 0.1)
        w = dt[keep] * q[keep]
        means.append((w @ alpha[keep] / w.sum(), w @ mach[keep] / w.sum()))
        cells.append(
            {(int(a // 0.25), int(m // 0.02)) for a, m in zip(alpha[keep], mach[keep], strict=True)}
        )
    assert len(records) == 2
    assert len(pooled.weight) == len(cells[0]) + len(cells[1])
    assert pooled.weight.sum() == pytest.approx(1.0, abs=1e-12)
    assert pooled.weight[: len(cells[0])].sum() == pytest.approx(0.5, abs=1e-12)
    assert pooled.weight @ pooled.alpha_deg == pytest.approx(np.mean([m[0] for m in means]))
    assert pooled.weight @ pooled.mach == pytest.approx(np.mean([m[1] for m in means]))

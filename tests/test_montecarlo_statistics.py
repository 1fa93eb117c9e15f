"""The Monte Carlo's statistics and configuration (tvcaero.control.statistics, the montecarlo
section of config.yaml): intervals that cover what they claim in simulations of known truth,
rank correlations against a hand computation, config errors naming the key."""

from __future__ import annotations

import math

import numpy as np
import pytest
from scipy.stats import norm

from tvcaero.control.statistics import (
    percentile_interval,
    rank_correlations,
    within_lower_bound,
)
from tvcaero.errors import ConfigError

pytest.importorskip("jsbsim")  # tvcaero.control.montecarlo imports the flight modules


@pytest.mark.parametrize(("n", "p"), [(100, 0.5), (100, 0.95), (1000, 0.99)])
def test_percentile_interval_covers_95_percent(n, p):
    """2,000 samples of N normal values: [x_(l), x_(u)] contains the true p-quantile in at
    least 95 % of them (less 3 binomial standard errors of the simulation)."""
    ranks = percentile_interval(n, p)
    assert ranks is not None
    low, high = ranks
    truth = norm.ppf(p)
    rng = np.random.default_rng(5)
    trials = 2000
    samples = np.sort(rng.normal(size=(trials, n)), axis=1)
    covered = (samples[:, low - 1] <= truth) & (truth <= samples[:, high - 1])
    assert covered.mean() >= 0.95 - 3 * math.sqrt(0.95 * 0.05 / trials)


def test_percentile_the_sample_cannot_support():
    """The 99th percentile of 100 flights has no upper order statistic to bound it (u > N):
    none is reported rather than the sample's maximum."""
    assert percentile_interval(100, 0.99) is None
    assert percentile_interval(1000, 0.99) is not None


@pytest.mark.parametrize(("n", "p"), [(100, 0.98), (100, 0.9), (1000, 0.995)])
def test_within_lower_bound_covers_95_percent(n, p):
    """The one-sided Clopper–Pearson bound is below the true fraction in at least 95 % of
    5,000 simulated runs."""
    rng = np.random.default_rng(9)
    k = rng.binomial(n, p, size=5000)
    bounds = np.array([within_lower_bound(int(x), n) for x in k])
    assert (bounds <= p).mean() >= 0.95 - 3 * math.sqrt(0.95 * 0.05 / 5000)


def test_zero_failures_in_100_still_allow_3_percent():
    """All 100 within: the bound is 0.05^(1/100) = 0.9705 (the rule of three's 3 %)."""
    assert within_lower_bound(100, 100) == pytest.approx(0.05 ** (1 / 100), rel=1e-9)
    assert within_lower_bound(0, 100) == 0.0


def test_rank_correlations_by_hand():
    """Spearman's ρ = 1 − 6 Σd²/(n(n² − 1)) without ties, computed here; a monotone driver
    gives 1, an input that does not vary NaN."""
    x = [3.0, 1.0, 4.0, 1.5, 9.0, 2.6]
    y = [2.0, 7.0, 1.0, 8.0, 2.5, 3.0]
    rows = [{"x": a, "y": b, "z": 1.0, "m": a**3} for a, b in zip(x, y, strict=True)]
    rx, ry = np.argsort(np.argsort(x)), np.argsort(np.argsort(y))
    n = len(x)
    expected = 1 - 6 * float(((rx - ry) ** 2).sum()) / (n * (n**2 - 1))
    rho = rank_correlations(rows, ["x", "z", "m"], ["y", "m"])
    assert rho["y"]["x"] == pytest.approx(expected, rel=1e-12)
    assert rho["m"]["x"] == pytest.approx(1.0)
    assert math.isnan(rho["y"]["z"])


# ----------------------------------------------------------------------- the config section


def _config(dispersions: dict, **others):
    from tvcaero.control.montecarlo import read_config

    return read_config({"dispersions": dispersions, **others}, lambda key: f"config.yaml {key}")


def test_config_dispersions_in_si():
    c = _config(
        {
            "wind_speed": {"distribution": "uniform", "low": "0 m/s", "high": "10 kn"},
            "impulse": {"distribution": "normal", "sigma": "2 %"},
            "cg": {"distribution": "normal", "sigma": "0.5 in", "mean": "1 mm"},
            "actuator_lag": {"distribution": "normal", "sigma": 0.1},
        },
        roughness="0.1 m",
        flights=7,
    )
    d = c.dispersions
    assert (d.wind_speed.a, d.wind_speed.b) == (0.0, pytest.approx(10 * 1852 / 3600, rel=1e-9))
    assert d.impulse.b == pytest.approx(0.02, rel=1e-12)
    assert (d.cg.a, d.cg.b) == (pytest.approx(0.001), pytest.approx(0.0127, rel=1e-12))
    assert d.actuator_lag.b == 0.1
    assert c.roughness == pytest.approx(0.1) and c.flights == 7
    # the others keep their defaults
    from tvcaero.control.dispersions import DISPERSIONS

    assert d.misalignment_yaw == DISPERSIONS.misalignment_yaw


@pytest.mark.parametrize(
    ("entry", "words"),
    [
        ({"windspeed": {"distribution": "normal", "sigma": "1 m/s"}}, ["windspeed", "unknown"]),
        ({"cg": {"distribution": "normal", "sigma": "1 s"}}, ["dispersions.cg.sigma", "length"]),
        ({"cg": {"distribution": "uniform", "low": "1 mm"}}, ["dispersions.cg", "'high'"]),
        ({"impulse": {"distribution": "normal", "sigma": "1 percent"}}, ["impulse", "1 %"]),
        ({"dry_mass": {"distribution": "normal", "sigma": "30 %"}}, ["dry_mass", "σ too large"]),
        ({"wind_speed": {"distribution": "normal", "sigma": "1 m/s"}}, ["wind_speed", "uniform"]),
        (
            {"gust_half_duration": {"distribution": "uniform", "low": "0 s", "high": "1 s"}},
            ["half-duration", "above 0"],
        ),
    ],
)
def test_config_errors_name_the_key(entry, words):
    with pytest.raises(ConfigError) as error:
        _config(entry)
    message = str(error.value)
    assert "config.yaml montecarlo.dispersions" in message
    for word in words:
        assert word in message


def test_failed_rules_from_the_run_log(tmp_path):
    """The rules of the failed jobs in Snakemake's run log: what onerror reads to keep the
    default run's outputs when only TVC jobs failed."""
    from tvcaero.pipeline.failures import failed_rules

    log = tmp_path / "run.log"
    log.write_text(
        "Error in rule montecarlo_chunk:\n    jobid: 3\nError in rule products:\n  x\n",
        encoding="utf-8",
    )
    assert failed_rules(log) == {"montecarlo_chunk", "products"}
    assert failed_rules([tmp_path / "missing.log"]) == set()

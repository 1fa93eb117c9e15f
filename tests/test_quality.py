"""The quality gates (issue 12): an outlier, random data, a sweep at one Mach number and a
mislabelled α each stop the run with a message naming the cases, and nothing is published;
``on_failure: warn`` publishes the fit flagged. The per-case columns of ``fits/cases.csv`` are
checked against the formulas typed here and leave-one-out refits done here by other routes.

The bad inputs are copies of the bundled example's exports, modified (loads scaled).
"""

from __future__ import annotations

import io
import json
import re
import shutil
from pathlib import Path

import numpy as np
import pandas as pd
import pytest
from scipy.optimize import curve_fit

from conftest import ROOT, committed_bytes, snakemake
from tvcaero.aero.models import MODELS
from tvcaero.cases.caserecord import CaseRecord
from tvcaero.cases.manifest import read_manifest
from tvcaero.errors import ConfigError, FitError, ManifestError
from tvcaero.fit.quality import case_errors, check_mach_coverage
from tvcaero.pipeline.steps import fit_step
from tvcaero.settings.config import load_settings
from tvcaero.settings.configfile import read_config

OUTLIER = "alpha2.5_mach0.4.frp"
_NUMBER = re.compile(r"[-+]?(?:\d+\.\d*|\.\d+|\d+)(?:[eE][-+]?\d+)?")
#: A zone or Net row of a Forces or Moments table (not a title, header or separator line).
_TABLE_ROW = re.compile(r"^(?!Forces\b|Moments\b|Zone\b)[A-Za-z_][\w-]*\s+[(\-+\d.]")


def _scale_loads(path: Path, factor: float) -> None:
    """Multiply every number of every zone and Net row of the export by `factor` (its forces
    and moments; the table titles' direction vectors and moment centres stay)."""
    lines = path.read_text().splitlines(keepends=True)
    path.write_text(
        "".join(
            _NUMBER.sub(lambda m: repr(float(m.group()) * factor), line)
            if _TABLE_ROW.match(line)
            else line
            for line in lines
        )
    )


def _published(directory: Path) -> dict[str, bytes]:
    return {
        p.relative_to(directory).as_posix(): p.read_bytes()
        for p in sorted((directory / "fits").rglob("*"))
        if p.is_file()
    }


@pytest.fixture
def run_copy(finished_run, tmp_path) -> Path:
    directory = tmp_path / "w"
    shutil.copytree(finished_run, directory, symlinks=True)
    return directory


def _failed_run(directory: Path, *args: str) -> str:
    """Run snakemake, which must fail without touching fits/; its stderr."""
    before = _published(directory)
    result = snakemake(directory, *args)
    assert result.returncode != 0, result.stderr[-3000:]
    assert _published(directory) == before
    return result.stderr


# --- the per-case columns of fits/cases.csv -----------------------------------------------------


def _cl(alpha, mach, a, b):  # paper Eq 3, typed here
    return a * alpha / (b + np.sqrt(1 - mach**2))


def _cm(alpha, mach, a, b, c, d):  # paper Eq 6, typed here
    return alpha * (a / (b + np.sqrt(1 - mach**2)) + c * np.abs(alpha) + d)


def _cm_karman_tsien(alpha, mach, a, b, c, d):  # Eq 6 with the Kármán–Tsien denominator
    root = np.sqrt(1 - mach**2)
    return alpha * (a / (root + b * np.abs(alpha) * mach**2 / (1 + root)) + c * np.abs(alpha) + d)


def _loo_curve_fit(function, alpha, mach, data, start) -> np.ndarray:
    """Each case predicted by `function` fitted to the other cases with scipy's curve_fit
    (trust-region reflective, not the pipeline's solver), from `start`, with B (the second
    parameter) ≥ 0."""
    predictions = []
    for i in range(len(data)):
        others = np.arange(len(data)) != i
        values, _ = curve_fit(
            lambda x, *p: function(x[0], x[1], *p),
            np.vstack([alpha[others], mach[others]]),
            data[others],
            p0=start,
            method="trf",
            bounds=([-np.inf, 0.0] + [-np.inf] * (len(start) - 2), np.inf),
            xtol=1e-15,
            ftol=1e-15,
            gtol=1e-15,
            max_nfev=100_000,  # Eq 6's A, B, D are correlated 0.999 here: many small steps
        )
        predictions.append(function(alpha[i], mach[i], *values))
    return np.array(predictions)


def _loo_linear_cd(alpha, data) -> np.ndarray:
    """Eq 4 is linear in (A, B): the leave-one-out residual is e_i / (1 − h_ii) with the hat
    matrix H = X (XᵀX)⁻¹ Xᵀ (Allen's PRESS), so the prediction is data − e_i/(1 − h_ii)."""
    x = np.column_stack([np.abs(alpha), np.ones_like(alpha)])
    hat = x @ np.linalg.solve(x.T @ x, x.T)
    residual = data - hat @ data
    return data - residual / (1 - np.diag(hat))


def test_case_table_columns_equal_independent_computations(finished_run):
    """CL_fit, CD_fit, CM_fit are the published models (Eqs 3, 4 and, as the selection rule
    publishes it, Eq 6 or its Kármán–Tsien form) with the published parameters; the residual
    and leave-one-out columns are 100·(prediction − data)/|data| with the leave-one-out
    prediction from refits done here (curve_fit for C_L and C_M, the hat matrix for Eq 4),
    empty at α = 0 for CL and CM (left out of the MRE there, as they vanish by symmetry)."""
    table = pd.read_csv(finished_run / "fits/cases.csv")
    document = json.loads((finished_run / "fits/coefficients.json").read_text())
    published = document["coefficients"]["CM"]["model"]
    assert published in ("paper", "karman_tsien")
    moment = _cm if published == "paper" else _cm_karman_tsien
    moment_start = [0.21441, 0.57737, 0.00030, -0.03344]  # Table 2, typed
    if published == "karman_tsien":  # the paper form at B = 0, its least squares by lstsq
        moment_start = [0.0746, 1e-6, 0.0003, 0.0285]
    p = {
        n: {k: v["value"] for k, v in c["parameters"].items()}
        for n, c in document["coefficients"].items()
    }
    alpha, mach = table["alpha_deg"].to_numpy(), table["mach"].to_numpy()
    fitted = {
        "CL": _cl(alpha, mach, p["CL"]["A"], p["CL"]["B"]),
        "CD": p["CD"]["A"] * np.abs(alpha) + p["CD"]["B"],
        "CM": moment(alpha, mach, *(p["CM"][k] for k in "ABCD")),
    }
    # started from the paper's Table 2 (typed), not from the pipeline's values
    loo = {
        "CL": _loo_curve_fit(_cl, alpha, mach, table["CL"].to_numpy(), [0.33592, 2.7509]),
        "CD": _loo_linear_cd(alpha, table["CD"].to_numpy()),
        "CM": _loo_curve_fit(moment, alpha, mach, table["CM"].to_numpy(), moment_start),
    }
    at_zero = alpha == 0
    # the pipeline's leave-one-out predictions are exact refits (docs/uncertainty.md): they
    # equal the refits done here to scipy's tolerance
    loo_tolerance = {"CL": 1e-4, "CD": 1e-9, "CM": 1e-3}
    for name in ("CL", "CD", "CM"):
        data = table[name].to_numpy()
        assert table[f"{name}_fit"].to_numpy() == pytest.approx(fitted[name], rel=1e-12, abs=1e-15)
        measured = ~at_zero if name != "CD" else np.ones_like(at_zero)
        for column, prediction, tolerance in (
            ("residual_percent", fitted[name], 1e-9),
            ("loo_percent", loo[name], None),
        ):
            written = table[f"{name}_{column}"].to_numpy()
            assert np.isnan(written[~measured]).all(), (name, column)
            expected = (100 * (prediction - data) / np.abs(data))[measured]
            if tolerance is None:
                tolerance = loo_tolerance[name] * np.abs(expected) + 1e-9
            assert np.all(np.abs(written[measured] - expected) <= tolerance), (name, column)
        # leaving a case out can only predict it worse than the fit that saw it
        assert (np.abs(loo[name] - data) >= np.abs(fitted[name] - data) - 1e-12)[measured].all()
    quality = document["quality"]
    assert quality["passed"] is True
    assert (quality["max_mre_percent"], quality["on_failure"]) == (5, "stop")
    for name, verdict in quality["coefficients"].items():
        assert verdict["verdict"] == "pass"
        worst = np.nanargmax(
            np.where(at_zero & (name != "CD"), np.nan, np.abs(loo[name] - table[name]))
        )
        assert verdict["largest_loo_errors"][0]["case"] == table["case"][worst], name


def test_case_errors_by_hand():
    """Data 2, 0, 4 at α = 0, 1, 2 (odd model CL): α = 0 and the zero datum have no percent;
    at α = 2 the fit 5 is +25 %, the prediction 1 is −75 %; only α = 2 is ranked. C_D is measured
    at α = 0 too, and ranked by |prediction − data| (1.5, 1, 0.5), not by percent."""
    errors = case_errors(
        MODELS["CL"], [0.0, 1.0, 2.0], [2.0, 0.0, 4.0], [0.0, 0.5, 5.0], [0.0, 9.0, 1.0]
    )
    assert np.isnan(errors.residual_percent[:2]).all() and np.isnan(errors.loo_percent[:2]).all()
    assert errors.residual_percent[2] == 25.0
    assert errors.loo_percent[2] == -75.0
    assert errors.largest_loo_errors() == [2]
    drag = case_errors(
        MODELS["CD"], [0.0, 1.0, 2.0], [2.0, 1.0, 4.0], [1.0, 1.0, 3.0], [3.0, 2.5, 3.5]
    )
    assert drag.residual_percent.tolist() == [-50.0, 0.0, -25.0]  # CD is measured at α = 0
    assert drag.largest_loo_errors() == [1, 0, 2]  # percent: −150, +50, −12.5


# --- the gates, end to end -----------------------------------------------------------------------


def test_outlier_stops_the_run_naming_it_and_warn_publishes_it_flagged(run_copy):
    """One export with 10× loads: every fit's MRE exceeds 5 % (the issue's 34–71 %); the stop
    message names that export first for each coefficient, with its value (10× the committed
    one) and what the other cases predict (the committed value within the example's scatter),
    and fits/ stays as it was. With fit.quality.on_failure: warn the run publishes, flagged."""
    directory = run_copy
    committed = (
        pd.read_csv(io.BytesIO(committed_bytes("fits/cases.csv"))).set_index("case").loc[OUTLIER]
    )
    _scale_loads(directory / "cfd_exports" / OUTLIER, 10.0)
    stderr = _failed_run(directory)
    assert "\nError: CL: the fit does not describe its data" in stderr
    assert "Nothing was published" in stderr
    assert "raise fit.quality.max_mre_percent or set fit.quality.on_failure: warn" in stderr
    # the log the message points to is left, with the outlier's 10x value among every case's
    assert "build/logs/reduce.log lists every case's values" in stderr
    log = (directory / "build/logs/reduce.log").read_text()
    assert len(re.findall(r"\(alpha \S+ deg, Mach \S+\): CL=", log)) == 18
    logged = re.search(rf"{re.escape(OUTLIER)} \(alpha 2.5 deg, Mach 0.4\): CL=(\S+) ", log)
    assert float(logged[1]) == pytest.approx(10 * committed["CL"], rel=1e-4)
    for name in ("CL", "CD", "CM"):
        match = re.search(
            rf"^(?:Error: )?{name}: the fit does not describe its data: mean relative error "
            rf"(\S+) % exceeds fit.quality.max_mre_percent = 5 %.*?\n\s+(\S+) \(alpha = 2.5 deg, "
            rf"M = 0.4\): {name} = (\S+), the other cases predict (\S+) ",
            stderr,
            flags=re.M | re.S,
        )
        assert match, stderr[-4000:]
        assert 30 < float(match[1]) < 80, name
        assert match[2] == OUTLIER
        assert float(match[3]) == pytest.approx(10 * committed[name], rel=1e-5)
        # the hat-matrix estimate of the leave-one-out prediction (first order for the
        # nonlinear Eqs 3 and 6, README "Choosing a model"): within 10 % with this outlier
        assert float(match[4]) == pytest.approx(committed[name], rel=0.1)

    # the outlier's C_M fit has a pole at M 0.809 (B < 0: before bounded fits), refused below
    # model.max_mach, so the model is limited to 0.75 here
    warn = "fit:\n  quality:\n    on_failure: warn\nmodel:\n  max_mach: 0.75\n"
    (directory / "warn.yaml").write_text(warn)
    result = snakemake(directory, "--configfile", "warn.yaml")
    assert result.returncode == 0, result.stderr[-3000:]
    assert "Published all the same" in result.stderr
    assert "Published all the same" in (directory / "build/logs/fit.log").read_text()
    quality = json.loads((directory / "fits/coefficients.json").read_text())["quality"]
    assert quality["passed"] is False and quality["on_failure"] == "warn"
    cases = pd.read_csv(directory / "fits/cases.csv").set_index("case")
    for name, verdict in quality["coefficients"].items():
        assert verdict["verdict"] == "fail"
        assert verdict["mre_percent"] > 5
        assert verdict["largest_loo_errors"][0]["case"] == OUTLIER
        assert verdict["largest_loo_errors"][0]["loo_percent"] == pytest.approx(
            cases.loc[OUTLIER, f"{name}_loo_percent"], rel=1e-12
        )
        assert cases.loc[OUTLIER, name] == pytest.approx(10 * committed[name], rel=1e-5)


def test_random_data_stop_the_run(run_copy):
    """Every export's loads scaled by a random factor between 0.1 and 10 (seeded): the
    coefficients are random numbers; every fit fails the gate, three cases named each."""
    directory = run_copy
    rng = np.random.default_rng(12)
    for case in read_manifest(directory / "cfd_exports/cases.csv"):
        _scale_loads(case.path, 10 ** rng.uniform(-1, 1))
    stderr = _failed_run(directory)
    for name in ("CL", "CD", "CM"):
        match = re.search(
            rf"^(?:Error: )?{name}: the fit does not describe its data: mean relative error "
            r"(\S+) % .*?:\n"
            r"((?:    \S+ \(alpha = .*\n){3})",
            stderr,
            flags=re.M | re.S,
        )
        assert match, stderr[-4000:]
        assert float(match[1]) > 50, name


def test_one_mach_number_stops_the_run(run_copy):
    """The six cases at M = 0.4 and 0.5 minus the α ≠ 0 ones at 0.5: C_L and C_M are seen at one
    Mach number (α = 0 shows no Mach dependence); C_D has no Mach term and is not named."""
    directory = run_copy
    manifest = directory / "cfd_exports/cases.csv"
    rows = manifest.read_text().splitlines()
    keep = [r for r in rows[1:] if ",0.4" in r or r.startswith("alpha0_mach0.5")]
    manifest.write_text("\n".join([rows[0], *keep]) + "\n")
    stderr = _failed_run(directory)
    for name, equation in (("CL", "paper Eq (3)"), ("CM", "paper Eq (6)")):
        assert (
            f"{name} ({equation}, " in stderr
            and "its cases at alpha != 0 lie at 1 distinct Mach number(s) (0.4): the Mach "
            "dependence is not determined by the data"
            in stderr
        ), stderr[-3000:]
    assert "CD (" not in stderr
    assert "at least 3 distinct Mach numbers" in stderr  # C_L; C_M (4) is named too


def test_mislabelled_alpha_stops_the_run_at_the_manifest(run_copy):
    """α = 400 in one row (a typo for 4.00): the run stops while Snakemake parses, its last
    line naming the manifest's line, no traceback; fits/ untouched."""
    directory = run_copy
    manifest = directory / "cfd_exports/cases.csv"
    manifest.write_text(manifest.read_text().replace(f"{OUTLIER},2.5,", f"{OUTLIER},400,"))
    stderr = _failed_run(directory)
    last = stderr.strip().splitlines()[-1]
    assert last.startswith("Error: cfd_exports/cases.csv, line 10: alpha_deg = 400 is outside"), (
        last
    )
    assert "fit.max_alpha_deg" in last
    assert "Traceback" not in stderr


def test_a_failed_gate_writes_nothing(finished_run, tmp_path):
    """fit_step on the run's case records with one case's coefficients ×10 raises before it
    writes any of its files (the gate runs before the coefficients file and the tables)."""
    records = json.loads((finished_run / "build/cases.json").read_text())
    (outlier,) = (r for r in records if r["case"] == OUTLIER)
    for name in ("CL", "CD", "CM"):
        outlier[name] *= 10
    settings = load_settings(*read_config(ROOT / "config.yaml", [], {}))
    outputs = {k: str(tmp_path / "out" / k) for k in ("coefficients", "cases", "table_csv")}
    outputs |= {k: str(tmp_path / "out" / k) for k in ("table_md", "table_tex")}
    with pytest.raises(FitError, match=rf"CM: the fit .*\n    {re.escape(OUTLIER)} "):
        fit_step([CaseRecord.from_json(r) for r in records], outputs, settings.products)
    assert not (tmp_path / "out").exists()


# --- the gates' pieces ---------------------------------------------------------------------------


def test_max_alpha_is_inclusive_and_symmetric(tmp_path):
    export = ROOT / "cfd_exports" / "alpha0_mach0.2.frp"
    for name in ("a.frp", "b.frp"):
        shutil.copyfile(export, tmp_path / name)
    manifest = tmp_path / "cases.csv"
    manifest.write_text("file,alpha_deg,mach\na.frp,15,0.2\nb.frp,-15,0.2\n")
    assert len(read_manifest(manifest, max_alpha_deg=15.0)) == 2
    manifest.write_text("file,alpha_deg,mach\na.frp,15,0.2\nb.frp,-15.5,0.2\n")
    with pytest.raises(ManifestError, match=r"cases.csv, line 3: alpha_deg = -15.5 is outside"):
        read_manifest(manifest, max_alpha_deg=15.0)
    assert len(read_manifest(manifest)) == 2  # no limit given: no check


def _sweep(machs_at_alpha: list[float], machs_at_zero: list[float]) -> pd.DataFrame:
    return pd.DataFrame(
        {
            "alpha_deg": [2.5] * len(machs_at_alpha) + [0.0] * len(machs_at_zero),
            "mach": machs_at_alpha + machs_at_zero,
        }
    )


def test_mach_coverage_counts_the_mach_numbers_a_model_is_seen_at():
    check_mach_coverage(_sweep([0.2, 0.4, 0.6, 0.7], []), MODELS)
    with pytest.raises(FitError, match=r"2 distinct Mach number\(s\) \(0.2, 0.6\)") as error:
        check_mach_coverage(_sweep([0.2, 0.6, 0.6], [0.4, 0.5]), MODELS)
    assert str(error.value).startswith("CL (paper Eq (3)")
    assert "CM (paper Eq (6)" in str(error.value)


def test_fit_settings_defaults_and_bad_values():
    config = read_config(ROOT / "config.yaml", [], {})[0]
    del config["fit"]
    fit = load_settings(config).fit
    assert (fit.quality.max_mre_percent, fit.quality.on_failure, fit.max_alpha_deg) == (
        5,
        "stop",
        15,
    )
    for bad, where in (
        ({"quality": {"on_failure": "ignore"}}, "fit.quality.on_failure"),
        ({"quality": {"max_mre_percent": 0}}, "fit.quality.max_mre_percent"),
        ({"max_alpha_deg": 400}, "fit.max_alpha_deg"),
    ):
        config["fit"] = bad
        with pytest.raises(ConfigError, match=re.escape(where)):
            load_settings(config)

"""The Snakemake workflow end to end: products, determinism, reruns, failures, report, lint.

Each test works on its own copy of the workflow (see conftest.py), so the repository's fits/
are never touched; the first run is shared by the tests that only read it.
"""

from __future__ import annotations

import io
import json
import re
import shutil
import struct
from decimal import Decimal
from pathlib import Path

import numpy as np
import pandas as pd
import pytest

import platform_fingerprint
from conftest import (
    committed_bytes,
    committed_files,
    copy_workflow,
    recorded_versions_installed,
    snakemake,
)
from tvcaero.pipeline.publish import OPTIONAL_FOLDERS

#: The committed products of the default run: fits/ without the folders of the targets outside
#: it (snakemake tvc, montecarlo), which the default run carries over untouched.
PRODUCTS = [path for path in committed_files("fits") if path.split("/")[0] not in OPTIONAL_FOLDERS]


def _planned_jobs(directory: Path, *args: str) -> list[str]:
    """The rule of every job a dry run (with `args`) would execute (the rules have no
    wildcards)."""
    output = snakemake(directory, "--dry-run", *args).stdout
    return sorted(re.findall(r"^(?:local)?(?:rule|checkpoint) (\w+):", output, flags=re.MULTILINE))


@pytest.fixture
def run_copy(finished_run, tmp_path) -> Path:
    """A private copy of the finished run (inputs, products and Snakemake's metadata)."""
    directory = tmp_path / "w"
    shutil.copytree(finished_run, directory, symlinks=True)
    return directory


def _hashes(directory: Path) -> dict[str, bytes]:
    return {p: (directory / "fits" / p).read_bytes() for p in PRODUCTS}


def test_run_publishes_every_product(finished_run):
    """A run writes exactly the products the repository ships in fits/ (issue 2 outputs)."""
    produced = sorted(
        p.relative_to(finished_run / "fits").as_posix()
        for p in (finished_run / "fits").rglob("*")
        if p.is_file()
    )
    assert produced == PRODUCTS
    assert {
        "coefficients.json",
        "cases.csv",
        "regression_table.md",
        "figures/fig8_lift_moment_surfaces.pdf",
    } <= set(produced)


def test_committed_fits_are_what_the_pipeline_produces(finished_run):
    """fits/ as committed is byte for byte the output of the pipeline on cfd_exports/, when
    this machine has the library versions recorded in the committed coefficients.json and
    computes as the machine that wrote it (tests/platform_fingerprint.py; otherwise: see the
    test below). The commit's files, not the working tree's, which the
    README's first command (`snakemake`) rewrites."""
    same_versions, recorded = recorded_versions_installed()
    if not same_versions:
        pytest.skip(f"bytes not compared: library versions differ from the committed {recorded}")
    if platform_fingerprint.fingerprint() != platform_fingerprint.recorded():
        pytest.skip(
            "bytes not compared: this machine's floating-point paths are not those of the "
            "machine that wrote fits/ (tests/platform_fingerprint.py, tests/data/"
            "fits_platform.json)"
        )
    for product in PRODUCTS:
        produced = finished_run / "fits" / product
        assert committed_bytes(f"fits/{product}") == produced.read_bytes(), product


#: Tolerances between library versions. lmfit's leastsq stops when the change of the scaled
#: parameter vector is below scipy's default xtol (1.49e-8) of its norm, so a parameter much
#: smaller than the others moves more (C_M's B: 7e-8 relative between NumPy 2.4 and 2.5), and
#: a correlation or covariance that is zero by the data's symmetry is noise (3e-9 and -8e-10).
#: What comes from the bootstrap ensemble moves more: its C_M refits stop along a nearly flat
#: valley (see :func:`_assert_ensembles_predict_alike`), and the prediction half-widths of
#: the long table (ensemble spread with the cases' scatter) moved 2.8e-6 relative between
#: NumPy 2.4/SciPy 1.17 (Python 3.11) and NumPy 2.5/SciPy 1.18 (Python 3.13).
VERSIONS_RTOL = 1e-5
VERSIONS_ATOL = 1e-8
_NUMBER = re.compile(r"[-+]?(?:\d+\.\d*|\.\d+|\d+)(?:[eE][-+]?\d+)?")


def _numbers_agree(committed: float, produced: float, printed_unit: float = 0.0) -> bool:
    """Equal to :data:`VERSIONS_RTOL`, or within one unit of the last printed digit."""
    tolerance = max(VERSIONS_RTOL * abs(committed), VERSIONS_ATOL, printed_unit)
    return abs(committed - produced) <= tolerance


def _assert_texts_agree(committed: str, produced: str, product: str) -> None:
    """The texts are equal but for their numbers, which agree (:func:`_numbers_agree`)."""
    assert _NUMBER.split(committed) == _NUMBER.split(produced), f"{product}: text differs"
    for index, (old, new) in enumerate(
        zip(_NUMBER.findall(committed), _NUMBER.findall(produced), strict=True)
    ):
        exact = not any(c in old for c in ".eE")  # integers: counts, versions, indices
        unit = 0.0 if exact else 10.0 ** Decimal(old).as_tuple().exponent
        assert old == new if exact else _numbers_agree(float(old), float(new), unit), (
            f"{product}: number {index} is {new}, committed {old}"
        )


#: A correlation between two parameters (|ρ| ≤ 1), between library versions: to this much.
#: C_M's (Kármán–Tsien, B held at its bound) A and C are uncorrelated to rounding: 8.0e-9 with
#: NumPy 2.4 (Python 3.11), −6.3e-9 with NumPy 2.5 (Python 3.13), beyond VERSIONS_ATOL.
CORRELATION_ATOL = 1e-7


def _assert_documents_agree(committed, produced, where: str) -> None:
    """Two JSON documents are equal but for their floats, which agree to the tolerance (a
    correlation matrix's entries to :data:`CORRELATION_ATOL`)."""
    if where.endswith(".correlation") and committed is not None:
        assert np.allclose(committed, produced, rtol=0.0, atol=CORRELATION_ATOL), where
    elif isinstance(committed, dict):
        assert committed.keys() == produced.keys(), where
        for key in committed:
            _assert_documents_agree(committed[key], produced[key], f"{where}.{key}")
    elif isinstance(committed, list):
        assert len(committed) == len(produced), where
        for index, (old, new) in enumerate(zip(committed, produced, strict=True)):
            _assert_documents_agree(old, new, f"{where}[{index}]")
    elif isinstance(committed, float):
        assert _numbers_agree(committed, produced), f"{where}: {produced}, committed {committed}"
    else:
        assert committed == produced, where


#: An interval's end between library versions, as a share of its distance from the value.
INTERVAL_RTOL = 1e-3


def _assert_intervals_agree(committed: dict, produced: dict) -> None:
    """Each parameter's 95 % interval ends agree to :data:`INTERVAL_RTOL` of their distance
    from the value (an open end stays open). The profile's refits along C_M's nearly flat
    valley amplify noise: data perturbed by 1e-10 relative move C_M D's lower end by 3-5e-5 of
    itself (measured), and it moved 4.7e-5 from Python 3.11's NumPy/SciPy to 3.13's."""
    for name, block in committed["coefficients"].items():
        for p, entry in block["parameters"].items():
            other = produced["coefficients"][name]["parameters"][p]
            for old, new in zip(entry["interval_95"], other["interval_95"], strict=True):
                where = f"{name}.{p}.interval_95: {new}, committed {old}"
                assert (old is None) == (new is None), where
                if old is not None:
                    assert abs(new - old) <= INTERVAL_RTOL * abs(old - entry["value"]), where


def _assert_ensembles_predict_alike(committed: dict, produced: dict, cases) -> None:
    """Each bootstrap ensemble row predicts, at every case, what the committed row predicts, to
    1e-5 relative. Not the rows' parameters: C_M's A, B and D are correlated 0.999, so a
    bootstrap refit stops somewhere along a nearly flat valley, and other library versions
    move it along the valley (parameters by up to 1 %) without changing what it predicts."""
    from tvcaero.aero.models import spec_of
    from tvcaero.fit.fitting import evaluate

    alpha, mach = cases["alpha_deg"].to_numpy(), cases["mach"].to_numpy()
    for name, block in committed["coefficients"].items():
        spec = spec_of(name, block)
        rows = {}
        for which, document in (("committed", committed), ("produced", produced)):
            ensemble = document["coefficients"][name]["ensemble"]
            assert ensemble["parameters"] == list(spec.parameters), (name, which)
            rows[which] = [dict(zip(spec.parameters, r, strict=True)) for r in ensemble["values"]]
        assert len(rows["committed"]) == len(rows["produced"]), name
        for index, (old, new) in enumerate(zip(rows["committed"], rows["produced"], strict=True)):
            expected = evaluate(spec, old, alpha, mach) + 0.0 * alpha
            got = evaluate(spec, new, alpha, mach) + 0.0 * alpha
            assert got == pytest.approx(expected, rel=1e-5, abs=1e-12), (name, index)


def _png_size(png: bytes) -> tuple[int, int]:
    """Width and height of a PNG from its IHDR chunk."""
    return struct.unpack(">II", png[16:24])


def _committed_cases() -> pd.DataFrame:
    """fits/cases.csv as the commit holds it."""
    return pd.read_csv(io.BytesIO(committed_bytes("fits/cases.csv")))


def test_committed_fits_agree_with_the_pipeline_whatever_the_library_versions(finished_run):
    """With any library versions (a newer Python gets newer NumPy and SciPy wheels), fits/
    holds what the pipeline produces: the same files, texts equal but for numbers agreeing to
    the fit's tolerance (tables read with their # header lines), the coefficients file equal
    but for its floats and the recorded versions, and figures of the same size to 2 % (their
    pixels depend on the matplotlib and FreeType versions)."""
    produced_files = sorted(
        p.relative_to(finished_run / "fits").as_posix()
        for p in (finished_run / "fits").rglob("*")
        if p.is_file()
    )
    assert produced_files == PRODUCTS
    for product in PRODUCTS:
        committed = committed_bytes(f"fits/{product}")
        produced = finished_run / "fits" / product
        if product == "coefficients.json":
            old, new = json.loads(committed), json.loads(produced.read_text())
            _assert_ensembles_predict_alike(old, new, _committed_cases())
            # A correlation across the ensemble's rows moves with them: to 1e-5 of its range.
            assert new["joint_ensemble"]["corr_CN_alpha_CM_alpha"] == pytest.approx(
                old["joint_ensemble"]["corr_CN_alpha_CM_alpha"], rel=0.0, abs=1e-5
            )
            _assert_intervals_agree(old, new)
            for document in (old, new):
                del document["provenance"]["packages"]
                del document["joint_ensemble"]["corr_CN_alpha_CM_alpha"]
                for coefficient in document["coefficients"].values():
                    for parameter in coefficient["parameters"].values():
                        del parameter["interval_95"]
                for coefficient in document["coefficients"].values():
                    del coefficient["ensemble"]["values"]
            _assert_documents_agree(old, new, product)
        elif product.endswith(".png"):
            for old, new in zip(
                _png_size(committed), _png_size(produced.read_bytes()), strict=True
            ):
                assert abs(new - old) <= 0.02 * old, f"{product}: {new} px, committed {old}"
        elif product.endswith(".pdf"):
            assert produced.read_bytes().startswith(b"%PDF-"), product
        else:
            _assert_texts_agree(committed.decode(), produced.read_text(), product)


def test_nothing_to_do_after_a_run(finished_run):
    """Unchanged inputs: a second invocation plans no job."""
    assert _planned_jobs(finished_run) == []


def test_forced_dry_run_lists_every_step(finished_run):
    """`snakemake -n --forceall` plans one job per step (workflow/rules/products.smk), so that
    `--forcerun` and `--until` can name a step; the convergence figure's job is decided by the
    reduce checkpoint, which a dry run does not run."""
    assert _planned_jobs(finished_run, "--forceall") == AGGREGATE_JOBS


def test_second_run_changes_no_byte(run_copy):
    """Rerunning every step from the same inputs rewrites identical bytes (determinism)."""
    before = _hashes(run_copy)
    result = snakemake(run_copy, "--forceall")
    assert result.returncode == 0, result.stderr[-3000:]
    assert _hashes(run_copy) == before


#: The jobs after a change of the cases: every step (the reduction reduces only the cases that
#: changed), then the publish.
AGGREGATE_JOBS = ["all", "figures", "fit", "lookup_tables", "publish", "reduce", "tables"]


def _reduced_cases(directory: Path) -> str:
    """The reduction's summary line: how many cases it reduced and how many it reused."""
    result = snakemake(directory)
    assert result.returncode == 0, result.stderr[-3000:]
    log = (directory / "build/logs/reduce.log").read_text()
    return re.search(r"\d+ cases: \d+ reduced, \d+ unchanged", log).group(0)


def test_changed_export_reruns_only_its_chain(run_copy):
    """Editing one export reruns the steps, the reduction reducing only that case (the others
    come from its cache), and the publish step."""
    directory = run_copy
    export = directory / "cfd_exports" / "alpha2.5_mach0.4.frp"
    export.write_text(export.read_text() + "\n")
    assert _planned_jobs(directory) == AGGREGATE_JOBS
    assert _reduced_cases(directory) == "18 cases: 1 reduced, 17 unchanged"


def test_changed_manifest_row_reruns_only_that_case(run_copy):
    directory = run_copy
    manifest = directory / "cfd_exports" / "cases.csv"
    # 100 kPa, not a larger change: 90 kPa moved the fit's C_M pole to Mach 0.81, which the
    # products step rightly refuses below model.max_mach 0.9
    manifest.write_text(
        manifest.read_text().replace("alpha5_mach0.7.frp,5,0.7", "alpha5_mach0.7.frp,5,0.7,100000")
    )
    manifest.write_text(
        manifest.read_text().replace("file,alpha_deg,mach", "file,alpha_deg,mach,pressure_pa")
    )
    assert _planned_jobs(directory) == AGGREGATE_JOBS
    assert _reduced_cases(directory) == "18 cases: 1 reduced, 17 unchanged"


def test_changed_freestream_default_reruns_every_case(run_copy):
    """The config's freestream fills the manifest's blank pressure: a new default changes every
    case's state but neither the manifest nor an export, so only the reduce rule's params (the
    digest of the case entries, workflow/rules/products.smk) can tell Snakemake: it reruns the
    reduction for that reason, and every case is reduced again."""
    directory = run_copy
    config = directory / "config.yaml"
    config.write_text(config.read_text().replace("pressure: 101325 Pa", "pressure: 101000 Pa"))
    dry_run = snakemake(directory, "--dry-run").stdout
    reduce_job = re.search(r"^(?:local)?checkpoint reduce:\n(?:    .*\n)+", dry_run, flags=re.M)
    assert reduce_job, dry_run
    assert "reason: Params have changed since last execution" in reduce_job.group(0), dry_run
    assert _planned_jobs(directory) == AGGREGATE_JOBS
    assert _reduced_cases(directory) == "18 cases: 18 reduced, 0 unchanged"


def test_reduce_in_a_process_of_its_own_writes_the_same_records(run_copy):
    """Without the profile's force-use-threads (and so under profiles/slurm) the reduce job is
    a Snakemake process of its own that parses the workflow again; its run: block reads the
    case entries from that parse's globals (the params hold only their digest) and writes the
    same records."""
    directory = run_copy
    before = (directory / "build/cases.json").read_bytes()
    result = snakemake(
        directory, "--workflow-profile", "none", "--until", "reduce", "--forcerun", "reduce"
    )
    assert result.returncode == 0, result.stderr[-3000:]
    log = (directory / "build/logs/reduce.log").read_text()
    assert "18 cases: 18 reduced, 0 unchanged" in log
    assert (directory / "build/cases.json").read_bytes() == before


def test_same_value_in_other_units_reruns_nothing(run_copy):
    """72 in² is 0.5 ft²: the reduction's params are in SI, so no case is reduced again (and
    nothing else runs: tests/test_config.py)."""
    directory = run_copy
    config = directory / "config.yaml"
    config.write_text(config.read_text().replace("area: 0.5 ft^2", "area: 72 in^2"))
    assert _planned_jobs(directory) == []


def test_changed_reference_value_reruns_every_case(run_copy):
    directory = run_copy
    config = directory / "config.yaml"
    config.write_text(config.read_text().replace("area: 0.5 ft^2", "area: 0.6 ft^2"))
    assert _planned_jobs(directory) == AGGREGATE_JOBS
    assert _reduced_cases(directory) == "18 cases: 18 reduced, 0 unchanged"


@pytest.mark.parametrize(
    ("spoil", "expected"),
    [
        (lambda text: text.replace("Net ", "Nett ", 1), r"alpha2\.5_mach0\.4\.frp, line 15: "),
        (
            lambda text: (
                text.replace("-12.", "nan ", 1)
                if "-12." in text
                else re.sub(r"(?m)^(nose_tip\s+)\(\S+", r"\1(nan", text, count=1)
            ),
            "not a finite number",
        ),
        (lambda text: text[: len(text) // 3], "truncated"),
        (lambda text: "just some notes\n", "no force table"),
    ],
    ids=["missing-net-row", "nan", "truncated", "no-tables"],
)
def test_bad_export_fails_clearly_and_keeps_fits(run_copy, spoil, expected):
    """A spoiled export stops the run with a message naming the file, and fits/ is untouched."""
    directory = run_copy
    before = _hashes(directory)
    export = directory / "cfd_exports" / "alpha2.5_mach0.4.frp"
    export.write_text(spoil(export.read_text()))
    result = snakemake(directory)
    assert result.returncode != 0
    assert re.search(expected, result.stderr), result.stderr[-3000:]
    assert "alpha2.5_mach0.4.frp" in result.stderr
    assert _hashes(directory) == before


@pytest.mark.parametrize(
    ("edit", "expected"),
    [
        (("gamma: 1.4", "gama: 1.4"), "'gama' was unexpected"),
        (("length: 0.5 ft ", "length: 0.5 ft^2 "), "reference.length: '0.5 ft^2' is not a length"),
        (("pressure: 101325 Pa", "pressure: 101325"), "freestream.pressure"),
    ],
    ids=["unknown-key", "wrong-dimension", "no-unit"],
)
def test_bad_config_fails_before_any_job(run_copy, edit, expected):
    directory = run_copy
    before = _hashes(directory)
    config = directory / "config.yaml"
    config.write_text(config.read_text().replace(*edit))
    result = snakemake(directory)
    assert result.returncode != 0
    assert expected in result.stderr, result.stderr[-3000:]
    assert _hashes(directory) == before


def test_manifest_row_with_missing_file_fails_with_its_line(run_copy):
    directory = run_copy
    manifest = directory / "cfd_exports" / "cases.csv"
    manifest.write_text(manifest.read_text() + "alpha7_mach0.7.frp,7,0.7\n")
    result = snakemake(directory, "--dry-run")
    assert result.returncode != 0
    output = result.stdout + result.stderr  # a dry run prints its errors on stdout
    assert "cases.csv, line 20: file 'alpha7_mach0.7.frp' does not exist" in output


def test_report_builds(run_copy):
    """`snakemake --report` gathers the figures and tables into one HTML file."""
    directory = run_copy
    result = snakemake(directory, "--report", "report.html")
    assert result.returncode == 0, result.stderr[-3000:]
    html = (directory / "report.html").read_text()
    assert "coefficients.json" in html
    # every figure of the figures folder, each with its own caption
    for figure in sorted((directory / "fits" / "figures").glob("*.png")):
        assert figure.name in html, figure.name
    for caption in ("Fig. 5: lift coefficient", "Fig. 6: pitching-moment", "Fig. 8: the fitted"):
        assert caption in html, caption
    # the regression table and the case table are shown inline, cell by cell, not only as
    # downloads (issue 10)
    for table in ("regression_table.csv", "cases.csv"):
        rows = (directory / "fits" / table).read_text().splitlines()[1:]
        cells = [cell for row in rows for cell in row.split(",")]
        missing = [cell for cell in cells if cell and f"<td>{cell}</td>" not in html]
        assert not missing, (table, missing[:5])


def test_lint_reports_only_the_conda_notice(tmp_path):
    """`snakemake --lint` finds nothing but the missing per-rule conda environments."""
    directory = copy_workflow(tmp_path)
    result = snakemake(directory, "--lint")
    lints = re.findall(r"^\s+\* (.+?):?$", result.stdout + result.stderr, flags=re.M)
    assert lints, "the linter printed nothing: has its output format changed?"
    assert set(lints) == {"Specify a conda environment or container for each rule."}


# --- the report-file form of the example (cfd_exports/report_files/) ---------------------------

REPORT_CONFIG = "cfd_exports/report_files/config.yaml"
REPORT_QUANTITIES = ("drag-force", "lift-force", "cm-pitch")


@pytest.fixture(scope="module")
def report_files_run(tmp_path_factory) -> Path:
    """A copy of the workflow run once with `--configfile cfd_exports/report_files/config.yaml`."""
    directory = copy_workflow(tmp_path_factory.mktemp("report-files"))
    result = snakemake(directory, "--configfile", REPORT_CONFIG)
    assert result.returncode == 0, result.stderr[-4000:]
    return directory


def _fits(directory: Path) -> dict[str, bytes]:
    return {
        p.relative_to(directory).as_posix(): p.read_bytes()
        for p in sorted((directory / "fits").rglob("*"))
        if p.is_file()
    }


def test_report_file_run_publishes_convergence_statistics(report_files_run):
    """18 converged cases with per-quantity window statistics (window 401–600 of 600
    iterations, 200 samples), the provenance summary, the convergence figure, and the same
    coefficients as the Forces-report form committed in fits/ (to 1e-6)."""
    directory = report_files_run
    cases = pd.read_csv(directory / "fits/cases.csv")
    assert len(cases) == 18
    assert cases["converged"].tolist() == [True] * 18
    assert (cases["max_drift"] < 0.005).all()
    for name in REPORT_QUANTITIES:
        for key in ("mean", "std", "drift", "first", "last", "samples"):
            assert f"{name}_{key}" in cases.columns, f"{name}_{key}"
        assert cases[f"{name}_samples"].tolist() == [200] * 18
        assert cases[f"{name}_first"].tolist() == [401] * 18
        assert cases[f"{name}_last"].tolist() == [600] * 18
        assert (cases[f"{name}_drift"] <= cases["max_drift"]).all()
    # half model at the case's wind axes: the full rocket's drag is twice the window mean
    assert cases["drag_n"].to_numpy() == pytest.approx(2 * cases["drag-force_mean"], rel=1e-12)
    assert cases["lift_n"].to_numpy() == pytest.approx(
        2 * cases["lift-force_mean"], rel=1e-9, abs=1e-12
    )
    committed = _committed_cases()
    by_case = committed.assign(case=committed["case"].str.removesuffix(".frp")).set_index("case")
    mine = cases.set_index("case").loc[by_case.index]
    for name in ("CL", "CD", "CM"):
        assert mine[name].to_numpy() == pytest.approx(by_case[name].to_numpy(), rel=1e-6), name
    document = json.loads((directory / "fits/coefficients.json").read_text())
    convergence = document["provenance"]["convergence"]
    assert convergence["cases_with_histories"] == 18
    assert convergence["unconverged_cases"] == []
    assert (convergence["window"], convergence["max_relative_drift"]) == (200, 0.005)
    assert convergence["on_failure"] == "stop"
    assert convergence["largest_drift"] == pytest.approx(cases["max_drift"].max(), rel=1e-12)
    figure = directory / "fits/figures/convergence.png"
    assert figure.read_bytes()[:8] == b"\x89PNG\r\n\x1a\n"


def test_report_file_run_keeps_histories_apart_from_the_records(report_files_run):
    """build/cases.json holds each quantity's window statistics without its history;
    build/histories.json holds the 200-sample window of every quantity of the 18 cases, whose
    mean, first and last are those of the record (computed again here from the samples)."""
    from tvcaero.cases.caserecord import read_records

    records = read_records(report_files_run / "build/cases.json")
    histories = json.loads((report_files_run / "build/histories.json").read_text())
    assert sorted(histories) == sorted(r.case for r in records) and len(records) == 18
    assert "history" not in (report_files_run / "build/cases.json").read_text()
    for record in records:
        assert sorted(record.convergence) == sorted(REPORT_QUANTITIES)
        for name, summary in record.convergence.items():
            stats = histories[record.case][name]
            assert len(stats["history"]) == summary.samples == 200
            assert np.mean(stats["history"]) == pytest.approx(summary.mean, rel=1e-12)
            assert (stats["first"], stats["last"]) == (summary.first, summary.last)


def test_drifting_history_stops_the_run_and_warn_keeps_it_flagged(report_files_run, tmp_path):
    """The last 100 rows of one drag history ×1.05: the window's halves differ by 0.05·D and
    its mean is 1.025·D (lift ≈ 0 at α = 0), so drift = 0.05/1.025 ≈ 0.0488 > 0.005. The run
    stops naming the file, the quantity and the drift, and fits/ is untouched; with
    convergence.on_failure: warn it succeeds with that case flagged."""
    directory = tmp_path / "w"
    shutil.copytree(report_files_run, directory, symlinks=True)
    before = _fits(directory)
    export = directory / "cfd_exports/report_files/alpha0_mach0.4/drag-rfile.out"
    lines = export.read_text().splitlines(keepends=True)
    assert lines[-100].startswith("501 ") and lines[-1].startswith("600 ")
    drifted = [f"{s} {float(v) * 1.05:.16g}\n" for s, v in (line.split() for line in lines[-100:])]
    export.write_text("".join(lines[:-100] + drifted))

    result = snakemake(directory, "--configfile", REPORT_CONFIG)
    assert result.returncode != 0
    assert "alpha0_mach0.4/drag-rfile.out" in result.stderr, result.stderr[-3000:]
    assert "'drag-force' is not converged" in result.stderr
    assert re.search(r"moved by 0\.048[78]", result.stderr), result.stderr[-3000:]
    assert _fits(directory) == before

    (directory / "warn.yaml").write_text("convergence:\n  on_failure: warn\n")
    result = snakemake(directory, "--configfile", REPORT_CONFIG, "warn.yaml")
    assert result.returncode == 0, result.stderr[-3000:]
    cases = pd.read_csv(directory / "fits/cases.csv").set_index("case")
    assert not cases.loc["alpha0_mach0.4", "converged"]
    assert cases.loc["alpha0_mach0.4", "drag-force_drift"] == pytest.approx(0.05 / 1.025, rel=1e-4)
    assert cases.drop(index="alpha0_mach0.4")["converged"].all()
    convergence = json.loads((directory / "fits/coefficients.json").read_text())["provenance"][
        "convergence"
    ]
    assert convergence["unconverged_cases"] == ["alpha0_mach0.4"]
    assert convergence["on_failure"] == "warn"


def test_slurm_profile_builds_the_dag(tmp_path):
    """`snakemake --profile profiles/slurm --dry-run` plans every job with the SLURM executor
    and the rules' resources, on a machine without a cluster (the plugin is a test extra)."""
    pytest.importorskip("snakemake_executor_plugin_slurm")
    directory = copy_workflow(tmp_path)
    result = snakemake(directory, "--profile", "profiles/slurm", "--dry-run")
    assert result.returncode == 0, result.stderr[-3000:]
    output = result.stdout + result.stderr
    for rule in ("reduce", "fit", "tables", "lookup_tables", "figures", "publish"):
        assert re.search(rf"^{rule}\s+1$", output, flags=re.M), rule
    assert "mem_mb=2009" in output  # the reduce job's memory: 2000 MB + 18 exports / 2


def test_reduction_cache_keeps_only_current_cases(run_copy):
    """After an export changed, the cache holds one entry per case: the stale one is gone."""
    export = run_copy / "cfd_exports" / "alpha2.5_mach0.4.frp"
    export.write_text(export.read_text() + "\n")
    result = snakemake(run_copy)
    assert result.returncode == 0, result.stderr[-3000:]
    assert len(list((run_copy / "build" / "cache" / "cases").glob("*.json"))) == 18


# --- the OpenFOAM and SU2 forms of the example (tvcaero example --form ...) ------------------


@pytest.mark.parametrize("form", ["openfoam", "su2"])
def test_open_solver_forms_of_the_example_give_the_committed_fits(tmp_path, form):
    """`tvcaero example cfd_exports --form F`, then `snakemake --configfile
    cfd_exports/F/config.yaml`: the whole pipeline (manifest of case folders or histories with
    their cfgs, reader, window means, reduction, fits) gives every case's C_L, C_D, C_M of the
    committed Forces-report fits/ to 1e-6, and its fitted parameters to 1e-4 (C_M's A and B
    are correlated 0.999: a 1e-7 change in the data moves them by 1e-6)."""
    from tvcaero.cli import main

    directory = copy_workflow(tmp_path)
    assert main(["example", str(directory / "cfd_exports"), "--form", form]) == 0
    result = snakemake(directory, "--configfile", f"cfd_exports/{form}/config.yaml")
    assert result.returncode == 0, result.stderr[-4000:]
    cases = pd.read_csv(directory / "fits/cases.csv")
    committed = _committed_cases()
    assert len(cases) == len(committed) == 18
    assert cases["converged"].tolist() == [True] * 18
    key = committed["case"].str.removesuffix(".frp")
    mine = cases.assign(case=cases["file"].str.split("/").str[0]).set_index("case").loc[key]
    for name in ("CL", "CD", "CM"):
        expected = committed[name].to_numpy()
        assert mine[name].to_numpy() == pytest.approx(expected, rel=1e-6, abs=1e-12), name
    fitted = json.loads((directory / "fits/coefficients.json").read_text())["coefficients"]
    reference = json.loads(committed_bytes("fits/coefficients.json"))["coefficients"]
    for name, block in reference.items():
        for parameter, entry in block["parameters"].items():
            got = fitted[name]["parameters"][parameter]["value"]
            assert got == pytest.approx(entry["value"], rel=1e-4), (name, parameter)

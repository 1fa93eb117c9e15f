"""The steps the rules of workflow/rules/products.smk call, called in turn as plain functions:
each reads its inputs from the files the step before it wrote, and together they write the
run's intermediate files and every product byte for byte; the fit validates the coefficients
document once and the products downstream of it read only the files their rules declare."""

from __future__ import annotations

import json
from pathlib import Path

from conftest import ROOT
from tvcaero.cases.manifest import case_entries, read_manifest
from tvcaero.files import package_data
from tvcaero.fit import document
from tvcaero.model import evaluator as model
from tvcaero.pipeline import steps
from tvcaero.products.names import (
    FIGURE_FORMATS,
    FIGURES,
    FIT_FILES,
    REGRESSION_TABLE_FILES,
    TABLE_FILES,
)
from tvcaero.settings.config import load_settings
from tvcaero.settings.configfile import read_config


def test_the_steps_in_turn_write_the_runs_files(finished_run, tmp_path, monkeypatch):
    """From the run's exports (with an empty case cache): reduce, fit, tables, lookup tables and
    figures write the run's records, histories, leave-one-out errors and products; the fit
    validates its document once, and the products after it each once at most (only the
    lookup tables' AeroModel does), reading what their rules declare."""
    validations = []

    def counted(*args, **kwargs):
        validations.append(args[1:])
        return validate(*args, **kwargs)

    settings = load_settings(*read_config(ROOT / "config.yaml", [], {}))
    manifest = read_manifest(
        finished_run / settings.manifest, max_alpha_deg=settings.fit.max_alpha_deg
    )
    validate = document.validate_coefficients
    monkeypatch.setattr(model, "validate_coefficients", counted)
    monkeypatch.setattr(document, "validate_coefficients", counted)
    build, fits = tmp_path / "build", tmp_path / "build" / "fits"
    fits.mkdir(parents=True)
    records, histories, loo = (str(build / n) for n in ("cases.json", "histories.json", "loo.json"))
    steps.reduce_cases_step(
        case_entries(manifest, settings.freestream),
        records,
        histories,
        settings=settings.products.reduction,
        cache=str(build / "cache"),
    )
    fit_files = {key: str(fits / name) for key, name in FIT_FILES.items()}
    steps.fit_files_step(records, fit_files, loo, settings=settings.products)
    assert len(validations) == 1
    coefficients = fit_files["coefficients"]
    tables = {key: str(fits / name) for key, name in REGRESSION_TABLE_FILES.items()}
    steps.tables_step(coefficients, tables)
    steps.lookup_tables_step(coefficients, settings.products.tables, str(build / "tables"))
    assert len(validations) == 2
    style = str(package_data("tvcaero.mplstyle"))
    steps.figures_step(coefficients, records, loo, style, str(build / "figures"), processes=2)

    run = finished_run / "build"
    for name in ("cases.json", "histories.json", "loo_errors.json"):
        mine = build / ("loo.json" if name == "loo_errors.json" else name)
        assert mine.read_bytes() == (run / name).read_bytes(), name
    assert (build / "histories.json").read_text() == "{}\n"  # no histories here
    published = finished_run / "fits"
    figures = [f"figures/{n}.{e}" for n in FIGURES if n != "convergence" for e in FIGURE_FORMATS]
    names = [*FIT_FILES.values(), *REGRESSION_TABLE_FILES.values(), *figures]
    names += [f"tables/{t}" for t in TABLE_FILES]
    for name in names:
        assert (build / "fits" / name if "/" not in name else build / name).read_bytes() == (
            published / name
        ).read_bytes(), name
    produced = {p.relative_to(build).as_posix() for p in build.rglob("*") if p.is_file()}
    assert {p for p in produced if not p.startswith("cache/")} == {
        *(f"fits/{n}" for n in names if "/" not in n),
        *(n for n in names if "/" in n),
        "cases.json",
        "histories.json",
        "loo.json",
    }
    assert sorted(json.loads(Path(loo).read_text())) == ["CD", "CL", "CM"]

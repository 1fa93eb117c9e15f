"""The products job reads what it is handed: the case records go in memory from the reduction to
the fit, and the fitted model and the records to the tables, lookup tables and figures; the
coefficients document is validated once."""

from __future__ import annotations

import json
from pathlib import Path

import pandas as pd

from conftest import ROOT
from tvcaero.cases.manifest import case_entries, read_manifest
from tvcaero.files import package_data
from tvcaero.fit import document
from tvcaero.model import evaluator as model
from tvcaero.pipeline.steps import products_step
from tvcaero.products.names import FIT_FILES, TABLE_FILES
from tvcaero.settings.config import load_settings
from tvcaero.settings.configfile import read_config


def test_products_validate_once_read_nothing_back_and_equal_the_run(
    finished_run, tmp_path, monkeypatch
):
    """From the run's exports (with an empty case cache), products_step writes the run's case
    records and every product of that run byte for byte, validates the document once (it did
    three times: after the fit, in the lookup tables' AeroModel, in the figures) and reads
    neither the case records, the coefficients file nor cases.csv back."""
    validations = []

    def counted(*args, **kwargs):
        validations.append(args[1:])
        return validate(*args, **kwargs)

    settings = load_settings(*read_config(ROOT / "config.yaml", [], {}))
    manifest = read_manifest(
        finished_run / settings.manifest, max_alpha_deg=settings.fit.max_alpha_deg
    )
    cases = case_entries(manifest, settings.freestream)
    validate = document.validate_coefficients
    monkeypatch.setattr(model, "validate_coefficients", counted)
    monkeypatch.setattr(document, "validate_coefficients", counted)
    monkeypatch.setattr(pd, "read_csv", lambda *a, **k: (_ for _ in ()).throw(AssertionError(a)))
    monkeypatch.setattr(document, "load_json", lambda *a: (_ for _ in ()).throw(AssertionError(a)))
    monkeypatch.setattr(json, "load", lambda *a: (_ for _ in ()).throw(AssertionError(a)))
    products_step(
        cases,
        str(package_data("tvcaero.mplstyle")),
        records=str(tmp_path / "cases.json"),
        histories=str(tmp_path / "histories.json"),
        cache=str(tmp_path / "cache"),
        fit_outputs={key: str(tmp_path / name) for key, name in FIT_FILES.items()},
        figures=str(tmp_path / "figures"),
        tables=str(tmp_path / "tables"),
        settings=settings.products,
        processes=2,
    )
    records = (finished_run / "build" / "cases.json").read_bytes()
    assert (tmp_path / "cases.json").read_bytes() == records
    assert len(validations) == 1
    published = finished_run / "fits"
    names = [*FIT_FILES.values(), *(f"tables/{t}" for t in TABLE_FILES)]
    names += [p.relative_to(published).as_posix() for p in (published / "figures").iterdir()]
    for name in names:
        assert (tmp_path / name).read_bytes() == (published / name).read_bytes(), name
    produced = {p.relative_to(tmp_path).as_posix() for p in tmp_path.rglob("*") if p.is_file()}
    assert produced - {p for p in produced if p.startswith("cache/")} == {
        *names,
        "cases.json",
        "histories.json",
    }
    assert not any(Path(n).stem == "convergence" for n in names)  # no histories here
    assert (tmp_path / "histories.json").read_text() == "{}\n"

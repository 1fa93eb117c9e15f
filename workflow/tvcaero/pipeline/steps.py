"""The pipeline's steps as plain functions: each Snakemake script is one call to one of these.

Every step takes its inputs, outputs and settings as arguments (so a test or a user can call
it without Snakemake), writes its outputs atomically, and reports bad input as a
:class:`~tvcaero.errors.TvcaeroError` naming the file; :func:`tvcaero.logs.run_logged` runs a
step with the rule's log file and turns such an error into one clear line and a failed job.
"""

from __future__ import annotations

import json
import logging
import time
from collections.abc import Iterator, Mapping, Sequence
from contextlib import contextmanager
from pathlib import Path
from typing import TYPE_CHECKING, Any

from tvcaero.errors import ReductionError, TvcaeroError
from tvcaero.files import dumps_json, sha256, write_atomic
from tvcaero.settings.params import to_plain

if TYPE_CHECKING:
    import pandas as pd

    from tvcaero.cases.caserecord import CaseRecord
    from tvcaero.fit.comparison import Comparison, LooErrors
    from tvcaero.fit.fitting import FitResult
    from tvcaero.fit.view import FittedView
    from tvcaero.model.evaluator import AeroModel
    from tvcaero.settings.config import FitSettings, ProductSettings, ReductionSettings, TableGrid

log = logging.getLogger("tvcaero")


def reduce_cases_step(
    cases: dict[str, dict],
    output: str,
    histories: str,
    *,
    settings: ReductionSettings,
    cache: str,
) -> tuple[list[CaseRecord], dict[str, dict[str, dict]]]:
    """Reduce every case and write the records, sorted by case, to `output`
    (:func:`tvcaero.cases.caserecord.write_records`) and the report-file histories of those that
    have them to `histories` (:func:`tvcaero.cases.caserecord.write_histories`); the records and
    the histories (case → quantity → window statistics with the history).

    `cases` maps each case to its ``file`` (as the manifest names it), ``exports`` (its files)
    and ``state``. A case whose exports, state and settings are unchanged since it was last
    reduced is read back from `cache` (a :class:`~tvcaero.cases.cache.RecordCache` keyed by their
    SHA-256), so one changed export costs one reduction, not one per case. Every failing case
    is reported, not only the first.

    The cache holds only what the exports' content determines (a record without its ``case``
    and ``file``, and its histories); each record's ``case`` and ``file`` are those of the
    manifest now.
    """
    from tvcaero.cases.cache import RecordCache
    from tvcaero.cases.caserecord import CaseRecord, write_histories, write_records

    store = RecordCache(cache)
    records, case_histories, problems, keys, reduced = [], {}, [], [], 0
    case_keys = _CaseKeys(to_plain(settings))
    for case, entry in sorted(cases.items()):
        digests = {path: sha256(path) for path in entry["exports"]}
        key = case_keys.of(entry["state"], digests)
        keys.append(key)
        content = store.get(key)
        if content is None:
            try:
                record, stats = reduce_case_record(
                    entry["exports"],
                    case=case,
                    file=entry["file"],
                    state=entry["state"],
                    settings=settings,
                    digests=digests,
                )
            except TvcaeroError as e:
                problems.append(str(e))
                continue
            named = record.to_json()
            rest = {k: v for k, v in named.items() if k not in ("case", "file")}
            content = dumps_json({"record": rest, "histories": stats}, compact=True).rstrip("\n")
            store.put(key, content)
            reduced += 1
        cached = json.loads(content)
        names = {"case": case, "file": entry["file"]}
        records.append(CaseRecord.from_json({**cached["record"], **names}))
        if cached["histories"]:
            case_histories[case] = cached["histories"]
    store.keep_only(keys)  # entries of cases no longer as they were
    if problems:
        listed = "\n".join(f"  - {p}" for p in problems)
        raise TvcaeroError(f"{len(problems)} of {len(cases)} cases cannot be reduced:\n{listed}")
    log.info(
        "%d cases: %d reduced, %d unchanged (from %s)",
        len(cases),
        reduced,
        len(cases) - reduced,
        cache,
    )
    write_records(output, records)
    write_histories(histories, case_histories)
    for record in records:  # in the log, which a failed fit leaves (unlike `output`)
        loads = record.loads
        log.info(
            "%s (alpha %g deg, Mach %g): CL=%.6g CD=%.6g CM=%.6g",
            record.file,
            record.state.alpha_deg,
            record.state.mach,
            loads.CL,
            loads.CD,
            loads.CM,
        )
    return records, case_histories


#: The layout of a cache entry, in the cache key: raised when it changes (2: the field
#: ``reconstructed``; 3: the record and its histories apart), so that no cached entry of an
#: older layout is used.
_RECORD_LAYOUT = 3


class _CaseKeys:
    """The cache keys of one reduction's cases: the SHA-256 of everything a case's record is
    derived from. First what every case shares, encoded and hashed once: the settings (their
    plain form, :func:`tvcaero.settings.params.to_plain`), the tvcaero version and the record
    layout; then the case's own: its exports' paths within the case (from their common folder,
    so moving a case keeps its key, but renaming an OpenFOAM time directory, which is a
    restart's start time, does not) and bytes, and its state."""

    def __init__(self, settings: Any) -> None:
        import hashlib

        from tvcaero.version import version

        shared = json.dumps([settings, version(), _RECORD_LAYOUT], sort_keys=True)
        self._shared = hashlib.sha256(shared.encode())

    def of(self, state: dict, digests: Mapping[str, str]) -> str:
        """The key of the case in `state` whose exports have the SHA-256 `digests` (path →
        digest)."""
        import os

        absolute = {os.path.abspath(path): digest for path, digest in digests.items()}
        common = os.path.commonpath([os.path.dirname(path) for path in absolute])
        files = sorted(
            (Path(os.path.relpath(path, common)).as_posix(), digest)
            for path, digest in absolute.items()
        )
        key = self._shared.copy()
        key.update(json.dumps([files, state], sort_keys=True).encode())
        return key.hexdigest()


def reduce_case_record(
    exports: Sequence[str],
    *,
    case: str,
    file: str,
    state: dict,
    settings: ReductionSettings,
    digests: Mapping[str, str] | None = None,
) -> tuple[CaseRecord, dict[str, dict]]:
    """One case's record (loads, coefficients, convergence verdict and window statistics) from
    its exports (Forces reports, transcripts, report files): its files read
    (:func:`tvcaero.cases.readers.read_case`), reduced (:func:`tvcaero.cases.reduce.reduce_case`);
    and the window statistics with their histories
    (:func:`tvcaero.cases.caserecord.histories_of`). `digests` are the exports' SHA-256 (path →
    digest) when the caller has them (the cache key's), else they are read here."""
    import dataclasses

    from tvcaero.cases.caserecord import CaseRecord, WindowSummary, histories_of
    from tvcaero.cases.convergence import converged
    from tvcaero.cases.readers.dispatch import read_case
    from tvcaero.cases.reduce import FlightState, reduce_case

    loads = read_case(exports, settings, case)
    flight = FlightState(**state)
    try:
        result = reduce_case(loads, flight, frame=settings.frame, reference=settings.reference)
    except ReductionError as e:
        raise ReductionError(f"{', '.join(sorted(exports))}: {e}") from e
    stats = loads.statistics
    used = tuple(_within_case(where, exports) for where in result.tables_used)
    record = CaseRecord(
        case=case,
        file=file,
        sha256=_combined_sha256(digests or {path: sha256(path) for path in exports}),
        state=flight,
        loads=dataclasses.replace(result, tables_used=used),
        converged=converged(stats, settings.convergence),
        convergence={name: WindowSummary.of(s) for name, s in sorted(stats.items())},
        reconstructed=loads.reconstructed,  # marked as the example's data, not CFD
    )
    return record, histories_of(stats)


def _within_case(where: str, exports: Sequence[str]) -> str:
    """A table's ``<export>, line N`` with the export named as in its case (its file name), so
    that the record depends only on what the cache key covers, not on where the case is."""
    path, separator, line = where.rpartition(", line ")
    names = {str(p): Path(p).name for p in exports}
    return f"{names.get(path, path)}{separator}{line}"


def _combined_sha256(digests: Mapping[str, str]) -> str:
    """SHA-256 of the one export, or of the sorted (name, SHA-256) list of a case folder's files,
    from the exports' SHA-256 `digests` (path → digest)."""
    if len(digests) == 1:
        (digest,) = digests.values()
        return digest
    import hashlib

    listing = "".join(f"{Path(p).name}\t{digests[p]}\n" for p in sorted(digests))
    return hashlib.sha256(listing.encode()).hexdigest()


def case_frame(records: Sequence[CaseRecord]) -> pd.DataFrame:
    """The case records as a frame (a row of :meth:`CaseRecord.to_json` each) sorted by Mach, α
    and case: the order of the fit, of ``fits/cases.csv`` and of the figures."""
    import pandas as pd

    return pd.DataFrame([r.to_json() for r in records]).sort_values(
        ["mach", "alpha_deg", "case"], kind="stable"
    )


def fit_step(
    records: Sequence[CaseRecord], outputs: Mapping[str, str], settings: ProductSettings
) -> tuple[AeroModel, pd.DataFrame, list[Comparison]]:
    """Fit the configured models (`settings.fit.models`) to every case (`records`, as
    :func:`reduce_cases_step` returns them), pass them through the quality gates
    (:mod:`tvcaero.fit.quality`; a failed gate raises before anything is written), compare every
    candidate model, and write the fit's files to `outputs` (by their names in
    :data:`tvcaero.products.names.FIT_FILES`; the comparison's two only when given): the
    coefficients file (validated once, here), the case table and the comparison; the model, the case
    records as a frame (:func:`case_frame`) and the comparison rows, for the products drawn
    from them (:func:`regression_tables`, the lookup tables, the figures)."""
    from tvcaero.fit import quality
    from tvcaero.fit.document import coefficients_document, quality_block
    from tvcaero.model.evaluator import AeroModel
    from tvcaero.products import tables

    frame = case_frame(records)
    fit, reduction = settings.fit, settings.reduction
    fits = _fit_all(frame, fit)
    comparison = _compare_all(frame, fits)
    fits, comparison, selections = _select_all(frame, fits, comparison, fit.min_delta_aicc)
    errors = {
        name: quality.case_errors(
            result.spec, frame["alpha_deg"], frame[name], result.fitted, result.loo
        )
        for name, result in fits.items()
    }
    verdicts = quality.judge(fits, errors, frame, fit.quality)
    document = coefficients_document(
        fits,
        frame.to_dict("records"),
        reference=reduction.reference,
        geometry=settings.geometry,
        damping=settings.damping,
        half_domain=reduction.half_domain,
        convergence=reduction.convergence,
        model=settings.model,
        quality=quality_block(fit, verdicts),
        model_form_percent=fit.model_form_percent,
    )
    evaluator = AeroModel(document, "coefficients document")  # checks it against the schema
    write_atomic(outputs["coefficients"], dumps_json(document))
    case_table = tables.case_table(frame, errors)
    write_atomic(outputs["cases"], case_table.to_csv(index=False, lineterminator="\n"))
    if "comparison_csv" in outputs and "comparison_md" in outputs:
        write_atomic(outputs["comparison_csv"], tables.comparison_csv(comparison))
        write_atomic(outputs["comparison_md"], tables.comparison_markdown(comparison, selections))
    return evaluator, frame, comparison


def _fit_all(frame: pd.DataFrame, fit: FitSettings) -> dict[str, FitResult]:
    """Each coefficient's configured model fitted to the cases of `frame`, once the Mach
    coverage gate has passed (:func:`tvcaero.fit.quality.check_mach_coverage`)."""
    from tvcaero.aero.models import MODELS, resolve
    from tvcaero.fit import quality
    from tvcaero.fit.fitting import fit_coefficient

    chosen = {name: getattr(fit.models, name) for name in MODELS}
    quality.check_mach_coverage(frame, {n: resolve(n, c) for n, c in chosen.items()})
    where = (frame["alpha_deg"], frame["mach"])
    fits = {
        name: fit_coefficient(name, *where, frame[name], frame["file"], choice)
        for name, choice in chosen.items()
    }
    for result in fits.values():
        log.info(
            "%s (%s): %s, MRE %.3f %%", result.name, result.model, result.values, result.mre_percent
        )
    return fits


def _compare_all(frame: pd.DataFrame, fits: dict[str, FitResult]) -> list[Comparison]:
    """Every built-in candidate of each coefficient fitted to the same cases
    (:func:`tvcaero.fit.fitting.compare_models`); a candidate that does not fit is logged."""
    from tvcaero.fit.comparison import compare_models

    where = (frame["alpha_deg"], frame["mach"])
    comparison = [
        row
        for name, result in fits.items()
        for row in compare_models(name, *where, frame[name], result, frame["file"])
    ]
    for row in comparison:
        if row.error:
            log.warning(
                "model comparison: %s %s did not fit: %s", row.coefficient, row.model, row.error
            )
    return comparison


def _select_all(frame: pd.DataFrame, fits, comparison, min_delta_aicc: float):
    """The selection rule (:func:`tvcaero.fit.fitting.select`) for each coefficient: where another
    candidate wins, it is fitted with its uncertainty and published instead, and its row is
    marked selected; the fits, the comparison rows and the selections (logged)."""
    import dataclasses

    from tvcaero.fit.comparison import select
    from tvcaero.fit.fitting import fit_coefficient

    where = (frame["alpha_deg"], frame["mach"])
    fits, rows, selections = dict(fits), list(comparison), []
    for name in list(fits):
        own = [r for r in rows if r.coefficient == name]
        chosen = select(own, min_delta_aicc)
        selections.append(chosen)
        log.info("model selection: %s: %s", name, chosen.reason)
        if chosen.model == fits[name].model:
            continue
        fits[name] = fit_coefficient(name, *where, frame[name], frame["file"], chosen.model)
        rows = [
            dataclasses.replace(r, selected=r.model == chosen.model,
                                fit=fits[name] if r.model == chosen.model else r.fit)
            if r.coefficient == name
            else r
            for r in rows
        ]  # fmt: skip
    return fits, rows, selections


def regression_tables(view: FittedView, outputs: Mapping[str, str]) -> None:
    """Write the regression tables of the fitted model `view` (:mod:`tvcaero.products.tables`) to
    `outputs`, by their names in :data:`tvcaero.products.names.REGRESSION_TABLE_FILES`."""
    from tvcaero.products import tables

    write_atomic(outputs["table_csv"], tables.to_csv(view))
    write_atomic(outputs["table_md"], tables.to_markdown(view))
    write_atomic(outputs["table_tex"], tables.to_latex(view))


# --- the per-step rules (workflow/rules/products.smk): each reads its inputs from files ---


def fit_files_step(
    records: str, outputs: Mapping[str, str], loo: str, *, settings: ProductSettings
) -> None:
    """Rule fit: the fit of the case records in the file `records` (:func:`fit_step`, its files
    to `outputs`) and the model comparison's leave-one-out errors, which only their figure
    reads, to `loo` (:func:`write_loo_errors`)."""
    from tvcaero.cases.caserecord import read_records
    from tvcaero.fit.comparison import loo_errors

    with _timed("fit"):
        _, frame, comparison = fit_step(read_records(records), outputs, settings)
        write_loo_errors(loo, loo_errors(comparison, frame))


def write_loo_errors(path: str, errors: LooErrors) -> None:
    """Write the leave-one-out errors (:func:`tvcaero.fit.fitting.loo_errors`) as JSON, in their
    order, a case's NaN (not measured) as null."""
    plain = {
        name: {
            label: [None if v != v else float(v) for v in values] for label, values in by.items()
        }
        for name, by in errors.items()
    }
    write_atomic(path, dumps_json(plain, compact=True))


def read_loo_errors(path: str) -> LooErrors:
    """The leave-one-out errors :func:`write_loo_errors` wrote."""
    import numpy as np

    data = json.loads(Path(path).read_text(encoding="utf-8"))
    return {
        name: {label: np.array(values, dtype=float) for label, values in by.items()}
        for name, by in data.items()
    }


def tables_step(coefficients: str, outputs: Mapping[str, str]) -> None:
    """Rule tables: the regression tables (:func:`regression_tables`) of the coefficients file."""
    from tvcaero.fit.view import FittedView

    with _timed("regression tables"):
        regression_tables(FittedView.of(_document(coefficients)), outputs)


def lookup_tables_step(coefficients: str, grid: TableGrid, directory: str) -> None:
    """Rule lookup_tables: the lookup tables (:func:`tvcaero.products.lookup.write_tables`) of the
    coefficients file on `grid`, into the folder `directory`."""
    from tvcaero.model.evaluator import AeroModel
    from tvcaero.products.lookup import write_tables

    with _timed("lookup tables"):
        write_tables(AeroModel.from_json(coefficients), grid, directory, Path(coefficients).name)


def figures_step(
    coefficients: str, records: str, loo: str, style: str, directory: str, *, processes: int
) -> None:
    """Rule figures: the figures of the coefficients file with the case `records` as markers
    and the leave-one-out errors `loo` (:data:`tvcaero.products.names.FIGURES` but the convergence
    figure, :func:`convergence_figure_step`), into the folder `directory`, drawn in the figure
    pool (:mod:`tvcaero.products.drawer`; up to `processes` workers where none was started)."""
    from tvcaero.cases.caserecord import read_records
    from tvcaero.fit.view import FittedView
    from tvcaero.products.drawer import draw, figure_pool
    from tvcaero.products.names import FIGURES

    with _timed("figures"):
        view = FittedView.of(_document(coefficients))
        frame = case_frame(read_records(records))
        names = [name for name in FIGURES if name != "convergence"]
        with figure_pool(processes) as pool:
            draw(names, view, frame, {}, read_loo_errors(loo), directory, style, pool)


def convergence_figure_step(
    coefficients: str, records: str, histories: str, style: str, directory: str
) -> None:
    """Rule convergence_figure: the convergence figure of the report-file `histories` (the cases
    that failed the drift limit of the coefficients file marked, from the `records`), into the
    folder `directory`, drawn in the figure pool (:mod:`tvcaero.products.drawer`)."""
    from tvcaero.cases.caserecord import read_records
    from tvcaero.fit.view import FittedView
    from tvcaero.products.drawer import draw, figure_pool

    with _timed("convergence figure"):
        view = FittedView.of(_document(coefficients))
        frame = case_frame(read_records(records))
        stats = json.loads(Path(histories).read_text(encoding="utf-8"))
        with figure_pool(1) as pool:
            draw(["convergence"], view, frame, stats, None, directory, style, pool)


def _document(coefficients: str) -> dict[str, Any]:
    """The coefficients file the fit wrote (and validated)."""
    return json.loads(Path(coefficients).read_text(encoding="utf-8"))


@contextmanager
def _timed(part: str) -> Iterator[None]:
    """Log the wall time of the block as ``time of <part>: <seconds> s``."""
    start = time.perf_counter()
    yield
    log.info("time of %s: %.3f s", part, time.perf_counter() - start)

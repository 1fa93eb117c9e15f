"""The pipeline's steps as plain functions: each Snakemake script is one call to one of these.

Every step takes its inputs, outputs and settings as arguments (so a test or a user can call
it without Snakemake), writes its outputs atomically, and reports bad input as a
:class:`~tvcaero.errors.TvcaeroError` naming the file. :func:`run_logged` runs a step with the
rule's log file and turns such an error into one clear line and a failed job.
"""

from __future__ import annotations

import logging
import sys
from collections.abc import Callable, Sequence
from pathlib import Path
from typing import Any

from .errors import ReductionError, TvcaeroError
from .files import dumps_json, sha256, write_atomic

log = logging.getLogger("tvcaero")


def reduce_case_step(
    export: str, output: str, *, case: str, file: str, state: dict, reduction: dict
) -> None:
    """Read one case's export and write its loads and coefficients as JSON to `output`."""
    from .fluent import read_blocks
    from .reduce import FlightState, reduce_case

    blocks = read_blocks(export)
    log.info("%s: %d force/moment tables", export, len(blocks))
    try:
        result = reduce_case(blocks, FlightState(**state), **reduction)
    except ReductionError as e:
        raise ReductionError(f"{export}: {e}") from e
    record = {"case": case, "file": file, "sha256": sha256(export), **state, **result.as_dict()}
    record["tables_used"] = list(record["tables_used"])
    log.info("%s: CL=%.6g CD=%.6g CM=%.6g", case, result.CL, result.CD, result.CM)
    write_atomic(output, dumps_json(record))


def fit_step(
    case_records: Sequence[str],
    *,
    coefficients: str,
    cases: str,
    table_csv: str,
    table_md: str,
    table_tex: str,
    reference: dict,
    reference_text: dict,
    half_domain: bool,
    geometry: dict,
    geometry_text: dict,
    damping: dict,
) -> None:
    """Fit the models to every case and write the coefficients file (with the damping inputs
    `geometry` [m] and options `damping`), the case table and the regression tables."""
    import json

    import pandas as pd

    from . import tables
    from .export import coefficients_document, dynamic_block, validate_coefficients
    from .fitting import fit_coefficient
    from .models import MODELS

    records = [json.loads(Path(p).read_text()) for p in sorted(case_records)]
    frame = pd.DataFrame(records).sort_values(["mach", "alpha_deg", "case"], kind="stable")
    records = frame.to_dict("records")
    fits = {
        name: fit_coefficient(name, frame["alpha_deg"], frame["mach"], frame[name])
        for name in MODELS
    }
    for fit in fits.values():
        log.info("%s: %s, MRE %.3f %%", fit.name, fit.values, fit.mre_percent)
    dynamic = dynamic_block(geometry, geometry_text, damping)
    document = coefficients_document(fits, records, reference, reference_text, half_domain, dynamic)
    validate_coefficients(document)
    write_atomic(coefficients, dumps_json(document))
    write_atomic(cases, case_table(frame).to_csv(index=False, lineterminator="\n"))
    write_atomic(table_csv, tables.to_csv(document))
    write_atomic(table_md, tables.to_markdown(document))
    write_atomic(table_tex, tables.to_latex(document))


#: Columns of ``fits/cases.csv`` and their names there (units in the names).
CASE_COLUMNS = {
    "case": "case",
    "file": "file",
    "alpha_deg": "alpha_deg",
    "mach": "mach",
    "pressure": "pressure_pa",
    "temperature": "temperature_k",
    "density": "density_kg_m3",
    "velocity": "velocity_m_s",
    "dynamic_pressure": "dynamic_pressure_pa",
    "lift": "lift_n",
    "drag": "drag_n",
    "pitching_moment": "pitching_moment_nm",
    "CL": "CL",
    "CD": "CD",
    "CM": "CM",
}


def case_table(frame):
    """The per-case table of ``fits/cases.csv``: state, dimensional loads, coefficients."""
    return frame[list(CASE_COLUMNS)].rename(columns=CASE_COLUMNS)


def figures_step(coefficients: str, cases: str, style: str, outputs: Sequence[str]) -> None:
    """Draw Figures 5–8 from the coefficients file and the case table into the outputs' folder."""
    import pandas as pd

    from .export import load_json, validate_coefficients
    from .figures import figure_paths, write_figures

    document = load_json(coefficients)
    validate_coefficients(document, coefficients)
    frame = pd.read_csv(cases).rename(columns={v: k for k, v in CASE_COLUMNS.items()})
    directory = Path(outputs[0]).parent
    expected = sorted(map(str, figure_paths(directory)))
    if sorted(map(str, outputs)) != expected:
        raise TvcaeroError(f"the figures rule must declare exactly {expected}")
    write_figures(document, frame, directory, style)


def run_logged(log_file: str, step: Callable[..., None], *args: Any, **kwargs: Any) -> None:
    """Run `step` with logging to `log_file` and stderr; exit 1 with one line on bad input."""
    logging.basicConfig(
        level=logging.INFO,
        format="%(asctime)s %(levelname)s %(message)s",
        handlers=[logging.FileHandler(log_file, mode="w"), logging.StreamHandler(sys.stderr)],
        force=True,
    )
    try:
        step(*args, **kwargs)
    except TvcaeroError as e:
        log.error("%s", e)
        sys.exit(1)
    except Exception:
        log.exception("unexpected error (please report it with this log)")
        raise

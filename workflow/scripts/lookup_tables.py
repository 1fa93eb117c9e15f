"""Snakemake script of rule lookup_tables: coefficients -> Mach x alpha tables (CSV)."""

from pathlib import Path

from tvcaero.export.lookup import write_tables
from tvcaero.steps import run_logged

sm = snakemake  # noqa: F821  (injected by Snakemake)
run_logged(
    sm.log[0], write_tables, sm.input.coefficients, sm.params.grid, Path(sm.output[0]).parent
)

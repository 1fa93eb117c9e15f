"""Snakemake script of rule products: the cases' exports -> case records, coefficients, tables,
lookup tables and figures."""

from pathlib import Path

from tvcaero.logs import run_logged
from tvcaero.pipeline.steps import products_step
from tvcaero.products.names import FIT_FILES
from tvcaero.settings.config import ProductSettings
from tvcaero.settings.params import from_plain
from tvcaero.workarounds.exitgc import leave_objects_to_exit

sm = snakemake  # noqa: F821  (injected by Snakemake)
run_logged(
    sm.log[0],
    products_step,
    sm.params.cases,
    sm.input.style,
    records=sm.output.records,
    histories=sm.output.histories,
    cache=sm.params.cache,
    fit_outputs={name: sm.output[name] for name in FIT_FILES},
    figures=sm.output.figures,
    tables=str(Path(sm.output.tables[0]).parent),
    settings=from_plain(ProductSettings, sm.params.settings),
    processes=sm.threads,
)
leave_objects_to_exit()  # the job is done: its exit skips the libraries' objects

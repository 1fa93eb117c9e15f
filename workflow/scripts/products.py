"""Snakemake script of rule products: the cases' exports -> case records, coefficients, tables,
lookup tables and figures."""

from pathlib import Path

from tvcaero.config import (
    ConvergencePolicy,
    DampingOptions,
    FitSettings,
    Geometry,
    ModelSettings,
    ReductionSettings,
    Reference,
    TableGrid,
)
from tvcaero.exitgc import leave_objects_to_exit
from tvcaero.params import from_plain
from tvcaero.steps import products_step, run_logged

sm = snakemake  # noqa: F821  (injected by Snakemake)
params = sm.params
fit_outputs = (
    "coefficients",
    "cases",
    "table_csv",
    "table_md",
    "table_tex",
    "comparison_csv",
    "comparison_md",
)
run_logged(
    sm.log[0],
    products_step,
    params.cases,
    sm.input.style,
    records=sm.output.records,
    reduction=from_plain(ReductionSettings, params.reduction),
    cache=params.cache,
    fit_outputs={name: sm.output[name] for name in fit_outputs},
    figures=sm.output.figures,
    tables=str(Path(sm.output.tables[0]).parent),
    grid=from_plain(TableGrid, params.grid),
    reference=from_plain(Reference, params.reference),
    half_domain=params.half_domain,
    geometry=from_plain(Geometry, params.geometry),
    damping=from_plain(DampingOptions, params.damping),
    convergence=from_plain(ConvergencePolicy, params.convergence),
    model=from_plain(ModelSettings, params.model),
    fit=from_plain(FitSettings, params.fit),
    processes=sm.threads,
)
leave_objects_to_exit()  # the job is done: its exit skips the libraries' objects

"""Snakemake script of rule reduce_cases: every case's exports -> build/cases.json."""

from tvcaero.steps import reduce_cases_step, run_logged

sm = snakemake  # noqa: F821  (injected by Snakemake)
run_logged(
    sm.log[0],
    reduce_cases_step,
    sm.params.cases,
    sm.output.records,
    reduction=sm.params.reduction,
    reports=sm.params.reports,
    cache=sm.params.cache,
)

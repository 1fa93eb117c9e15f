"""Snakemake script of rule reduce_cases: every case's exports -> build/cases.json."""

from tvcaero.config import ReductionSettings
from tvcaero.params import from_plain
from tvcaero.steps import reduce_cases_step, run_logged

sm = snakemake  # noqa: F821  (injected by Snakemake)
run_logged(
    sm.log[0],
    reduce_cases_step,
    sm.params.cases,
    sm.output.records,
    settings=from_plain(ReductionSettings, sm.params.reduction),
    cache=sm.params.cache,
)

"""Snakemake script of rule reduce_case: one export -> build/cases/{case}.json."""

from tvcaero.steps import reduce_case_step, run_logged

sm = snakemake  # noqa: F821  (injected by Snakemake)
run_logged(
    sm.log[0],
    reduce_case_step,
    list(sm.input.exports),
    sm.output.record,
    case=sm.params.case,
    file=sm.params.file,
    state=sm.params.state,
    reduction=sm.params.reduction,
    reports=sm.params.reports,
)

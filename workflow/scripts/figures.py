"""Snakemake script of rule figures: coefficients and case table -> Figs 5-8 (PNG, PDF)."""

from tvcaero.steps import figures_step, run_logged

sm = snakemake  # noqa: F821  (injected by Snakemake)
run_logged(
    sm.log[0],
    figures_step,
    sm.input.coefficients,
    sm.input.cases,
    sm.input.records,
    sm.input.style,
    list(sm.output),
)

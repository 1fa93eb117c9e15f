"""Snakemake script of rule fit: case records -> coefficients, case table, regression tables."""

from tvcaero.steps import fit_step, run_logged

sm = snakemake  # noqa: F821  (injected by Snakemake)
run_logged(
    sm.log[0],
    fit_step,
    sm.input.records,
    **dict(sm.output.items()),
    reference=sm.params.reference,
    reference_text=sm.params.reference_text,
    half_domain=sm.params.half_domain,
    geometry=sm.params.geometry,
    geometry_text=sm.params.geometry_text,
    damping=sm.params.damping,
    convergence=sm.params.convergence,
)

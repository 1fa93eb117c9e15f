"""Snakemake script of rule products: case records -> coefficients, tables, lookup tables and
figures."""

from tvcaero.steps import products_step, run_logged

sm = snakemake  # noqa: F821  (injected by Snakemake)
fit_outputs = ("coefficients", "cases", "table_csv", "table_md", "table_tex")
run_logged(
    sm.log[0],
    products_step,
    sm.input.records,
    sm.input.style,
    fit_outputs={name: sm.output[name] for name in fit_outputs},
    figures=list(sm.output.figures),
    tables=list(sm.output.tables),
    fit_settings={
        key: sm.params[key]
        for key in (
            "reference",
            "reference_text",
            "half_domain",
            "geometry",
            "geometry_text",
            "damping",
            "convergence",
            "max_mach",
        )
    },
    grid=sm.params.grid,
    processes=sm.threads,
)

"""The names of the products: one list, read by the code that writes them and by the workflow's
rules that declare them (``workflow/rules/``). Cheap to import: the Snakefile reads it while it
parses."""

from __future__ import annotations

#: The figures (:mod:`tvcaero.products.figures`), in drawing order; each is written in every format
#: of :data:`FIGURE_FORMATS`. ``convergence`` only when some case has report-file histories.
FIGURES = (
    "fig5_lift_vs_mach",
    "fig6_moment_vs_mach",
    "fig7_drag_vs_alpha",
    "fig8_lift_moment_surfaces",
    "model_comparison_loo",
    "convergence",
)
FIGURE_FORMATS = ("png", "pdf")
#: The figures from the slowest to draw to the fastest, the order a pool is handed them in so
#: that its workers finish together.
COSTLIEST_FIRST = (
    "fig8_lift_moment_surfaces",
    "convergence",
    "fig5_lift_vs_mach",
    "fig6_moment_vs_mach",
    "fig7_drag_vs_alpha",
    "model_comparison_loo",
)
#: The fit's files (:func:`tvcaero.pipeline.steps.fit_step`) in ``build/fits/`` and ``fits/``, by
#: the name of the fit rule's output (``workflow/rules/products.smk``) and of the step's argument:
#: the coefficients file, the case table, and the model comparison
#: (:func:`tvcaero.fit.fitting.compare_models`, :mod:`tvcaero.products.tables`; its figure of
#: leave-one-out errors is ``model_comparison_loo`` above).
FIT_FILES = {
    "coefficients": "coefficients.json",
    "cases": "cases.csv",
    "comparison_csv": "model_comparison.csv",
    "comparison_md": "model_comparison.md",
}
#: The regression tables of the coefficients file
#: (:func:`tvcaero.pipeline.steps.regression_tables`), beside the fit's files, by the name of the
#: tables rule's output.
REGRESSION_TABLE_FILES = {
    "table_csv": "regression_table.csv",
    "table_md": "regression_table.md",
    "table_tex": "regression_table.tex",
}
#: The lookup tables (:mod:`tvcaero.products.lookup`): a Mach × α grid per coefficient, and one
#: long table of every coefficient and rate derivative.
GRID_FILES = {"CL": "CL_mach_alpha.csv", "CD": "CD_mach_alpha.csv", "CM": "CM_mach_alpha.csv"}
LONG_FILE = "coefficients_long.csv"
TABLE_FILES = (*GRID_FILES.values(), LONG_FILE)

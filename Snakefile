# tvcaero: Fluent force reports -> fitted aerodynamic coefficient models.
#
#   cfd_exports/ (one export per case, listed in cases.csv)
#     -> build/cases/{case}.json   reduce_case: loads and C_L, C_D, C_M of one case
#     -> build/fits/, build/figures/   fit, figures: models, tables, Figs 5-8
#     -> fits/                     publish: copied only once every step has succeeded, so a
#                                  failed run leaves the last good results untouched
from snakemake.utils import min_version

min_version("9.20")


configfile: "config.yaml"


report: "workflow/report/workflow.rst"


include: "workflow/rules/common.smk"
include: "workflow/rules/reduce.smk"
include: "workflow/rules/products.smk"
include: "workflow/rules/publish.smk"


rule all:
    default_target: True
    input:
        rules.publish.output,

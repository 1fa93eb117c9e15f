# tvcaero: Fluent force reports -> fitted aerodynamic coefficient models.
#
#   cfd_exports/ (the exports of every case, listed in cases.csv)
#     -> build/cases.json          reduce_cases: loads and C_L, C_D, C_M of every case (a case
#                                  whose inputs did not change comes from build/cache/)
#     -> build/fits/, build/figures/, build/tables/
#                                  products: models, regression and lookup tables, figures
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


# Before the jobs of a real run (not a dry run): save the unit cache, drop the case cache if the
# reduction was forced (prepare_caches in workflow/rules/common.smk).
onstart:
    prepare_caches()


# Snakemake keeps the process alive for up to a second after the last job (a scheduler timer);
# the run is over here, so release it (tvcaero.steps.release_scheduler_timers).
onsuccess:
    release_scheduler_timers()


onerror:
    release_scheduler_timers()

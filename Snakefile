# tvcaero: CFD exports -> fitted aerodynamic coefficient models.
#
#   cfd_exports/ (the exports of every case, listed in cases.csv)
#     -> build/cases.json          reduce: the loads and C_L, C_D, C_M of every case (a case
#                                  whose inputs did not change comes from build/cache/)
#     -> build/fits/               fit: the models, the case table, the model comparison
#     -> build/fits/, build/tables/, build/figures/
#                                  tables, lookup_tables, figures, convergence_figure
#     -> fits/                     publish: swapped in whole (tvcaero.pipeline.publish) only once every
#                                  step has succeeded, so a failed or killed run leaves the
#                                  last good results untouched
# (workflow/rules/products.smk: run: rules, in threads of this process under the profile)
from snakemake.utils import min_version

min_version("9.20")


# No `configfile:` directive: Snakemake's loader would evaluate YTE templates (code) in
# config.yaml. workflow/rules/common.smk reads it as plain data (tvcaero.settings.configfile).
report: "workflow/report/workflow.rst"


include: "workflow/rules/common.smk"
include: "workflow/rules/products.smk"
include: "workflow/rules/publish.smk"
include: "workflow/rules/tvc.smk"  # targets tvc, montecarlo: not in the default run
include: "workflow/rules/cfd.smk"  # targets cfd, cfd_grid (a cfd block in config.yaml)
include: "workflow/rules/design.smk"  # targets envelope, suggest: not in the default run


rule all:
    default_target: True
    input:
        # the publish manifest, and the republish step too when fits/ no longer holds what
        # that manifest records (a file edited or deleted by hand)
        lambda wildcards: publish_targets(rules.publish.output[0], rules.republish.output[0]),


# Before the jobs of a real run (not a dry run): save the unit cache, drop the case cache if the
# reduction was forced (prepare_caches in workflow/rules/common.smk), start the figure pool
# (prepare_figure_pool), write the CFD's set-up.
onstart:
    prepare_caches()
    prepare_figure_pool()
    if SETTINGS.cfd is not None:
        write_setup(CFD_SETUP_FILE, CFD_SETUP)  # what the OpenFOAM jobs read (rules/cfd.smk)


# Snakemake keeps the process alive for up to a second after the last job (its scheduler's
# timer); the run is over here, so release it (tvcaero.workarounds.snakemake_timer), and leave the
# process's objects to its exit (tvcaero.workarounds.exitgc: its shutdown then skips collecting them).
onsuccess:
    stop_figure_pool()
    release_exit_timer(workflow.scheduler)
    leave_objects_to_exit()


onerror:
    stop_figure_pool()
    release_exit_timer(workflow.scheduler)
    # the next run runs every step again, so the same bad input fails again; not when only
    # TVC jobs failed (a killed Monte Carlo keeps the coefficients, so its finished chunks
    # are kept)
    if failed_rules(log) - TVC_RULES:
        forget_publish(
            [
                path
                for rule in (rules.reduce, *PRODUCT_RULES, rules.convergence_figure, rules.publish)
                for path in rule.output
            ]
        )
    print_failure(log)  # tvcaero's message of each failed job, as the last lines

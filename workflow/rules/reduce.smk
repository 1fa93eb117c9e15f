CASE_CACHE = "build/cache/cases"  # tvcaero.cache.RecordCache of the reductions


def prepare_caches():
    """Called by onstart (never in a dry run, and only when jobs are to run): save this parse's
    unit conversions, and drop the case cache when the reduction runs because the user forced
    it (--forceall, --forcerun reduce_cases, --force build/cases.json), so that every case is
    reduced again rather than read back."""
    from tvcaero.cache import RecordCache

    UNIT_CACHE.save()
    dag = workflow.dag
    jobs = [job for job in dag.needrun_jobs() if job.rule.name == "reduce_cases"]
    if any(dag.reason(job).forced for job in jobs):
        RecordCache(CASE_CACHE).clear()


rule reduce_cases:
    """Loads and coefficients of every case from its Fluent exports, in one job: a case whose
    inputs did not change is read back from build/cache/ (see tvcaero.steps.reduce_cases_step)."""
    input:
        exports=ALL_EXPORTS,
    output:
        records="build/cases.json",
    log:
        "build/logs/reduce_cases.log",
    benchmark:
        "build/benchmarks/reduce_cases.tsv"
    resources:
        mem_mb=reduction_memory_mb,
        runtime=30,  # minutes
    params:
        cases=CASE_PARAMS,
        reduction=SETTINGS.reduction_params(),
        reports=SETTINGS.report_params(),
        cache=CASE_CACHE,
        tvcaero_version=TVCAERO_VERSION,  # a new release reruns the steps
    script:
        "../scripts/reduce_cases.py"

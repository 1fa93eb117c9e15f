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
        reduction=to_plain(SETTINGS.reduction),  # rebuilt by tvcaero.params.from_plain
        cache=CASE_CACHE,
        tvcaero_version=TVCAERO_VERSION,  # a new release reruns the steps
    script:
        "../scripts/reduce_cases.py"

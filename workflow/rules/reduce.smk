rule reduce_case:
    """Loads and coefficients of one case from its Fluent export."""
    input:
        exports=exports_of,
    output:
        record="build/cases/{case}.json",
    log:
        "build/logs/reduce_case/{case}.log",
    params:
        case="{case}",
        file=file_of,
        state=state_of,
        reduction=SETTINGS.reduction_params(),
        reports=SETTINGS.report_params(),
        tvcaero_version=TVCAERO_VERSION,  # a new release reruns the steps
    script:
        "../scripts/reduce_case.py"

rule products:
    """Everything built from the CFD exports, in one job: each case's loads and coefficients
    (a case whose inputs did not change is read back from build/cache/, see
    tvcaero.pipeline.steps.reduce_cases_step), the fit of Eqs 3, 4 and 6, then the coefficients file,
    the case table, the regression tables, the lookup tables and the figures. One job, not
    one per step: a job's start and imports (pandas, lmfit, matplotlib) cost more than its
    work, and the figures are drawn in forked processes that share those imports
    (bench/bench_workflow.py)."""
    input:
        exports=ALL_EXPORTS,
        # from the working directory, which is not the repository with --directory
        style=os.path.relpath(f"{workflow.basedir}/workflow/tvcaero/data/tvcaero.mplstyle"),
    output:
        # every case's record (loads, coefficients, convergence), as the fit reads them
        records="build/cases.json",
        # their report-file histories, which only the convergence figure reads
        histories="build/histories.json",
        # the fit's files (tvcaero.products.names.FIT_FILES); the report's items are some of them
        # (fits/ holds copies; publish.smk)
        **fit_outputs("build/fits"),
        # every figure as PNG and PDF (tvcaero.products.names.FIGURES); which ones depends on the
        # data (the convergence figure only for cases with report-file histories)
        figures=report(
            directory("build/figures"),
            patterns=["{name}.png"],
            caption="../report/figures.rst",
            category="Figures",
        ),
        tables=expand("build/tables/{file}", file=TABLE_FILES),
    log:
        "build/logs/products.log",
    benchmark:
        "build/benchmarks/products.tsv"
    threads: 4  # figures drawn in parallel; Snakemake lowers it to the cores it has
    resources:
        mem_mb=products_memory_mb,
        runtime=15,  # minutes
    params:
        cases=CASE_PARAMS,
        cache=CASE_CACHE,
        # the typed settings as plain data (tvcaero.settings.params), rebuilt by the script
        settings=to_plain(SETTINGS.products),
        tvcaero_version=TVCAERO_VERSION,  # a new release reruns the steps
    script:
        "../scripts/products.py"

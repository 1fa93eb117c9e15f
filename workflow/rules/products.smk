# The steps from the CFD exports to the products, one rule each (tvcaero.pipeline.steps):
#
#   manifest, exports -> reduce -> build/cases.json, build/histories.json
#                     -> fit -> build/fits/ (coefficients, case table, model comparison)
#                     -> tables (regression tables), lookup_tables (build/tables/),
#                        figures (build/figures/), convergence_figure (only when some case has
#                        report-file histories: reduce is a checkpoint)
#
# Each is a run: rule, so under the workflow profile's force-use-threads (profiles/default) it
# runs in a thread of this Snakemake process: a job costs no new Python and no imports after
# the first (a script: job's start cost about 0.5 s, more than most steps' work;
# bench/bench_workflow.py). The figures are drawn in the pool onstart starts
# (tvcaero.products.drawer), which imports matplotlib while the cases are reduced and fitted.
from tvcaero.settings.config import ProductSettings, ReductionSettings, TableGrid
from tvcaero.logs import run_step
from tvcaero.products.names import REGRESSION_TABLE_FILES

checkpoint reduce:
    """Each case's loads and coefficients (a case whose inputs did not change is read back
    from build/cache/, see tvcaero.pipeline.steps.reduce_cases_step). A checkpoint: whether the
    convergence figure is drawn depends on the histories it writes."""
    input:
        manifest=SETTINGS.manifest,
        exports=ALL_EXPORTS,
    output:
        # every case's record (loads, coefficients, convergence), as the fit reads them
        records="build/cases.json",
        # their report-file histories, which only the convergence figure reads
        histories="build/histories.json",
    log:
        "build/logs/reduce.log",
    benchmark:
        "build/benchmarks/reduce.tsv"
    resources:
        mem_mb=reduce_memory_mb,
        runtime=15,  # minutes
    params:
        # the digest of every case's entry (file, exports, state), not the entries: Snakemake
        # records each param as text in .snakemake/metadata for each output (0.48 MB each at
        # 1,800 cases); the job reads CASE_PARAMS from the Snakefile's globals, which a job
        # run in a process of its own (profiles/slurm) computes again from the same manifest
        cases=digest(CASE_PARAMS),
        cache=CASE_CACHE,
        # the typed settings as plain data (tvcaero.settings.params), rebuilt in the job
        settings=to_plain(SETTINGS.products.reduction),
        tvcaero_version=TVCAERO_VERSION,  # a new release reruns the steps
    run:
        run_step(
            log[0],
            reduce_cases_step,
            CASE_PARAMS,
            output.records,
            output.histories,
            settings=from_plain(ReductionSettings, params.settings),
            cache=params.cache,
        )


rule fit:
    """The fit of Eqs 3, 4 and 6 (or the configured models) to every case, through the quality
    gates, with every candidate model compared: the coefficients file, the case table, the
    model comparison, and the comparison's leave-one-out errors for its figure."""
    input:
        records=rules.reduce.output.records,
    output:
        # the fit's files (tvcaero.products.names.FIT_FILES); the report's items are some of them
        # (fits/ holds copies; publish.smk)
        **fit_outputs("build/fits", FIT_FILES),
        loo="build/loo_errors.json",
    log:
        "build/logs/fit.log",
    benchmark:
        "build/benchmarks/fit.tsv"
    resources:
        runtime=15,
    params:
        settings=to_plain(SETTINGS.products),
        tvcaero_version=TVCAERO_VERSION,
    run:
        run_step(
            log[0],
            fit_files_step,
            input.records,
            {name: output[name] for name in FIT_FILES},
            output.loo,
            settings=from_plain(ProductSettings, params.settings),
        )


rule tables:
    """The regression tables (CSV, Markdown, LaTeX) of the coefficients file."""
    input:
        coefficients=rules.fit.output.coefficients,
    output:
        **fit_outputs("build/fits", REGRESSION_TABLE_FILES),
    log:
        "build/logs/tables.log",
    benchmark:
        "build/benchmarks/tables.tsv"
    params:
        tvcaero_version=TVCAERO_VERSION,
    run:
        run_step(
            log[0],
            tables_step,
            input.coefficients,
            {name: output[name] for name in REGRESSION_TABLE_FILES},
        )


rule lookup_tables:
    """The lookup tables of the coefficients file: a Mach x alpha grid per coefficient and one
    long table (tvcaero.products.lookup)."""
    input:
        coefficients=rules.fit.output.coefficients,
    output:
        expand("build/tables/{file}", file=TABLE_FILES),
    log:
        "build/logs/lookup_tables.log",
    benchmark:
        "build/benchmarks/lookup_tables.tsv"
    params:
        grid=to_plain(SETTINGS.products.tables),
        tvcaero_version=TVCAERO_VERSION,
    run:
        run_step(
            log[0],
            lookup_tables_step,
            input.coefficients,
            from_plain(TableGrid, params.grid),
            os.path.dirname(output[0]),
        )


rule figures:
    """Figures 5-8 and the model comparison's leave-one-out errors, as PNG and PDF
    (tvcaero.products.names.FIGURES), drawn in parallel."""
    input:
        coefficients=rules.fit.output.coefficients,
        records=rules.reduce.output.records,
        loo=rules.fit.output.loo,
        # from the working directory, which is not the repository with --directory
        style=STYLE,
    output:
        figure_files(DATA_FIGURES),
    log:
        "build/logs/figures.log",
    benchmark:
        "build/benchmarks/figures.tsv"
    threads: FIGURE_PROCESSES  # the figure pool's workers; Snakemake lowers it to its cores
    params:
        tvcaero_version=TVCAERO_VERSION,
    run:
        run_step(
            log[0],
            figures_step,
            input.coefficients,
            input.records,
            input.loo,
            input.style,
            os.path.dirname(output[0]),
            processes=threads,
        )


rule convergence_figure:
    """The convergence figure of the cases with report-file histories (requested only when
    there are some: convergence_products in common.smk)."""
    input:
        coefficients=rules.fit.output.coefficients,
        records=rules.reduce.output.records,
        histories=rules.reduce.output.histories,
        style=STYLE,
    output:
        figure_files(["convergence"]),
    log:
        "build/logs/convergence_figure.log",
    benchmark:
        "build/benchmarks/convergence_figure.tsv"
    params:
        tvcaero_version=TVCAERO_VERSION,
    run:
        run_step(
            log[0],
            convergence_figure_step,
            input.coefficients,
            input.records,
            input.histories,
            input.style,
            os.path.dirname(output[0]),
        )

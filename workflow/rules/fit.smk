rule fit:
    """Fit Eqs 3, 4 and 6 to every case; write the coefficients file and the tables."""
    input:
        records=rules.reduce_cases.output.records,
    output:
        coefficients="build/fits/coefficients.json",
        cases="build/fits/cases.csv",
        table_csv="build/fits/regression_table.csv",
        table_md="build/fits/regression_table.md",
        table_tex="build/fits/regression_table.tex",
    log:
        "build/logs/fit.log",
    benchmark:
        "build/benchmarks/fit.tsv"
    resources:
        mem_mb=2000,
        runtime=15,  # minutes
    params:
        reference=SETTINGS.reduction_params()["reference"],
        reference_text=SETTINGS.reference_text,
        half_domain=SETTINGS.half_domain,
        geometry=SETTINGS.geometry,
        geometry_text=SETTINGS.geometry_text,
        damping=SETTINGS.damping,
        convergence=SETTINGS.convergence,
        tvcaero_version=TVCAERO_VERSION,  # a new release reruns the steps
    script:
        "../scripts/fit.py"


rule figures:
    """Figures 5-8 from the fitted models and the CFD cases."""
    input:
        coefficients=rules.fit.output.coefficients,
        cases=rules.fit.output.cases,
        records=rules.reduce_cases.output.records,
        style="workflow/tvcaero.mplstyle",
    output:
        expand("build/figures/{file}", file=FIGURE_FILES),
    log:
        "build/logs/figures.log",
    benchmark:
        "build/benchmarks/figures.tsv"
    resources:
        mem_mb=2000,
        runtime=15,  # minutes
    script:
        "../scripts/figures.py"


rule lookup_tables:
    """Mach x alpha lookup tables and the long table for table-driven simulators."""
    input:
        coefficients=rules.fit.output.coefficients,
    output:
        expand("build/tables/{file}", file=TABLE_FILES),
    log:
        "build/logs/lookup_tables.log",
    benchmark:
        "build/benchmarks/lookup_tables.tsv"
    resources:
        mem_mb=1000,
        runtime=15,  # minutes
    params:
        grid=SETTINGS.tables,
    script:
        "../scripts/lookup_tables.py"

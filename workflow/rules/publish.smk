rule publish:
    """Copy the products into fits/ once every step has succeeded (a failed run never gets
    here, so fits/ keeps the last good results)."""
    localrule: True
    input:
        rules.products.output,
    output:
        report(
            "fits/coefficients.json",
            caption="../report/coefficients.rst",
            category="Coefficients",
        ),
        report("fits/cases.csv", caption="../report/cases.rst", category="Coefficients"),
        report(
            "fits/regression_table.csv",
            caption="../report/regression_table.rst",
            category="Regression table",
        ),
        "fits/regression_table.md",
        "fits/regression_table.tex",
        [published_figure(file) for file in FIGURE_FILES],
        expand("fits/tables/{file}", file=TABLE_FILES),
    log:
        "build/logs/publish.log",
    params:
        # Any change of settings or version reruns publish, and with it every step whose
        # output a failed run deleted: Snakemake does not rerun a step with a missing output
        # for outputs downstream that already exist.
        settings=repr(SETTINGS),
        tvcaero_version=TVCAERO_VERSION,
        python=sys.executable,  # the Python that runs Snakemake, where tvcaero is installed
    shell:
        # a shell job: Snakemake runs a run: job in a new Snakemake process (about 2 s)
        "{params.python:q} -m tvcaero.files {input:q} {output:q} > {log} 2>&1"

# Parse-time setup: read and validate config.yaml and read the manifest. Both raise a clear
# TvcaeroError before any job starts; only cheap modules are imported here.
import os
import sys
from pathlib import Path

try:
    from tvcaero import __version__ as TVCAERO_VERSION, load_settings, read_manifest
    from tvcaero.settings.configfile import read_config
    from tvcaero.cases.manifest import case_entries
    from tvcaero.pipeline.failures import stop_on_bad_input
    from tvcaero.settings.units import UnitCache
    from tvcaero.workarounds.snakemake_timer import release_exit_timer
    from tvcaero.workarounds.exitgc import leave_objects_to_exit
    from tvcaero.products.drawer import stop_pool as stop_figure_pool
    from tvcaero.products.names import FIGURE_FORMATS, FIGURES, FIT_FILES, TABLE_FILES
    from tvcaero.settings.params import digest, from_plain, to_plain
    from tvcaero.pipeline.steps import (
        convergence_figure_step,
        figures_step,
        fit_files_step,
        lookup_tables_step,
        reduce_cases_step,
        tables_step,
    )
except ModuleNotFoundError as missing:
    raise WorkflowError(
        "the tvcaero package is not installed in this Python; run 'pip install -e .' in the "
        f"repository first ({missing})"
    )

UNIT_CACHE = UnitCache.read("build/cache/units.json")  # no-op runs need not import pint
# config.yaml, then the files of --configfile, then --config KEY=VALUE, merged as Snakemake
# merges them (--replace-workflow-config drops config.yaml), each read as plain data; Snakemake's
# `config` (which the report's captions read) becomes that data.
with stop_on_bad_input():  # a bad config or manifest: its message, last, no traceback
    merged_config, config_locator = read_config(
        None if workflow.config_settings.replace_workflow_config else "config.yaml",
        workflow.config_settings.configfiles,
        workflow.config_settings.config,
    )
    with UNIT_CACHE.used():  # saved by prepare_caches (onstart): a dry run writes nothing
        SETTINGS = load_settings(merged_config, config_locator)
    config.clear()
    config.update(merged_config)
    if SETTINGS.cfd is None:
        CASES = {
            case.id: case
            for case in read_manifest(
                SETTINGS.manifest,
                default_pressure=SETTINGS.freestream.pressure,
                default_temperature=SETTINGS.freestream.temperature,
                allow_outside=SETTINGS.allow_outside,
                su2_config=SETTINGS.su2_config,
                max_alpha_deg=SETTINGS.fit.max_alpha_deg,
            )
        }
    else:  # the run matrix's cases, whose exports the cfd rules write (workflow/rules/cfd.smk)
        from tvcaero.cfd.case import Setup, manifest_cases

        CFD_SETUP = Setup.of(SETTINGS)
        CASES = {case.id: case for case in manifest_cases(CFD_SETUP)}


# Each case's manifest entry, its files and its state: what the reduce job reduces (its params
# hold only their digest: workflow/rules/products.smk).
CASE_PARAMS = case_entries(CASES.values(), SETTINGS.freestream)


#: The fit's files that are items of the report (``snakemake --report``), with their captions.
REPORT_ITEMS = {
    "coefficients": ("../report/coefficients.rst", "Coefficients"),
    "cases": ("../report/cases.rst", "Coefficients"),
    "table_csv": ("../report/regression_table.rst", "Regression table"),
}


def fit_outputs(folder, files):
    """The rule's output of each of `files` (tvcaero.products.names.FIT_FILES, REGRESSION_TABLE_FILES:
    output name -> file name) in `folder`, the report's items marked as such."""
    outputs = {}
    for name, file in files.items():
        path = f"{folder}/{file}"
        if name in REPORT_ITEMS:
            caption, category = REPORT_ITEMS[name]
            path = report(path, caption=caption, category=category)
        outputs[name] = path
    return outputs


def reduce_memory_mb(wildcards, input):
    """Memory of the reduce job for a cluster: a base plus about 0.5 MB per export."""
    return 2000 + len(input) // 2


#: The figures' style file, from the working directory (not the repository with --directory).
STYLE = os.path.relpath(f"{workflow.basedir}/workflow/tvcaero/data/tvcaero.mplstyle")
#: Workers of the figure pool (tvcaero.products.drawer) at most: the figures job's threads.
FIGURE_PROCESSES = 4


ALL_EXPORTS = sorted({path for entry in CASE_PARAMS.values() for path in entry["exports"]})


CASE_CACHE = "build/cache/cases"  # tvcaero.cases.cache.RecordCache of the reductions


def prepare_caches():
    """Called by onstart (never in a dry run, and only when jobs are to run): save this parse's
    unit conversions, and drop the case cache when the reduction runs because the user forced
    it (--forceall, --forcerun reduce, --force build/cases.json), so that every case is
    reduced again rather than read back."""
    from tvcaero.cases.cache import RecordCache

    UNIT_CACHE.save()
    dag = workflow.dag
    jobs = [job for job in dag.needrun_jobs() if job.rule.name == "reduce"]
    if any(dag.reason(job).forced for job in jobs):
        RecordCache(CASE_CACHE).clear()


def prepare_figure_pool():
    """Called by onstart: when figures are to be drawn by jobs in this process (run: jobs under
    --force-use-threads, profiles/default), start the figure pool now (tvcaero.products.drawer), so that
    its workers import matplotlib while the cases are reduced and fitted."""
    from tvcaero.products.drawer import start_pool

    drawing = {"figures", "convergence_figure"}
    if workflow.execution_settings.use_threads and any(
        job.rule.name in drawing for job in workflow.dag.needrun_jobs()
    ):
        start_pool(min(FIGURE_PROCESSES, workflow.resource_settings.cores))


def convergence_products(wildcards):
    """The convergence figure's files when some case has report-file histories (known once the
    reduce checkpoint has run), else none."""
    from tvcaero.cases.caserecord import has_histories

    if has_histories(checkpoints.reduce.get().output.histories):
        return list(rules.convergence_figure.output)
    return []


#: The figures drawn whatever the data (the convergence figure only with histories).
DATA_FIGURES = [name for name in FIGURES if name != "convergence"]


def figure_files(names):
    """The PNG and PDF of each figure of `names` in build/figures/, the PNGs as the report's
    items."""
    files = []
    for name in names:
        for ext in FIGURE_FORMATS:
            path = f"build/figures/{name}.{ext}"
            if ext == "png":
                caption = f"../report/figures/{name}.rst"
                path = report(path, caption=caption, category="Figures")
            files.append(path)
    return files


def fits_name(path):
    """The name in fits/ of a product: build/fits/x -> x, build/x -> x (build/tables/x ->
    tables/x, build/figures/x -> figures/x)."""
    return str(path).removeprefix("build/fits/").removeprefix("build/")


def products_of(input):
    """The publish's products (name in fits/ -> file) from its input."""
    return {fits_name(path): Path(path) for path in [*input.products, *input.convergence]}

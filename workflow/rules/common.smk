# Parse-time setup: read and validate config.yaml and read the manifest. Both raise a clear
# TvcaeroError before any job starts; only cheap modules are imported here.
import sys

try:
    from tvcaero import __version__ as TVCAERO_VERSION, load_settings, read_manifest
    from tvcaero.configfile import read_config
    from tvcaero.params import to_plain
    from tvcaero.units import UnitCache
    from tvcaero.steps import release_scheduler_timers
except ModuleNotFoundError as missing:
    raise WorkflowError(
        "the tvcaero package is not installed in this Python; run 'pip install -e .' in the "
        f"repository first ({missing})"
    )

UNIT_CACHE = UnitCache.read("build/cache/units.json")  # no-op runs need not import pint
# config.yaml, then the files of --configfile, then --config KEY=VALUE, merged as Snakemake
# merges them (--replace-workflow-config drops config.yaml), each read as plain data; Snakemake's
# `config` (which the report's captions read) becomes that data.
merged_config, config_locator = read_config(
    None if workflow.config_settings.replace_workflow_config else "config.yaml",
    workflow.config_settings.configfiles,
    workflow.config_settings.config,
)
with UNIT_CACHE.used():  # saved by prepare_caches (onstart), so a dry run writes nothing
    SETTINGS = load_settings(merged_config, config_locator)
config.clear()
config.update(merged_config)
CASES = {
    case.id: case
    for case in read_manifest(
        SETTINGS.manifest,
        default_pressure=SETTINGS.freestream.pressure,
        default_temperature=SETTINGS.freestream.temperature,
        allow_outside=SETTINGS.allow_outside,
    )
}




def case_state(case):
    """Freestream of one case: its manifest row, with the config's defaults filled in."""
    freestream = SETTINGS.freestream
    return {
        "alpha_deg": case.alpha_deg,
        "mach": case.mach,
        "pressure": case.pressure if case.pressure is not None else freestream.pressure,
        "temperature": (
            case.temperature if case.temperature is not None else freestream.temperature
        ),
        "gamma": freestream.gamma,
        "gas_constant": freestream.gas_constant,
    }


# Each case's manifest entry, its files and its state: the params of the one reduction job.
CASE_PARAMS = {
    case_id: {
        "file": case.file,
        "exports": [str(path) for path in case.exports],
        "state": case_state(case),
    }
    for case_id, case in sorted(CASES.items())
}
def reduction_memory_mb(wildcards, input):
    """Memory of the reduction job for a cluster: a base plus about 0.5 MB per export."""
    return 1000 + len(input) // 2


ALL_EXPORTS = sorted({path for entry in CASE_PARAMS.values() for path in entry["exports"]})


# Figures 5-8 (tvcaero.figures.FIGURES), each as PNG and PDF; the PNGs go into the report.
FIGURE_CAPTIONS = {
    "fig5_lift_vs_mach": "../report/fig5.rst",
    "fig6_moment_vs_mach": "../report/fig6.rst",
    "fig7_drag_vs_alpha": "../report/fig7.rst",
    "fig8_lift_moment_surfaces": "../report/fig8.rst",
    "convergence": "../report/convergence.rst",
}
TABLE_FILES = ["CL_mach_alpha.csv", "CD_mach_alpha.csv", "CM_mach_alpha.csv", "coefficients_long.csv"]
FIGURE_FILES = [f"{name}.{ext}" for name in FIGURE_CAPTIONS for ext in ("png", "pdf")]


def published_figure(file):
    name, ext = file.rsplit(".", 1)
    path = f"build/figures/{file}"
    if ext != "png":
        return path
    return report(path, caption=FIGURE_CAPTIONS[name], category="Figures")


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

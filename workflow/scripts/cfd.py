"""Snakemake script of the CFD rules that do not call OpenFOAM (workflow/rules/cfd.smk): the
manifest, the grid study's report, the runs table, the comparison with
experiment. (The surface, mesh and solve jobs are shell rules: tvcaero.cfd.job.)"""

import copy
from pathlib import Path

from tvcaero import AeroModel
from tvcaero.cfd.case import Setup
from tvcaero.cfd.gci import report
from tvcaero.cfd.runs import write_runs
from tvcaero.cfd.validation import compare, grid_summary, read_experiment, write
from tvcaero.files import write_atomic
from tvcaero.logs import run_logged
from tvcaero.settings.config import load_settings

sm = snakemake  # noqa: F821  (injected by Snakemake)
# the settings from the workflow's merged config (config.yaml, --configfile, --config), as the
# Snakefile read them; each rule's params hold only what its result depends on (its rerun
# trigger), not the whole set-up
settings = load_settings(copy.deepcopy(sm.config))
setup = Setup.of(settings)
if sm.rule == "cfd_manifest":
    run_logged(sm.log[0], write_atomic, sm.output[0], sm.params.text)
elif sm.rule == "cfd_grid":
    run_logged(
        sm.log[0],
        report,
        [Path(p).parent for p in sm.input],
        sm.params.sizes,
        sm.params.window,
        Path(sm.output.csv),
        Path(sm.output.md),
    )
elif sm.rule == "cfd_runs":
    run_logged(
        sm.log[0], write_runs, [Path(p) for p in sm.input], Path(sm.output.csv), Path(sm.output.md)
    )
elif sm.rule == "cfd_validation":

    def validation() -> None:
        measurements = read_experiment(Path(sm.input.experiment))
        model = AeroModel.from_json(sm.input.coefficients)
        rows = compare(model, setup, settings.geometry.fins, settings.damping, measurements)
        grid = grid_summary(Path(sm.input.grid[0])) if sm.input.grid else None
        write(rows, grid, Path(sm.output.csv), Path(sm.output.md))

    run_logged(sm.log[0], validation)

"""The command line of the CFD jobs that call OpenFOAM (workflow/rules/cfd.smk):
``python -m tvcaero.cfd.job surface|mesh|solve SETUP LOG …``.

These jobs are ``shell:`` rules, not ``script:`` ones, on purpose: Snakemake reruns a job whose
code changed, and a script's code is its file, so an edit of the script would solve every case
of the matrix again. A shell job's code is its command line, which stays the same. Each job
reads the set-up from ``SETUP`` (``build/cfd/setup.json``, written as a run starts, before any
job: ``write_cfd_setup`` in the rules); what its result depends on is its params (the rerun
trigger).
"""

from __future__ import annotations

import argparse
import json
from collections.abc import Sequence
from pathlib import Path

from tvcaero.cfd.case import PlannedCase, Setup, grid_cases, plan
from tvcaero.cfd.run import make_mesh, solve, write_surface
from tvcaero.files import write_atomic
from tvcaero.logs import run_logged
from tvcaero.settings.params import from_plain, to_plain


def read_setup(path: str | Path) -> Setup:
    return from_plain(Setup, json.loads(Path(path).read_text()))


def write_setup(path: str | Path, setup: Setup) -> None:
    """The set-up file the jobs read (called by the Snakefile's onstart, before any job)."""
    write_atomic(path, json.dumps(to_plain(setup), indent=1) + "\n")


def case_of(setup: Setup, name: str) -> PlannedCase:
    """The matrix's case `name`, or ``grid/<level>``: the grid study's case on that level."""
    if name.startswith("grid/"):
        level = int(name.removeprefix("grid/"))
        return next(c for c in grid_cases(setup) if c.level == level)
    return next(c for c in plan(setup) if c.id == name)


def main(argv: Sequence[str] | None = None) -> None:
    parser = argparse.ArgumentParser(prog="python -m tvcaero.cfd.job")
    steps = parser.add_subparsers(dest="step", required=True)
    surface = steps.add_parser("surface", help="the rocket's STL")
    mesh = steps.add_parser("mesh", help="blockMesh, snappyHexMesh, checkMesh of one grid level")
    case = steps.add_parser("solve", help="one case")
    for sub in (surface, mesh, case):
        sub.add_argument("setup", help="build/cfd/setup.json")
        sub.add_argument("log", help="tvcaero's log of the job")
    surface.add_argument("output")
    for sub in (mesh, case):
        sub.add_argument("foam_log", help="the OpenFOAM tools' output")
    mesh.add_argument("level", type=int)
    mesh.add_argument("stl")
    mesh.add_argument("output", help="mesh.json, written last")
    case.add_argument("case", help="the matrix's case name, or grid/<level>")
    case.add_argument("mesh", help="the mesh's mesh.json")
    case.add_argument("threads", type=int)
    args = parser.parse_args(argv)
    setup = read_setup(args.setup)
    if args.step == "surface":
        run_logged(args.log, write_surface, setup, Path(args.output))
    elif args.step == "mesh":
        run_logged(
            args.log,
            make_mesh,
            setup,
            args.level,
            Path(args.stl),
            Path(args.output),
            Path(args.foam_log),
        )
    else:
        run_logged(
            args.log,
            solve,
            setup,
            case_of(setup, args.case),
            Path(args.mesh),
            args.threads,
            Path(args.foam_log),
        )


if __name__ == "__main__":
    main()

"""Running the OpenFOAM tools: the surface, the mesh and each case's solve (the jobs of
``workflow/rules/cfd.smk``; docs/cfd.md).

- :func:`write_surface`: the rocket's STL (:mod:`.surface`) in the shape's frame moved into
  the export's coordinates.
- :func:`make_mesh`: blockMesh, surfaceFeatureExtract, snappyHexMesh and checkMesh in a fresh
  mesh case; a failed check stops the job naming it; last, ``mesh.json`` (the cell count).
- :func:`solve`: a fresh run folder with the mesh and the case's dictionaries, the solver
  (serial, or decomposePar and ``mpirun -np threads`` above one thread), then the case's
  export folder, built beside it and swapped in whole (:func:`tvcaero.exchange.exchange`): the
  dictionaries, the function objects' files, the solver's log (gzip) and ``solver.json``
  (the dictionaries' digest, iterations, final residuals, times, cells). A killed solve
  leaves the export folder as it was; its run folder is started afresh next time.

Each tool's output goes to the job's log; a tool that fails stops the job with its last lines
and the log's path. OpenFOAM is found on the PATH (Debian's ``openfoam`` package: its
``WM_PROJECT_DIR`` is set here when missing; ``mpirun`` as root is allowed).
"""

from __future__ import annotations

import gzip
import json
import os
import re
import shutil
import subprocess
import time
from collections.abc import Sequence
from pathlib import Path

from tvcaero.cfd.case import PlannedCase, Setup, case_files, digest
from tvcaero.cfd.mesh import SURFACE, MeshCheck, mesh_files, read_check, to_case
from tvcaero.cfd.surface import Mesh, rocket_meshes, stl_text
from tvcaero.errors import TvcaeroError
from tvcaero.exchange import exchange
from tvcaero.files import write_atomic

#: Debian's OpenFOAM installs here (apt-get install openfoam).
DEBIAN_OPENFOAM = Path("/usr/share/openfoam")
SOLVER = "rhoSimpleFoam"


class CfdRunError(TvcaeroError):
    """An OpenFOAM tool that is missing or failed, or a mesh that failed its checks."""


def environment() -> dict[str, str]:
    env = dict(os.environ)
    if "WM_PROJECT_DIR" not in env and DEBIAN_OPENFOAM.is_dir():
        env["WM_PROJECT_DIR"] = str(DEBIAN_OPENFOAM)
    env.setdefault("OMPI_ALLOW_RUN_AS_ROOT", "1")
    env.setdefault("OMPI_ALLOW_RUN_AS_ROOT_CONFIRM", "1")
    env.setdefault("OMPI_MCA_rmaps_base_oversubscribe", "1")
    return env


def tool(command: Sequence[str], case: Path, log: Path) -> str:
    """Run one OpenFOAM tool in `case`, its output appended to `log`; its output."""
    if shutil.which(command[0]) is None:
        raise CfdRunError(
            f"OpenFOAM's {command[0]} is not on the PATH; install OpenFOAM (Debian or Ubuntu: "
            "apt-get install openfoam; elsewhere see docs/cfd.md) and run again"
        )
    log.parent.mkdir(parents=True, exist_ok=True)
    with log.open("a", encoding="utf-8") as stream:
        stream.write(f"==> {' '.join(command)} (in {case})\n")
        stream.flush()
        start = stream.tell()
        started = time.monotonic()
        # the tool writes straight into the log, which can be followed while it runs
        result = subprocess.run(
            list(command),
            cwd=case,
            env=environment(),
            stdout=stream,
            stderr=subprocess.STDOUT,
            check=False,
        )
    with log.open("r", encoding="utf-8", errors="replace") as stream:
        stream.seek(start)
        output = stream.read()
    with log.open("a", encoding="utf-8") as stream:
        stream.write(
            f"<== {command[0]}: exit {result.returncode}, {time.monotonic() - started:.1f} s\n"
        )
    if result.returncode != 0:
        tail = "\n".join(output.strip().splitlines()[-12:])
        raise CfdRunError(
            f"{' '.join(command)} failed in {case} (exit {result.returncode}); its last lines:\n"
            f"{tail}\nThe whole output: {log}"
        )
    return output


def write_files(folder: Path, files: dict[str, str]) -> None:
    for relative, text in files.items():
        path = folder / relative
        path.parent.mkdir(parents=True, exist_ok=True)
        path.write_text(text, encoding="utf-8")


def surface(setup: Setup) -> list[Mesh]:
    """The rocket's closed surfaces in the export's coordinates."""
    return [Mesh(to_case(setup, m.vertices), m.faces, m.patch) for m in rocket_meshes(setup.rocket)]


def write_surface(setup: Setup, path: Path) -> None:
    write_atomic(path, stl_text(surface(setup)))


def fresh(folder: Path) -> Path:
    if folder.exists():
        shutil.rmtree(folder)
    folder.mkdir(parents=True)
    return folder


def make_mesh(setup: Setup, level: int, stl: Path, record: Path, log: Path) -> MeshCheck:
    """The mesh of grid `level` in ``record``'s folder, checked; `record` (mesh.json) last."""
    case = fresh(record.parent / "case")
    log.parent.mkdir(parents=True, exist_ok=True)
    log.write_text("")
    write_files(case, mesh_files(setup, level))
    (case / "constant/triSurface").mkdir(parents=True)
    shutil.copyfile(stl, case / "constant/triSurface" / SURFACE)
    tool(["blockMesh"], case, log)
    tool(["surfaceFeatureExtract"], case, log)
    tool(["snappyHexMesh", "-overwrite"], case, log)
    check = read_check(tool(["checkMesh"], case, log), str(log))
    if check.failed:
        raise CfdRunError(
            f"the mesh of level {level} failed checkMesh: {'; '.join(check.failed)}. Change "
            f"cfd.mesh (levels, background_cell) or the geometry; checkMesh's report: {log}"
        )
    write_atomic(record, json.dumps({"level": level, "cells": check.cells}, indent=2) + "\n")
    return check


_TIME = re.compile(r"^Time = (\d+)\s*$", re.MULTILINE)
_RESIDUAL = re.compile(r"Solving for (\w+), Initial residual = ([-+0-9.eE]+)")
_CLOCK = re.compile(r"ExecutionTime = ([0-9.]+) s\s+ClockTime = ([0-9.]+) s")
_VERSION = re.compile(r"^Build\s*:\s*(\S+)", re.MULTILINE)


def summary(log: str) -> dict[str, object]:
    """What the solver's log says of the run: iterations, each equation's last initial
    residual, CPU (ExecutionTime) and wall (ClockTime) seconds, whether SIMPLE converged
    (all residuals below the target), the OpenFOAM build."""
    iterations = [int(t) for t in _TIME.findall(log)]
    last: dict[str, float] = {}
    for field, value in _RESIDUAL.findall(log):
        last[field] = float(value)
    clock = _CLOCK.findall(log)
    version = _VERSION.search(log)
    return {
        "iterations": iterations[-1] if iterations else 0,
        "final_initial_residuals": dict(sorted(last.items())),
        "cpu_seconds": float(clock[-1][0]) if clock else None,
        "wall_seconds": float(clock[-1][1]) if clock else None,
        "residual_target_reached": "SIMPLE solution converged" in log,
        "openfoam_build": version.group(1) if version else None,
    }


def solve(setup: Setup, case: PlannedCase, mesh_record: Path, threads: int, log: Path) -> None:
    """Run `case` on the mesh beside `mesh_record` and publish its export folder (module
    docstring)."""
    mesh = json.loads(mesh_record.read_text())
    cells = mesh["cells"]
    folder = Path(case.folder)
    run = fresh(Path("build/cfd/run") / f"level{mesh['level']}" / folder.name)
    log.parent.mkdir(parents=True, exist_ok=True)
    log.write_text("")
    shutil.copytree(mesh_record.parent / "case/constant/polyMesh", run / "constant/polyMesh")
    files = case_files(case, setup)
    write_files(run, files)
    if threads > 1:
        tool(["decomposePar", "-force"], run, log)
        output = tool(["mpirun", "-np", str(threads), SOLVER, "-parallel"], run, log)
    else:
        output = tool([SOLVER], run, log)
    record = {
        "case": case.id,
        "alpha_deg": case.alpha_deg,
        "mach": case.mach,
        "dictionaries_sha256": digest(files),
        "cells": cells,
        "threads": threads,
        "solver": SOLVER,
        **summary(output),
    }
    publish_case(run, folder, files, case.force_files(), record, output)
    shutil.rmtree(run)


def publish_case(
    run: Path,
    folder: Path,
    files: dict[str, str],
    force_files: list[str],
    record: dict[str, object],
    log_text: str,
) -> None:
    """Build the export folder beside `folder` and swap it in whole."""
    new, old = folder.with_name(f".{folder.name}.new"), folder.with_name(f".{folder.name}.old")
    for leftover in (new, old):
        if leftover.exists():
            shutil.rmtree(leftover)
    write_files(new, files)
    for relative in force_files:
        source = run / relative
        if not source.is_file():
            raise CfdRunError(
                f"the solver wrote no {relative} in {run}: the function object did not run; "
                "see the solver's log"
            )
        (new / relative).parent.mkdir(parents=True, exist_ok=True)
        shutil.copyfile(source, new / relative)
    with gzip.GzipFile(new / f"log.{SOLVER}.gz", "wb", mtime=0) as stream:
        stream.write(log_text.encode())
    (new / "solver.json").write_text(json.dumps(record, indent=2) + "\n")
    if folder.exists():
        exchange(new, folder, old)
        shutil.rmtree(old)
    else:
        folder.parent.mkdir(parents=True, exist_ok=True)
        os.rename(new, folder)

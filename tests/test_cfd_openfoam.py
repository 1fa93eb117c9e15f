"""Real OpenFOAM: one coarse case of the Basic Finner set up, meshed and solved by the workflow
(`snakemake` on the case's record), then read by the pipeline's OpenFOAM reader.

Skipped where OpenFOAM is not installed, except in CI (CI=true), where `.ci/run` installs
Debian's openfoam and a missing solver is a failure. What it checks is what the genuine solver
wrote: the reduction's coefficients equal the function object's own (C_L = Cl, C_D = Cd,
C_M = −CmPitch, means over the same window), the normal force at α = 5° is positive and its
slope within a stated band, the mesh passed checkMesh, a second run solves nothing, and a
changed case setting solves that case again.
"""

from __future__ import annotations

import json
import math
import os
import shutil
from pathlib import Path

import numpy as np
import pytest
import yaml

from conftest import CODE_FILES, ROOT, copy_workflow, snakemake
from tvcaero.cases.manifest import read_manifest
from tvcaero.cases.readers.dispatch import read_case
from tvcaero.cases.readers.openfoam_layouts import parse_foam_file
from tvcaero.cases.reduce import FlightState, reduce_case
from tvcaero.settings.config import load_settings
from tvcaero.settings.configfile import read_config

pytestmark = pytest.mark.skipif(
    shutil.which("rhoSimpleFoam") is None and not os.environ.get("CI"),
    reason="OpenFOAM is not installed (apt-get install openfoam); CI installs it",
)
CASE = "openfoam/alpha5_mach0.5"
#: C_Nα [1/rad] of this coarse mesh must lie in this band: the published wind-tunnel value at
#: M = 0.5 is 15.0 (docs/cfd.md), Barrowman's 11.2; a sign, axis or reference-area error lands
#: far outside (a factor of 2, or negative).
SLOPE_BAND = (9.0, 19.0)


@pytest.fixture(scope="module")
def smoke(tmp_path_factory) -> Path:
    """The example's workflow with a one-case matrix on the coarsest mesh, 150 iterations."""
    directory = tmp_path_factory.mktemp("cfd")
    copy_workflow(directory, CODE_FILES)
    config = yaml.safe_load((ROOT / "examples/basic_finner/config.yaml").read_text())
    config["cfd"] = {
        "alpha_deg": [5],
        "mach": [0.5],
        "mesh": {"level": -1},
        "solver": {"iterations": 150, "threads": 1},
    }
    config["convergence"]["window"] = 50
    (directory / "config.yaml").write_text(yaml.safe_dump(config, sort_keys=False))
    result = snakemake(directory, f"{CASE}/solver.json")
    assert result.returncode == 0, result.stderr[-4000:]
    return directory


def _settings(directory: Path):
    return load_settings(read_config(directory / "config.yaml")[0])


def test_solver_record_and_checked_mesh(smoke):
    record = json.loads((smoke / CASE / "solver.json").read_text())
    assert record["openfoam_build"].startswith("OPENFOAM=")
    assert 0 < record["iterations"] <= 150
    assert record["cells"] > 1000
    mesh_log = (smoke / "build/logs/cfd/mesh_level-1.openfoam.log").read_text()
    assert "Mesh OK." in mesh_log


def test_reduction_equals_the_function_objects_coefficients(smoke, monkeypatch):
    """Reader and reduction (half model doubled, q·S_ref·d from the config) against the
    whole-rocket function object's columns, averaged over the same last-window rows."""
    monkeypatch.chdir(smoke)
    settings = _settings(smoke)
    (smoke / "cases.csv").write_text(f"file,alpha_deg,mach\n{CASE},5,0.5\n")
    (case,) = read_manifest(smoke / "cases.csv")
    readings = read_case([str(p) for p in case.exports], settings.reduction, case.id)
    gas = settings.freestream
    state = FlightState(5.0, 0.5, gas.pressure, gas.temperature, gas.gamma, gas.gas_constant)
    loads = reduce_case(readings, state, frame=settings.frame, reference=settings.reference)
    coefficients = parse_foam_file(
        (smoke / CASE / "postProcessing/coeffs/0/coefficient.dat").read_text()
    )
    window = settings.convergence.window
    mean = {k: float(np.mean(v[-window:])) for k, v in coefficients.series.items()}
    assert pytest.approx(mean["Cl"], rel=1e-9) == loads.CL
    assert pytest.approx(mean["Cd"], rel=1e-9) == loads.CD
    assert pytest.approx(-mean["CmPitch"], rel=1e-9) == loads.CM
    alpha = math.radians(5)
    normal = mean["Cl"] * math.cos(alpha) + mean["Cd"] * math.sin(alpha)
    assert normal > 0
    assert SLOPE_BAND[0] < normal / alpha < SLOPE_BAND[1]
    assert -mean["CmPitch"] > 0  # restoring: the centre of pressure is behind 5.5 d


def test_second_run_solves_nothing_and_a_changed_setting_solves_again(smoke):
    again = snakemake(smoke, "-n", f"{CASE}/solver.json")
    assert "Nothing to be done" in again.stdout + again.stderr
    config = yaml.safe_load((smoke / "config.yaml").read_text())
    config["cfd"]["solver"]["iterations"] = 160
    (smoke / "config.yaml").write_text(yaml.safe_dump(config, sort_keys=False))
    changed = snakemake(smoke, "-n", f"{CASE}/solver.json")
    assert "cfd_solve" in changed.stdout and "cfd_mesh" not in changed.stdout.split("Job stats")[-1]


def test_killed_matrix_keeps_finished_cases_and_restarts_the_killed_one(tmp_path):
    """Two cases solved one at a time; the whole run killed (SIGKILL to its process group)
    while the second solves: the first case's folder is kept and not solved again, the killed
    case has no half-written folder, and the next run solves only it."""
    import signal
    import subprocess
    import sys
    import time

    copy_workflow(tmp_path, CODE_FILES)
    config = yaml.safe_load((ROOT / "examples/basic_finner/config.yaml").read_text())
    config["cfd"] = {
        "alpha_deg": [0, 5],
        "mach": [0.5],
        "mesh": {"level": -1},
        "solver": {"iterations": 150},
    }
    (tmp_path / "config.yaml").write_text(yaml.safe_dump(config, sort_keys=False))
    first, second = tmp_path / "openfoam/alpha0_mach0.5", tmp_path / "openfoam/alpha5_mach0.5"
    targets = [f"openfoam/{c}/solver.json" for c in ("alpha0_mach0.5", "alpha5_mach0.5")]
    run = subprocess.Popen(
        [sys.executable, "-m", "snakemake", "--cores", "1", *targets],
        cwd=tmp_path,
        stdout=subprocess.DEVNULL,
        stderr=subprocess.DEVNULL,
        start_new_session=True,
    )
    deadline = time.monotonic() + 600
    solved = None
    while time.monotonic() < deadline and run.poll() is None:
        done = [f for f in (first, second) if (f / "solver.json").is_file()]
        running = list((tmp_path / "build/cfd/run").glob("level-1/*/postProcessing"))
        if len(done) == 1 and any(p.parent.name != done[0].name for p in running):
            solved = done[0]
            time.sleep(3)  # well inside the second solve
            break
        time.sleep(0.5)
    assert solved is not None, "the first case never finished while the second ran"
    os.killpg(run.pid, signal.SIGKILL)
    run.wait()
    killed = second if solved == first else first
    # Snakemake makes the output folders before the job; nothing of the killed solve is in them
    assert not any(p.is_file() for p in killed.rglob("*"))
    record = (solved / "solver.json").read_text()
    plan = snakemake(tmp_path, "-n", *targets)
    assert plan.stdout.count("rule cfd_solve:") == 1 and f"case={killed.name}" in plan.stdout
    again = snakemake(tmp_path, *targets)
    assert again.returncode == 0, again.stderr[-3000:]
    assert (solved / "solver.json").read_text() == record  # not solved again
    assert (killed / "solver.json").is_file()
    assert not list((tmp_path / "openfoam").glob(".*"))  # no .new/.old folder left


def test_two_threads_decompose_and_run_in_parallel(tmp_path):
    """cfd.solver.threads 2: decomposePar and mpirun -np 2; the function object's file is the
    case's, one row an iteration."""
    copy_workflow(tmp_path, CODE_FILES)
    config = yaml.safe_load((ROOT / "examples/basic_finner/config.yaml").read_text())
    config["cfd"] = {
        "alpha_deg": [5],
        "mach": [0.5],
        "mesh": {"level": -1},
        "solver": {"iterations": 30, "threads": 2},
    }
    (tmp_path / "config.yaml").write_text(yaml.safe_dump(config, sort_keys=False))
    result = snakemake(tmp_path, f"{CASE}/solver.json")
    assert result.returncode == 0, result.stderr[-3000:]
    log = (tmp_path / "build/logs/cfd/alpha5_mach0.5.openfoam.log").read_text()
    assert "==> decomposePar -force" in log and "==> mpirun -np 2 rhoSimpleFoam -parallel" in log
    record = json.loads((tmp_path / CASE / "solver.json").read_text())
    assert record["threads"] == 2
    rows = parse_foam_file(
        (tmp_path / CASE / "postProcessing/coeffs/0/coefficient.dat").read_text()
    )
    assert len(rows.time) == record["iterations"] == 30

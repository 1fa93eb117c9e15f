"""The bundled example's OpenFOAM form (``tvcaero example --form openfoam``): the same cases as
OpenFOAM case folders, ESI ``forces`` output with converging histories and one restart, so that
the OpenFOAM reader is checked end to end against the force-table form."""

from __future__ import annotations

from collections.abc import Sequence
from pathlib import Path

import numpy as np

from tvcaero.example.table2 import (
    _ITERATIONS,
    ALPHAS_DEG,
    MACHS,
    SEA_LEVEL_PRESSURE,
    ExampleCase,
    _write_manifest,
    example_cases,
    half_model_tables,
)

OPENFOAM = "openfoam"  # the third form of the example, an OpenFOAM case folder per case
_RESTART = 300  # the OpenFOAM form's restart time directory
_CONTROL_DICT = """FoamFile
{{
    format      ascii;
    class       dictionary;
    object      controlDict;
}}
application     rhoPimpleFoam;
writePrecision  12;
functions
{{
    forces
    {{
        type            forces;
        libs            (forces);
        writeControl    timeStep;
        writeInterval   1;
        patches         (rocket);
        rho             rho;
        CofR            (0 0 0);
    }}
}}
"""


def openfoam_case_files(case: ExampleCase, pressure: float = SEA_LEVEL_PRESSURE) -> dict:
    """The OpenFOAM form of one case: path in its case folder → text. The half model's net
    force [N] and moment about the nose tip [N·m] of its Fluent tables
    (:func:`half_model_tables`, so both forms hold the same numbers), as ESI ``forces``
    output (``force.dat``/``moment.dat``, layout G of shared/cfd-samples/FORMATS.md) that
    settles as :func:`half_model_histories` does; a first run in ``0/`` to time 350 and a
    restart from 300 in ``300/``, whose rows replace the first run's from 301 on."""
    from tvcaero.cases.readers.fluent_tables import parse_blocks

    blocks = parse_blocks(half_model_tables(case, pressure))
    net = {b.kind: np.array(b.total) for b in blocks if b.form == "vector"}
    steps = np.arange(1, _ITERATIONS + 1, dtype=float)
    files = {"system/controlDict": _CONTROL_DICT.format()}
    for offset, (name, title) in enumerate((("force", "Force"), ("moment", "Moment"))):
        settling = 0.3 * np.exp(-steps / 25.0) * np.cos(steps / 7.0 + offset)
        wiggle = 1e-4 * np.sin(2 * np.pi * steps / 20.0 + offset)
        history = net[name][None, :] * (1.0 + settling + wiggle)[:, None]
        first = np.concatenate([history[:_RESTART], history[_RESTART:350] * 1.01])
        for start, rows, times in (
            ("0", first, steps[:350]),
            (str(_RESTART), history[_RESTART:], steps[_RESTART:]),
        ):
            files[f"postProcessing/forces/{start}/{name}.dat"] = _esi_force_file(title, times, rows)
    return files


def _esi_force_file(title: str, times: np.ndarray, totals: np.ndarray) -> str:
    """An ESI ``force.dat``/``moment.dat`` at writePrecision 12: the time padded to 20
    characters, then total, pressure and viscous vectors, single spaces (FORMATS.md, G)."""
    lines = [
        f"# {title:<12}",
        "# CofR                : (0.000000000000e+00 0.000000000000e+00 0.000000000000e+00)",
        "#",
        "# Time                \ttotal_x total_y total_z\tpressure_x pressure_y pressure_z"
        "\tviscous_x viscous_y viscous_z",
    ]
    for time, total in zip(times, totals, strict=True):
        pressure = 0.9 * total
        values = [*total, *pressure, *(total - pressure)]
        lines.append(f"{time:<20g} " + " ".join(f"{v:.12e}" for v in values))
    return "\n".join(lines) + "\n"


_OPENFOAM_CONFIG = """# The bundled example's OpenFOAM form: the same 18 cases as OpenFOAM case
# folders (ESI forces output, one restart each). Run it with
#   snakemake --configfile {folder}/config.yaml
# (these keys override config.yaml's; everything else is shared).
exports:
  manifest: {folder}/cases.csv
  openfoam:
    function_object: forces        # postProcessing/forces/<time>/force.dat and moment.dat
convergence:
  window: 200
  max_relative_drift: 0.005
"""


def write_openfoam_example(
    directory: str | Path, alphas: Sequence[float] = ALPHAS_DEG, machs: Sequence[float] = MACHS
) -> list[Path]:
    """Write the OpenFOAM form into ``directory/openfoam``: a case folder per case, its
    ``cases.csv`` and its ``config.yaml`` (for ``snakemake --configfile``); the paths written."""
    directory = Path(directory) / OPENFOAM
    cases = example_cases(alphas, machs)
    written = []
    for case in cases:
        for name, text in openfoam_case_files(case).items():
            path = directory / case.file.removesuffix(".frp") / name
            path.parent.mkdir(parents=True, exist_ok=True)
            path.write_text(text, newline="\n")
            written.append(path)
    written.append(_write_manifest(directory, cases, lambda c: c.file.removesuffix(".frp")))
    config = directory / "config.yaml"
    config.write_text(_OPENFOAM_CONFIG.format(folder=directory.as_posix()), newline="\n")
    return [*written, config]

"""The bundled example as SU2 would write it: a folder per case with ``history.csv`` and the
run's ``.cfg``, a ``cases.csv`` and a ``config.yaml`` beside them (``tvcaero example --form su2``).

The values are the example's (:func:`tvcaero.example.table2.example_cases`), so this form follows
the generator. Each case is the half model (cut at the XZ plane) of a 3-D SU2 run: mesh x from the
nose aft, z up, so SU2's AOA turns the flow from +x toward +z as tvcaero's frame does. The cfg's
reference values are the example's (S_ref = 72 in², d = 6 in, moment origin at the CG, 60 in),
so the history's coefficients are the half model's: C_D/2, C_L/2 and C_My = −C_M/2 (SU2's moment
about +y is nose-up positive; tvcaero's about x × z = −y restores). The histories settle as the
report-file form's do and hold ``HISTORY_OUTPUT= (ITER, AERO_COEFF)``'s columns.
"""

from __future__ import annotations

import csv
import math
from collections.abc import Sequence
from pathlib import Path

import numpy as np

from tvcaero.example.su2_format import format_config, format_history
from tvcaero.example.table2 import (
    ALPHAS_DEG,
    GAMMA,
    MACHS,
    MOMENT_CENTER,
    REFERENCE_AREA,
    REFERENCE_LENGTH,
    SEA_LEVEL_PRESSURE,
    ExampleCase,
    example_cases,
)

FOLDER = "su2"
HISTORY = "history.csv"
CONFIG = "run.cfg"
COLUMNS = (
    "Time_Iter", "Outer_Iter", "Inner_Iter", "RefForce", "CD", "CL", "CSF",
    "CMx", "CMy", "CMz", "CFx", "CFy", "CFz", "CEff", "Buffet",
)  # fmt: skip
_ITERATIONS = 600
TEMPERATURE = 288.15


def case_config(case: ExampleCase) -> str:
    """The cfg of one case's run."""
    options = {
        "SOLVER": "RANS",
        "KIND_TURB_MODEL": "SA",
        "MACH_NUMBER": f"{case.mach:.12g}",
        "AOA": f"{case.alpha_deg:.12g}",
        "SIDESLIP_ANGLE": "0.0",
        "FREESTREAM_PRESSURE": f"{SEA_LEVEL_PRESSURE:.12g}",
        "FREESTREAM_TEMPERATURE": f"{TEMPERATURE:.12g}",
        "GAMMA_VALUE": f"{GAMMA:.12g}",
        "REF_ORIGIN_MOMENT_X": f"{MOMENT_CENTER[0]:.12g}",
        "REF_ORIGIN_MOMENT_Y": f"{MOMENT_CENTER[1]:.12g}",
        "REF_ORIGIN_MOMENT_Z": f"{MOMENT_CENTER[2]:.12g}",
        "REF_LENGTH": f"{REFERENCE_LENGTH:.12g}",
        "REF_AREA": f"{REFERENCE_AREA:.12g}",
        "MARKER_MONITORING": "( rocket )",
        "HISTORY_OUTPUT": "(ITER, AERO_COEFF)",
        "TABULAR_FORMAT": "CSV",
        "CONV_FILENAME": "history",
        "ITER": str(_ITERATIONS),
    }
    return format_config(
        options, f"tvcaero example: half model, alpha {case.alpha_deg:g}, Mach {case.mach:g}"
    )


def case_history(case: ExampleCase) -> str:
    """The history of one case: the half model's coefficients settling to their values."""
    alpha = math.radians(case.alpha_deg)
    finals = {"CD": case.CD / 2, "CL": case.CL / 2, "CMy": -case.CM / 2}
    steps = np.arange(_ITERATIONS, dtype=float)
    series = {}
    for offset, (name, final) in enumerate(finals.items()):
        settling = 0.3 * np.exp(-(steps + 1) / 25.0) * np.cos((steps + 1) / 7.0 + offset)
        wiggle = 1e-4 * np.sin(2 * np.pi * (steps + 1) / 20.0 + offset)
        series[name] = final * (1.0 + settling + wiggle)
    cd, cl = series["CD"], series["CL"]
    side = -0.9 * cl - 0.02 * cd  # the half model's out-of-plane force (cancels in full)
    q_area = 0.5 * GAMMA * SEA_LEVEL_PRESSURE * case.mach**2 * REFERENCE_AREA
    columns = {
        "Time_Iter": 0 * steps,
        "Outer_Iter": 0 * steps,
        "Inner_Iter": steps,
        "RefForce": q_area + 0 * steps,
        "CD": cd,
        "CL": cl,
        "CSF": side,
        "CMx": 0.004 * series["CMy"] + 1e-5,
        "CMy": series["CMy"],
        "CMz": 0.6 * side,
        "CFx": cd * math.cos(alpha) - cl * math.sin(alpha),
        "CFy": side,
        "CFz": cd * math.sin(alpha) + cl * math.cos(alpha),
        "CEff": cl / cd,
        "Buffet": 0 * steps,
    }
    return format_history(COLUMNS, np.column_stack([columns[c] for c in COLUMNS]))


def write_su2_example(
    directory: str | Path, alphas: Sequence[float] = ALPHAS_DEG, machs: Sequence[float] = MACHS
) -> list[Path]:
    """Write the SU2 form into ``directory/su2``: a folder per case (history and cfg), its
    ``cases.csv`` and its ``config.yaml`` (for ``snakemake --configfile``); the paths written."""
    folder = Path(directory) / FOLDER
    written = []
    cases = example_cases(alphas, machs)
    for case in cases:
        case_folder = folder / case.file.removesuffix(".frp")
        case_folder.mkdir(parents=True, exist_ok=True)
        for name, text in ((HISTORY, case_history(case)), (CONFIG, case_config(case))):
            (case_folder / name).write_text(text, newline="")
            written.append(case_folder / name)
    manifest = folder / "cases.csv"
    with manifest.open("w", newline="") as handle:
        writer = csv.writer(handle, lineterminator="\n")
        writer.writerow(["file", "alpha_deg", "mach"])
        for case in cases:
            stem = case.file.removesuffix(".frp")
            writer.writerow([f"{stem}/{HISTORY}", f"{case.alpha_deg:g}", f"{case.mach:g}"])
    config = folder / "config.yaml"
    config.write_text(
        "# The bundled example's SU2 form: the same cases as SU2 histories with their cfgs.\n"
        f"# Run it with  snakemake --configfile {config.as_posix()}\n"
        "# (these keys override config.yaml's; the frame, reference values and half_domain are\n"
        "# shared: SU2's 3-D axes are x aft and z up, as the example's).\n"
        f"exports:\n  manifest: {manifest.as_posix()}\n"
    )
    return [*written, manifest, config]

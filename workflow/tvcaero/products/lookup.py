"""Lookup tables for MATLAB/Simulink and other table-driven simulators (``fits/tables/``).

For each of C_L, C_D, C_M a regular Mach × α grid (rows Mach, columns α, axes in the header)
and one long table with every coefficient, rate derivative and 95 % prediction half-width of
a new CFD case (:meth:`~tvcaero.model.evaluator.AeroModel.prediction_half_width`) per (Mach, α) row.
Values come from :class:`~tvcaero.model.evaluator.AeroModel`, so they are what the Python evaluator
returns; negative α comes from the rocket's symmetry. Each file opens with ``#`` comment lines
giving the units, the reference quantities, the fitted range and the extrapolation policy.
"""

from __future__ import annotations

import csv
import io
import warnings
from pathlib import Path
from typing import Any

import numpy as np

from tvcaero.errors import ConfigError
from tvcaero.files import write_atomic
from tvcaero.model.evaluator import AeroModel
from tvcaero.products.names import GRID_FILES, LONG_FILE
from tvcaero.settings.config import TableGrid

_NAMES = {
    "CL": "lift coefficient C_L (wind axes)",
    "CD": "drag coefficient C_D (wind axes, along the flow)",
    "CM": "pitching-moment coefficient C_M (positive restoring: nose down for alpha > 0)",
}
#: Columns of the long table: (name, unit or meaning).
LONG_COLUMNS = (
    ("mach", "-"),
    ("alpha_deg", "deg"),
    ("CL", "-"),
    ("CD", "-"),
    ("CM", "-, positive restoring"),
    ("CL_qhat", "1/rad, dCL/d(q d/2V)"),
    ("CM_qhat", "1/rad, dCM/d(q d/2V), positive restoring (standard Cmq = -CM_qhat)"),
    ("Cl_phat", "1/rad, dCl/d(p d/2V), negative: opposes the roll"),
    ("CL_pred95", "-, 95 % prediction half-width of a new CFD case of CL"),
    ("CD_pred95", "-, 95 % prediction half-width of a new CFD case of CD"),
    ("CM_pred95", "-, 95 % prediction half-width of a new CFD case of CM"),
    ("extrapolated", "1 outside the fitted range, else 0"),
)


def write_tables(
    model: AeroModel, grid: TableGrid, directory: str | Path, source: str = "coefficients.json"
) -> list[Path]:
    """Write the grid tables and the long table of `model` on `grid` (config.yaml's
    ``tables``) into `directory`; the headers name `source`, the model's coefficients file."""
    alpha = grid.alpha_deg.points("alpha_deg")
    mach = grid.mach.points("mach")
    _check_mach_limit(mach, model, source)
    mach_grid, alpha_grid = np.meshgrid(mach, alpha, indexing="ij")
    with warnings.catch_warnings():
        warnings.simplefilter("ignore")  # the extrapolated cells are marked in the files
        values = model.coefficients(alpha_grid, mach_grid)
        rates = model.rate_derivatives(mach_grid)
        widths = model.prediction_half_width(alpha_grid, mach_grid)
        fine = _fine_grid_error(model, mach, alpha, values)
    outside = model.extrapolated(alpha_grid, mach_grid)
    header = _header(model, source, mach, alpha, grid, fine)
    directory = Path(directory)
    written = []
    for name, file in GRID_FILES.items():
        text = _grid_csv(name, header, mach, alpha, values[name], fine[name])
        write_atomic(directory / file, text)
        written.append(directory / file)
    long = {
        **{k: values[k] for k in ("CL", "CD", "CM")},
        **rates,
        **{f"{k}_pred95": w for k, w in widths.items()},
    }
    write_atomic(directory / LONG_FILE, _long_csv(header, mach_grid, alpha_grid, long, outside))
    return [*written, directory / LONG_FILE]


def _check_mach_limit(mach: np.ndarray, model: AeroModel, source) -> None:
    """The grid stays within the model's max_mach: a table cell the evaluator refuses would
    hand a simulator numbers nearer the Prandtl–Glauert singularity than the model allows."""
    if mach[-1] > model.max_mach or mach[0] < 0:
        raise ConfigError(
            f"tables.mach: the grid ({mach[0]:g} to {mach[-1]:g}) leaves [0, model.max_mach = "
            f"{model.max_mach:g}] of {source}: lower tables.mach.max, or raise model.max_mach "
            "(below 1), in config.yaml and rerun snakemake"
        )


def _header(model: AeroModel, source: str, mach, alpha, grid: TableGrid, fine) -> list[str]:
    validity = model.document["validity"]
    reference = model.document["reference"]
    return [
        f"source: {Path(source).name} (tvcaero; schema {model.document['schema_version']})",
        f"Mach: {mach[0]:g} to {mach[-1]:g} step {grid.mach.step:g}; "
        f"alpha [deg]: {alpha[0]:g} to {alpha[-1]:g} step {grid.alpha_deg.step:g}",
        f"reference: S_ref = {_rounded(reference['area'])}, "
        f"d = {_rounded(reference['length'])}, "
        f"moment centre {_rounded(reference['moment_center'])} (export frame), "
        f"{model.cg_from_nose:.7g} m aft of the nose tip",
        "negative alpha by the rocket's symmetry: CL and CM odd, CD even",
        f"fitted range: |alpha| <= {validity['alpha_deg']['max']:g} deg, "
        f"{validity['mach']['min']:g} <= Mach <= {validity['mach']['max']:g}; cells outside "
        "it are extrapolations of the fitted model",
        "extrapolation policy: interpolate linearly inside the table; outside it hold the edge "
        f"values (clamp, as JSBSim tables do); never use it above Mach {model.max_mach:g} "
        "(model.max_mach: the model is subsonic)",
    ]


def _rounded(quantity: dict[str, Any]) -> str:
    """A reference quantity of the coefficients file to 7 significant digits with its unit
    (``0.04645152 m^2``, ``[1.524, 0, 0] m``); the file keeps full precision."""
    value = quantity["value"]
    if isinstance(value, list):
        return f"[{', '.join(f'{v:.7g}' for v in value)}] {quantity['unit']}"
    return f"{value:.7g} {quantity['unit']}"


def _grid_csv(name: str, header: list[str], mach, alpha, table, error: float) -> str:
    lines = [
        f"# tvcaero lookup table: {_NAMES[name]}",
        *(f"# {h}" for h in header),
        f"# bilinear interpolation between grid points stays within {error:.3g} (absolute)"
        f" of the model (largest error on a 4x4 sub-grid of every cell)",
        "# rows: Mach; columns: alpha [deg]; first row and column are the axes",
    ]
    buffer = io.StringIO()
    writer = csv.writer(buffer, lineterminator="\n")
    writer.writerow([r"mach\alpha_deg", *map(repr, map(float, alpha))])
    for m, row in zip(mach, table, strict=True):
        writer.writerow([repr(float(m)), *map(repr, map(float, row))])
    return "\n".join(lines) + "\n" + buffer.getvalue()


def _long_csv(header, mach_grid, alpha_grid, values: dict[str, Any], outside) -> str:
    units = "; ".join(f"{name} [{unit}]" for name, unit in LONG_COLUMNS)
    lines = [
        "# tvcaero long table: every coefficient and rate derivative per (Mach, alpha)",
        *(f"# {h}" for h in header),
        f"# columns: {units}",
    ]
    buffer = io.StringIO()
    writer = csv.writer(buffer, lineterminator="\n")
    writer.writerow([name for name, _ in LONG_COLUMNS])
    columns = [mach_grid, alpha_grid, *(values[n] for n, _ in LONG_COLUMNS[2:-1])]
    for index in np.ndindex(mach_grid.shape):
        writer.writerow([*(repr(float(c[index])) for c in columns), int(outside[index])])
    return "\n".join(lines) + "\n" + buffer.getvalue()


def _fine_grid_error(model: AeroModel, mach, alpha, values) -> dict[str, float]:
    """Largest |bilinear interpolation − model| over a 4×4 sub-grid of every cell."""
    fraction = np.linspace(0.0, 1.0, 5)[1:-1]
    sub_mach = (mach[:-1, None] + np.diff(mach)[:, None] * fraction).ravel()
    sub_alpha = (alpha[:-1, None] + np.diff(alpha)[:, None] * fraction).ravel()
    m, a = np.meshgrid(sub_mach, sub_alpha, indexing="ij")
    exact = model.coefficients(a, m)
    return {
        name: float(np.abs(bilinear(mach, alpha, values[name], m, a) - exact[name]).max())
        for name in GRID_FILES
    }


def bilinear(mach, alpha, table, at_mach, at_alpha):
    """Bilinear interpolation of `table` (rows `mach`, columns `alpha`) at the given points,
    as a Simulink 2-D lookup with linear interpolation does inside the table."""
    i = np.clip(np.searchsorted(mach, at_mach, side="right") - 1, 0, len(mach) - 2)
    j = np.clip(np.searchsorted(alpha, at_alpha, side="right") - 1, 0, len(alpha) - 2)
    u = (at_mach - mach[i]) / (mach[i + 1] - mach[i])
    v = (at_alpha - alpha[j]) / (alpha[j + 1] - alpha[j])
    return (
        (1 - u) * (1 - v) * table[i, j]
        + u * (1 - v) * table[i + 1, j]
        + (1 - u) * v * table[i, j + 1]
        + u * v * table[i + 1, j + 1]
    )

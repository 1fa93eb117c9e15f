"""Roache's grid convergence index of one case solved on three grids (``snakemake cfd_grid``).

The procedure of Celik, Ghia, Roache, Freitas, Coleman and Raad, "Procedure for Estimation
and Reporting of Uncertainty Due to Discretization in CFD Applications", *J. Fluids Eng.* 130
(2008) 078001 (after Roache, *Verification and Validation in Computational Science and
Engineering*, 1998): grids 1 (fine), 2, 3 (coarse) of representative cell sizes
h₁ < h₂ < h₃ (Celik et al. take h = N^(−1/D) of N cells in D dimensions; here every cell of
a grid level is the background cell cut by snappyHexMesh's fixed levels, so every cell scales
with the background cell, which is h), ratios r₂₁ = h₂/h₁, r₃₂ = h₃/h₂; ε₃₂ = φ₃ − φ₂,
ε₂₁ = φ₂ − φ₁, s = sign(ε₃₂/ε₂₁); the apparent order p solves p = |ln|ε₃₂/ε₂₁| + q(p)|/ln r₂₁ with
q(p) = ln((r₂₁^p − s)/(r₃₂^p − s)) (fixed-point iteration, their Eqs 3a–3c); the
extrapolated value φ_ext = (r₂₁^p φ₁ − φ₂)/(r₂₁^p − 1) (Eq 4), the relative error
e₂₁ = |(φ₁ − φ₂)/φ₁| and GCI_fine = 1.25·e₂₁/(r₂₁^p − 1) (Eq 5). s < 0 is oscillatory
convergence: the order is still computed from |ε₃₂/ε₂₁| as they advise, and flagged.

The apparent order is trusted only where the grids are in the asymptotic range: convergence
monotone and 0.5 ≤ p ≤ :data:`FORMAL_ORDER` + 1 (Roache 1998, §5.9: an observed order far
from the scheme's formal order means the grids are not asymptotic). Otherwise the index is
Roache's conservative one, GCI_fine = 3·e₂₁/(r₂₁^p_f − 1) with the formal order p_f and the
safety factor 3 of a study that cannot confirm its order, and the extrapolation uses p_f too.
"""

from __future__ import annotations

import json
import math
from dataclasses import dataclass
from pathlib import Path

import numpy as np

from tvcaero.cases.readers.openfoam_layouts import parse_foam_file
from tvcaero.cfd.case import COEFFICIENT_FILE, SOLVER_RECORD
from tvcaero.files import write_atomic
from tvcaero.settings.cfd import TOTAL

#: Roache's safety factor for a three-grid study that confirms its order, and for one that
#: cannot.
SAFETY_FACTOR = 1.25
CONSERVATIVE_SAFETY_FACTOR = 3.0
#: The schemes' formal order (second-order convection and gradients of the template; the
#: turbulence equations' first-order upwind makes the observed order lower, not higher).
FORMAL_ORDER = 2.0


@dataclass(frozen=True)
class GridIndex:
    """The study of one quantity: the three values (fine first), the apparent order, the
    extrapolated value, the fine grid's relative error to the medium and its GCI (fractions),
    whether the convergence is oscillatory, and whether the apparent order was trusted (else
    the extrapolation and the GCI are the conservative ones of the module docstring)."""

    values: tuple[float, float, float]
    order: float
    extrapolated: float
    relative_error: float
    gci_fine: float
    oscillatory: bool
    order_trusted: bool = True

    @property
    def medium_error(self) -> float:
        """|φ₂ − φ_ext|/|φ_ext|: the medium grid's error estimate (the matrix's grid)."""
        return abs((self.values[1] - self.extrapolated) / self.extrapolated)


def grid_index(sizes: tuple[float, float, float], values: tuple[float, float, float]) -> GridIndex:
    """The GCI of `values` on grids of cell sizes `sizes`, both fine to coarse (module
    docstring)."""
    h1, h2, h3 = sizes
    if not h1 < h2 < h3:
        raise ValueError(f"grids of cell sizes {sizes}: they must be fine to coarse")
    f1, f2, f3 = values
    r21, r32 = h2 / h1, h3 / h2
    e32, e21 = f3 - f2, f2 - f1
    if e21 == 0 or e32 == 0:
        return GridIndex(values, math.inf, f1, 0.0, 0.0, False)
    s = math.copysign(1.0, e32 / e21)
    order = abs(math.log(abs(e32 / e21))) / math.log(r21)
    for _ in range(200):
        q = math.log((r21**order - s) / (r32**order - s))
        new = abs(math.log(abs(e32 / e21)) + q) / math.log(r21)
        if abs(new - order) < 1e-12:
            break
        order = new
    trusted = s > 0 and 0.5 <= order <= FORMAL_ORDER + 1.0
    used, factor = (order, SAFETY_FACTOR) if trusted else (FORMAL_ORDER, CONSERVATIVE_SAFETY_FACTOR)
    growth = r21**used
    extrapolated = (growth * f1 - f2) / (growth - 1.0)
    # a quantity that is 0 on the fine grid has no relative error (C_L at α = 0, say)
    relative = abs((f1 - f2) / f1) if f1 else math.inf
    return GridIndex(
        values, order, extrapolated, relative, factor * relative / (growth - 1.0), s < 0, trusted
    )


#: The coefficients the study reports, from the whole rocket's function object: the
#: project's C_L = Cl, C_D = Cd, C_M = −CmPitch (:mod:`.case`).
QUANTITIES = ("CL", "CD", "CM")


def window_means(path: Path, window: int) -> dict[str, float]:
    """C_L, C_D, C_M of one forceCoeffs file: means over its last `window` rows (the window
    of ``convergence.window``, as the reduction takes them)."""
    file = parse_foam_file(path.read_text(encoding="utf-8"), str(path))
    last = {name: float(np.mean(values[-window:])) for name, values in file.series.items()}
    return {"CL": last["Cl"], "CD": last["Cd"], "CM": -last["CmPitch"]}


def study(
    folders: list[Path], sizes: list[float], window: int
) -> tuple[tuple[int, int, int], dict[str, GridIndex]]:
    """The grid study of the case folders `folders` of background cells `sizes` [m] (coarse to
    fine, as cfd.grid_study.levels): their cell counts (fine first) and each quantity's index."""
    records = [json.loads((f / SOLVER_RECORD).read_text()) for f in folders][::-1]
    means = [
        window_means(f / f"postProcessing/{TOTAL}/0/{COEFFICIENT_FILE}", window) for f in folders
    ][::-1]
    cells = tuple(int(r["cells"]) for r in records)
    return cells, {  # type: ignore[return-value]
        q: grid_index(tuple(sizes[::-1]), tuple(m[q] for m in means))
        for q in QUANTITIES  # type: ignore[arg-type]
    }


def report(
    folders: list[Path], sizes: list[float], window: int, csv_path: Path, md_path: Path
) -> None:
    """gci.csv and gci.md of the study."""
    cells, indices = study(folders, sizes, window)
    header = (
        "quantity,fine,medium,coarse,apparent_order,extrapolated,relative_error_percent,"
        "gci_fine_percent,medium_error_percent,oscillatory,order_trusted"
    )
    rows = [header]
    table = [
        f"Grid study of one case: cells {cells[0]} (fine), {cells[1]}, {cells[2]} (coarse); "
        f"means over the last {window} iterations. Roache's GCI by Celik et al. (2008); where "
        "the apparent order is not trusted (oscillatory, or outside 0.5 to "
        f"{FORMAL_ORDER + 1:g}), the grids are not in the asymptotic range and the GCI and "
        f"the extrapolation use the formal order {FORMAL_ORDER:g} with a safety factor of "
        f"{CONSERVATIVE_SAFETY_FACTOR:g} (Roache 1998).",
        "",
        "| Quantity | fine | medium | coarse | order p | extrapolated | e21 (%) | GCI fine (%) "
        "| medium vs extrapolated (%) |",
        "| --- | ---: | ---: | ---: | ---: | ---: | ---: | ---: | ---: |",
    ]
    for name, g in indices.items():
        rows.append(
            f"{name},{g.values[0]:.6g},{g.values[1]:.6g},{g.values[2]:.6g},{g.order:.4g},"
            f"{g.extrapolated:.6g},{100 * g.relative_error:.4g},{100 * g.gci_fine:.4g},"
            f"{100 * g.medium_error:.4g},{str(g.oscillatory).lower()},"
            f"{str(g.order_trusted).lower()}"
        )
        flag = (" oscillatory" if g.oscillatory else "") + (
            "" if g.order_trusted else ", not trusted"
        )
        table.append(
            f"| {name} | {g.values[0]:.4f} | {g.values[1]:.4f} | {g.values[2]:.4f} | "
            f"{g.order:.2f}{flag} | "
            f"{g.extrapolated:.4f} | {100 * g.relative_error:.2f} | {100 * g.gci_fine:.2f} | "
            f"{100 * g.medium_error:.2f} |"
        )
    write_atomic(csv_path, "\n".join(rows) + "\n")
    write_atomic(md_path, "\n".join(table) + "\n")

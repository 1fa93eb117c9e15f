"""The fitted CFD model side by side with experiment and with the handbook estimates, per
Mach number (``snakemake cfd`` with ``cfd.experiment``; docs/cfd.md).

Quantities, all referenced to the config's S_ref and d, slopes per radian:

- C_Nα: the slope of a straight line through the origin fitted to C_N = C_L cos α + C_D sin α
  at α = 2.5° and 5° (the wind tunnels fitted straight lines over |α| ≤ 5°; the models are odd
  in α, so ±α add nothing), from the fitted models at the experiment's Mach number;
- C_mα: the same fit of −C_M, in the experiments' sign (a nose-down moment at positive α is
  negative; the project's C_M is positive when it restores);
- x_cp [calibers from the nose tip]: x_ref/d − C_mα/C_Nα;
- C_D0: the fitted C_D at α = 0;
- C_lp per p̂ = p·d/(2V): not computed by this CFD (no spinning case); the damping formula's
  value (:meth:`tvcaero.aero.damping.FinSetDamping.derivatives`, paper Eq 14 corrected, as
  ``AeroModel.rate_derivatives`` gives it; evaluated up to Mach 1, past the model's
  ``max_mach``) beside the experiment.

The estimates: Barrowman's C_Nα, C_mα and x_cp (:mod:`tvcaero.aero.barrowman`), the damping
formula's C_lp. A Mach number outside the fitted range gets no CFD value (the model would
extrapolate). Nothing here is tuned: the numbers are what the fits and formulas give.
"""

from __future__ import annotations

import csv
from dataclasses import dataclass
from pathlib import Path

import numpy as np

from tvcaero.aero.barrowman import estimate
from tvcaero.aero.damping import FinSetDamping
from tvcaero.cfd.case import Setup
from tvcaero.errors import TvcaeroError
from tvcaero.files import write_atomic

QUANTITIES = {
    "CN_alpha": ("C_Nα [1/rad]", "{:.2f}"),
    "Cm_alpha": ("C_mα [1/rad] about the moment centre (nose-down negative)", "{:.1f}"),
    "x_cp": ("x_cp [cal from nose]", "{:.2f}"),
    "CD0": ("C_D0", "{:.3f}"),
    "Clp": ("C_lp [per p·d/(2V)]", "{:.1f}"),
}
#: The angles of the straight-line fit through the origin [deg].
FIT_ALPHAS = (2.5, 5.0)


@dataclass(frozen=True)
class Measurement:
    """One experimental value: its row of the experiment file."""

    quantity: str
    mach: float
    value: float
    uncertainty: str
    source: str
    how_obtained: str
    note: str
    line: int


@dataclass(frozen=True)
class Row:
    """A measurement with the CFD fit's value (None outside the fitted range) and the
    handbook estimate's."""

    measurement: Measurement
    cfd: float | None
    estimate: float | None

    @property
    def difference_percent(self) -> float | None:
        if self.cfd is None:
            return None
        return 100.0 * (self.cfd - self.measurement.value) / abs(self.measurement.value)


def read_experiment(path: Path) -> list[Measurement]:
    """The experiment file: CSV with columns quantity, mach, value, uncertainty, source_key,
    how_obtained, note (others ignored); rows of other quantities or without a Mach number are
    skipped."""
    found = []
    with path.open(newline="", encoding="utf-8") as handle:
        reader = csv.DictReader(handle)
        for row in reader:
            if row["quantity"] not in QUANTITIES or not row["mach"].strip():
                continue
            try:
                mach, value = float(row["mach"]), float(row["value"])
            except ValueError:
                raise TvcaeroError(
                    f"{path}, line {reader.line_num}: mach {row['mach']!r} or value "
                    f"{row['value']!r} is not a number"
                ) from None
            found.append(
                Measurement(
                    row["quantity"],
                    mach,
                    value,
                    row["uncertainty"],
                    row["source_key"],
                    row["how_obtained"],
                    row["note"],
                    reader.line_num,
                )
            )
    return found


def slopes(model, mach: float, x_ref_cal: float) -> dict[str, float]:
    """C_Nα, x_cp and C_D0 of the fitted `model` (an AeroModel) at `mach` (module docstring)."""
    alpha = np.array(FIT_ALPHAS)
    values = model.coefficients(alpha_deg=alpha, mach=np.full(alpha.shape, mach))
    rad = np.radians(alpha)
    normal = values["CL"] * np.cos(rad) + values["CD"] * np.sin(rad)
    cn_alpha = float(rad @ normal / (rad @ rad))
    cm_alpha = float(rad @ values["CM"] / (rad @ rad))
    cd0 = float(model.coefficients(alpha_deg=0.0, mach=mach)["CD"])
    return {
        "CN_alpha": cn_alpha,
        "Cm_alpha": -cm_alpha,
        "x_cp": x_ref_cal + cm_alpha / cn_alpha,
        "CD0": cd0,
    }


def compare(model, setup: Setup, fins, damping, measurements: list[Measurement]) -> list[Row]:
    """Every measurement with the CFD fit's and the estimate's value at its Mach number."""
    d = setup.reference.length
    x_ref = (setup.reference.moment_center[0] - setup.nose_tip[0]) / d
    low, high = min(setup.cfd.mach), max(setup.cfd.mach)
    roll = FinSetDamping.build(
        fins,
        setup.reference.area,
        d,
        fin_count_factor=damping.fin_count_factor,
        body_interference=damping.body_interference,
    )
    rows = []
    for m in measurements:
        inside = low - 1e-9 <= m.mach <= high + 1e-9
        cfd = None
        if m.quantity != "Clp" and inside:
            cfd = slopes(model, m.mach, x_ref)[m.quantity]
        if m.quantity == "Clp":
            guess = float(roll.derivatives(m.mach, x_ref * d)[2]) if m.mach < 1 else None
        elif m.quantity in ("CN_alpha", "Cm_alpha", "x_cp") and m.mach < 1:
            barrowman = estimate(
                setup.rocket.body,
                fins,
                m.mach,
                setup.reference.area,
                fin_count_factor=damping.fin_count_factor,
                body_interference=damping.body_interference,
            )
            guess = {
                "CN_alpha": barrowman.normal_force_slope,
                "Cm_alpha": -barrowman.normal_force_slope
                * (barrowman.center_of_pressure / d - x_ref),
                "x_cp": barrowman.center_of_pressure / d,
            }[m.quantity]
        else:
            guess = None
        rows.append(Row(m, cfd, guess))
    return rows


def _cell(value: float | None, quantity: str) -> str:
    return "–" if value is None else QUANTITIES[quantity][1].format(value)


def write(rows: list[Row], grid: str | None, csv_path: Path, md_path: Path) -> None:
    """validation.csv (every row, full precision) and validation.md (one table a quantity)."""
    lines = [
        "quantity,mach,experiment,uncertainty,source,cfd_fit,estimate,cfd_minus_experiment_percent"
    ]
    for r in rows:
        m = r.measurement
        lines.append(
            ",".join(
                [
                    m.quantity,
                    f"{m.mach:g}",
                    f"{m.value:g}",
                    f'"{m.uncertainty}"',
                    f'"{m.source}"',
                    "" if r.cfd is None else f"{r.cfd:.6g}",
                    "" if r.estimate is None else f"{r.estimate:.6g}",
                    "" if r.difference_percent is None else f"{r.difference_percent:.3g}",
                ]
            )
        )
    write_atomic(csv_path, "\n".join(lines) + "\n")
    text = [
        "## This CFD against experiment",
        "",
        "Generated by `snakemake cfd` (tvcaero.cfd.validation) from `fits/coefficients.json` and "
        "the experiment file; sources and how each number was read: the experiment file's notes.",
        "CFD: the fitted models of this project's OpenFOAM runs; estimate: Barrowman (C_Nα, x_cp) "
        "or the damping formula (C_lp). Slopes: straight line through the origin at α = 2.5°, 5°.",
        "",
    ]
    if grid:
        text += [grid, ""]
    for quantity, (label, _) in QUANTITIES.items():
        chosen = [r for r in rows if r.measurement.quantity == quantity]
        if not chosen:
            continue
        text += [
            f"### {label}",
            "",
            "| Mach | experiment | ± | source | CFD fit | CFD − exp. | estimate |",
            "| ---: | ---: | --- | --- | ---: | ---: | ---: |",
        ]
        for r in sorted(chosen, key=lambda r: (r.measurement.mach, r.measurement.line)):
            m = r.measurement
            diff = "–" if r.difference_percent is None else f"{r.difference_percent:+.1f} %"
            text.append(
                f"| {m.mach:g} | {_cell(m.value, quantity)} | {m.uncertainty} | {m.source} | "
                f"{_cell(r.cfd, quantity)} | {diff} | {_cell(r.estimate, quantity)} |"
            )
        text.append("")
    write_atomic(md_path, "\n".join(text))


def grid_summary(gci_csv: Path) -> str | None:
    """One sentence of the grid study's discretisation error, from gci.csv (None without)."""
    if not gci_csv.is_file():
        return None
    with gci_csv.open(newline="") as handle:
        rows = list(csv.DictReader(handle))
    parts = ", ".join(f"{r['quantity']} {float(r['medium_error_percent']):.1f} %" for r in rows)
    return (
        "Discretisation error of the matrix's grid (the grid study's medium level against the "
        f"Richardson-extrapolated value, one case): {parts} (`{gci_csv.name}`)."
    )

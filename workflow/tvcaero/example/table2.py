"""The bundled example: the paper's 18 cases rebuilt as half-domain Fluent force reports whose
least-squares optimum is exactly the paper's Table 2.

The paper publishes no CFD data, only its fitted models (Table 2). This module rebuilds the 18
cases (α = 0, 2.5, 5°; M = 0.2 … 0.7) so that the fit reproduces Table 2 exactly, which
verifies the fitting code on data of known optimum (it is not the paper's CFD). For each
coefficient, with the project's own objective (unweighted least squares on the coefficient,
α in degrees, :mod:`tvcaero.fit.fitting`), the value of a case is y = f(α, M; θ₂) + r:

1. f(·; θ₂) is the Table 2 model (Eqs 3, 4, 6);
2. r is a seeded pattern, g_i = f_i·sin(2.399963·(i + 1) + φ) (golden angle, φ = 0, 1, 2 for
   C_L, C_D, C_M), projected onto the orthogonal complement of the columns of the model's
   Jacobian J at θ₂ (the derivatives by hand, :func:`jacobian`): r = s·(g − Q·Qᵀg) with J = QR.
   So Jᵀr = 0: θ₂ is a stationary point of the sum of squares (and, the residuals being small,
   its minimum; the tests refit and compare);
3. s is the root (``scipy.optimize.brentq``) of MRE(s) = Table 2's MRE, the MRE as
   ``fitting._errors`` takes it: mean |r_i| / |y_i| over the cases it counts (α ≠ 0 for C_L and
   C_M, all for C_D);
4. at α = 0, where C_L and C_M vanish by symmetry and so does every derivative, r is a small
   residual a CFD solution would carry, 1e-4 of the α = 2.5° value with the pattern's sign; it
   moves neither the optimum nor the MRE.

A plausible geometry then turns the coefficients into loads, and each case is written as Fluent
would for a model cut at its XZ symmetry plane: the tables of ``/report/forces/wall-forces``
along x and z and ``/report/forces/wall-moments`` about the nose tip, in SI, with realistic
zones, numbers to :data:`TABLE_DIGITS` significant digits (Fluent prints 8, too few for the
moment about the nose tip to give back C_M's parameters to Table 2's digits); and again as
report files with histories. Every file starts with the comment line :data:`MARK_LINE`
(``# reconstructed CFD…``), which both readers skip and which the reader reports, so that the
coefficients file (``provenance.example_data``) and the figures' legends say the data are
reconstructed.

Export frame: x from the nose tip aft (the freestream direction at α = 0), z up (lift at
α = 0), y completing a right-handed set; the half model is the y > 0 side.
"""

from __future__ import annotations

import csv
import math
from collections.abc import Sequence
from dataclasses import dataclass
from pathlib import Path

import numpy as np

from tvcaero.aero.models import MODELS
from tvcaero.cases.readers.dispatch import RECONSTRUCTED_MARK
from tvcaero.example.fluent_format import (
    force_title,
    format_report_file,
    format_table,
    moment_title,
)
from tvcaero.fit.fitting import evaluate

#: Paper Table 2, the fitted coefficients the example is rebuilt from.
TABLE2 = {
    "CL": {"A": 0.33592, "B": 2.7509},
    "CD": {"A": 0.01383, "B": 0.14023},
    "CM": {"A": 0.21441, "B": 0.57737, "C": 0.00030, "D": -0.03344},
}
#: Paper Table 2, MRE row [%]: the mean relative error the scatter of each coefficient has.
TABLE2_MRE_PERCENT = {"CL": 0.801, "CD": 1.384, "CM": 0.758}
#: The phase φ that seeds the scatter pattern of each coefficient (:func:`pattern`).
_PATTERN_PHASE = {"CL": 0.0, "CD": 1.0, "CM": 2.0}
ALPHAS_DEG = (0.0, 2.5, 5.0)
MACHS = (0.2, 0.3, 0.4, 0.5, 0.6, 0.7)

INCH = 0.0254  # m
#: The example's geometry: d = 6 in and S_ref = 72 in² (two fins of 8 in root, 4 in tip and
#: 6 in span), moment centre at the full-motor CG, 60 in aft of the nose tip.
REFERENCE_AREA = 72 * INCH**2
REFERENCE_LENGTH = 6 * INCH
MOMENT_CENTER = (60 * INCH, 0.0, 0.0)
SEA_LEVEL_PRESSURE, GAMMA = 101325.0, 1.4
#: Fluent's default reference values (area 1 m², density 1.225 kg/m³, velocity 1 m/s, length
#: 1 m), which fill the Coefficients columns exactly as an untouched Fluent setup would.
_FLUENT_DEFAULT_Q_AREA = 0.5 * 1.225 * 1.0**2 * 1.0
#: Significant digits of the force tables (Fluent prints 8): with 8, rounding the moment about
#: the nose tip, up to some 30 times the moment about the CG, moves the optimum's C_M B by
#: about 6e-6, more than half a unit of Table 2's last digit (5e-6); with 10, by about 1e-7.
TABLE_DIGITS = 10
#: The first line of every file of the example (both Fluent readers skip it).
MARK_LINE = (
    f"{RECONSTRUCTED_MARK}: not a CFD result. Written by `tvcaero example` "
    "(workflow/tvcaero/example/table2.py) so that the paper's Table 2 is the exact least-squares "
    "optimum of the example's cases; see cfd_exports/README.md"
)

#: Zones of the half model and their shares of each in-plane load (rows sum to 1), plus the
#: viscous fraction of their drag; fins carry most of the lift, the body most of the friction.
_ZONES = (
    # name, share of drag, of lift, of side force, of pitching moment, viscous part of drag
    ("nose_tip", 0.010, 0.004, 0.004, -0.010, 0.30),
    ("nosecone", 0.180, 0.120, 0.110, -0.180, 0.45),
    ("body_tube", 0.330, 0.080, 0.070, 0.020, 0.85),
    ("fin_1", 0.140, 0.380, 0.420, 0.560, 0.55),
    ("fin_2", 0.140, 0.380, 0.360, 0.560, 0.55),
    ("boattail", 0.120, 0.030, 0.030, 0.040, 0.40),
    ("aft_closure", 0.080, 0.006, 0.006, 0.010, 0.05),
)


@dataclass(frozen=True)
class ExampleCase:
    """One rebuilt case: its state and the full-rocket coefficients written into its file."""

    file: str
    alpha_deg: float
    mach: float
    CL: float
    CD: float
    CM: float


def jacobian(name: str, alpha: np.ndarray, mach: np.ndarray) -> np.ndarray:
    """∂f/∂θ of model `name` at Table 2, one column per parameter (in the model's order), at
    α [deg] and Mach: the derivatives of Eqs 3, 4 and 6 by hand, with w = B + √(1 − M²):
    C_L: (α/w, −Aα/w²); C_D: (|α|, 1); C_M: (α/w, −Aα/w², α|α|, α)."""
    p = TABLE2[name]
    if name == "CD":
        return np.column_stack([np.abs(alpha), np.ones_like(alpha)])
    w = p["B"] + np.sqrt(1.0 - mach**2)
    columns = [alpha / w, -p["A"] * alpha / w**2]
    if name == "CM":
        columns += [alpha * np.abs(alpha), alpha]
    return np.column_stack(columns)


def pattern(count: int, coefficient: str) -> np.ndarray:
    """The seeded relative pattern of the scatter: sin(2.399963·(i + 1) + φ), the golden angle
    [rad] stepping through the cases (evenly spread, no random generator whose stream could
    change between library versions), φ = 0, 1, 2 for C_L, C_D, C_M."""
    phase = _PATTERN_PHASE[coefficient]
    return np.sin(2.399963 * (np.arange(count) + 1.0) + phase)


def scatter(name: str, alpha, mach) -> np.ndarray:
    """The residuals r added to the Table 2 values of coefficient `name` at the cases (α [deg],
    Mach): exactly orthogonal to the Jacobian's columns, so Table 2 is a stationary point of the
    sum of squares, and scaled so that the mean relative error is Table 2's MRE.

    On the cases the MRE counts (α ≠ 0 for C_L and C_M, all for C_D; as ``fitting._errors``),
    the pattern times the Table 2 value is projected onto the orthogonal complement of the
    Jacobian's columns (``numpy.linalg.qr``: r = g − Q·Qᵀg) and scaled by the s that gives the
    MRE (``scipy.optimize.brentq``). At α = 0 C_L and C_M vanish by symmetry and every
    derivative is zero, so any value there leaves the optimum: a CFD solution still carries a
    small residual, set to 1e-4 of the α = 2.5° value, with the pattern's sign. With no more
    counted cases than parameters there is no such scatter, and the values are Table 2's.
    """
    from scipy.optimize import brentq

    spec = MODELS[name]
    alpha, mach = np.asarray(alpha, float), np.asarray(mach, float)
    exact = evaluate(spec, TABLE2[name], alpha, mach)
    relative = pattern(len(alpha), name)
    counted = alpha != 0 if spec.odd_in_alpha else np.ones(len(alpha), bool)
    residual = np.where(
        counted, 0.0, 1e-4 * evaluate(spec, TABLE2[name], 2.5, mach) * np.sign(relative)
    )
    if counted.sum() <= len(spec.parameters):
        return residual
    q, _ = np.linalg.qr(jacobian(name, alpha[counted], mach[counted]))
    g = relative[counted] * exact[counted]
    direction = g - q @ (q.T @ g)
    ratio = direction / exact[counted]
    target = TABLE2_MRE_PERCENT[name] / 100

    def excess(s: float) -> float:  # the MRE (as a fraction) at scale s, minus the target
        return float(np.mean(np.abs(s * ratio) / np.abs(1.0 + s * ratio))) - target

    # up to |s·ratio| = 0.5 every term grows with s, so the root in [0, s_max] is the only one
    s_max = 0.5 / np.max(np.abs(ratio))
    scale = brentq(excess, 0.0, s_max, xtol=1e-300, rtol=4 * np.finfo(float).eps)
    residual[counted] = scale * direction
    return residual


def example_cases(alphas: Sequence[float] = ALPHAS_DEG, machs: Sequence[float] = MACHS):
    """The cases on the grid `alphas` × `machs`: Table 2's values plus :func:`scatter`."""
    grid = [(a, m) for a in alphas for m in machs]
    alpha, mach = np.array(grid, float).reshape(-1, 2).T
    values = {
        name: evaluate(MODELS[name], TABLE2[name], alpha, mach) + scatter(name, alpha, mach)
        for name in MODELS
    }
    return [
        ExampleCase(
            f"alpha{a:g}_mach{m:g}.frp", a, m, *(float(values[n][i]) for n in ("CL", "CD", "CM"))
        )
        for i, (a, m) in enumerate(grid)
    ]


def half_model_tables(case: ExampleCase, pressure: float = SEA_LEVEL_PRESSURE) -> str:
    """The Fluent report text of one case: the half model's tables, SI, nose-tip moment centre."""
    q = 0.5 * GAMMA * pressure * case.mach**2
    alpha = math.radians(case.alpha_deg)
    drag_dir = np.array([math.cos(alpha), 0.0, math.sin(alpha)])
    lift_dir = np.array([-math.sin(alpha), 0.0, math.cos(alpha)])
    pitch_axis = np.cross([1.0, 0, 0], [0, 0, 1.0])  # freestream × lift = −y
    half = 0.5 * q * REFERENCE_AREA
    drag, lift, moment = half * case.CD, half * case.CL, half * case.CM * REFERENCE_LENGTH
    side = -0.9 * lift - 0.02 * drag  # the half model's out-of-plane force (cancels in full)
    rolling, yawing = 0.004 * moment + 0.01, 0.6 * side * REFERENCE_LENGTH  # likewise
    rows_force, rows_moment = [], []
    for name, s_drag, s_lift, s_side, s_moment, viscous in _ZONES:
        force_total = (
            s_drag * drag * drag_dir
            + s_lift * lift * lift_dir
            + s_side * side * np.array([0, 1.0, 0])
        )
        force_viscous = viscous * s_drag * drag * drag_dir
        moment_cg = s_moment * moment * pitch_axis + s_lift * np.array([rolling, 0, yawing])
        moment_nose = moment_cg + np.cross(np.array(MOMENT_CENTER), force_total)
        # viscous moment about the nose: the viscous force acting along the body axis
        moment_viscous = np.cross(np.array(MOMENT_CENTER) * 0.5, force_viscous)
        rows_force.append((name, force_total - force_viscous, force_viscous, force_total))
        rows_moment.append((name, moment_nose - moment_viscous, moment_viscous, moment_nose))
    return "\n".join(
        [
            MARK_LINE,
            " " * 36 + '"Force Report"\n',
            _table(force_title(), "n", rows_force, lambda v: v),
            _table(force_title((1, 0, 0)), "n", rows_force, lambda v: v[0]),
            _table(force_title((0, 0, 1)), "n", rows_force, lambda v: v[2]),
            _table(moment_title((0, 0, 0)), "n-m", rows_moment, lambda v: v),
            _table(moment_title((0, 0, 0), (0, 1, 0)), "n-m", rows_moment, lambda v: v[1]),
        ]
    )


def _table(title: str, unit: str, rows, component) -> str:
    """Zone rows and the Net row (their sum), with coefficients at Fluent's default reference."""
    net = ("Net", *(sum(np.asarray(r[i]) for r in rows) for i in (1, 2, 3)))
    cells = []
    for name, pressure, viscous, total in [*rows, net]:
        values = [component(np.asarray(v)) for v in (pressure, viscous, total)]
        scale = _FLUENT_DEFAULT_Q_AREA  # a moment coefficient also divides by length 1 m
        coefficients = [component(np.asarray(v) / scale) for v in (pressure, viscous, total)]
        cells.append((name, [_plain(v) for v in values + coefficients]))
    return format_table(title, unit, cells, digits=TABLE_DIGITS)


def _plain(value):
    return float(value) if np.ndim(value) == 0 else [float(v) for v in value]


MANIFEST_NOTE = "cases.csv"
REPORT_FILES = "report_files"  # the second form of the example, a folder per case
#: Report definitions of the second form (as config.yaml's report_definitions names them).
REPORT_DEFINITIONS = {
    "drag-rfile.out": ("drag-force", "wind_drag"),
    "lift-rfile.out": ("lift-force", "wind_lift"),
    "moment-rfile.out": ("cm-pitch", "moment"),
}
_ITERATIONS = 600


def half_model_histories(case: ExampleCase, pressure: float = SEA_LEVEL_PRESSURE) -> dict:
    """The report files of one case: file name → text, for the half model.

    Drag and lift forces along the case's wind axes [N] and the pitching-moment coefficient
    about the nose tip, axis +y, at Fluent's default reference values (so the pipeline must
    turn it back into a moment). Each history settles from a decaying oscillation to the value
    (the transient is below 1e-7 of it by iteration 400) and keeps a small wiggle of ten whole
    periods over the last 200 iterations, so the window mean is the value; a restart at
    iteration 300 rewrites iterations 301–350 (the later rows win).
    """
    q = 0.5 * GAMMA * pressure * case.mach**2
    half = 0.5 * q * REFERENCE_AREA
    drag, lift = half * case.CD, half * case.CL
    moment_cg = half * case.CM * REFERENCE_LENGTH  # about the CG, positive restoring (−y)
    alpha = math.radians(case.alpha_deg)
    normal_force = lift * math.cos(alpha) + drag * math.sin(alpha)  # along +z
    # about the nose tip, axis +y: −(M_cg + x_cg·N) (M_nose = M_cg + (cg − nose) × F)
    moment_nose_y = -(moment_cg + MOMENT_CENTER[0] * normal_force)
    finals = {
        "drag-rfile.out": drag,
        "lift-rfile.out": lift,
        "moment-rfile.out": moment_nose_y / (_FLUENT_DEFAULT_Q_AREA * 1.0),
    }
    steps = np.arange(1, _ITERATIONS + 1, dtype=float)
    files = {}
    for offset, (name, final) in enumerate(sorted(finals.items())):
        settling = 0.3 * np.exp(-steps / 25.0) * np.cos(steps / 7.0 + offset)
        wiggle = 1e-4 * np.sin(2 * np.pi * steps / 20.0 + offset)
        history = final * (1.0 + settling + wiggle)
        restart = steps[300:350]  # the first, superseded attempt at iterations 301–350
        index = np.concatenate([steps[:350], restart, steps[350:]])
        values = np.concatenate([history[:350], history[300:350] * 1.01, history[350:]])
        column = REPORT_DEFINITIONS[name][0]
        text = format_report_file(
            name.removesuffix(".out"), "Iteration", [column], index, values[:, None]
        )
        files[name] = f"{MARK_LINE}\n{text}"
    return files


def write_example(
    directory: str | Path, alphas: Sequence[float] = ALPHAS_DEG, machs: Sequence[float] = MACHS
) -> list[Path]:
    """Write every case file and ``cases.csv`` into `directory`, and the second form (report
    files, a folder per case, and its own ``cases.csv``) into ``directory/report_files``;
    return the paths written."""
    directory = Path(directory)
    directory.mkdir(parents=True, exist_ok=True)
    written = []
    cases = example_cases(alphas, machs)
    for case in cases:
        path = directory / case.file
        path.write_text(half_model_tables(case), newline="\n")
        written.append(path)
    written.append(_write_manifest(directory, cases, lambda c: c.file))
    folder = directory / REPORT_FILES
    for case in cases:
        case_folder = folder / case.file.removesuffix(".frp")
        case_folder.mkdir(parents=True, exist_ok=True)
        for name, text in half_model_histories(case).items():
            (case_folder / name).write_text(text, newline="\n")
            written.append(case_folder / name)
    written.append(_write_manifest(folder, cases, lambda c: c.file.removesuffix(".frp")))
    return written


def _write_manifest(directory: Path, cases: list[ExampleCase], file_of) -> Path:
    manifest = directory / MANIFEST_NOTE
    with manifest.open("w", newline="") as handle:
        writer = csv.writer(handle, lineterminator="\n")
        writer.writerow(["file", "alpha_deg", "mach"])
        writer.writerows([file_of(c), f"{c.alpha_deg:g}", f"{c.mach:g}"] for c in cases)
    return manifest

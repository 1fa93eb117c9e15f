"""The static regression models of the paper (Section III.F), as plain functions.

α is in degrees and M is the freestream Mach number (0 ≤ M < 1). The keyword names are the
fitted parameters, so :class:`lmfit.Model` reads them from the signatures (as lmfit's own
lineshapes do). They use only operators and ``abs``, so the same code evaluates Python floats
at full speed (the evaluator's scalar path) and NumPy arrays. The paper fits α ≥ 0 only; for
negative α the models are extended by the rocket's symmetry: C_L and C_M are odd in α, C_D is
even (|α| in Eq 4 and in the C term of Eq 6).
"""

from __future__ import annotations

import math
from dataclasses import dataclass


def lift_coefficient(alpha, mach, A, B):
    """C_L, paper Eq (3): a Prandtl–Glauert rule with a constant B added to the root.

    C_L = A·α / (B + √(1 − M²)); A [1/deg], B [-].
    """
    return A * alpha / (B + (1.0 - mach**2) ** 0.5)


def drag_coefficient(alpha, A, B):
    """C_D, paper Eq (4): linear in |α| and independent of Mach. A [1/deg], B [-]."""
    return A * abs(alpha) + B


def moment_coefficient(alpha, mach, A, B, C, D):
    """C_M, paper Eq (6), positive when restoring: α·(A / (B + √(1 − M²)) + C·|α| + D).

    A [1/deg], B [-], C [1/deg²], D [1/deg]. The paper prints C·α; |α| keeps C_M odd.
    """
    return alpha * (A / (B + (1.0 - mach**2) ** 0.5) + C * abs(alpha) + D)


@dataclass(frozen=True)
class ModelSpec:
    """A coefficient's regression: function, equation, formula text and parameter units."""

    name: str
    function: object
    equation: str
    formula: str
    independent: tuple[str, ...]
    parameter_units: dict[str, str]
    odd_in_alpha: bool
    #: The parameter added to √(1 − M²) in the Prandtl–Glauert denominator, if the model has one.
    denominator: str | None = None

    @property
    def parameters(self) -> tuple[str, ...]:
        return tuple(self.parameter_units)


MODELS: dict[str, ModelSpec] = {
    "CL": ModelSpec(
        "CL",
        lift_coefficient,
        "paper Eq (3)",
        "A * alpha / (B + sqrt(1 - mach**2))",
        ("alpha", "mach"),
        {"A": "1/deg", "B": "1"},
        odd_in_alpha=True,
        denominator="B",
    ),
    "CD": ModelSpec(
        "CD",
        drag_coefficient,
        "paper Eq (4)",
        "A * abs(alpha) + B",
        ("alpha",),
        {"A": "1/deg", "B": "1"},
        odd_in_alpha=False,
    ),
    "CM": ModelSpec(
        "CM",
        moment_coefficient,
        "paper Eq (6)",
        "alpha * (A / (B + sqrt(1 - mach**2)) + C * abs(alpha) + D)",
        ("alpha", "mach"),
        {"A": "1/deg", "B": "1", "C": "1/deg^2", "D": "1/deg"},
        odd_in_alpha=True,
        denominator="B",
    ),
}


def denominator_pole(b: float) -> float | None:
    """The Mach number in [0, 1] at which B + √(1 − M²) (Eqs 3 and 6) is zero, or None.

    √(1 − M²) falls from 1 at M = 0 to 0 at M = 1, so the denominator has a zero on [0, 1]
    exactly when −1 ≤ B ≤ 0, at M = √(1 − B²); there it changes sign. For B < −1 it is negative
    and for B > 0 positive on the whole subsonic range.
    """
    if not -1.0 <= b <= 0.0:
        return None
    return math.sqrt(1.0 - b * b)

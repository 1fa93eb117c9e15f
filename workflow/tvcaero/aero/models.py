"""The static regression models of the paper (Section III.F), as plain functions.

α is in degrees and M is the freestream Mach number (0 ≤ M < 1). The keyword names are the
fitted parameters, so :class:`lmfit.Model` reads them from the signatures (as lmfit's own
lineshapes do). They use only operators and ``abs``, so the same code evaluates Python floats
at full speed (the evaluator's scalar path) and NumPy arrays. The paper fits α ≥ 0 only; for
negative α the models are extended by the rocket's symmetry: C_L and C_M are odd in α, C_D is
even (|α| in Eq 4 and in the C term of Eq 6).
"""

from __future__ import annotations

import dataclasses
import math
from collections.abc import Callable
from dataclasses import dataclass
from functools import lru_cache

import numpy as np

from tvcaero.aero.expression import parse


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
    #: The parameter that must stay ≥ 0 so that the model's denominator cannot reach zero for
    #: 0 ≤ M < 1 (B in B + √(1 − M²)), if the model has one.
    denominator: str | None = None
    #: The candidate's key in :data:`CANDIDATES` (config ``fit.models``).
    key: str = "paper"
    #: The parameters the model is linear in once `denominator` is fixed, and their columns:
    #: ``basis(alpha, mach, d)`` → one array per linear parameter (the design matrix at a trial
    #: value d of the denominator parameter), for start values and a profiled grid.
    linear: tuple[str, ...] = ()
    basis: Callable | None = None
    #: ``denominator_value(mach, d)``: the denominator as a function of Mach, falling with M
    #: on [0, 1), for the pole check of the evaluator (None: the model has no denominator).
    denominator_value: Callable | None = None
    #: Where the candidate is written up (textbook or paper, with the equation).
    source: str = ""

    @property
    def parameters(self) -> tuple[str, ...]:
        return tuple(self.parameter_units)


def _root(mach):
    """√(1 − M²), the Prandtl–Glauert factor β."""
    return (1.0 - mach**2) ** 0.5


def _paper_denominator(alpha, mach, b):
    return b + (1.0 - mach**2) ** 0.5


def _karman_tsien_denominator(alpha, mach, b):
    root = (1.0 - mach**2) ** 0.5
    return root + b * abs(alpha) * mach**2 / (1.0 + root)


def _laitone_denominator(alpha, mach, b):
    root = (1.0 - mach**2) ** 0.5
    return root + b * abs(alpha) * mach**2 * (1.0 + 0.2 * mach**2) / (2.0 * root)


def karman_tsien_lift(alpha, mach, A, B):
    """C_L = A·α / (√(1 − M²) + B·|α|·M²/(1 + √(1 − M²))): the Kármán–Tsien rule with a free
    numerator A [1/deg] and B·|α| [-] for its C_p0/2 (the incompressible coefficient is ∝ α;
    with a constant there the rule would be Eq 3 again, since M²/(1 + √(1 − M²)) =
    1 − √(1 − M²))."""
    root = (1.0 - mach**2) ** 0.5
    return A * alpha / (root + B * abs(alpha) * mach**2 / (1.0 + root))


def laitone_lift(alpha, mach, A, B):
    """C_L = A·α / (√(1 − M²) + B·|α|·M²(1 + 0.2·M²)/(2√(1 − M²))): Laitone's rule (γ = 1.4)
    with a free numerator A [1/deg] and B·|α| for its C_p0; B [1/deg]."""
    root = (1.0 - mach**2) ** 0.5
    return A * alpha / (root + B * abs(alpha) * mach**2 * (1.0 + 0.2 * mach**2) / (2.0 * root))


def karman_tsien_moment(alpha, mach, A, B, C, D):
    """C_M = α·(A / (√(1 − M²) + B·|α|·M²/(1 + √(1 − M²))) + C·|α| + D): Eq 6 with the
    Kármán–Tsien denominator of :func:`karman_tsien_lift`."""
    root = (1.0 - mach**2) ** 0.5
    return alpha * (A / (root + B * abs(alpha) * mach**2 / (1.0 + root)) + C * abs(alpha) + D)


def laitone_moment(alpha, mach, A, B, C, D):
    """C_M = α·(A / (√(1 − M²) + B·|α|·M²(1 + 0.2·M²)/(2√(1 − M²))) + C·|α| + D): Eq 6 with
    the Laitone denominator of :func:`laitone_lift`."""
    root = (1.0 - mach**2) ** 0.5
    slope = A / (root + B * abs(alpha) * mach**2 * (1.0 + 0.2 * mach**2) / (2.0 * root))
    return alpha * (slope + C * abs(alpha) + D)


def quadratic_drag(alpha, A, B):
    """C_D = A·α² + B: the parabolic drag polar C_D0 + K·C_L² with C_L ∝ α. A [1/deg²], B [-]."""
    return A * alpha**2 + B


def pg_mach_drag(alpha, mach, A, B, C):
    """C_D = A·|α| + B + C/√(1 − M²): Eq 4 with a pressure-drag part C that follows the
    Prandtl–Glauert rule. A [1/deg], B, C [-]."""
    return A * abs(alpha) + B + C / (1.0 - mach**2) ** 0.5


def _lift_basis(denominator):
    return lambda alpha, mach, b: [alpha / denominator(alpha, mach, b)]


def _moment_basis(denominator):
    return lambda alpha, mach, b: [
        alpha / denominator(alpha, mach, b),
        alpha * abs(alpha),
        alpha,
    ]


_PG = (
    "the Prandtl-Glauert rule C_p = C_p0/sqrt(1 - M^2) "
    "(Anderson, Fundamentals of Aerodynamics, Sec. 11.4)"
)
_KT = (
    "the Karman-Tsien rule C_p = C_p0 / (sqrt(1 - M^2) + (M^2/(1 + sqrt(1 - M^2))) C_p0/2) "
    "(von Karman 1941, paper ref. [14]; Anderson, Fundamentals of Aerodynamics, Sec. 11.9), "
    "with a free numerator A and B*abs(alpha) for C_p0/2 (the incompressible coefficient is "
    "proportional to alpha)"
)
_LAITONE = (
    "Laitone's rule C_p = C_p0 / (sqrt(1 - M^2) + (M^2 (1 + (gamma - 1)/2 M^2) / "
    "(2 sqrt(1 - M^2))) C_p0) (Laitone 1951, paper ref. [15]; Anderson, Fundamentals of "
    "Aerodynamics, Sec. 11.9), gamma = 1.4, with a free numerator A and B*abs(alpha) for C_p0"
)
_LIFT_UNITS = {"A": "1/deg", "B": "1"}
_MOMENT_UNITS = {"A": "1/deg", "B": "1", "C": "1/deg^2", "D": "1/deg"}
#: Kármán–Tsien and Laitone: B multiplies |α| [deg].
_RULE_LIFT_UNITS = {"A": "1/deg", "B": "1/deg"}
_RULE_MOMENT_UNITS = {"A": "1/deg", "B": "1/deg", "C": "1/deg^2", "D": "1/deg"}
_MOMENT_LINEAR = ("A", "C", "D")
_KT_TEXT = "(sqrt(1 - mach**2) + B * abs(alpha) * mach**2 / (1 + sqrt(1 - mach**2)))"
_LAITONE_TEXT = (
    "(sqrt(1 - mach**2) + B * abs(alpha) * mach**2 * (1 + 0.2 * mach**2) / (2 * sqrt(1 - mach**2)))"
)

#: Every built-in candidate per coefficient (config ``fit.models``: the key). ``paper`` are
#: the paper's Eqs 3, 4 and 6, the default. Each with a denominator is finite and smooth for
#: 0 ≤ M < 1 when its ``denominator`` parameter is ≥ 0 (the denominator is then at least
#: √(1 − M²) > 0); the drag candidates have none.
CANDIDATES: dict[str, dict[str, ModelSpec]] = {
    "CL": {
        "paper": ModelSpec(
            "CL",
            lift_coefficient,
            "paper Eq (3)",
            "A * alpha / (B + sqrt(1 - mach**2))",
            ("alpha", "mach"),
            _LIFT_UNITS,
            odd_in_alpha=True,
            denominator="B",
            linear=("A",),
            basis=_lift_basis(_paper_denominator),
            denominator_value=_paper_denominator,
            source="Negandhi et al., Eq (3): " + _PG + " with a constant B added to the root",
        ),
        "karman_tsien": ModelSpec(
            "CL",
            karman_tsien_lift,
            "Karman-Tsien rule, free numerator",
            "A * alpha / " + _KT_TEXT,
            ("alpha", "mach"),
            _RULE_LIFT_UNITS,
            odd_in_alpha=True,
            denominator="B",
            key="karman_tsien",
            linear=("A",),
            basis=_lift_basis(_karman_tsien_denominator),
            denominator_value=_karman_tsien_denominator,
            source=_KT,
        ),
        "laitone": ModelSpec(
            "CL",
            laitone_lift,
            "Laitone's rule, free numerator",
            "A * alpha / " + _LAITONE_TEXT,
            ("alpha", "mach"),
            _RULE_LIFT_UNITS,
            odd_in_alpha=True,
            denominator="B",
            key="laitone",
            linear=("A",),
            basis=_lift_basis(_laitone_denominator),
            denominator_value=_laitone_denominator,
            source=_LAITONE,
        ),
    },
    "CD": {
        "paper": ModelSpec(
            "CD",
            drag_coefficient,
            "paper Eq (4)",
            "A * abs(alpha) + B",
            ("alpha",),
            {"A": "1/deg", "B": "1"},
            odd_in_alpha=False,
            linear=("A", "B"),
            basis=lambda alpha, mach, b: [abs(alpha), 1.0 + 0.0 * alpha],
            source="Negandhi et al., Eq (4): linear in |alpha|, independent of Mach",
        ),
        "quadratic": ModelSpec(
            "CD",
            quadratic_drag,
            "parabolic drag polar",
            "A * alpha**2 + B",
            ("alpha",),
            {"A": "1/deg^2", "B": "1"},
            odd_in_alpha=False,
            key="quadratic",
            linear=("A", "B"),
            basis=lambda alpha, mach, b: [alpha**2, 1.0 + 0.0 * alpha],
            source=(
                "the parabolic drag polar C_D = C_D0 + K C_L^2 (induced drag, C_Di ~ C_L^2 ~ "
                "alpha^2; Negandhi et al., Sec. III.F; Anderson, Fundamentals of Aerodynamics, "
                "Sec. 5.3), with C_L proportional to alpha"
            ),
        ),
        "pg_mach": ModelSpec(
            "CD",
            pg_mach_drag,
            "Eq (4) with a Prandtl-Glauert term",
            "A * abs(alpha) + B + C / sqrt(1 - mach**2)",
            ("alpha", "mach"),
            {"A": "1/deg", "B": "1", "C": "1"},
            odd_in_alpha=False,
            key="pg_mach",
            linear=("A", "B", "C"),
            basis=lambda alpha, mach, b: [abs(alpha), 1.0 + 0.0 * alpha, 1.0 / _root(mach)],
            source="Negandhi et al., Eq (4), plus a pressure-drag part C scaled by " + _PG,
        ),
    },
    "CM": {
        "paper": ModelSpec(
            "CM",
            moment_coefficient,
            "paper Eq (6)",
            "alpha * (A / (B + sqrt(1 - mach**2)) + C * abs(alpha) + D)",
            ("alpha", "mach"),
            _MOMENT_UNITS,
            odd_in_alpha=True,
            denominator="B",
            linear=_MOMENT_LINEAR,
            basis=_moment_basis(_paper_denominator),
            denominator_value=_paper_denominator,
            source="Negandhi et al., Eq (6) (C*abs(alpha) for C*alpha: odd in alpha)",
        ),
        "karman_tsien": ModelSpec(
            "CM",
            karman_tsien_moment,
            "Eq (6) with the Karman-Tsien denominator",
            "alpha * (A / " + _KT_TEXT + " + C * abs(alpha) + D)",
            ("alpha", "mach"),
            _RULE_MOMENT_UNITS,
            odd_in_alpha=True,
            denominator="B",
            key="karman_tsien",
            linear=_MOMENT_LINEAR,
            basis=_moment_basis(_karman_tsien_denominator),
            denominator_value=_karman_tsien_denominator,
            source="Negandhi et al., Eq (6), with " + _KT,
        ),
        "laitone": ModelSpec(
            "CM",
            laitone_moment,
            "Eq (6) with Laitone's denominator",
            "alpha * (A / " + _LAITONE_TEXT + " + C * abs(alpha) + D)",
            ("alpha", "mach"),
            _RULE_MOMENT_UNITS,
            odd_in_alpha=True,
            denominator="B",
            key="laitone",
            linear=_MOMENT_LINEAR,
            basis=_moment_basis(_laitone_denominator),
            denominator_value=_laitone_denominator,
            source="Negandhi et al., Eq (6), with " + _LAITONE,
        ),
    },
}
#: The paper's models (Eqs 3, 4, 6), the default of each coefficient.
MODELS: dict[str, ModelSpec] = {name: c["paper"] for name, c in CANDIDATES.items()}
#: The key of a user-written expression in the products (``model`` in coefficients.json).
CUSTOM = "custom"


def denominator_zero(spec: ModelSpec, b: float, limit: float) -> str | None:
    """Where the denominator of `spec` (its parameter ``spec.denominator`` = `b`) is zero for
    some Mach number in [0, `limit`] and some α, as text ("Mach 0.9979", "|alpha| = 41.3 deg
    at Mach 0.9"), or None.

    For b ≥ 0 every denominator of :data:`CANDIDATES` is at least √(1 − M²) > 0. For b < 0:
    Eq 3's B + √(1 − M²) falls with M, so it has a zero in [0, limit] exactly when it changes
    sign there (found by bisection); the Kármán–Tsien and Laitone denominators fall linearly
    with |α| at every M > 0, so they reach zero at some α (given at `limit`, where it is
    smallest).
    """
    value = spec.denominator_value
    if value is None or b >= 0:
        return None
    slope = value(1.0, limit, b) - value(0.0, limit, b)
    if slope != 0:
        return f"|alpha| = {-value(0.0, limit, b) / slope:.6g} deg at Mach {limit:g}"
    low, high = 0.0, limit
    at_low = value(0.0, low, b)
    if at_low * value(0.0, high, b) > 0:
        return None
    while at_low != 0 and low < 0.5 * (low + high) < high:
        middle = 0.5 * (low + high)
        low, high = (middle, high) if value(0.0, middle, b) * at_low > 0 else (low, middle)
    return f"Mach {high if at_low else low:.6g}"


def informative(spec: ModelSpec, alpha) -> np.ndarray:
    """The cases that carry information about `spec`'s parameters: all but those where the
    model is zero whatever its parameters (α = 0 for a model odd in α, f(0) = −f(0)). The
    others are left out of n in every fit, variance, interval, test and criterion."""
    alpha = np.asarray(alpha, float)
    return alpha != 0 if spec.odd_in_alpha else np.ones(alpha.shape, bool)


def resolve(name: str, model: str) -> ModelSpec:
    """Candidate `model` of coefficient `name` ("CL", "CD", "CM"): a key of
    :data:`CANDIDATES` or a user expression (:func:`custom_spec`); ValueError for a bad one."""
    return CANDIDATES[name].get(model) or custom_spec(name, model)


@lru_cache(maxsize=64)
def custom_spec(name: str, text: str) -> ModelSpec:
    """The model of a user expression (:func:`tvcaero.aero.expression.parse`) for coefficient
    `name`; odd in α if it is numerically (:func:`symmetry`)."""
    expression = parse(text)
    spec = ModelSpec(
        name,
        expression,
        "user expression (config fit.models)",
        expression.text,
        ("alpha", "mach"),
        dict.fromkeys(expression.parameters, "unspecified"),
        odd_in_alpha=False,
        key=CUSTOM,
        source="config fit.models",
    )
    return dataclasses.replace(spec, odd_in_alpha=symmetry(spec) == "odd in alpha")


#: Where :func:`symmetry` compares f(−α) with ±f(α): several α [deg] and Mach numbers.
_SYMMETRY_ALPHA = (0.5, 1.7, 3.1, 7.3)
_SYMMETRY_MACH = (0.0, 0.35, 0.62)


def symmetry(spec: ModelSpec) -> str:
    """ "odd in alpha", "even in alpha" or "neither": the built-ins as declared; a user
    expression by comparing f(−α) with ±f(α) (to 1e-12 relative) at a few α and Mach with
    every parameter 0.7 + 0.1·k (k its position; generic values, not special ones)."""
    if spec.key != CUSTOM:
        return "odd in alpha" if spec.odd_in_alpha else "even in alpha"
    values = {p: 0.7 + 0.1 * k for k, p in enumerate(spec.parameters)}
    pairs = [
        (spec.function(a, m, **values), spec.function(-a, m, **values))
        for a in _SYMMETRY_ALPHA
        for m in _SYMMETRY_MACH
    ]
    for sign, text in ((-1.0, "odd in alpha"), (1.0, "even in alpha")):
        if all(
            math.isclose(minus, sign * plus, rel_tol=1e-12, abs_tol=1e-300) for plus, minus in pairs
        ):
            return text
    return "neither"


def choice_of(block: dict) -> str:
    """The model a coefficients document names (`block`: ``coefficients/<name>``), as
    :func:`resolve` takes it: its ``model`` key, or for ``custom`` its ``formula``; files
    written before models were named (schema 1.2.0 and older) hold the paper's."""
    model = block.get("model", "paper")
    return block["formula"] if model == CUSTOM else model


def spec_of(name: str, block: dict) -> ModelSpec:
    """The model of coefficient `name` as a coefficients document names it (:func:`choice_of`)."""
    return resolve(name, choice_of(block))

"""Exact least squares for the built-in candidates, many data sets at once (variable projection).

Every built-in candidate of :data:`tvcaero.aero.models.CANDIDATES` is linear in its parameters once
its denominator parameter B is fixed (``ModelSpec.linear``, ``ModelSpec.basis``): the others
follow from one linear solve, and the sum of squares is a function S(B) of B alone (the
separable least-squares problem of Golub & Pereyra, SIAM J. Numer. Anal. 10(2), 1973, 413–432).
B is searched in t = 1/(1 + B), which maps B ∈ [0, ∞) onto (0, 1]; t is kept in
[:data:`T_MIN`, 1], so B ∈ [0, :data:`B_MAX`], a closed set on which the optimum exists. At
B = B_MAX the Prandtl–Glauert term A/(B + √(1 − M²)) differs from its B → ∞ limit (with A and
D rescaled) by a relative O(1/B_MAX) = 1e-4 in its Mach dependence, and the linear solve
there (where the columns α/(B + √(1 − M²)) and α of Eq 6 are nearly parallel) keeps a
relative 1e-10 of the sum of squares: the bound is the model's limit, not a physical
statement, and a fit that ends there is reported at that bound.

S(t) is evaluated on a grid (:data:`_GRID`, dense near t = 0) and its least grid point refined
by golden-section search on the bracket of its neighbours (Kiefer 1953; Press et al.,
*Numerical Recipes*, 3rd ed., 2007, Sec. 10.2), then compared with the bracket's ends (an end of
[T_MIN, 1] is a bound). Every solve is checked by a tight re-solve (a grid four times denser and
more golden steps): :attr:`Solution.gap` is the relative excess of the sum of squares over that
re-solve's, and a row whose gap exceeds :data:`GAP_TOLERANCE` has not converged (counted, never
silently used as an optimum). A parameter held at a value (a profile) is removed from the linear
solve (its column times the value subtracted from the data) or, for B, fixes t. Weights (0 for
a case left out, the count of a case drawn twice) multiply the squared residuals.

The linear solves are :mod:`tvcaero.fit.gram`'s: orthogonal projections off the columns that do
not depend on B, factored once per solve, and for the grid one design per grid point shared by
every data set of uniform weight. 45 golden steps shrink the coarse bracket (at most 0.02 wide)
below 1e-11, 55 the tight one (0.005) below 1e-13: past the width over which S(t) changes by
more than its rounding (about 1e-14 relative; its optimum's t is fixed to a few 1e-6 of its
standard error).
"""

from __future__ import annotations

from collections.abc import Mapping
from dataclasses import dataclass

import numpy as np

from tvcaero.aero.models import ModelSpec
from tvcaero.fit import gram

#: The lower end of t = 1/(1 + B): B ≤ B_MAX.
T_MIN = 1e-4
B_MAX = 1.0 / T_MIN - 1.0
_GRID = np.unique(np.concatenate([np.geomspace(T_MIN, 0.02, 16), np.linspace(0.02, 1.0, 99)]))
_TIGHT_GRID = np.unique(
    np.concatenate([np.geomspace(T_MIN, 0.02, 64), np.linspace(0.02, 1.0, 397)])
)
_GOLDEN_STEPS, _TIGHT_GOLDEN_STEPS = 45, 55
#: The grid of t on which the profile intervals are searched (:mod:`tvcaero.fit.uncertainty`).
PROFILE_GRID = _TIGHT_GRID
#: The largest relative gap of a solve's sum of squares to the tight re-solve's that counts as
#: converged.
GAP_TOLERANCE = 1e-8
_INVERSE_GOLDEN = (np.sqrt(5.0) - 1.0) / 2.0
_CHUNK_ELEMENTS = 4_000_000


@dataclass(frozen=True)
class Solution:
    """Least-squares parameter sets (rows × parameters in ``spec.parameters`` order), their sums
    of squares, and each row's relative gap to the tight re-solve (0 for a linear model)."""

    sets: np.ndarray
    sse: np.ndarray
    gap: np.ndarray

    @property
    def not_converged(self) -> int:
        return int(np.count_nonzero(~(self.gap <= GAP_TOLERANCE)))


#: The linear solves of one search (grid, golden section, the bracket's ends): its "nfev".
SOLVES = _GRID.size + 2 + _GOLDEN_STEPS + 3


@dataclass(frozen=True)
class Convergence:
    """How a set of refits converged: how many, how many did not reach their optimum, and the
    largest relative gap of a sum of squares to its tight re-solve (None: not measured, the
    Levenberg–Marquardt refits of a user expression, which count a row that still descends
    after its iterations as not converged)."""

    refits: int
    not_converged: int
    largest_gap: float | None

    @classmethod
    def of(cls, solution: Solution) -> Convergence:
        gap = float(np.max(solution.gap)) if solution.gap.size else 0.0
        return cls(int(solution.gap.size), solution.not_converged, gap)

    def plus(self, other: Convergence) -> Convergence:
        gaps = [g for g in (self.largest_gap, other.largest_gap) if g is not None]
        return Convergence(
            self.refits + other.refits,
            self.not_converged + other.not_converged,
            max(gaps) if gaps else None,
        )

    def text(self) -> str:
        gap = "not measured" if self.largest_gap is None else f"{self.largest_gap:.3g}"
        return (
            f"{self.refits} refits, {self.not_converged} not converged, largest relative gap "
            f"of a sum of squares to a tight re-solve {gap} (tolerance {GAP_TOLERANCE:g})"
        )

    def as_dict(self) -> dict:
        return {
            "refits": self.refits,
            "not_converged": self.not_converged,
            "largest_sse_gap": self.largest_gap,
            "gap_tolerance": GAP_TOLERANCE,
        }


def applies(spec: ModelSpec) -> bool:
    """True for a model this module solves exactly: one with a linear basis."""
    return spec.basis is not None


def b_of(t):
    return 1.0 / np.asarray(t, float) - 1.0


def t_of(b):
    return 1.0 / (1.0 + np.asarray(b, float))


def solve(
    spec: ModelSpec,
    independent: Mapping[str, np.ndarray],
    targets: np.ndarray,
    weights: np.ndarray | None = None,
    held: tuple[np.ndarray, np.ndarray] | None = None,
    check: bool = True,
) -> Solution:
    """The least-squares parameters of `spec` for each row of `targets` (data sets × cases) at
    the cases `independent`, with `weights` (rows × cases, or None: all 1) on the squared
    residuals, and per row optionally one parameter `held` = (indices, values) (index −1:
    none); `check` re-solves tightly and reports the gap (module docstring)."""
    targets = np.atleast_2d(np.asarray(targets, float))
    rows, n = targets.shape
    if weights is not None:
        weights = np.broadcast_to(np.asarray(weights, float), (rows, n))
    index = np.full(rows, -1) if held is None else np.broadcast_to(held[0], rows).astype(int)
    value = np.zeros(rows) if held is None else np.broadcast_to(held[1], rows).astype(float)
    coarse = _chunked(spec, independent, targets, weights, index, value, _GRID, _GOLDEN_STEPS)
    if not check or spec.denominator is None:
        return Solution(*coarse, np.zeros(rows))
    tight = _chunked(spec, independent, targets, weights, index, value, _TIGHT_GRID,
                     _TIGHT_GOLDEN_STEPS)  # fmt: skip
    scale = np.maximum(tight[1], np.finfo(float).tiny)
    gap = np.maximum(coarse[1] - tight[1], 0.0) / scale
    better = tight[1] < coarse[1]  # keep the better of the two; the gap says how far off
    sets = np.where(better[:, None], tight[0], coarse[0])
    return Solution(sets, np.minimum(coarse[1], tight[1]), gap)


def _chunked(spec, independent, targets, weights, index, value, grid, steps):
    """:func:`_solve` on chunks of rows, each at most :data:`_CHUNK_ELEMENTS` elements of the
    designs of its last step (three trials per row; memory stays small for large sweeps; the
    rows are independent)."""
    size = max(1, _CHUNK_ELEMENTS // (3 * targets.shape[1] * max(1, len(spec.linear))))
    parts = [
        _solve(spec, independent, targets[i : i + size],
               None if weights is None else weights[i : i + size],
               index[i : i + size], value[i : i + size], grid, steps)
        for i in range(0, len(targets), size)
    ]  # fmt: skip
    return np.concatenate([p[0] for p in parts]), np.concatenate([p[1] for p in parts])


def _solve(spec, independent, targets, weights, index, value, grid, steps):
    names = spec.parameters
    k = len(names)
    denominator = -1 if spec.denominator is None else names.index(spec.denominator)
    linear = [names.index(p) for p in spec.linear]
    # per row, the position among the linear columns of a held linear parameter (−1: none)
    positions = np.full(k, -1)
    positions[linear] = np.arange(len(linear))
    position = np.where(index >= 0, positions[index], -1)
    sets = np.zeros((len(targets), k))
    sse = np.zeros(len(targets))
    fixed_t = (index == denominator) & (denominator >= 0)
    if denominator < 0:
        fixed_t[:] = True  # no denominator: one linear solve
    t_rows = np.where(fixed_t, t_of(np.where(fixed_t, value, 0.0)), 1.0)
    # rows with t fixed: one solve
    at = np.flatnonzero(fixed_t)
    if at.size:
        rows = _rows(
            spec, independent, targets[at], None if weights is None else weights[at],
            position[at], value[at],
        )  # fmt: skip
        coefficients, cost = _linear(spec, independent, rows, t_rows[at, None])
        sets[at[:, None], linear] = coefficients[:, 0]
        sse[at] = cost[:, 0]
        if denominator >= 0:
            sets[at, denominator] = b_of(t_rows[at])
    search = np.flatnonzero(~fixed_t)
    if search.size:
        rows = _rows(
            spec, independent, targets[search], None if weights is None else weights[search],
            position[search], value[search],
        )  # fmt: skip
        t, coefficients, cost = _search(spec, independent, rows, grid, steps)
        sets[search[:, None], linear] = coefficients
        sets[search, denominator] = b_of(t)
        sse[search] = cost
    held_rows = np.flatnonzero((index >= 0) & (index != denominator))
    sets[held_rows, index[held_rows]] = value[held_rows]
    return sets, sse


@dataclass(frozen=True)
class _Rows:
    """The data sets of one solve: targets (rows × cases), weights (rows × cases, or None: all
    1), per row the value of its held linear parameter, the linear columns' order with those
    that depend on B first (`order`, `kv` of them) and the constant columns factored for these
    data sets (:func:`tvcaero.fit.gram.prepare`)."""

    targets: np.ndarray
    weights: np.ndarray | None
    value: np.ndarray
    order: np.ndarray
    kv: int
    prepared: gram.Prepared


def _rows(spec, independent, targets, weights, position, value) -> _Rows:
    """:class:`_Rows` of `targets` (rows × cases) with `weights`, per row the linear column held
    (its position in ``spec.linear``, −1: none) at `value`."""
    n = targets.shape[1]
    alpha, mach = _arguments(independent, n)
    with np.errstate(invalid="ignore", over="ignore", divide="ignore"):
        basis = spec.basis(alpha, mach, np.array([[0.5]]))  # any trial: which columns vary
    order = np.array(sorted(range(len(basis)), key=lambda j: np.ndim(basis[j]) <= 1), int)
    kv = sum(1 for c in basis if np.ndim(c) > 1)
    constant = np.array([np.broadcast_to(basis[j], (n,)) for j in order[kv:]], float)
    split = np.where(position >= 0, np.argsort(order)[position], -1)
    prepared = gram.prepare(constant.reshape(-1, n), targets, weights, split, value, kv)
    return _Rows(targets, weights, value, order, kv, prepared)


def _search(spec, independent, rows: _Rows, grid, steps):
    """Grid, then golden section on the least point's bracket, then the bracket's ends."""
    count = len(rows.targets)
    if rows.weights is None:  # one design per grid point for every data set
        cost = gram.shared_sse(_varying(spec, independent, grid, rows), rows.prepared, rows.value)
    else:
        cost = _linear(spec, independent, rows, np.broadcast_to(grid, (count, grid.size)))[1]
    best = np.argmin(np.where(np.isfinite(cost), cost, np.inf), axis=1)
    low = grid[np.maximum(best - 1, 0)]
    high = grid[np.minimum(best + 1, grid.size - 1)]
    c = high - _INVERSE_GOLDEN * (high - low)
    d = low + _INVERSE_GOLDEN * (high - low)
    fc, fd = _linear(spec, independent, rows, np.stack([c, d], axis=1))[1].T
    for _ in range(steps):
        left = fc < fd  # the minimum lies in [low, d]
        high = np.where(left, d, high)
        low = np.where(left, low, c)
        c, d, fc, fd = (
            np.where(left, high - _INVERSE_GOLDEN * (high - low), d),
            np.where(left, c, low + _INVERSE_GOLDEN * (high - low)),
            np.where(left, np.nan, fd),
            np.where(left, fc, np.nan),
        )
        new = np.where(left, c, d)
        f_new = _linear(spec, independent, rows, new[:, None])[1][:, 0]
        fc = np.where(left, f_new, fc)
        fd = np.where(left, fd, f_new)
    middle = np.where(fc < fd, c, d)
    candidates = np.stack([middle, low, high], axis=1)  # the ends: a bound may be the optimum
    coefficients, cost = _linear(spec, independent, rows, candidates)
    cost = np.where(np.isfinite(cost), cost, np.inf)
    pick = np.argmin(cost, axis=1)
    rows_ = np.arange(count)
    return candidates[rows_, pick], coefficients[rows_, pick], cost[rows_, pick]


def _linear(spec, independent, rows: _Rows, t):
    """The weighted linear least squares at each trial t (rows × trials): the coefficients of
    the linear parameters (rows × trials × linear) and the sums of squares (rows × trials), by
    :func:`tvcaero.fit.gram.solve_rows` with the columns that do not depend on B apart. A held
    linear parameter's column times its value is moved to the data and its coefficient is 0."""
    varying = _varying(spec, independent, t, rows)
    with np.errstate(invalid="ignore", over="ignore", divide="ignore"):
        coefficients, cost = gram.solve_rows(varying, rows.prepared, rows.weights, rows.value)
    return coefficients[..., np.argsort(rows.order)], cost


def _varying(spec, independent, t, rows: _Rows) -> np.ndarray:
    """The linear columns that depend on B at each trial t (any shape): t's shape × kv ×
    cases."""
    n = rows.targets.shape[1]
    alpha, mach = _arguments(independent, n)
    shape = (*np.shape(t), n)
    if not rows.kv:
        return np.zeros((*shape[:-1], 0, n))
    with np.errstate(invalid="ignore", over="ignore", divide="ignore"):
        basis = spec.basis(alpha, mach, b_of(t)[..., None])
    return np.stack([np.broadcast_to(basis[j], shape) for j in rows.order[: rows.kv]], axis=-2)


def _arguments(independent, n: int):
    """α and M of the cases (zeros for one the model does not take)."""
    arguments = {k: np.asarray(v, float) for k, v in independent.items()}
    return arguments.get("alpha", np.zeros(n)), arguments.get("mach", np.zeros(n))


def _columns(spec, independent, t, n: int) -> np.ndarray:
    """The linear parameters' columns at each trial t (any shape): t's shape × n cases × linear."""
    b = b_of(t)[..., None]
    alpha, mach = _arguments(independent, n)
    shape = (*np.shape(t), n)
    return np.stack([np.broadcast_to(c, shape) for c in spec.basis(alpha, mach, b)], axis=-1)


def jacobian(spec: ModelSpec, independent: Mapping[str, np.ndarray], values) -> np.ndarray:
    """The exact Jacobian (cases × parameters) of a built-in candidate at the parameter
    `values`: its linear parameters' columns are the basis (the model is linear in them), the
    denominator parameter's is Σ c_j·∂x_j/∂B by the complex step (Squire & Trapp, SIAM Rev.
    40(1), 1998, 110–112: Im x(B + ih)/h, exact to O(h²), no cancellation)."""
    names, linear = spec.parameters, spec.linear
    n = np.broadcast_shapes(*(np.shape(v) for v in independent.values()))[-1]
    alpha, mach = _arguments(independent, n)
    b = values[spec.denominator] if spec.denominator is not None else 0.0
    columns = [np.broadcast_to(c, (n,)) for c in spec.basis(alpha, mach, np.float64(b))]
    out = np.zeros((n, len(names)))
    for j, p in enumerate(linear):
        out[:, names.index(p)] = columns[j]
    if spec.denominator is not None:
        step = 1e-30 * max(abs(b), 1.0)
        shifted = spec.basis(alpha, mach, np.complex128(b + 1j * step))
        out[:, names.index(spec.denominator)] = sum(
            values[p] * np.imag(np.broadcast_to(c, (n,))) / step
            for p, c in zip(linear, shifted, strict=True)
        )
    return out


def conditional(spec: ModelSpec, independent: Mapping[str, np.ndarray], data, t):
    """The unweighted least squares of `spec`'s linear parameters to `data` with its
    denominator parameter at B = 1/t − 1, at each trial of `t` (1-D): the coefficients (trials
    × linear, ``spec.linear`` order), the sums of squares (trials) and the diagonal of
    (XᵀX)⁻¹ (trials × linear), X the design at t; by the pseudo-inverse of the design with its
    columns scaled to unit norm (one data set: an SVD per trial costs little here)."""
    data = np.asarray(data, float)
    design = _columns(spec, independent, np.asarray(t, float), data.size)
    norm = np.linalg.norm(design, axis=1)  # trials × linear
    scale = np.where(norm > 0, norm, 1.0)
    with np.errstate(invalid="ignore", over="ignore"):
        pseudo = np.linalg.pinv(design / scale[:, None, :])  # trials × linear × cases
    coefficients = pseudo @ data / scale
    residual = np.einsum("tnk,tk->tn", design, coefficients) - data
    variance = np.einsum("tkn,tkn->tk", pseudo, pseudo) / scale**2
    return coefficients, np.einsum("tn,tn->t", residual, residual), variance

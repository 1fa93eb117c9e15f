"""Fit the regression models of :mod:`tvcaero.aero.models` to per-case coefficients.

As in the paper: unweighted least squares on the coefficients themselves, α in degrees, over
the informative cases (:func:`tvcaero.aero.models.informative`: α = 0 carries nothing for the odd
C_L and C_M, and is left out of n everywhere). Every built-in candidate is linear in its
parameters once its denominator parameter is fixed, so it is solved exactly by variable
projection (:mod:`tvcaero.fit.projection`: the linear parameters by a linear solve, the denominator
parameter searched on a closed interval, every solve checked against a tight re-solve). A user
expression (lmfit ``ExpressionModel``, Levenberg–Marquardt ``leastsq``) is started from
:data:`_CUSTOM_STARTS` in turn, keeping the lowest χ² (a small deterministic multi-start: its
structure is unknown, so no linear solve applies). Standard errors are 1σ from s²·(JᵀJ)⁻¹,
s² = SSE/(n − k) over the informative cases and free parameters (what lmfit reports for
unweighted data).

Physical bounds (:func:`parameter_bounds`): the Prandtl–Glauert denominator B + √(1 − M²) of
Eqs 3 and 6 (and the Kármán–Tsien and Laitone forms, whose denominators are at least
√(1 − M²) when B ≥ 0) must stay positive for every M < 1, and since √(1 − M²) → 0 as M → 1
that holds exactly when B ≥ 0. B is therefore bounded below by 0, and above by
:data:`tvcaero.fit.projection.B_MAX` (B → ∞ as a finite end). A parameter that ends at its bound
(:data:`AT_BOUND_TOLERANCE`) is held there exactly and the others solved again; the log names
the pole the unbounded optimum would have had. The 95 % intervals and the bootstrap ensemble
come from :mod:`tvcaero.fit.uncertainty`.

Leave-one-out predictions are exact refits (each case's weight 0) for a built-in candidate on
up to :data:`EXACT_LOO_MAX_CASES` informative cases. Beyond, and for a user expression, they use
the hat matrix of the fit's Jacobian J at the optimum: ŷ_(i) = y_i − e_i/(1 − h_ii),
h_ii = diag(J (JᵀJ)⁻¹ Jᵀ), exact for a model linear in its parameters and, for a nonlinear one,
the first Gauss–Newton step of the refit without case i from the full optimum (Cook &
Weisberg, *Residuals and Influence in Regression*, 1982, Sec. 2.2 and 5.4).
"""

from __future__ import annotations

import logging
import math
from collections.abc import Mapping, Sequence
from dataclasses import dataclass, field
from typing import TYPE_CHECKING

import numpy as np

from tvcaero.aero.models import (
    CUSTOM,
    ModelSpec,
    denominator_zero,
    informative,
    resolve,
)
from tvcaero.errors import FitError
from tvcaero.fit import projection, uncertainty

if TYPE_CHECKING:  # imported where it fits (_least_squares): the figures need only evaluate
    import lmfit

log = logging.getLogger("tvcaero")

_LISTED_CASES = 30  # cases named in a fit error
#: Start values of a user expression's parameters (every parameter the same), tried in turn.
_CUSTOM_STARTS = (1.0, 0.1, 10.0, -1.0)
#: Up to this many informative cases the leave-one-out predictions are exact refits; beyond,
#: the one-step (hat-matrix) prediction of the module docstring, whose error falls as 1/n².
EXACT_LOO_MAX_CASES = 200
#: A leverage this close to 1 means the case alone fixes a parameter: no LOO prediction.
_MAX_LEVERAGE = 1.0 - 1e-9
#: A parameter within this distance of a bound, relative to max(1, |bound|), is at the bound.
AT_BOUND_TOLERANCE = 1e-6
#: The highest Mach number at which a pole the bound kept out is reported (the models are
#: subsonic; √(1 − M²) is 0 at M = 1).
_SUBSONIC = 1.0 - 1e-9


@dataclass(frozen=True)
class FitResult:
    """A fitted coefficient model, with its uncertainty and its error against the data.

    `model` is the candidate's key (:data:`tvcaero.aero.models.CANDIDATES`) or ``"custom"``;
    `fitted` the model at each case and `loo` its leave-one-out prediction there (input order;
    NaN where a case alone determines a parameter); `sse` the residual sum of squares.
    """

    name: str
    values: dict[str, float]
    stderr: dict[str, float | None]
    covariance: list[list[float]] | None
    correlation: list[list[float]] | None
    n_points: int
    #: The informative cases (:func:`tvcaero.aero.models.informative`): n of every variance.
    n_fit_points: int
    n_error_points: int
    mre_percent: float
    max_relative_error_percent: float
    error_excludes: str | None
    nfev: int
    model: str
    formula: str
    fitted: tuple[float, ...]
    loo: tuple[float, ...]
    sse: float
    #: True for a parameter held at a bound (see :func:`parameter_bounds`).
    at_bound: dict[str, bool] = field(default_factory=dict)
    #: 95 % interval per parameter, [low, high]; None where the data set no limit.
    interval_95: dict[str, tuple[float | None, float | None]] = field(default_factory=dict)
    interval_method: str = ""
    #: True where the profile closes inside the bounds on both sides (the data bound it).
    identifiable: dict[str, bool] = field(default_factory=dict)
    #: True where the 95 % interval excludes 0.
    significant: dict[str, bool] = field(default_factory=dict)
    #: How the refits (fit, leave-one-out, profiles, bootstrap) converged.
    convergence: projection.Convergence | None = None
    #: The cases' relative residual scatter and its degrees of freedom (n − k, informative
    #: cases, free parameters): the case-to-case part of the prediction uncertainty.
    relative_scatter: float = 0.0
    scatter_dof: int = 0
    #: Bootstrap parameter sets (:class:`tvcaero.fit.uncertainty.Ensemble`), None if not drawn.
    ensemble: uncertainty.Ensemble | None = None

    @property
    def spec(self) -> ModelSpec:
        return resolve(self.name, self.formula if self.model == CUSTOM else self.model)

    def predict(self, alpha, mach):
        return evaluate(self.spec, self.values, alpha, mach)


def evaluate(spec: ModelSpec, values: dict[str, float], alpha, mach):
    """The model `spec` with parameter `values` at α [deg] and Mach."""
    arguments = {"alpha": np.asarray(alpha, float), "mach": np.asarray(mach, float)}
    return spec.function(**{k: arguments[k] for k in spec.independent}, **values)


def parameter_bounds(spec: ModelSpec) -> dict[str, tuple[float, float]]:
    """The bounds (min, max) of `spec`'s parameters: [0, B_MAX] for its denominator parameter
    (``spec.denominator``): ≥ 0 so that its denominator stays positive for every M < 1 (the
    module docstring says why), ≤ :data:`tvcaero.fit.projection.B_MAX`, B → ∞ as a finite end;
    none for the others."""
    bounds = {p: (-math.inf, math.inf) for p in spec.parameters}
    if spec.denominator is not None:
        bounds[spec.denominator] = (0.0, projection.B_MAX)
    return bounds


@dataclass(frozen=True)
class _Cases:
    """What one fit is fitted to: the model, the cases (α [deg], Mach, values) and their files
    (named in errors)."""

    spec: ModelSpec
    alpha: np.ndarray
    mach: np.ndarray
    data: np.ndarray
    files: Sequence[str]

    @property
    def independent(self) -> dict[str, np.ndarray]:
        return {k: {"alpha": self.alpha, "mach": self.mach}[k] for k in self.spec.independent}


def fit_coefficient(
    name: str,
    alpha,
    mach,
    data,
    files: Sequence[str] = (),
    model: str = "paper",
    uncertain: bool = True,
    leave_one_out: bool = True,
) -> FitResult:
    """Fit coefficient `name` ("CL", "CD" or "CM") with candidate `model` (a key of
    :data:`~tvcaero.aero.models.CANDIDATES` or an expression, config ``fit.models``) to `data` at
    α [deg] and Mach, within :func:`parameter_bounds`; `files` (the cases' exports, in the
    same order) name the cases in errors. Only the informative cases
    (:func:`tvcaero.aero.models.informative`: not α = 0 for a model odd in α) enter the fit and
    every count of points. With `uncertain`, also the 95 % intervals and the bootstrap
    ensemble (:func:`tvcaero.fit.uncertainty.analyse`; the model comparison skips them). Without
    `leave_one_out`, the leave-one-out predictions are NaN (the design loop of
    :mod:`tvcaero.design`, which refits many times, needs only the fit)."""
    spec = resolve(name, model)
    alpha, mach, data = (np.asarray(x, float) for x in (alpha, mach, data))
    acting = informative(spec, alpha)
    listed = list(files) or ["?"] * len(data)
    cases = _Cases(
        spec, alpha[acting], mach[acting], data[acting], [f for f, a in zip(listed, acting,
        strict=True) if a]
    )  # fmt: skip
    if len(cases.data) < len(spec.parameters) + 1:
        where = " at alpha != 0" if spec.odd_in_alpha else ""
        raise FitError(
            f"{name} ({spec.key}): {len(cases.data)} cases{where} cannot fit "
            f"{len(spec.parameters)} parameters with an error estimate; add cases"
        )
    _check_zero_by_symmetry(spec, alpha, mach, data, listed, acting)
    bounds = parameter_bounds(spec)
    optimum = _optimum(cases, bounds, logging.WARNING if uncertain else logging.INFO)
    return _result(cases, (alpha, mach, data), optimum, bounds, uncertain, leave_one_out)


#: A coefficient at α = 0 above this fraction of its largest |value| elsewhere is not zero by
#: symmetry: the odd model cannot describe it (the bundled example's are 0.004 % of it; the
#: yaw moment read as C_M in tests/test_bad_exports.py 0.65 %).
_ZERO_BY_SYMMETRY = 0.002


def _check_zero_by_symmetry(spec, alpha, mach, data, files, acting) -> None:
    """Refuse data of a model odd in α that are not small at α = 0, where the model is 0
    whatever its parameters (those cases are left out of the fit, so nothing else would see
    them): a FitError naming the cases, as for a fit that fails."""
    if acting.all() or not acting.any():
        return
    largest = float(np.max(np.abs(data[acting])))
    worst = float(np.max(np.abs(data[~acting])))
    if worst > _ZERO_BY_SYMMETRY * largest:
        raise _fit_failed(
            spec.name,
            f"{spec.name} is {worst:.6g} at alpha = 0, {worst / largest:.3g} of its largest "
            f"value, where {spec.equation}, odd in alpha, is 0 whatever its parameters",
            alpha, mach, data, files,
        )  # fmt: skip


@dataclass(frozen=True)
class _Optimum:
    """The least-squares optimum of one fit: its parameters, those held at a bound, the
    covariance (parameter order, zero rows for held ones; None if singular), the evaluations
    it took, a scale per held parameter for the profile search, and the solve's convergence."""

    values: dict[str, float]
    held: dict[str, float]
    covariance: np.ndarray | None
    nfev: int
    steps: dict[str, float | None]
    convergence: projection.Convergence


def _optimum(cases: _Cases, bounds, level: int) -> _Optimum:
    """The optimum: exact (:func:`tvcaero.fit.projection.solve`) for a built-in candidate, lmfit's
    Levenberg–Marquardt from :data:`_CUSTOM_STARTS` for a user expression; a parameter that
    ends at its bound is held there and the rest solved again."""
    spec = cases.spec
    if projection.applies(spec):
        solution = projection.solve(spec, cases.independent, cases.data)
        values = dict(zip(spec.parameters, map(float, solution.sets[0]), strict=True))
        nfev = projection.SOLVES
    else:
        result = _least_squares(cases, _starts(cases), bounds)
        values = {p: float(result.params[p].value) for p in spec.parameters}
        nfev = int(result.nfev)
    held = {p: end for p in spec.parameters if (end := _bound_reached(values[p], bounds[p]))
            is not None}  # fmt: skip
    steps = {}
    if held:  # the constrained optimum: the rest solved again with those parameters held
        try:  # only for the log and the profile's step: its failure stops nothing
            # started off the bound: at B ≈ 0 lmfit's relative difference step vanishes
            start = values | {p: end + 0.1 for p, end in held.items() if end == 0.0}
            unbounded = _least_squares(cases, [start], {})
        except FitError:
            unbounded = None
        _log_bounds(spec, held, unbounded, level)
        steps = {p: _float_or_none(unbounded and unbounded.params[p].stderr) for p in held}
        values |= held
        if projection.applies(spec):
            ((p, end),) = held.items()  # only the denominator parameter has a bound
            solution = projection.solve(
                spec, cases.independent, cases.data,
                held=(np.array([spec.parameters.index(p)]), np.array([end])),
            )  # fmt: skip
            values = dict(zip(spec.parameters, map(float, solution.sets[0]), strict=True))
            values |= held  # exactly the bound (t = 1/(1 + B) and back may round)
        else:
            result = _least_squares(cases, [values], bounds, held)
            values = {p: float(result.params[p].value) for p in spec.parameters}
            nfev += int(result.nfev)
    convergence = (
        projection.Convergence.of(solution)
        if projection.applies(spec)
        else projection.Convergence(1, 0, None)
    )
    covariance = _covariance(spec, values, held, cases)
    return _Optimum(values, held, covariance, nfev, steps, convergence)


def _result(
    cases: _Cases, given, optimum: _Optimum, bounds, uncertain: bool, leave_one_out: bool = True
) -> FitResult:
    """The :class:`FitResult` of the `optimum` on `cases` (the informative ones of the cases
    `given`: α, Mach and the data of every case, in input order)."""
    spec = cases.spec
    alpha, mach, data = given
    values, held = optimum.values, optimum.held
    covariance = optimum.covariance
    stderr = {
        p: None if p in held or covariance is None else _float_or_none(np.sqrt(covariance[j, j]))
        for j, p in enumerate(spec.parameters)
    }
    fitted = evaluate(spec, values, alpha, mach) + 0.0 * alpha
    acting = informative(spec, alpha)
    if leave_one_out:
        loo, convergence = _leave_one_out(cases, values, bounds)
    else:
        loo, convergence = np.full(len(cases.data), math.nan), projection.Convergence(0, 0, None)
    loo_all = fitted.copy()
    loo_all[acting] = loo
    draws, pool = _joint_draws(alpha, acting)
    spread = (
        uncertainty.analyse(
            spec, cases.independent, cases.data, values, bounds, stderr | optimum.steps, draws, pool
        )
        if uncertain and pool.any()
        else None
    )
    convergence = optimum.convergence.plus(convergence)
    if spread is not None:
        convergence = convergence.plus(spread.convergence)
    if convergence.not_converged:
        log.warning(
            "%s: %d of %d refits did not reach their optimum (%s)",
            spec.name, convergence.not_converged, convergence.refits, convergence.text(),
        )  # fmt: skip
    residual = cases.data - evaluate(spec, values, cases.alpha, cases.mach)
    scatter, scatter_dof = uncertainty.relative_scatter(
        spec, cases.independent, cases.data, values, len(spec.parameters) - len(held)
    )
    return FitResult(
        name=spec.name,
        values=values,
        stderr=stderr,
        covariance=None if covariance is None else covariance.tolist(),
        correlation=_correlation(covariance),
        n_points=len(data),
        n_fit_points=len(cases.data),
        **_errors(spec, fitted, alpha, data),
        nfev=optimum.nfev,
        model=spec.key,
        formula=spec.formula,
        fitted=tuple(map(float, fitted)),
        loo=tuple(map(float, loo_all)),
        sse=float(residual @ residual),
        at_bound={p: p in held for p in spec.parameters},
        convergence=convergence,
        relative_scatter=scatter,
        scatter_dof=scatter_dof,
        **(
            {}
            if spread is None
            else {
                "interval_95": spread.intervals,
                "interval_method": spread.interval_method,
                "identifiable": spread.identifiable,
                "significant": spread.significant,
                "ensemble": spread.ensemble,
            }
        ),
    )


def _joint_draws(alpha, acting) -> tuple[np.ndarray, np.ndarray]:
    """The bootstrap's draws for the informative cases `acting` of the cases at `alpha`, and
    its pool among them: the cases at α ≠ 0, informative for every model, so that the draws
    (:func:`tvcaero.fit.uncertainty.joint_draws`) are the same for every coefficient."""
    common = np.asarray(alpha) != 0
    return uncertainty.joint_draws(int(common.sum()), len(common))[:, acting], common[acting]


def _starts(cases: _Cases) -> list[dict[str, float]]:
    """The start values of a user expression: every parameter at each of
    :data:`_CUSTOM_STARTS`."""
    return [dict.fromkeys(cases.spec.parameters, start) for start in _CUSTOM_STARTS]


def _least_squares(cases: _Cases, starts, bounds, held=None) -> lmfit.model.ModelResult:
    """lmfit's Levenberg–Marquardt fit of the cases' model within `bounds`, with the
    parameters of `held` fixed at their values: the lowest χ² of the fits from `starts`; a
    FitError naming the cases if none succeeds."""
    import lmfit  # here, not above: drawing the figures needs evaluate, not lmfit (0.6 s)

    spec = cases.spec
    if spec.key == CUSTOM:
        model = lmfit.models.ExpressionModel(spec.formula, independent_vars=["alpha", "mach"])
        independent = {"alpha": cases.alpha, "mach": cases.mach}
    else:
        model = lmfit.Model(spec.function, independent_vars=list(spec.independent))
        independent = cases.independent
    best, message = None, "no start value converged"
    for start in starts:
        params = model.make_params(**start)
        for p, (low, high) in bounds.items():
            params[p].set(min=low, max=high)
        for p, value in (held or {}).items():
            params[p].set(value=value, vary=False)
        try:
            result = model.fit(cases.data, params, method="leastsq", **independent)
        except ValueError as e:  # lmfit aborts on NaN from the model (a pole, a log of < 0)
            message = str(e)
            continue
        if not result.success:
            message = result.message
        elif best is None or result.chisqr < best.chisqr:
            best = result
    if best is None:
        raise _fit_failed(spec.name, message, cases.alpha, cases.mach, cases.data, cases.files)
    return best


def _bound_reached(value: float, bound: tuple[float, float]) -> float | None:
    """The bound `value` lies at (within :data:`AT_BOUND_TOLERANCE`), or None."""
    for end in bound:
        if math.isfinite(end) and abs(value - end) <= AT_BOUND_TOLERANCE * max(1.0, abs(end)):
            return end
    return None


def _log_bounds(spec: ModelSpec, held: Mapping[str, float], unbounded, level: int) -> None:
    """Say (at logging `level`), for each parameter held at its bound, what the data wanted
    instead (the `unbounded` fit, None if it failed): for the denominator parameter, where the
    unbounded optimum's denominator is zero (:func:`tvcaero.aero.models.denominator_zero`)."""
    for p, bound in held.items():
        wanted = None if unbounded is None else float(unbounded.params[p].value)
        zero = (
            denominator_zero(spec, wanted, _SUBSONIC)
            if p == spec.denominator and wanted is not None
            else None
        )
        what = "not found (that fit failed)" if wanted is None else f"{p} = {wanted:.6g}"
        where = (
            f"; its denominator is zero at {zero}: the data wanted a pole there, which the "
            "bound keeps out of the model"
            if zero is not None
            else ""
        )
        log.log(
            level,
            "%s: parameter %s ended at its bound %g and is held there (%s); the unbounded "
            "optimum is %s%s. The data do not determine %s within its physical range",
            spec.name, p, bound, spec.equation, what, where, p,
        )  # fmt: skip


def _covariance(spec: ModelSpec, values, held, cases: _Cases) -> np.ndarray | None:
    """s²·(JᵀJ)⁻¹ over the free parameters (J the central-difference Jacobian at the optimum,
    s² = SSE/(n − k) with n the informative cases and k the free parameters: the covariance
    lmfit reports for unweighted data), in parameter order with zero rows and columns for the
    held ones; None if JᵀJ is singular or no degree of freedom is left."""
    free = [p for p in spec.parameters if p not in held]
    derivatives = jacobian(spec, values, free, cases.alpha, cases.mach)
    residual = cases.data - evaluate(spec, values, cases.alpha, cases.mach)
    dof = len(cases.data) - len(free)
    full = np.zeros((len(spec.parameters),) * 2)
    if not free:
        return full
    normal = derivatives.T @ derivatives
    scale = np.sqrt(np.diag(normal))
    if dof <= 0 or not np.all(scale > 0):
        return None
    scaled = normal / np.outer(scale, scale)  # the condition of the parameters' correlation
    if np.linalg.cond(scaled) > 1e14:
        return None
    order = [spec.parameters.index(p) for p in free]
    inverse = np.linalg.inv(scaled) / np.outer(scale, scale)
    full[np.ix_(order, order)] = float(residual @ residual) / dof * inverse
    return full


def jacobian(spec: ModelSpec, values, free, alpha, mach) -> np.ndarray:
    """Central-difference derivatives of the model at the cases by each of `free` (columns)."""
    columns = []
    for p in free:
        step = 1e-6 * max(abs(values[p]), 1e-6)
        up = evaluate(spec, {**values, p: values[p] + step}, alpha, mach)
        down = evaluate(spec, {**values, p: values[p] - step}, alpha, mach)
        columns.append((up - down) / (2 * step) + 0.0 * alpha)
    return np.column_stack(columns) if columns else np.zeros((len(alpha), 0))


def _fit_failed(name: str, message: str, alpha, mach, data, files: Sequence[str]) -> FitError:
    """The error for a fit lmfit could not finish: the coefficient, its cases, what to check."""
    cases = [
        f"{file} (α = {a:g}°, M = {m:g}, {name} = {v:.6g})"
        for file, a, m, v in zip(list(files) or ["?"] * len(data), alpha, mach, data, strict=True)
    ]
    more = len(cases) - _LISTED_CASES
    listed = "; ".join(cases[:_LISTED_CASES]) + (f"; and {more} more" if more > 0 else "")
    return FitError(
        f"{name}: the least-squares fit to {len(data)} cases failed ({message}); the cases: "
        f"{listed}. Such values do not follow the model: check that each "
        "export is of the α and Mach its manifest row says, and that exports.frame is the "
        "frame of the exports (lift_at_zero_alpha the lift direction, in the symmetry plane, "
        "not along a half model's cut-plane normal); build/logs/reduce.log lists every "
        "case's values"
    )


def _leave_one_out(cases: _Cases, values, bounds) -> tuple[np.ndarray, projection.Convergence]:
    """Each informative case predicted by the model fitted to the others: exact refits
    (:func:`tvcaero.fit.projection.solve`, the case's weight 0) for a built-in candidate on at most
    :data:`EXACT_LOO_MAX_CASES` cases; otherwise ŷ_(i) = y_i − e_i/(1 − h_ii) with the
    leverages h_ii of the Jacobian at the optimum (parameters at a bound held; module
    docstring). NaN where h_ii reaches 1 (the case alone fixes a parameter)."""
    spec, alpha, mach, data = cases.spec, cases.alpha, cases.mach, cases.data
    fitted = evaluate(spec, values, alpha, mach) + 0.0 * alpha
    free = [p for p in spec.parameters if _bound_reached(values[p], bounds[p]) is None]
    leverage = np.zeros_like(data)
    derivatives = jacobian(spec, values, free, alpha, mach)
    if derivatives.shape[1]:
        u, s, _ = np.linalg.svd(derivatives, full_matrices=False)
        rank = int(np.sum(s > s[0] * len(data) * np.finfo(float).eps)) if s[0] > 0 else 0
        leverage = np.sum(u[:, :rank] ** 2, axis=1)
    if projection.applies(spec) and len(data) <= EXACT_LOO_MAX_CASES:
        n = len(data)
        solution = projection.solve(
            spec, cases.independent, np.tile(data, (n, 1)), weights=1.0 - np.eye(n)
        )
        columns = {p: solution.sets[:, j] for j, p in enumerate(spec.parameters)}
        loo = evaluate(spec, columns, alpha, mach) + 0.0 * alpha
        convergence = projection.Convergence.of(solution)
    else:
        with np.errstate(divide="ignore", invalid="ignore"):
            loo = data - (data - fitted) / (1.0 - leverage)
        convergence = projection.Convergence(0, 0, None)
    return np.where(leverage < _MAX_LEVERAGE, loo, math.nan), convergence


def leave_one_out_pit(name: str, alpha, mach, data, model: str = "paper", cases=None):
    """The probability integral transform of each case of `cases` (indices into the inputs;
    default every informative case) under the prediction distribution of a new CFD case made
    from the other cases: the fit without the case (:func:`fit_coefficient`), its joint
    bootstrap ensemble (the draws of :func:`_joint_draws` on those cases) and its relative
    scatter give the Student-t distribution, on the refit's n − k degrees of freedom, of
    location the refit's curve f and scale √(s_est² + (σ·f)²) (the 95 % prediction band's
    half-width over t_95, :meth:`tvcaero.fit.uncertainty.Prediction.half_width`, without a
    model-form term). The values are uniform on (0, 1) when the prediction band means what it
    says (Dawid, J. R. Stat. Soc. A 147, 1984, 278–292; Gneiting, Balabdaoui & Raftery, J. R.
    Stat. Soc. B 69, 2007, 243–268)."""
    from scipy import stats

    spec = resolve(name, model)
    alpha, mach, data = (np.asarray(x, float) for x in (alpha, mach, data))
    acting = informative(spec, alpha)
    chosen = np.flatnonzero(acting) if cases is None else np.asarray(cases, int)
    if not acting[chosen].all():
        raise ValueError(f"{name}: a case at alpha = 0 tells nothing of {spec.equation}")
    out = []
    for i in chosen:
        keep = np.arange(len(data)) != i
        fit = fit_coefficient(name, alpha[keep], mach[keep], data[keep], model=model,
                              uncertain=False)  # fmt: skip
        acting = informative(spec, alpha[keep])
        independent = {"alpha": alpha[keep][acting], "mach": mach[keep][acting]}
        ensemble, _ = uncertainty.bootstrap(
            spec, {k: independent[k] for k in spec.independent}, data[keep][acting],
            fit.values, parameter_bounds(spec), *_joint_draws(alpha[keep], acting),
        )  # fmt: skip
        at = {"alpha": alpha[[i]], "mach": mach[[i]]}
        curve = uncertainty.evaluate_many(spec, at, np.array([list(fit.values.values())]))[0]
        curves = uncertainty.evaluate_many(spec, at, ensemble.values)
        prediction = uncertainty.Prediction(
            fit.relative_scatter, fit.scatter_dof, 1.0, 0.0, float(np.max(np.abs(alpha[keep]))),
            float(np.min(mach[keep])), float(np.max(mach[keep])),
        )  # fmt: skip
        scale = prediction.half_width(curve, curves.std(axis=0, ddof=1), at["alpha"], at["mach"])
        out.append(float(stats.t.cdf((data[i] - curve[0]) / scale[0], fit.scatter_dof)))
    return np.array(out)


def _errors(spec: ModelSpec, fitted, alpha, data) -> dict:
    """Mean and maximum relative error [%], leaving out points that are zero by symmetry."""
    keep = error_points(spec, alpha, data)
    excludes = f"alpha = 0 ({spec.name} is zero there by symmetry)" if spec.odd_in_alpha else None
    if not keep.any():
        raise FitError(f"{spec.name}: no case with a non-zero value to measure the fit error on")
    relative = relative_errors(fitted, data, keep)
    return {
        "n_error_points": int(keep.sum()),
        "mre_percent": float(relative.mean()),
        "max_relative_error_percent": float(relative.max()),
        "error_excludes": excludes,
    }


def error_points(spec: ModelSpec, alpha, data) -> np.ndarray:
    """The cases the relative errors are measured on: non-zero data, and for a model odd in α
    not α = 0 (zero there by symmetry)."""
    keep = np.asarray(data) != 0
    return keep & (np.asarray(alpha) != 0) if spec.odd_in_alpha else keep


def relative_errors(predicted, data, keep) -> np.ndarray:
    """|predicted − data| / |data| [%] at the cases `keep`."""
    predicted, data = np.asarray(predicted, float), np.asarray(data, float)
    return np.abs(predicted[keep] - data[keep]) / np.abs(data[keep]) * 100.0


def _correlation(covariance) -> list[list[float]] | None:
    """The correlation matrix; zero in the rows and columns of held parameters (σ = 0)."""
    if covariance is None:
        return None
    covariance = np.asarray(covariance)
    sigma = np.sqrt(np.diag(covariance))
    if not np.any(sigma > 0):
        return None  # a perfect fit: no scatter, no correlation to report
    scale = np.where(sigma > 0, 1.0 / np.where(sigma > 0, sigma, 1.0), 0.0)
    return (covariance * np.outer(scale, scale)).tolist()


def _float_or_none(value) -> float | None:
    return None if value is None or not np.isfinite(value) else float(value)


def information_criteria(sse: float, n: int, k: int) -> tuple[float, float]:
    """(AICc, BIC) of a least-squares fit of `k` parameters to `n` points with residual sum of
    squares `sse`, for independent Gaussian errors of unknown variance (counted: K = k + 1).

    AIC = n·ln(SSE/n) + 2K and AICc = AIC + 2K(K + 1)/(n − K − 1) (Burnham & Anderson,
    *Model Selection and Multimodel Inference*, 2nd ed., 2002: Sec. 2.2, the least-squares
    case, and Sec. 2.4, AICc); BIC = n·ln(SSE/n) + K·ln n (Schwarz 1978). The constant
    n·(ln 2π + 1) common to every model
    fitted to the same cases is left out. AICc is infinite when n ≤ K + 1.
    """
    K = k + 1
    log_likelihood_term = n * math.log(sse / n) if sse > 0 else -math.inf
    aicc = log_likelihood_term + 2 * K + 2 * K * (K + 1) / (n - K - 1) if n > K + 1 else math.inf
    return aicc, log_likelihood_term + K * math.log(n)

"""The quality gates of the fits, checked in the fit step before anything is written.

- A Mach-dependent model needs cases at one more distinct Mach number than it has Mach-dependent
  parameters (:func:`mach_parameters`, :func:`check_mach_coverage`): with as many Mach
  numbers as parameters the fit passes through a free value per Mach number (Eq 3 has two,
  A and B: at one Mach number only A/(B + √(1 − M²)) is determined, the issue's single-Mach
  sweep gave B ± 6e8; Eq 6 has three, A, B and the constant C|α| + D of each α, so three Mach
  numbers give a free slope per Mach and test nothing; it needs four).
- Per case (:func:`outlier_tests`): the externally studentised residual on the relative
  scale, t_i = z_i/(s_(i)·√(1 − h_i)), z_i = (y_i − ŷ_i)/|ŷ_i| the relative residual, h_i the
  leverage of the Jacobian scaled by 1/|ŷ|, s_(i)² = ((n − k)s² − z_i²/(1 − h_i))/(n − k − 1)
  the relative scatter without case i (Belsley, Kuh & Welsch, *Regression Diagnostics*, 1980,
  Sec. 2.1; Cook & Weisberg 1982, Sec. 2.2.2: exact for a linear model with relative errors,
  first order for the Prandtl–Glauert forms). A case whose |t_i| exceeds the Student-t
  quantile 1 − α/(2N) on n − k − 1 degrees of freedom, N the cases tested over every
  coefficient and α config ``fit.quality.outlier_false_alarm`` (Bonferroni: a clean run
  raises a false alarm with probability at most α), stops the run naming it: one bad case
  among many moves the mean relative error little, but its own residual a lot.
- A fit whose mean relative error exceeds config ``fit.quality.max_mre_percent`` does not
  describe its data (:func:`judge`): the run stops, naming the cases with the largest
  leave-one-out errors as the likely outliers, or (``on_failure: warn``) the fit is published
  and flagged in the log and in ``coefficients.json`` (``quality``).

Per case (:class:`CaseErrors`, the columns ``<C>_fit``, ``<C>_residual_percent``,
``<C>_loo_percent`` of ``fits/cases.csv``): the model at the case, and its prediction by the fit
to the other cases (leave-one-out, Allen's PRESS residual: Allen 1974, Technometrics 16(1)
125–127). The errors in percent are 100·(prediction − data)/|data|, signed, measured where the
MRE is (:func:`tvcaero.fit.fitting.error_points`): not at α = 0 for C_L and C_M, which are zero
there by symmetry, nor where the data are 0; there the columns are empty.
"""

from __future__ import annotations

import logging
from collections.abc import Mapping
from dataclasses import dataclass
from typing import TYPE_CHECKING

import numpy as np

from tvcaero.aero.models import informative
from tvcaero.errors import FitError
from tvcaero.fit.fitting import error_points

if TYPE_CHECKING:
    import pandas as pd

    from tvcaero.aero.models import ModelSpec
    from tvcaero.fit.fitting import FitResult
    from tvcaero.settings.config import QualityPolicy

log = logging.getLogger("tvcaero")

#: Where :func:`mach_parameters` probes a model: one α [deg], a Mach grid, generic parameters.
_PROBE_ALPHA, _PROBE_MACH = 2.5, np.linspace(0.0, 0.8, 17)
#: Cases named per coefficient as the likely outliers.
LISTED_OUTLIERS = 3


@dataclass(frozen=True)
class CaseErrors:
    """One coefficient at each case, in the fit's input order: the data, the fitted model,
    the prediction of the fit to the other cases, and the cases errors are measured at."""

    name: str
    data: np.ndarray
    fitted: np.ndarray
    loo: np.ndarray
    measured: np.ndarray

    def _percent(self, prediction: np.ndarray) -> np.ndarray:
        """100·(prediction − data)/|data| at the measured cases, NaN (an empty field) elsewhere."""
        with np.errstate(divide="ignore", invalid="ignore"):
            percent = 100.0 * (prediction - self.data) / np.abs(self.data)
        return np.where(self.measured, percent, np.nan)

    @property
    def residual_percent(self) -> np.ndarray:
        return self._percent(self.fitted)

    @property
    def loo_percent(self) -> np.ndarray:
        return self._percent(self.loo)

    def largest_loo_errors(self, count: int = LISTED_OUTLIERS) -> list[int]:
        """The `count` measured cases with the largest |leave-one-out error|, largest first.

        Ranked by the error in the coefficient's own units, the unweighted least-squares
        objective of the fit, not in percent: a case with 10× loads is predicted at a tenth of
        its value by the others, −90 % of its own inflated value at most, while the cases it
        drags the fit away from show larger percentages (the issue's 10× case ranks 7th in C_M
        by percent, first by value)."""
        error = np.where(self.measured, np.abs(self.loo - self.data), -np.inf)
        order = np.argsort(-error, kind="stable")
        return [int(i) for i in order[: min(count, int(self.measured.sum()))]]


def case_errors(spec: ModelSpec, alpha, data, fitted, loo) -> CaseErrors:
    """The per-case errors of coefficient model `spec` from its predictions at each case: the
    fitted model `fitted` and the leave-one-out predictions `loo` (input order; a fit's
    :attr:`~tvcaero.fit.fitting.FitResult.fitted` and :attr:`~tvcaero.fit.fitting.FitResult.loo`).
    The one place the case table's columns and the stop message's ranking come from."""
    data = np.asarray(data, float)
    return CaseErrors(
        name=spec.name,
        data=data,
        fitted=np.asarray(fitted, float),
        loo=np.asarray(loo, float),
        measured=error_points(spec, alpha, data),
    )


def mach_parameters(spec: ModelSpec) -> int:
    """How many parameters `spec`'s Mach dependence has: the rank of the derivatives of the
    model at one α by its parameters over a Mach grid (generic parameter values 0.7 + 0.1·k,
    k the position), 0 for a model without Mach. Eq 3: 2 (A, B); Eq 6: 3 (A, B and the
    constant C|α| + D); Eq 4 with the Prandtl–Glauert term: 2 (the constant and C)."""
    from tvcaero.fit.fitting import evaluate, jacobian

    if "mach" not in spec.independent:
        return 0
    values = {p: 0.7 + 0.1 * k for k, p in enumerate(spec.parameters)}
    alpha = np.full(_PROBE_MACH.size, _PROBE_ALPHA)
    with np.errstate(all="ignore"):
        columns = jacobian(spec, values, list(spec.parameters), alpha, _PROBE_MACH)
        if not np.all(np.isfinite(columns)) or not np.all(
            np.isfinite(evaluate(spec, values, alpha, _PROBE_MACH))
        ):
            return len(spec.parameters)  # undefined there: ask for the most
    s = np.linalg.svd(columns, compute_uv=False)
    return int(np.sum(s > s[0] * 1e-8)) if s.size and s[0] > 0 else 0


def mach_coverage_problem(alpha, mach, name: str, spec: ModelSpec) -> str | None:
    """Why the cases at α [deg] and `mach` (those at α ≠ 0 for a model odd in α: at α = 0 it
    is zero whatever the Mach) cannot test `spec`'s Mach dependence: fewer distinct Mach
    numbers than its Mach parameters plus one; None if they can (or it has no Mach term)."""
    needed = mach_parameters(spec) + 1
    if needed == 1:
        return None
    seen = np.asarray(mach, float)[informative(spec, alpha)]
    machs = sorted({round(float(m), 12) for m in seen})
    if len(machs) >= needed:
        return None
    where = " at alpha != 0" if spec.odd_in_alpha else ""
    listed = ", ".join(f"{m:g}" for m in machs) or "none"
    return (
        f"{name} ({spec.equation}, {spec.formula}) depends on Mach through {needed - 1} "
        f"parameters, but its cases{where} lie at {len(machs)} distinct Mach number(s) "
        f"({listed}): the Mach dependence is not determined by the data (it needs at least "
        f"{needed} distinct Mach numbers: with {needed - 1} the fit is a free value per Mach "
        "number and tests nothing)"
    )


def check_mach_coverage(cases: pd.DataFrame, specs: Mapping[str, ModelSpec]) -> None:
    """Raise :class:`FitError` for every Mach-dependent model of `specs` (coefficient → model)
    whose cases cannot test its Mach dependence (:func:`mach_coverage_problem`)."""
    problems = [
        problem
        for name, spec in specs.items()
        if (problem := mach_coverage_problem(cases["alpha_deg"], cases["mach"], name, spec))
        is not None
    ]
    if problems:
        raise FitError(
            "\n".join(problems) + "\nAdd cases at other Mach numbers (each with a case at "
            "alpha != 0) to the manifest; nothing was published (fits/ is unchanged)"
        )


@dataclass(frozen=True)
class Outlier:
    """A case the fit to the other cases predicts badly: its value and that prediction, and its
    externally studentised relative residual `t` (None where it is not tested)."""

    case: str
    file: str
    alpha_deg: float
    mach: float
    value: float
    loo: float
    loo_percent: float
    t: float | None = None


@dataclass(frozen=True)
class Verdict:
    """A fit against the quality policy: its MRE [%], the limit, its likely outliers, and the
    per-case outlier test: its threshold on |t| and the cases beyond it (`flagged`)."""

    name: str
    mre_percent: float
    max_mre_percent: float
    outliers: tuple[Outlier, ...]
    threshold: float | None = None
    flagged: tuple[Outlier, ...] = ()
    largest_t: float | None = None

    @property
    def passed(self) -> bool:
        return self.mre_percent <= self.max_mre_percent and not self.flagged


def studentised_residuals(fit: FitResult, alpha, mach, data) -> tuple[np.ndarray, int]:
    """The externally studentised relative residual t_i of each case and its degrees of
    freedom n − k − 1 (n the informative cases, k the free parameters); NaN where not tested
    (not informative, data or prediction 0).

    t_i = d_i·√(1 − h_i)/s_(i): d_i = (y_i − ŷ_(i))/|ŷ_(i)| the relative deleted residual,
    ŷ_(i) the prediction of the fit without case i, s_(i) the relative scatter of that fit over
    the other cases (n − k − 1 degrees of freedom) and h_i the leverage of the Jacobian scaled
    by 1/|ŷ| (module docstring). The refits without each case are exact
    (:func:`tvcaero.fit.projection.solve`) for a built-in candidate on at most
    :data:`~tvcaero.fit.fitting.EXACT_LOO_MAX_CASES` cases; otherwise s_(i) follows from the full
    fit's relative residuals z by s_(i)² = ((n − k)s² − z_i²/(1 − h_i))/(n − k − 1) and
    d_i·√(1 − h_i) = z_i/√(1 − h_i)."""
    from tvcaero.fit import projection
    from tvcaero.fit.fitting import EXACT_LOO_MAX_CASES, evaluate, jacobian

    spec = fit.spec
    alpha, mach, data = (np.asarray(x, float) for x in (alpha, mach, data))
    fitted = np.asarray(fit.fitted, float)
    acting = informative(spec, alpha)
    tested = acting & (data != 0) & (fitted != 0)
    free = [p for p in spec.parameters if not fit.at_bound.get(p, False)]
    n, k = int(acting.sum()), len(free)
    dof = n - k - 1
    t = np.full(data.shape, np.nan)
    if dof < 1 or not tested.any():
        return t, dof
    scale = np.abs(fitted[acting])
    with np.errstate(divide="ignore", invalid="ignore"):
        z = np.where(scale > 0, (data[acting] - fitted[acting]) / scale, 0.0)
        derivatives = jacobian(spec, fit.values, free, alpha[acting], mach[acting])
        derivatives = np.where(scale[:, None] > 0, derivatives / scale[:, None], 0.0)
    u, s, _ = np.linalg.svd(derivatives, full_matrices=False)
    rank = int(np.sum(s > s[0] * n * np.finfo(float).eps)) if s.size and s[0] > 0 else 0
    leverage = np.clip(np.sum(u[:, :rank] ** 2, axis=1), 0.0, 1.0 - 1e-12)
    if projection.applies(spec) and n <= EXACT_LOO_MAX_CASES:
        a, m, y = alpha[acting], mach[acting], data[acting]
        independent = {"alpha": a, "mach": m}
        solution = projection.solve(
            spec, {v: independent[v] for v in spec.independent}, np.tile(y, (n, 1)),
            weights=1.0 - np.eye(n), check=False,
        )  # fmt: skip
        columns = {p: solution.sets[:, [j]] for j, p in enumerate(spec.parameters)}
        predicted = np.broadcast_to(evaluate(spec, columns, a[None, :], m[None, :]), (n, n))
        with np.errstate(divide="ignore", invalid="ignore"):
            relative = (y[None, :] - predicted) / np.abs(predicted)
        others = ~np.eye(n, dtype=bool)
        spread = np.where(others, relative, 0.0) ** 2
        spread = np.sum(np.nan_to_num(spread), axis=1) / dof
        deleted = np.diag(relative) * np.sqrt(1.0 - leverage)
    else:
        spread = np.maximum((float(z @ z) - z**2 / (1.0 - leverage)) / dof, 0.0)
        deleted = z / np.sqrt(1.0 - leverage)
    floor = np.finfo(float).tiny
    with np.errstate(divide="ignore", invalid="ignore"):
        values = deleted / np.sqrt(np.maximum(spread, floor))
    t[acting] = np.where(tested[acting] & np.isfinite(values), values, np.nan)
    return t, dof


def outlier_threshold(tests: int, dof: int, false_alarm: float) -> float:
    """The Bonferroni threshold on |t|: the Student-t quantile 1 − α/(2N) on `dof` degrees of
    freedom, N = `tests` cases tested in the run, α = `false_alarm`."""
    from scipy import stats

    return float(stats.t.ppf(1.0 - false_alarm / (2.0 * max(tests, 1)), dof))


def judge(
    fits: Mapping[str, FitResult],
    errors: Mapping[str, CaseErrors],
    cases: pd.DataFrame,
    policy: QualityPolicy,
) -> dict[str, Verdict]:
    """Each fit's verdict; a fit above ``policy.max_mre_percent``, or with a case whose
    externally studentised relative residual is beyond the Bonferroni threshold
    (:func:`studentised_residuals`, :func:`outlier_threshold`), raises :class:`FitError`
    naming its worst cases (``on_failure: stop``), or is logged as a warning (``warn``).
    `cases` holds ``case``, ``file``, ``alpha_deg``, ``mach`` in the fits' input order."""
    alpha, mach = cases["alpha_deg"].to_numpy(float), cases["mach"].to_numpy(float)
    tests = {
        name: studentised_residuals(fit, alpha, mach, errors[name].data)
        for name, fit in fits.items()
    }
    count = sum(int(np.isfinite(t).sum()) for t, _ in tests.values())
    verdicts = {}
    for name, fit in fits.items():
        t, dof = tests[name]
        threshold = outlier_threshold(count, dof, policy.outlier_false_alarm) if dof >= 1 else None
        beyond = np.flatnonzero(np.abs(np.nan_to_num(t)) > threshold) if threshold else []
        order = sorted(beyond, key=lambda i: -abs(t[i]))
        verdicts[name] = Verdict(
            name=name,
            mre_percent=fit.mre_percent,
            max_mre_percent=policy.max_mre_percent,
            outliers=_outliers(errors[name], cases, errors[name].largest_loo_errors(), t),
            threshold=threshold,
            flagged=_outliers(errors[name], cases, order, t),
            largest_t=float(np.nanmax(np.abs(t))) if np.isfinite(t).any() else None,
        )
    failed = [v for v in verdicts.values() if not v.passed]
    if failed and policy.on_failure == "stop":
        raise FitError(
            _failures(failed) + "\nNothing was published (fits/ is unchanged). Check those "
            "exports and their manifest rows (the export of the case the row names, its alpha "
            "and Mach, the report's units; build/logs/reduce.log lists every case's values). "
            "If the data are right and the model does not describe them, raise "
            "fit.quality.max_mre_percent or set fit.quality.on_failure: warn in config.yaml "
            "(the fit is then published, flagged)"
        )
    if failed:
        log.warning(
            "%s\nPublished all the same, flagged in coefficients.json (quality), because "
            "fit.quality.on_failure is warn",
            _failures(failed),
        )
    return verdicts


def _outliers(errors: CaseErrors, cases: pd.DataFrame, which, t) -> tuple[Outlier, ...]:
    percent = errors.loo_percent
    return tuple(
        Outlier(
            case=str(cases["case"].iloc[i]),
            file=str(cases["file"].iloc[i]),
            alpha_deg=float(cases["alpha_deg"].iloc[i]),
            mach=float(cases["mach"].iloc[i]),
            value=float(errors.data[i]),
            loo=float(errors.loo[i]),
            loo_percent=float(percent[i]),
            t=None if not np.isfinite(t[i]) else float(t[i]),
        )
        for i in which
    )


def _case_line(name: str, o: Outlier) -> str:
    return (
        f"    {o.file} (alpha = {o.alpha_deg:g} deg, M = {o.mach:g}): {name} = {o.value:.6g}, "
        f"the other cases predict {o.loo:.6g} ({o.loo_percent:+.3g} %)"
    )


def _failures(failed: list[Verdict]) -> str:
    """One paragraph per failed fit: its MRE, the limit and its likely outliers."""
    lines = []
    for verdict in failed:
        if verdict.mre_percent > verdict.max_mre_percent:
            lines.append(
                f"{verdict.name}: the fit does not describe its data: mean relative error "
                f"{verdict.mre_percent:.3g} % exceeds fit.quality.max_mre_percent = "
                f"{verdict.max_mre_percent:g} %. The cases the fit to the other cases predicts "
                "worst (largest leave-one-out errors), the likely outliers (files relative to "
                "the manifest's folder):"
            )
            lines += [_case_line(verdict.name, o) for o in verdict.outliers]
        if verdict.flagged:
            lines.append(
                f"{verdict.name}: case(s) far from what the other cases predict: their "
                "externally studentised relative residual |t| exceeds "
                f"{verdict.threshold:.3g} (Bonferroni, fit.quality.outlier_false_alarm over "
                "every case tested; files relative to the manifest's folder):"
            )
            lines += [f"{_case_line(verdict.name, o)}, t = {o.t:+.3g}" for o in verdict.flagged]
    return "\n".join(lines)

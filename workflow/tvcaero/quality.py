"""The quality gates of the fits, checked in the products job before anything is written.

- A Mach-dependent model (Eqs 3 and 6) needs cases at :data:`MIN_MACH_NUMBERS` distinct Mach
  numbers (:func:`check_mach_coverage`): at one Mach number only A/(B + √(1 − M²)) is
  determined, not A and B (the issue's single-Mach sweep gave B ± 6e8); two fix the two
  parameters of that Mach curve exactly, leaving no case to test its form.
- A fit whose mean relative error exceeds config ``fit.quality.max_mre_percent`` does not
  describe its data (:func:`judge`): the run stops, naming the cases with the largest
  leave-one-out errors as the likely outliers, or (``on_failure: warn``) the fit is published
  and flagged in the log and in ``coefficients.json`` (``quality``).

Per case (:class:`CaseErrors`, the columns ``<C>_fit``, ``<C>_residual_percent``,
``<C>_loo_percent`` of ``fits/cases.csv``): the model at the case, and its prediction by the fit
to the other cases (leave-one-out, Allen's PRESS residual: Allen 1974, Technometrics 16(1)
125–127). The errors in percent are 100·(prediction − data)/|data|, signed, measured where the
MRE is (:func:`tvcaero.fitting.error_points`): not at α = 0 for C_L and C_M, which are zero
there by symmetry, nor where the data are 0; there the columns are empty.
"""

from __future__ import annotations

import logging
from collections.abc import Mapping
from dataclasses import dataclass
from typing import TYPE_CHECKING

import numpy as np

from .errors import FitError
from .fitting import error_points

if TYPE_CHECKING:
    import pandas as pd

    from .config import QualityPolicy
    from .fitting import FitResult
    from .models import ModelSpec

log = logging.getLogger("tvcaero")

#: Distinct Mach numbers (of the cases a model's Mach term is seen at) a Mach-dependent fit needs.
MIN_MACH_NUMBERS = 3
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
    :attr:`~tvcaero.fitting.FitResult.fitted` and :attr:`~tvcaero.fitting.FitResult.loo`).
    The one place the case table's columns and the stop message's ranking come from."""
    data = np.asarray(data, float)
    return CaseErrors(
        name=spec.name,
        data=data,
        fitted=np.asarray(fitted, float),
        loo=np.asarray(loo, float),
        measured=error_points(spec, alpha, data),
    )


def check_mach_coverage(cases: pd.DataFrame, specs: Mapping[str, ModelSpec]) -> None:
    """Raise :class:`FitError` for every Mach-dependent model of `specs` (coefficient → model)
    whose cases (those at α ≠ 0 for a model odd in α: at α = 0 it is zero whatever the Mach)
    lie at fewer than :data:`MIN_MACH_NUMBERS` distinct Mach numbers."""
    problems = []
    for name, spec in specs.items():
        if "mach" not in spec.independent:
            continue
        seen = cases[cases["alpha_deg"] != 0] if spec.odd_in_alpha else cases
        machs = sorted({round(float(m), 12) for m in seen["mach"]})
        if len(machs) < MIN_MACH_NUMBERS:
            where = " at alpha != 0" if spec.odd_in_alpha else ""
            listed = ", ".join(f"{m:g}" for m in machs) or "none"
            problems.append(
                f"{name} ({spec.equation}, {spec.formula}) depends on Mach, but its cases{where} "
                f"lie at {len(machs)} distinct Mach number(s) ({listed}): the Mach dependence is "
                "not determined by the data"
            )
    if problems:
        raise FitError(
            "\n".join(problems) + f"\nAdd cases at other Mach numbers (at least "
            f"{MIN_MACH_NUMBERS} distinct ones, each with a case at alpha != 0) to the manifest; "
            "nothing was published (fits/ is unchanged)"
        )


@dataclass(frozen=True)
class Outlier:
    """A case the fit to the other cases predicts badly: its value and that prediction."""

    case: str
    file: str
    alpha_deg: float
    mach: float
    value: float
    loo: float
    loo_percent: float


@dataclass(frozen=True)
class Verdict:
    """A fit against the quality policy: its MRE [%], the limit, its likely outliers."""

    name: str
    mre_percent: float
    max_mre_percent: float
    outliers: tuple[Outlier, ...]

    @property
    def passed(self) -> bool:
        return self.mre_percent <= self.max_mre_percent


def judge(
    fits: Mapping[str, FitResult],
    errors: Mapping[str, CaseErrors],
    cases: pd.DataFrame,
    policy: QualityPolicy,
) -> dict[str, Verdict]:
    """Each fit's verdict; a fit above ``policy.max_mre_percent`` raises :class:`FitError`
    naming its worst cases (``on_failure: stop``), or is logged as a warning (``warn``).
    `cases` holds ``case``, ``file``, ``alpha_deg``, ``mach`` in the fits' input order."""
    verdicts = {
        name: Verdict(
            name=name,
            mre_percent=fit.mre_percent,
            max_mre_percent=policy.max_mre_percent,
            outliers=_outliers(errors[name], cases),
        )
        for name, fit in fits.items()
    }
    failed = [v for v in verdicts.values() if not v.passed]
    if failed and policy.on_failure == "stop":
        raise FitError(
            _failures(failed) + "\nNothing was published (fits/ is unchanged). Check those "
            "exports and their manifest rows (the export of the case the row names, its alpha "
            "and Mach, the report's units; build/logs/products.log lists every case's values). "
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


def _outliers(errors: CaseErrors, cases: pd.DataFrame) -> tuple[Outlier, ...]:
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
        )
        for i in errors.largest_loo_errors()
    )


def _failures(failed: list[Verdict]) -> str:
    """One paragraph per failed fit: its MRE, the limit and its likely outliers."""
    lines = []
    for verdict in failed:
        lines.append(
            f"{verdict.name}: the fit does not describe its data: mean relative error "
            f"{verdict.mre_percent:.3g} % exceeds fit.quality.max_mre_percent = "
            f"{verdict.max_mre_percent:g} %. The cases the fit to the other cases predicts "
            "worst (largest leave-one-out errors), the likely outliers (files relative to the "
            "manifest's folder):"
        )
        lines += [
            f"    {o.file} (alpha = {o.alpha_deg:g} deg, M = {o.mach:g}): {verdict.name} = "
            f"{o.value:.6g}, the other cases predict {o.loo:.6g} ({o.loo_percent:+.3g} %)"
            for o in verdict.outliers
        ]
    return "\n".join(lines)

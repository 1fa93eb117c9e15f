"""Choosing a model: every built-in candidate of a coefficient fitted to the same cases
(:func:`compare_models`, the rows of ``fits/model_comparison``) and the selection rule
(:func:`select`, config ``fit.selection.min_delta_aicc``): AICc and BIC with the free
parameters counted (one held at its bound is not free,
:func:`tvcaero.fit.fitting.information_criteria`) and the exact leave-one-out MRE."""

from __future__ import annotations

import dataclasses
from collections.abc import Mapping, Sequence
from dataclasses import dataclass

import numpy as np

from tvcaero.aero.models import CANDIDATES, CUSTOM
from tvcaero.errors import FitError
from tvcaero.fit.fitting import (
    FitResult,
    error_points,
    fit_coefficient,
    information_criteria,
    relative_errors,
)
from tvcaero.fit.quality import mach_coverage_problem


@dataclass(frozen=True)
class Comparison:
    """One row of ``fits/model_comparison``: a candidate fitted to the coefficient's cases, or
    why it could not be (`error`); `loo_mre_percent` is the MRE of the leave-one-out
    predictions over the same cases as the MRE; `n_params` counts the free parameters (one
    held at its bound is not free); `same_as` names the other candidates that ended as the
    same model (the same fitted values at every case, the same free parameters)."""

    coefficient: str
    model: str
    n_params: int
    selected: bool
    fit: FitResult | None
    error: str | None = None
    loo_mre_percent: float | None = None
    aicc: float | None = None
    bic: float | None = None
    same_as: tuple[str, ...] = ()

    @property
    def label(self) -> str:
        return " = ".join((self.model, *self.same_as))


#: Fitted values this close (relative) at every case: the same model.
_SAME_MODEL = 1e-9


def compare_models(
    name: str, alpha, mach, data, selected: FitResult, files: Sequence[str] = ()
) -> list[Comparison]:
    """Every built-in candidate of coefficient `name` fitted to the same cases, and the
    `selected` fit (the configured model, reused) among them or after them if it is a user
    expression. A candidate that fails, or whose Mach dependence the cases cannot test
    (:func:`tvcaero.fit.quality.mach_coverage_problem`), is a row with its error, never an
    exception; candidates that end as the same model are one row (:attr:`Comparison.same_as`,
    the selected one's row if it is among them)."""
    rows = []
    for key, spec in CANDIDATES[name].items():
        if key == selected.model:
            rows.append(_row(selected, alpha, data, selected=True))
            continue
        problem = mach_coverage_problem(alpha, mach, name, spec)
        if problem is not None:
            rows.append(Comparison(name, key, len(spec.parameters), False, None, problem))
            continue
        try:
            fit = fit_coefficient(name, alpha, mach, data, files, key, uncertain=False)
        except FitError as e:
            rows.append(Comparison(name, key, len(spec.parameters), False, None, str(e)))
            continue
        rows.append(_row(fit, alpha, data, selected=False))
    if selected.model == CUSTOM:
        rows.append(_row(selected, alpha, data, selected=True))
    return _merge_same(rows)


def _merge_same(rows: list[Comparison]) -> list[Comparison]:
    """One row per distinct model: a row whose fit equals an earlier one's (same free
    parameter count, fitted values within :data:`_SAME_MODEL`) joins it (the selected row
    keeps its place and takes the others' names)."""
    kept: list[Comparison] = []
    for row in rows:
        twin = next(
            (
                i
                for i, other in enumerate(kept)
                if row.fit is not None
                and other.fit is not None
                and row.n_params == other.n_params
                and np.allclose(row.fit.fitted, other.fit.fitted, rtol=_SAME_MODEL, atol=0.0)
            ),
            None,
        )
        if twin is None:
            kept.append(row)
            continue
        first, second = (row, kept[twin]) if row.selected else (kept[twin], row)
        kept[twin] = dataclasses.replace(
            first, same_as=(*first.same_as, second.model, *second.same_as)
        )
    return kept


def _row(fit: FitResult, alpha, data, selected: bool) -> Comparison:
    keep = error_points(fit.spec, alpha, data)
    loo = relative_errors(fit.loo, data, keep)
    k = sum(not held for held in fit.at_bound.values()) if fit.at_bound else len(fit.values)
    aicc, bic = information_criteria(fit.sse, fit.n_fit_points, k)
    return Comparison(
        fit.name,
        fit.model,
        k,
        selected,
        fit,
        loo_mre_percent=float(np.mean(loo)) if np.all(np.isfinite(loo)) else None,
        aicc=aicc,
        bic=bic,
    )


@dataclass(frozen=True)
class Selection:
    """Which candidate of a coefficient is published, and why (in words, with the numbers)."""

    coefficient: str
    model: str
    reason: str


def select(rows: Sequence[Comparison], min_delta_aicc: float) -> Selection:
    """The selection rule (config ``fit.selection.min_delta_aicc``): the configured model (the
    row marked selected) stays unless another candidate has an AICc lower by more than
    `min_delta_aicc` and a lower exact leave-one-out MRE; then the candidate with the lowest
    AICc among those is published instead."""
    configured = next(r for r in rows if r.selected)
    name = configured.coefficient
    if configured.aicc is None or configured.loo_mre_percent is None:
        return Selection(name, configured.model, "the configured model (no AICc to compare)")
    better = [
        r
        for r in rows
        if not r.selected
        and r.aicc is not None
        and r.loo_mre_percent is not None
        and configured.aicc - r.aicc > min_delta_aicc
        and r.loo_mre_percent < configured.loo_mre_percent
    ]
    if better:
        best = min(better, key=lambda r: r.aicc)
        return Selection(
            name,
            best.model,
            f"{best.label} replaces the configured {configured.label}: AICc lower by "
            f"{configured.aicc - best.aicc:.2f} (> fit.selection.min_delta_aicc = "
            f"{min_delta_aicc:g}) and leave-one-out MRE {best.loo_mre_percent:.3f} % < "
            f"{configured.loo_mre_percent:.3f} %",
        )
    others = [r for r in rows if not r.selected and r.aicc is not None]
    if not others:
        return Selection(name, configured.model, "the configured model (no other candidate fit)")
    rival = min(others, key=lambda r: r.aicc)
    gain = configured.aicc - rival.aicc
    return Selection(
        name,
        configured.model,
        f"the configured {configured.label} (config fit.models): no candidate has an AICc lower "
        f"by more than fit.selection.min_delta_aicc = {min_delta_aicc:g} together with a "
        f"lower leave-one-out MRE (the best rival, {rival.label}: AICc "
        f"{'lower' if gain > 0 else 'higher'} by {abs(gain):.2f}, leave-one-out MRE "
        + ("n/a" if rival.loo_mre_percent is None else f"{rival.loo_mre_percent:.3f} %")
        + f" against {configured.loo_mre_percent:.3f} %)",
    )


#: Coefficient → candidate → signed leave-one-out error [%] at each case (:func:`loo_errors`).
LooErrors = dict[str, dict[str, np.ndarray]]


def loo_errors(comparison: Sequence[Comparison], cases: Mapping[str, Sequence[float]]) -> LooErrors:
    """Coefficient → candidate → signed leave-one-out error (ŷ_(i) − y_i)/|y_i| [%] at each
    case (NaN where the MRE leaves the case out), from the `comparison` rows that fitted;
    `cases` holds ``alpha_deg`` and each coefficient's values, in the comparison's case order.
    A candidate is labelled by its model, ``(selected)`` added to the one published."""
    errors: LooErrors = {}
    for row in comparison:
        if row.fit is None:
            continue
        data = np.asarray(cases[row.coefficient], float)
        keep = error_points(row.fit.spec, np.asarray(cases["alpha_deg"], float), data)
        with np.errstate(divide="ignore", invalid="ignore"):
            signed = (np.asarray(row.fit.loo) - data) / np.abs(data) * 100.0
        label = row.model + (" (selected)" if row.selected else "")
        errors.setdefault(row.coefficient, {})[label] = np.where(keep, signed, np.nan)
    return errors

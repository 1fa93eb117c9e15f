"""Iteration-window statistics of report-file histories, and the convergence check.

For each quantity of a case: the mean over the last `window` iterations or time steps (the
value used), its standard deviation, and the drift, the change of the mean between the
window's two halves relative to the case's load scale. A case whose drift exceeds
``convergence.max_relative_drift`` is still moving and is refused (or, with
``on_failure: warn``, kept and flagged), in the spirit of NASA CAPE's ``nStats`` windows.

The scale of a force is the largest window-mean magnitude among the case's forces; of a
moment, the larger of the largest moment and the largest force times the reference length.
So a quantity that vanishes by symmetry (lift at α = 0) is judged against the loads that do
not, rather than against its own noise.
"""

from __future__ import annotations

import logging
from collections.abc import Sequence
from typing import TYPE_CHECKING

import numpy as np

from tvcaero.cases.readers.record import WindowStats
from tvcaero.errors import ConvergenceError

if TYPE_CHECKING:
    from tvcaero.cases.readers.record import History
    from tvcaero.settings.config import ConvergencePolicy

log = logging.getLogger(__name__)


def window_statistics(
    series: dict[str, tuple[str, np.ndarray, np.ndarray]], window: int, reference_length: float
) -> dict[str, WindowStats]:
    """Statistics of every quantity: `series` maps name → (kind, index, values in SI)."""
    windows = {
        name: (kind, index[-window:], values[-window:])
        for name, (kind, index, values) in series.items()
    }
    means = {name: float(np.mean(v)) for name, (_, _, v) in windows.items()}
    scale = _scales(windows, means, reference_length)
    stats = {}
    for name, (kind, index, values) in windows.items():
        half = len(values) // 2
        change = float(np.mean(values[half:]) - np.mean(values[:half])) if half else 0.0
        stats[name] = WindowStats(
            name=name,
            kind=kind,
            mean=means[name],
            std=float(np.std(values)),
            drift=abs(change) / scale[kind] if scale[kind] > 0 else 0.0,
            first=float(index[0]),
            last=float(index[-1]),
            samples=len(values),
            history=tuple(float(v) for v in values),
        )
    return stats


def _scales(windows, means, reference_length) -> dict[str, float]:
    forces = [abs(means[n]) for n, (kind, _, _) in windows.items() if kind == "force"]
    moments = [abs(means[n]) for n, (kind, _, _) in windows.items() if kind == "moment"]
    force = max(forces, default=0.0)
    return {"force": force, "moment": max(max(moments, default=0.0), force * reference_length)}


def unconverged(stats: dict[str, WindowStats], max_relative_drift: float) -> list[WindowStats]:
    """The quantities whose drift exceeds the limit."""
    return [s for s in stats.values() if s.drift > max_relative_drift]


def converged(stats: dict[str, WindowStats], policy: ConvergencePolicy) -> bool:
    """Whether every quantity's drift is within the policy's limit."""
    return all(s.drift <= policy.max_relative_drift for s in stats.values())


def check(
    histories: Sequence[History], policy: ConvergencePolicy, reference_length: float
) -> dict[str, WindowStats]:
    """The window statistics of a case's histories, each checked against `policy`: a quantity
    that is still moving stops the run (:class:`ConvergenceError` naming its file) or, with
    ``on_failure: warn``, is logged as a warning and kept (its case flagged unconverged)."""
    series = {h.name: (h.definition.kind, h.index, h.values) for h in histories}
    stats = window_statistics(series, policy.window, reference_length)
    paths = {h.name: h.path for h in histories}
    for failed in unconverged(stats, policy.max_relative_drift):
        message = (
            f"{paths[failed.name]}: {failed.name!r} is not converged: its mean moved by "
            f"{failed.drift:.3g} (relative) across the last {failed.samples} samples "
            f"({failed.first:g}–{failed.last:g}), above convergence.max_relative_drift = "
            f"{policy.max_relative_drift:g}"
        )
        if policy.on_failure == "stop":
            raise ConvergenceError(
                message + ". Run the case longer, or set convergence.on_failure: warn to keep it "
                "flagged"
            )
        log.warning("%s (kept: convergence.on_failure is warn)", message)
    return stats

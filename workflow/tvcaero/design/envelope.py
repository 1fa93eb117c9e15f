"""The envelope: where the model is used, as weighted (α, Mach) points.

From a flight (:func:`from_trace`): the powered phase of a recorded flight (thrust above a
fraction of its peak, Mach above a floor), each step weighted by its duration (``time``) or by
its duration times the dynamic pressure (``dynamic_pressure``, the loads' scale), binned on a
regular (α, Mach) grid so that the file and the design's matrices stay small (the weight of a
bin is the sum of its steps'; its point is their weighted mean). From several flights
(:func:`pool`): each flight's points, each flight with an equal share. From a box in config
(:func:`from_box`): a uniform grid of equal weights. Weights sum to 1. α is the total angle of
attack [deg] (≥ 0: the models are odd or even in α), Mach the freestream Mach number [-].
"""

from __future__ import annotations

import csv
import io
from dataclasses import dataclass
from pathlib import Path

import numpy as np

from tvcaero.errors import ConfigError
from tvcaero.files import write_atomic

#: How a flight's steps are weighted (config ``design.envelope.weighting``).
WEIGHTINGS = ("time", "dynamic_pressure")
_HEADER = ("alpha_deg", "mach", "weight")


@dataclass(frozen=True)
class Envelope:
    """Weighted (α [deg], Mach [-]) points, weights summing to 1; `source` says where from."""

    alpha_deg: np.ndarray
    mach: np.ndarray
    weight: np.ndarray
    source: str

    def __post_init__(self):
        if not (len(self.alpha_deg) == len(self.mach) == len(self.weight) > 0):
            raise ValueError("an envelope needs one weight per (alpha, mach) point, and a point")
        if np.any(self.weight < 0) or not np.isclose(self.weight.sum(), 1.0):
            raise ValueError("an envelope's weights are >= 0 and sum to 1")

    def fraction_near(self, alpha_deg: float, mach: float, radius: tuple[float, float]) -> float:
        """The envelope's weight within the box |Δα| ≤ radius[0] [deg], |ΔM| ≤ radius[1] of
        (α, Mach): the fraction of flight time (or of ∫q dt) spent near that point."""
        near = (np.abs(self.alpha_deg - alpha_deg) <= radius[0]) & (
            np.abs(self.mach - mach) <= radius[1]
        )
        return float(self.weight[near].sum())


def from_trace(
    time,
    alpha_deg,
    mach,
    dynamic_pressure,
    thrust,
    weighting: str = "dynamic_pressure",
    bins: tuple[float, float] = (0.25, 0.02),
    min_mach: float = 0.1,
    powered_fraction: float = 0.05,
    source: str = "flight",
) -> Envelope:
    """The envelope of one recorded flight (arrays per step: time [s], total α [deg], Mach,
    dynamic pressure [Pa], thrust [N]): the steps with thrust > `powered_fraction` of its peak
    and Mach > `min_mach` (on the rail and off the pad α is undefined or meaningless), weighted
    as `weighting` (:data:`WEIGHTINGS`), binned on cells of `bins` = (Δα [deg], ΔM)."""
    time, alpha_deg, mach, q, thrust = (
        np.asarray(x, float) for x in (time, alpha_deg, mach, dynamic_pressure, thrust)
    )
    if weighting not in WEIGHTINGS:
        raise ValueError(f"weighting {weighting!r} is not one of {', '.join(WEIGHTINGS)}")
    dt = np.gradient(time)  # each step's share of the time (trapezoid weights up to the ends)
    keep = (thrust > powered_fraction * thrust.max()) & (mach > min_mach)
    if not keep.any():
        raise ValueError(f"{source}: no powered step above Mach {min_mach:g}")
    w = dt[keep] * (q[keep] if weighting == "dynamic_pressure" else 1.0)
    a, m = np.abs(alpha_deg[keep]), mach[keep]
    cell = np.floor(a / bins[0]).astype(int) * 100_000 + np.floor(m / bins[1]).astype(int)
    cells, which = np.unique(cell, return_inverse=True)
    total = np.bincount(which, w, len(cells))
    mean_a = np.bincount(which, w * a, len(cells)) / total
    mean_m = np.bincount(which, w * m, len(cells)) / total
    return Envelope(mean_a, mean_m, total / total.sum(), source)


def pool(envelopes: list[Envelope], source: str) -> Envelope:
    """The union of the points of `envelopes` (each flight's, binned on its own), each
    envelope's weights scaled by 1/len(envelopes): every flight has an equal total weight."""
    if not envelopes:
        raise ValueError("pooling needs at least one envelope")
    share = 1.0 / len(envelopes)
    return Envelope(
        np.concatenate([e.alpha_deg for e in envelopes]),
        np.concatenate([e.mach for e in envelopes]),
        np.concatenate([e.weight * share for e in envelopes]),
        source,
    )


def from_box(alpha_deg: tuple[float, float], mach: tuple[float, float], points: int = 21,
             source: str = "box") -> Envelope:  # fmt: skip
    """A uniform `points` × `points` grid of equal weights over the box α [deg] × Mach."""
    a, m = np.meshgrid(np.linspace(*alpha_deg, points), np.linspace(*mach, points))
    return Envelope(a.ravel(), m.ravel(), np.full(a.size, 1.0 / a.size), source)


def envelope_csv(envelope: Envelope) -> str:
    """The envelope as CSV: alpha_deg, mach, weight (a ``# source`` line first)."""
    buffer = io.StringIO()
    buffer.write(f"# envelope from {envelope.source}\n")
    writer = csv.writer(buffer, lineterminator="\n")
    writer.writerow(_HEADER)
    for row in zip(envelope.alpha_deg, envelope.mach, envelope.weight, strict=True):
        writer.writerow([f"{x:.10g}" for x in row])
    return buffer.getvalue()


def write_envelope(envelope: Envelope, path: str | Path) -> None:
    write_atomic(Path(path), envelope_csv(envelope))


def read_envelope(path: str | Path) -> Envelope:
    """An envelope written by :func:`write_envelope`; a ConfigError naming the file and line
    of a bad row."""
    path = Path(path)
    lines = path.read_text().splitlines()
    source = lines[0].removeprefix("# envelope from ") if lines[:1] and lines[0][:1] == "#" else ""
    start = 1 if source else 0
    if lines[start : start + 1] != [",".join(_HEADER)]:
        raise ConfigError(f"{path}:{start + 1}: expected the header {','.join(_HEADER)}")
    rows = []
    for number, line in enumerate(lines[start + 1 :], start + 2):
        try:
            row = [float(x) for x in line.split(",")]
        except ValueError:
            row = []
        if len(row) != 3 or not all(np.isfinite(row)) or row[2] < 0:
            raise ConfigError(f"{path}:{number}: expected alpha_deg,mach,weight >= 0: {line!r}")
        rows.append(row)
    if not rows:
        raise ConfigError(f"{path}: no envelope points")
    table = np.array(rows)
    return Envelope(table[:, 0], table[:, 1], table[:, 2] / table[:, 2].sum(), source or str(path))

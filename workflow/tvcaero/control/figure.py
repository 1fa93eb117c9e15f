"""The closed-loop figure: pitch attitude, total α and the gimbal angles with their limit
against time, one line per flight (:mod:`.closed_loop`)."""

from __future__ import annotations

import io
import math
from pathlib import Path

import numpy as np

from tvcaero.control.flight import QBAR_MIN
from tvcaero.files import write_atomic

COLOURS = ("#d62728", "#1f77b4", "#2ca02c")  # each ≥ 3:1 against white


def closed_loop_figure(flights: dict, plan, path: str | Path) -> None:
    """Write the PNG at `path` (atomically)."""
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    limit = math.degrees(plan.spec.tvc.gimbal_limit)
    fig, axes = plt.subplots(4, 1, figsize=(8.0, 9.5), sharex=True, layout="constrained")
    ref = plan.reference
    burn_end = float(ref.time[np.flatnonzero(ref.thrust > 0.0)[-1]])
    axes[0].plot(ref.time, np.degrees(ref.theta), "k--", lw=1.0, label="reference (calm)")
    for (label, (record, _)), colour in zip(flights.items(), COLOURS, strict=True):
        t = record["time"]
        loaded = record["dynamic_pressure"] > QBAR_MIN
        axes[0].plot(t, np.degrees(record["theta"]), color=colour, label=label)
        axes[1].plot(t[loaded], np.degrees(record["alpha"][loaded]), color=colour, lw=0.8)
        axes[2].plot(t, np.degrees(record["gimbal_pitch"]), color=colour)
        axes[3].plot(t, np.degrees(record["gimbal_yaw"]), color=colour)
    for ax in axes[2:]:
        for sign in (-1, 1):
            ax.axhline(sign * limit, color="0.3", ls=":", lw=1.0)
        ax.set_ylim(-1.2 * limit, 1.2 * limit)
    for ax in axes:
        ax.axvline(burn_end, color="0.6", lw=0.8)
        ax.grid(alpha=0.3)
    axes[0].set_ylabel("pitch attitude θ [deg]")
    axes[1].set_ylabel(f"total α [deg]\n(q̄ > {QBAR_MIN / 1000:g} kPa)")
    axes[2].set_ylabel("gimbal, pitch [deg]")
    axes[3].set_ylabel("gimbal, yaw [deg]")
    axes[3].set_xlabel("time [s] (grey line: burnout; dotted: gimbal limit)")
    axes[0].legend(loc="upper left", bbox_to_anchor=(1.01, 1.0), fontsize="small")
    axes[0].set_title("Closed loop in JSBSim: 3 m/s crosswind, 0.25° thrust misalignment")
    _save(fig, path)


def _save(fig, path) -> None:
    import matplotlib.pyplot as plt

    buffer = io.BytesIO()
    fig.savefig(buffer, format="png", dpi=120, metadata={"Software": None})
    plt.close(fig)
    write_atomic(path, buffer.getvalue())


def dispersions_figure(rows: list[dict], limit_deg: float, path: str | Path) -> None:
    """Histograms of the outcomes a review asks for (:mod:`.statistics` labels)."""
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    from tvcaero.control.statistics import LABELS

    keys = (
        "apogee_m", "peak_alpha_deg", "peak_qbar_alpha_kpa_deg", "peak_gimbal_deg",
        "peak_error_deg", "burnout_error_deg",
    )  # fmt: skip
    # Rice's rule, 2·N^(1/3) bins (at least 30): 30 at 1,000 flights, 44 at 10,000
    bins = max(30, math.ceil(2 * len(rows) ** (1 / 3)))
    fig, axes = plt.subplots(2, 3, figsize=(12.0, 7.0), layout="constrained")
    for ax, key in zip(axes.flat, keys, strict=True):
        ax.hist([r[key] for r in rows], bins=bins, color=COLOURS[1])
        ax.set_xlabel(LABELS[key], fontsize="small")
        ax.set_ylabel("flights")
        ax.grid(alpha=0.3)
    axes[1, 0].axvline(limit_deg, color="0.3", ls=":", label="gimbal limit")
    axes[1, 0].legend(loc="upper right", fontsize="small")
    fig.suptitle(f"Monte Carlo: {len(rows)} closed-loop flights")
    _save(fig, path)


def sensitivity_figure(rows: list[dict], inputs: list[str], path: str | Path) -> None:
    """Peak q̄·α and peak gimbal against each one's three strongest drivers (largest |ρ|,
    Spearman, :func:`.statistics.rank_correlations`)."""
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    from tvcaero.control.statistics import LABELS, rank_correlations

    outcomes = ("peak_qbar_alpha_kpa_deg", "peak_gimbal_deg")
    rho = rank_correlations(rows, inputs, outcomes)
    # 0.4 up to 1,000 points, less as √N grows (0.13 at 10,000): the dense band stays graded
    opacity = min(0.4, 0.4 * math.sqrt(1000 / len(rows)))
    fig, axes = plt.subplots(2, 3, figsize=(12.0, 7.0), layout="constrained")
    for row_axes, o in zip(axes, outcomes, strict=True):
        top = sorted(inputs, key=lambda i: -np.nan_to_num(abs(rho[o][i])))[:3]
        y = [r[o] for r in rows]
        for ax, i in zip(row_axes, top, strict=True):
            ax.scatter([r[i] for r in rows], y, s=4, alpha=opacity, color=COLOURS[0], lw=0)
            ax.set_xlabel(i)
            ax.set_ylabel(LABELS[o], fontsize="small")
            ax.set_title(f"ρ = {rho[o][i]:+.2f}", fontsize="medium")
            ax.grid(alpha=0.3)
    fig.suptitle(f"Top drivers (Spearman rank correlation), {len(rows)} flights")
    _save(fig, path)

"""The Monte Carlo's statistics: percentiles with distribution-free confidence intervals, the
fraction of flights within the limits with its one-sided 95 % lower bound, rank correlations
of the dispersed inputs with the outcomes, and summary.md.

- Percentile ξ_p of N flights: the interval [x_(l), x_(u)] between order statistics with
  l = F⁻¹(α/2), u = F⁻¹(1 − α/2) + 1 of B ~ Binomial(N, p) (ranks from 1): it covers ξ_p with
  probability F(u − 1) − F(l − 1) ≥ 1 − α for any continuous distribution (Hahn & Meeker,
  *Statistical Intervals*, 1991, §5.2; the coverage is tested by simulation). Where l < 1 or
  u > N the sample does not support the percentile and none is reported.
- Fraction within limits k/N: the one-sided Clopper–Pearson lower bound
  Beta⁻¹(0.05; k, N − k + 1) (0 for k = 0; 0.05^(1/N) for k = N): 0 saturations in 100 flights
  still allow 3 % of flights to saturate.
- Sensitivity: Spearman's rank correlation ρ of each input with each outcome
  (``scipy.stats.spearmanr``); |ρ| above 1.96/√(N − 1) is marked as distinguishable from 0 at
  the 5 % level (the large-sample null distribution of ρ).
"""

from __future__ import annotations

import math

import numpy as np

#: Percentiles reported.
PERCENTILES = (50.0, 95.0, 99.0)

LABELS = {
    "apogee_m": "apogee [m]",
    "peak_alpha_deg": "peak α, powered, q̄ > 1 kPa [deg]",
    "peak_qbar_alpha_kpa_deg": "peak q̄·α, powered, q̄ > 1 kPa [kPa·deg]",
    "peak_gimbal_deg": "peak gimbal [deg]",
    "time_at_gimbal_limit_s": "time at the gimbal limit [s]",
    "time_at_rate_limit_s": "time at the rate limit [s]",
    "peak_error_deg": "peak attitude error, powered [deg]",
    "burnout_error_deg": "pointing error at burnout [deg]",
    "outside_fit_fraction": "powered time outside the fitted α/Mach range (q̄ > 1 kPa)",
}
#: The outcomes whose drivers the sensitivity table ranks.
DRIVEN = ("peak_qbar_alpha_kpa_deg", "peak_gimbal_deg", "peak_error_deg", "apogee_m")


def percentile_interval(n: int, p: float, confidence: float = 0.95) -> tuple[int, int] | None:
    """1-based ranks (l, u) of the order statistics bracketing the p-quantile (module
    docstring), or None where N flights do not support it."""
    from scipy.stats import binom

    alpha = 1.0 - confidence
    low = int(binom.ppf(alpha / 2, n, p))
    high = int(binom.ppf(1 - alpha / 2, n, p)) + 1
    if low < 1 or high > n:
        return None
    return low, high


def within_lower_bound(k: int, n: int, confidence: float = 0.95) -> float:
    """One-sided Clopper–Pearson lower bound of a fraction k of n."""
    from scipy.stats import beta

    if k == 0:
        return 0.0
    return float(beta.ppf(1.0 - confidence, k, n - k + 1))


def rank_correlations(rows, inputs: list[str], outcomes) -> dict[str, dict[str, float]]:
    """ρ[outcome][input] (NaN where an input or outcome does not vary)."""
    from scipy.stats import spearmanr

    result: dict[str, dict[str, float]] = {}
    for o in outcomes:
        y = np.array([r[o] for r in rows])
        result[o] = {}
        for i in inputs:
            x = np.array([r[i] for r in rows])
            if np.ptp(x) == 0 or np.ptp(y) == 0:
                result[o][i] = math.nan
            else:
                result[o][i] = float(spearmanr(x, y).statistic)
    return result


def _fmt(v: float) -> str:
    return f"{v:.4g}"


def summary(rows, config, inputs: list[str], tvc, aero: dict) -> str:
    """summary.md: the runs, the aerodynamic draws (`aero`: each coefficient's prediction
    block), the dispersions, each outcome's statistics, the limits, the time outside the
    fitted range and the drivers."""
    from tvcaero.control.dispersions import INPUTS

    n = len(rows)
    d = config.dispersions
    units = {"velocity": "m/s", "angle": "°", "time": "s", "length": "m", "relative": "%"}
    scale = {"angle": 180 / math.pi, "relative": 100.0}
    listed = [
        f"- {name.replace('_', ' ')}: "
        + getattr(d, name).describe(units[kind], scale.get(kind, 1.0))
        for name, (kind, _, _) in INPUTS.items()
    ]
    lines = [
        "# Monte Carlo of the closed-loop flight",
        "",
        f"{n} flights, seed {config.seed}, every flight off the launch rail; the "
        "static coefficients drawn as prediction-level joint rows (the uncertainty of a new "
        "CFD case, not only of the fitted curve): one row of the fit's bootstrap ensembles, "
        "the same for C_L, C_D and C_M (estimation uncertainty, jointly), each coefficient "
        "then times 1 + e + z·σ_mf(α, M), e = σ·T the cases' relative scatter (T Student-t on "
        "the fit's degrees of freedom: "
        + ", ".join(
            f"{name} σ = {100 * b['relative_scatter']:.2f} % on {b['dof']}"
            for name, b in aero.items()
        )
        + ") and z·σ_mf the model-form term ("
        + (
            "none in this file: z does not enter"
            if all(b["model_form_percent"] == 0 for b in aero.values())
            else ", ".join(f"{name} {b['model_form_percent']:g} %" for name, b in aero.items())
            + " inside the fitted range, growing outside it"
        )
        + "); the controller and reference of the nominal model and vehicle. Wind: "
        f"MIL-F-8785C log-law shear below 1000 ft, z0 = {config.roughness:g} m, the speed "
        "drawn at 20 ft; a 1-cosine gust (MIL-HDBK-1797). Dispersions:",
        "",
        *listed,
        "",
        "Percentiles with their distribution-free 95 % confidence interval (order statistics;"
        " — where the sample is too small to bound it).",
        "",
        "| outcome | mean | std | "
        + " | ".join(f"P{p:g} [95 % CI]" for p in PERCENTILES)
        + " | max |",
        "| --- | --- | --- | " + " | ".join("---" for _ in PERCENTILES) + " | --- |",
    ]
    for key, label in LABELS.items():
        v = np.sort(np.array([r[key] for r in rows]))
        cells = []
        for p in PERCENTILES:
            ranks = percentile_interval(n, p / 100.0)
            estimate = float(np.percentile(v, p))
            if ranks is None:
                cells.append(f"{_fmt(estimate)} [—]")
            else:
                cells.append(f"{_fmt(estimate)} [{_fmt(v[ranks[0] - 1])}, {_fmt(v[ranks[1] - 1])}]")
        std = v.std(ddof=1) if n > 1 else math.nan
        lines.append(
            f"| {label} | {_fmt(v.mean())} | {std:.3g} | "
            + " | ".join(cells)
            + f" | {_fmt(v[-1])} |"
        )
    lines += [
        "",
        "| limit | flights within | fraction | 95 % lower bound |",
        "| --- | --- | --- | --- |",
    ]
    for label, key in (
        ("never at the gimbal limit", "time_at_gimbal_limit_s"),
        ("never at the rate limit", "time_at_rate_limit_s"),
    ):
        k = sum(1 for r in rows if r[key] == 0)
        lines.append(f"| {label} | {k} of {n} | {k / n:.4f} | {within_lower_bound(k, n):.4f} |")
    outside = np.array([r["outside_fit_fraction"] for r in rows])
    lines += [
        "",
        f"Extrapolation: {np.count_nonzero(outside)} of {n} flights spent part of their powered "
        "time above q̄ = 1 kPa outside the fitted α/Mach range, where the aerodynamics are "
        f"extrapolated; on average {100 * outside.mean():.3g} % of it (largest "
        f"{100 * outside.max():.3g} %).",
    ]
    rho = rank_correlations(rows, inputs, DRIVEN)
    threshold = 1.96 / math.sqrt(n - 1) if n > 1 else math.inf
    lines += [
        "",
        "Sensitivity: Spearman rank correlation of each dispersed input with each outcome "
        f"(* where |ρ| > 1.96/√(N − 1) = {threshold:.3f}); inputs ordered by |ρ| with peak q̄·α.",
        "",
        "| input | " + " | ".join(LABELS[o] for o in DRIVEN) + " |",
        "| --- | " + " | ".join("---" for _ in DRIVEN) + " |",
    ]
    order = sorted(inputs, key=lambda i: -np.nan_to_num(abs(rho[DRIVEN[0]][i])))
    for i in order:
        cells = []
        for o in DRIVEN:
            value = rho[o][i]
            mark = "*" if abs(value) > threshold else ""
            cells.append("—" if math.isnan(value) else f"{value:+.3f}{mark}")
        lines.append(f"| {i} | " + " | ".join(cells) + " |")
    lines.append("")
    return "\n".join(lines)

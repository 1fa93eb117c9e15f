"""The next CFD cases: a sequential design that minimises the envelope-weighted expected
squared error of the fit a team would publish.

For each load that matters (config ``design.loads``; the fitted C_L and C_M by default) every
built-in candidate of :data:`tvcaero.aero.models.CANDIDATES` is fitted to the cases
(:func:`tvcaero.fit.fitting.fit_coefficient`) and weighted by its Akaike weight
w_k ∝ exp(−ΔAICc_k/2) (Burnham & Anderson, *Model Selection and Multimodel Inference*, 2nd ed.,
2002, Sec. 2.9).

The truth is taken as a candidate plus a discrepancy δ(x) no candidate represents (Kennedy &
O'Hagan, "Bayesian calibration of computer models", *J. R. Stat. Soc. B* 63, 2001, their
model ζ(x) = ρ·η(x, θ) + δ(x)): a Gaussian process of standard deviation
σ_δ(x) = max(r·|f̄(x)|, d(x)) and squared-exponential correlation
exp(−½((Δα/ℓ_α)² + (ΔM/ℓ_M)²)) (Rasmussen & Williams, *Gaussian Processes for Machine
Learning*, 2006, Eq. 2.31), (ℓ_α, ℓ_M) = ``design.correlation``. Here f̄ = Σ_k w_k f_k is the
model average; d(x)² = Σ_k w_k (f_k(x) − f̄(x))² the candidates' disagreement, the
between-model part of the variance of a Bayesian model average (Hoeting et al., "Bayesian
model averaging: a tutorial", *Statistical Science* 14, 1999): where the candidates disagree
the truth is uncertain even if each one's own variance is small; r the larger of
``design.discrepancy_percent``/100 and the cases' relative residual scatter about the fits
(:attr:`tvcaero.fit.fitting.FitResult.relative_scatter`, Akaike-weighted: what the cases show of
the candidates' lack of fit). A CFD case adds scatter ε of standard deviation (s/100)·|f̄|,
s = ``design.scatter_percent``.

The published fit is least squares, linearised at the candidate's optimum: θ̂ − θ =
A(δ_X + ε), A = (JᵀJ)⁻¹Jᵀ, J the Jacobian at the cases X (:func:`tvcaero.fit.fitting.jacobian`);
with ``design.fit_weighting: envelope`` weighted least squares, A = (JᵀΩJ)⁻¹JᵀΩ, Ω each
case's share of the envelope (:func:`envelope_weights`).
Its expected squared error at an envelope point x (j = J at x) is

    e(x) = jᵀA (K_XX + N) Aᵀj − 2 jᵀA K_Xx + K_xx,

K the discrepancy's covariance and N the scatter's (diagonal): variance plus bias, the
mean-squared-error criterion of Welch ("A mean squared error criterion for the design of
experiments", *Biometrika* 70, 1983; Box & Draper, *J. Am. Stat. Assoc.* 54, 1959,
for the bias part). The design minimises the envelope-weighted integral Σ_x w_x e(x), averaged
over the candidates with their weights and summed over the loads, each divided by its
envelope mean square Σ_x w_x f̄(x)² so the loads count alike (an I-optimal design when δ = 0;
Atkinson, Donev & Tobias, *Optimum Experimental Designs, with SAS*, 2007, Ch. 10). The K
cases are chosen greedily, each added to X before the next is chosen.

The stopping rule: the envelope's 95 % half-width, 1.96·√(Σ_x w_x e(x) / Σ_x w_x f̄²) [%],
below ``design.target_half_width_percent`` for every load.
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from functools import lru_cache

import numpy as np

from tvcaero.aero.models import CANDIDATES, ModelSpec, informative, resolve
from tvcaero.design.envelope import Envelope
from tvcaero.errors import ConfigError, FitError
from tvcaero.fit import projection
from tvcaero.fit.fitting import FitResult, evaluate, fit_coefficient, information_criteria, jacobian
from tvcaero.fit.uncertainty import relative_scatter

#: The normal quantile of a two-sided 95 % interval.
Z_95 = 1.959963984540054


@dataclass(frozen=True)
class Region:
    """The feasible cases: α [deg] and Mach limits (the solver's range) and the candidates'
    grid steps."""

    alpha_deg: tuple[float, float] = (0.5, 15.0)
    mach: tuple[float, float] = (0.1, 0.9)
    alpha_step_deg: float = 0.5
    mach_step: float = 0.05

    def candidates(self) -> tuple[np.ndarray, np.ndarray]:
        """The grid of feasible (α, Mach), flattened (α fastest)."""
        a = np.arange(self.alpha_deg[0], self.alpha_deg[1] + 1e-9, self.alpha_step_deg)
        m = np.arange(self.mach[0], self.mach[1] + 1e-9, self.mach_step)
        grid_a, grid_m = np.meshgrid(a, m)
        return grid_a.ravel(), grid_m.ravel()


@dataclass(frozen=True)
class DesignSettings:
    """config ``design``: the loads (fitted coefficients), the discrepancy's relative size [%]
    and correlation lengths (α [deg], Mach), a case's relative scatter [%], the stopping
    target [%], the half-widths of the box a suggestion's share of the flight is counted in
    (α [deg], Mach), and the fit the design is for (``none``: the paper's unweighted least
    squares; ``envelope``: least squares weighted by :func:`envelope_weights`)."""

    loads: tuple[str, ...] = ("CL", "CM")
    discrepancy_percent: float = 1.0
    correlation: tuple[float, float] = (2.0, 0.15)
    scatter_percent: float = 0.5
    target_half_width_percent: float = 2.0
    near: tuple[float, float] = (1.0, 0.05)
    fit_weighting: str = "none"


@dataclass(frozen=True)
class Cases:
    """The CFD cases run so far: α [deg], Mach and one array of values per load, in the order
    of `loads`."""

    alpha_deg: np.ndarray
    mach: np.ndarray
    loads: tuple[str, ...]
    values: tuple[np.ndarray, ...]

    def of(self, load: str) -> np.ndarray:
        return self.values[self.loads.index(load)]


@dataclass(frozen=True)
class WeightedFit:
    """A candidate fitted by weighted least squares (:func:`tvcaero.fit.projection.solve`, exact
    for the built-in candidates' linear bases): what the design reads of a fit. `sse` is the
    weighted sum of squares Σ ω_i r_i² (the weights of the informative cases, mean 1),
    `relative_scatter` the fit's sqrt(Σ((y − f)/f)²/(n − k))
    (:func:`tvcaero.fit.uncertainty.relative_scatter`)."""

    model: str
    spec: ModelSpec
    values: dict[str, float]
    sse: float
    n_fit_points: int
    relative_scatter: float
    at_bound: dict[str, bool]

    def predict(self, alpha, mach):
        return evaluate(self.spec, self.values, alpha, mach)


@dataclass(frozen=True)
class Candidate:
    """One candidate model of a load, fitted to the cases, and its Akaike weight."""

    key: str
    fit: FitResult | WeightedFit
    weight: float


@dataclass(frozen=True)
class Suggestion:
    """A case to run next and why: the share [%] of the envelope's expected squared error
    (summed over the loads, each relative to its scale) it removes, the share of the flight
    near it, and per load (load, candidate, distance [%]) the candidate it discriminates: the
    one whose prediction there is farthest from the model average, relative to the load's
    envelope RMS."""

    alpha_deg: float
    mach: float
    error_removed_percent: float
    flight_fraction_near: float
    discriminates: tuple[tuple[str, str, float], ...]


@dataclass(frozen=True)
class Design:
    """The K suggestions; per load the envelope's 95 % half-width [%] now and after them, the
    selected (highest-weight) candidate and its nearest rival; the configured target; the fit
    the design is for (:attr:`DesignSettings.fit_weighting`)."""

    suggestions: tuple[Suggestion, ...]
    loads: tuple[str, ...]
    half_width_percent: tuple[float, ...]
    half_width_after_percent: tuple[float, ...]
    target_half_width_percent: float
    selected: tuple[str, ...]
    rivals: tuple[str, ...]
    fit_weighting: str = "none"

    @property
    def stop(self) -> bool:
        """True when every load's half-width is below the target: stop buying CFD."""
        return all(h < self.target_half_width_percent for h in self.half_width_percent)


def envelope_weights(alpha, mach, usable, envelope: Envelope, correlation) -> np.ndarray:
    """Each case's share of the envelope (``fit_weighting: envelope``): every envelope point's
    weight goes to its nearest `usable` case in the distance scaled by the correlation lengths,
    √((Δα/ℓ_α)² + (ΔM/ℓ_M)²) (ties to the first), then :func:`_defensive` spreads a share
    evenly; unusable cases (an odd model's α = 0) get 0. The weights sum to 1. The weighted sum
    of squares Σ_i ω_i r_i² is then a nearest-case
    quadrature of the envelope-weighted squared misfit Σ_x w_x r(x)², the loss whose
    minimiser is the form's best approximation over the envelope (importance weighting for
    covariate shift: Shimodaira, "Improving predictive inference under covariate shift by
    weighting the log-likelihood function", *J. Stat. Plan. Inference* 90, 2000)."""
    usable = np.asarray(usable, bool)
    distance = _distance(alpha, mach, envelope, correlation)
    distance[~usable] = np.inf
    nearest = np.argmin(distance, axis=0)
    share = np.bincount(nearest, weights=envelope.weight, minlength=len(usable))
    return _defensive(share, usable)


#: The uniform share of the weights (:func:`_defensive`).
DEFENSIVE = 0.05


def _defensive(share: np.ndarray, usable: np.ndarray) -> np.ndarray:
    """(1 − ε)·share + ε/n over the n usable cases, ε = :data:`DEFENSIVE`: a defensive
    mixture (Hesterberg, "Weighted average importance sampling and defensive mixture
    distributions", *Technometrics* 37, 1995) that keeps every usable case in the fit, so
    that the parameters stay identifiable where the envelope sits near fewer cases than there
    are parameters (a case far from the flight still says something about the form)."""
    count = np.maximum(usable.sum(axis=-1, keepdims=True), 1)
    return (1.0 - DEFENSIVE) * share + DEFENSIVE * usable / count


def _distance(alpha, mach, envelope: Envelope, correlation) -> np.ndarray:
    """(Δα/ℓ_α)² + (ΔM/ℓ_M)² between each (α, Mach) and each envelope point."""
    alpha, mach = np.asarray(alpha, float), np.asarray(mach, float)
    return ((alpha[:, None] - envelope.alpha_deg[None]) / correlation[0]) ** 2 + (
        (mach[:, None] - envelope.mach[None]) / correlation[1]
    ) ** 2


def fit_candidates(
    load: str, cases: Cases, envelope: Envelope | None = None, correlation=(2.0, 0.15)
) -> tuple[Candidate, ...]:
    """Every candidate of `load` that fits the cases with an error estimate, with its Akaike
    weight (equal weights where no AICc is finite: too few cases to compare them). Without
    `envelope` the paper's unweighted least squares (:func:`tvcaero.fit.fitting.fit_coefficient`);
    with it, least squares weighted by :func:`envelope_weights` (scaled to mean 1 over the
    informative cases; the AICc then of the weighted sum of squares). The last few results are
    kept: the design loop asks for the same cases' fits twice."""
    arrays = [cases.alpha_deg, cases.mach, cases.of(load)]
    if envelope is not None:
        arrays += [envelope.alpha_deg, envelope.mach, envelope.weight]
    key = tuple(np.asarray(x, float).tobytes() for x in arrays)
    return _fit_candidates(load, tuple(correlation), *key)


def _weighted_fit(key, load, alpha_deg, machs, data, envelope, correlation) -> WeightedFit:
    spec = resolve(load, key)
    acting = informative(spec, alpha_deg)
    a, m, y = alpha_deg[acting], machs[acting], data[acting]
    weights = envelope_weights(alpha_deg, machs, acting, envelope, correlation)[acting]
    if len(y) < len(spec.parameters) + 1 or np.count_nonzero(weights) < len(spec.parameters):
        raise FitError(f"{load} ({key}): too few weighted cases for {len(spec.parameters)} "
                       "parameters")  # fmt: skip
    weights = weights / weights.mean()
    independent = {k: {"alpha": a, "mach": m}[k] for k in spec.independent}
    solution = projection.solve(spec, independent, y[None], weights=weights[None])
    values = dict(zip(spec.parameters, (float(v) for v in solution.sets[0]), strict=True))
    if not all(math.isfinite(v) for v in values.values()):
        raise FitError(f"{load} ({key}): the weighted fit has no finite optimum")
    scatter, _ = relative_scatter(spec, independent, y, values, len(spec.parameters))
    return WeightedFit(key, spec, values, float(solution.sse[0]), len(y), scatter,
                       dict.fromkeys(spec.parameters, False))  # fmt: skip


@lru_cache(maxsize=16)
def _fit_candidates(load: str, correlation, alpha: bytes, mach: bytes, values: bytes, *flown):
    alpha_deg, machs, data = (np.frombuffer(x) for x in (alpha, mach, values))
    envelope = Envelope(*(np.frombuffer(x) for x in flown), source="") if flown else None
    fits = []
    for key in CANDIDATES[load]:
        try:
            if envelope is None:
                fit = fit_coefficient(load, alpha_deg, machs, data, model=key, uncertain=False,
                                      leave_one_out=False)  # fmt: skip
                if fit.covariance is None:
                    continue
            else:
                fit = _weighted_fit(key, load, alpha_deg, machs, data, envelope, correlation)
        except FitError:
            continue
        fits.append(fit)
    if not fits:
        raise FitError(f"{load}: no candidate model fits the {len(machs)} cases; add cases")
    free = [sum(not h for h in f.at_bound.values()) for f in fits]
    aicc = np.array([information_criteria(f.sse, f.n_fit_points, k)[0] for f, k in
                     zip(fits, free, strict=True)])  # fmt: skip
    finite = np.isfinite(aicc)
    if finite.any():
        weight = np.where(finite, np.exp(-0.5 * (aicc - aicc[finite].min())), 0.0)
    else:
        weight = np.ones(len(fits))
    weight = weight / weight.sum()
    return tuple(Candidate(f.model, f, float(w)) for f, w in zip(fits, weight, strict=True))


@dataclass(frozen=True)
class _Points:
    """The points the design looks at: the cases run (X), the envelope's (E, weights w) and
    the feasible candidates' (C), concatenated in that order."""

    alpha: np.ndarray
    mach: np.ndarray
    n_cases: int
    n_envelope: int
    weight: np.ndarray

    def block(self, name: str) -> slice:
        x, e = self.n_cases, self.n_cases + self.n_envelope
        return {"X": slice(0, x), "E": slice(x, e), "C": slice(e, None)}[name]

    @property
    def n_candidates(self) -> int:
        return len(self.alpha) - self.n_cases - self.n_envelope


@dataclass(frozen=True)
class _Load:
    """One load at the points: its candidates, their predictions, the model average and the
    discrepancy's and scatter's standard deviations, its envelope mean square."""

    name: str
    candidates: tuple[Candidate, ...]
    predictions: tuple[np.ndarray, ...]
    mean: np.ndarray
    discrepancy_sd: np.ndarray
    scatter_sd: np.ndarray
    scale: float

    @property
    def best(self) -> Candidate:
        return max(self.candidates, key=lambda c: c.weight)


def _fitted_to(envelope: Envelope, settings: DesignSettings) -> Envelope | None:
    """The envelope the fits are weighted by (``fit_weighting: envelope``), or None."""
    if settings.fit_weighting not in ("none", "envelope"):
        raise ValueError(f"fit_weighting {settings.fit_weighting!r}: none or envelope")
    return envelope if settings.fit_weighting == "envelope" else None


def _load(name: str, cases: Cases, points: _Points, settings: DesignSettings, envelope) -> _Load:
    candidates = fit_candidates(name, cases, _fitted_to(envelope, settings), settings.correlation)
    predictions = tuple(c.fit.predict(points.alpha, points.mach) + 0.0 * points.alpha
                        for c in candidates)  # fmt: skip
    w = np.array([c.weight for c in candidates])
    mean = np.tensordot(w, np.array(predictions), 1)
    disagreement = np.sqrt(np.tensordot(w, (np.array(predictions) - mean) ** 2, 1))
    shown = sum(c.weight * c.fit.relative_scatter for c in candidates)  # the cases' lack of fit
    relative = max(settings.discrepancy_percent / 100.0, shown)
    sd = np.maximum(relative * np.abs(mean), disagreement)
    scale = float(points.weight @ mean[points.block("E")] ** 2)
    scatter = settings.scatter_percent / 100.0 * np.abs(mean)
    return _Load(name, candidates, predictions, mean, sd, scatter, scale)


def _kernel(points: _Points, sd: np.ndarray, rows: slice, columns: slice, settings) -> np.ndarray:
    """The discrepancy's covariance between the points `rows` and `columns`."""
    da = (points.alpha[rows, None] - points.alpha[None, columns]) / settings.correlation[0]
    dm = (points.mach[rows, None] - points.mach[None, columns]) / settings.correlation[1]
    return np.outer(sd[rows], sd[columns]) * np.exp(-0.5 * (da**2 + dm**2))


def _row_weights(points: _Points, x_index, usable, settings) -> np.ndarray:
    """The fit's weights on the cases X (`x_index` into the points, `usable` the informative
    ones) plus each candidate of C, and none: one row per candidate of C and a last for none
    added, columns X then the candidate. Unweighted: all 1. ``envelope``:
    :func:`envelope_weights` of X with the candidate (an envelope point moves to the candidate
    when it is nearer than every usable case of X)."""
    c_slice, e_slice = points.block("C"), points.block("E")
    n, rows = len(x_index), points.n_candidates + 1
    if settings.fit_weighting == "none":
        return np.ones((rows, n + 1))
    flown = Envelope(points.alpha[e_slice], points.mach[e_slice], points.weight, source="")
    to_x = _distance(points.alpha[x_index], points.mach[x_index], flown, settings.correlation)
    to_x[~usable[:n]] = np.inf
    nearest, gap = np.argmin(to_x, axis=0), np.min(to_x, axis=0)
    base = np.bincount(nearest, weights=flown.weight, minlength=n)
    to_c = _distance(points.alpha[c_slice], points.mach[c_slice], flown, settings.correlation)
    moved = ((to_c < gap[None]) & usable[n:, None]) * flown.weight[None]  # (C, E)
    share = np.zeros((rows, n + 1))
    share[-1, :n] = base
    owner = np.zeros((len(flown.weight), n))
    owner[np.arange(len(flown.weight)), nearest] = 1.0
    share[:-1, :n] = base[None] - moved @ owner
    share[:-1, n] = moved.sum(axis=1)
    counted = np.zeros((rows, n + 1), bool)
    counted[:, :n] = usable[:n]
    counted[:-1, n] = usable[n:]
    return _defensive(share, counted)


def _expected_errors(load: _Load, points: _Points, chosen: list[int], settings) -> np.ndarray:
    """Σ_x w_x e(x) (module docstring) for the cases run plus `chosen` (indices of C), plus
    one more candidate: one value per candidate of C, and the last for none added.

    For each candidate c of C the fit's rows are X ∪ {c} with weights Ω_c (:func:`_row_weights`),
    A_c = (J_cᵀ Ω_c J_c)⁻¹ J_cᵀ Ω_c and Σ_x w_x e(x) = tr(A_c K_c A_cᵀ Q) − 2 tr(A_c R_c) +
    Σ_x w_x K_xx, with Q = Σ_x w_x j_x j_xᵀ and R_c = Σ_x w_x K_(X∪c),x j_xᵀ (the candidate "none"
    a zero row of J, adding nothing)."""
    x_index = np.concatenate([np.arange(points.n_cases), points.block("C").start + np.array(
        chosen, int)])  # fmt: skip
    e_slice, c_slice = points.block("E"), points.block("C")
    n = len(x_index)
    total = np.zeros(points.n_candidates + 1)
    every = slice(None)
    k_all = _kernel(points, load.discrepancy_sd, every, every, settings)
    noise = load.scatter_sd**2
    # the rows' covariance per candidate: K + N on X ∪ {c}
    k_rows = np.zeros((len(total), n + 1, n + 1))
    k_rows[:, :n, :n] = k_all[np.ix_(x_index, x_index)] + np.diag(noise[x_index])
    k_rows[:-1, :n, n] = k_rows[:-1, n, :n] = k_all[x_index][:, c_slice].T
    k_rows[:-1, n, n] = np.diag(k_all)[c_slice] + noise[c_slice]
    k_ee = float(points.weight @ np.diag(k_all)[e_slice])
    usable = {}
    for candidate in load.candidates:
        spec, fit = candidate.fit.spec, candidate.fit
        odd = spec.odd_in_alpha
        if odd not in usable:
            rows_alpha = np.concatenate([points.alpha[x_index], points.alpha[c_slice]])
            flag = informative(spec, rows_alpha)
            usable[odd] = (flag, _row_weights(points, x_index, flag, settings))
        _, omega = usable[odd]
        free = [p for p in spec.parameters if not fit.at_bound.get(p, False)]
        jac = jacobian(spec, fit.values, free, points.alpha, points.mach)
        je = jac[e_slice]
        rows = np.zeros((len(total), n + 1, jac.shape[1]))
        rows[:, :n] = jac[x_index]
        rows[:-1, n] = jac[c_slice]
        weighted_je = je * points.weight[:, None]
        q = je.T @ weighted_je
        r = np.zeros_like(rows)
        r[:, :n] = k_all[x_index][:, e_slice] @ weighted_je
        r[:-1, n] = k_all[c_slice, e_slice] @ weighted_je
        scaled = rows * omega[:, :, None]
        normal = np.einsum("cip,ciq->cpq", scaled, rows)
        a = np.linalg.solve(normal, np.transpose(scaled, (0, 2, 1)))  # (c, p, rows)
        variance = np.einsum("cpi,cij,cqj,pq->c", a, k_rows, a, q)
        cross = np.einsum("cpi,cip->c", a, r)
        total += candidate.weight * (variance - 2.0 * cross + k_ee)
    return total / load.scale


def suggest(
    cases: Cases, envelope: Envelope, region: Region, n: int, settings: DesignSettings | None = None
) -> Design:
    """The `n` next cases among `region`'s candidates (module docstring), each with its
    reasons, and the stopping rule's half-widths."""
    settings = settings or DesignSettings()
    if n < 1:
        raise ValueError(f"the number of cases to suggest is at least 1, not {n}")
    ca, cm = region.candidates()
    points = _Points(
        np.concatenate([cases.alpha_deg, envelope.alpha_deg, ca]),
        np.concatenate([cases.mach, envelope.mach, cm]),
        len(cases.mach),
        len(envelope.weight),
        envelope.weight,
    )
    loads = [_load(name, cases, points, settings, envelope) for name in settings.loads]
    chosen: list[int] = []
    run = _already_run(ca, cm, cases)
    if run.sum() + n > len(ca):
        raise ConfigError(
            f"{n} cases asked for, {len(ca) - run.sum()} feasible candidates not run yet; "
            "widen design.feasible or refine its steps"
        )
    suggestions = []
    for _ in range(n):
        errors = [_expected_errors(u, points, chosen, settings) for u in loads]
        if not chosen:  # the last entry: no case added
            before = now = [float(e[-1]) for e in errors]
        total = sum(errors)[:-1]
        total[chosen] = np.inf  # each case once: a repeat re-measures only the scatter
        total[run] = np.inf
        best = int(np.argmin(total))
        chosen.append(best)
        after = [float(e[best]) for e in errors]
        at = points.block("C").start + best
        suggestions.append(
            Suggestion(
                alpha_deg=float(ca[best]),
                mach=float(cm[best]),
                error_removed_percent=100.0 * (sum(now) - sum(after)) / sum(before),
                flight_fraction_near=envelope.fraction_near(ca[best], cm[best], settings.near),
                discriminates=tuple(_discriminated(u, at) for u in loads),
            )
        )
        now = after
    return Design(
        suggestions=tuple(suggestions),
        loads=tuple(settings.loads),
        half_width_percent=tuple(_half_width(e) for e in before),
        half_width_after_percent=tuple(_half_width(e) for e in now),
        target_half_width_percent=settings.target_half_width_percent,
        selected=tuple(u.best.key for u in loads),
        rivals=tuple(_rival(u) for u in loads),
        fit_weighting=settings.fit_weighting,
    )


def _already_run(alpha, mach, cases: Cases) -> np.ndarray:
    """True for the candidates at a case already run (to 1e-6 deg and 1e-6 in Mach)."""
    same = (np.abs(alpha[:, None] - cases.alpha_deg[None]) < 1e-6) & (
        np.abs(mach[:, None] - cases.mach[None]) < 1e-6
    )
    return same.any(axis=1)


def _half_width(relative_error: float) -> float:
    """The 95 % half-width [%] of an envelope mean squared error relative to the load's."""
    return 100.0 * Z_95 * math.sqrt(max(relative_error, 0.0))


def _discriminated(u: _Load, point: int) -> tuple[str, str, float]:
    """(load, candidate, |f_k − f̄| relative to the load's envelope RMS [%]) for the candidate
    farthest from the model average at `point`."""
    distances = [abs(float(f[point] - u.mean[point])) for f in u.predictions]
    k = int(np.argmax(distances))
    return u.name, u.candidates[k].key, 100.0 * distances[k] / math.sqrt(u.scale)


def _rival(u: _Load) -> str:
    """The candidate with the highest weight after the selected one ("" if there is none)."""
    others = sorted((c for c in u.candidates if c is not u.best), key=lambda c: -c.weight)
    return others[0].key if others else ""

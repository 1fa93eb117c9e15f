"""How well the data determine a fitted model: profile-likelihood intervals and a bootstrap.

Generic over a :class:`~tvcaero.aero.models.ModelSpec` (its function, parameters and bounds), for
unweighted least squares on the coefficients as :mod:`tvcaero.fit.fitting` does it.

- **Intervals.** Each parameter's 95 % interval is where its profile, the least sum of squares
  S with the parameter held and the others refitted, crosses the threshold S ≤ S₀·(1 +
  c·F₀.₉₅(1, n − k)/(n − k)) (the likelihood profile of Bates & Watts, *Nonlinear Regression
  Analysis and Its Applications*, 1988, Sec. 6.1, the criterion of lmfit's ``conf_interval``,
  with its rise scaled by :func:`variance_ratio` c: the fit is unweighted, as the paper's, but
  the errors are relative, and the unscaled F-test covered C_L's A and B 85–87 % of the time in
  a re-simulation of the example). Unlike the linearised standard error it
  follows the curved, correlated valleys of the Prandtl–Glauert fits. For a built-in candidate
  the profile is exact (:func:`exact_profile_intervals`, variable projection: the searched
  profile, whose steps in standard errors missed the ends of C_M's valley, covered Eq 6's A
  86 % of the time); for a user expression it is searched (:func:`profile_intervals`). An end
  not reached within the parameter's bound is the bound; one the data set no limit to (B → ∞
  reached; for a user expression not within 50 standard errors) is None. n counts the
  informative cases and k the free parameters (one held at its bound is not). Near the bound
  B ≥ 0 of a built-in candidate the F-test's null distribution is wrong (a parameter correlated
  with B has a heavier likelihood ratio there, B's own a lighter one: Self & Liang, JASA 82,
  1987, 605–610), so the thresholds are calibrated for the bound (:func:`_boundary_limits`).
  A parameter is *identifiable* when its profile crosses the threshold inside its bounds on
  both sides, *significant* when its interval excludes 0 (two questions: a small linear term
  can be identifiable and not significant).
- **Ensemble.** A joint residual bootstrap (model-based resampling with modified residuals,
  Davison & Hinkley, *Bootstrap Methods and their Application*, 1997, Sec. 6.2.3, here with
  the Jacobian at the optimum in place of the design matrix, on the relative scale of the
  models' errors): each fitted value times 1 + a relative residual of a case at α ≠ 0, drawn
  with replacement, each first divided by √(1 − h) (h its leverage) and centred, so that their
  spread is that of the errors. The draws (:func:`joint_draws`) depend only on the seed, the
  number of cases and the number at α ≠ 0, which C_L, C_D and C_M share: row i of the three
  ensembles resamples the same cases, one joint draw (what a static margin needs). Each resampled
  data set is refitted within the bounds. The seed is fixed (:data:`BOOTSTRAP_SEED`): the same
  inputs give the same ensemble.
- **Prediction.** :class:`Prediction`: where a new CFD case would fall, the cases' relative
  scatter and an optional model-form term growing outside the fitted range, beside the
  estimation error of the ensemble.

The refits are many (:data:`ENSEMBLE_SIZE` per coefficient, and tens per parameter for the
profile), so they are solved together: exactly by :func:`tvcaero.fit.projection.solve` for a
built-in candidate, by :func:`refit_many` (Levenberg–Marquardt on all data sets at once in
NumPy) for a user expression; both count the refits that did not converge. (Measured before
the exact solver, on the example's C_M one refit at a time: lmfit ``leastsq`` 6.7 ms, scipy's
``least_squares`` 22 ms per refit; batched Levenberg–Marquardt 0.04 s for an ensemble.)
"""

from __future__ import annotations

import functools
import logging
import math
from collections.abc import Mapping
from dataclasses import dataclass

import numpy as np

from tvcaero.aero.models import ModelSpec
from tvcaero.fit import projection

log = logging.getLogger("tvcaero")

ENSEMBLE_SIZE = 200
BOOTSTRAP_SEED = 12
CONFIDENCE = 0.95
INTERVAL_METHOD = (
    "profile likelihood: the parameter held, the others refitted; ends where the sum of squares "
    "reaches S0*(1 + c*F(0.95; 1, n - k)/(n - k)), the F-test of lmfit's conf_interval with its "
    "rise scaled by c, the parameter's variance under relative errors (Var y = sigma^2 f^2, the "
    "sandwich of the unweighted fit) over the constant-variance s^2 (J^T J)^-1 (at an optimum "
    "with a singular J^T J, a parameter at its bound, the free parameters' own, and the largest "
    "of them for the held one); exact for the built-in candidates (with B fixed the others are "
    "linear: B's profile is the conditional sum of squares, a linear parameter's the union over "
    "B of its conditional intervals); an end at a bound is that bound, null where the data set "
    "no limit (B -> infinity reached); near the bound B >= 0 (the data allow B within reach of "
    "0) a linear parameter's rise is c*F(0.95; 1, n - k)/(n - k) (k all the parameters) times "
    "the ratio of the 95 % quantiles of its likelihood ratio with and without the bound in the "
    "linearised model at the lowest B of B's interval (at least 1), and B's threshold towards "
    "0 is that of a parameter delta standard errors above its bound (at the bound the mixture "
    "of Self & Liang 1987, F(0.90)/F(0.95) of the rise)"
)
ENSEMBLE_METHOD = (
    "joint residual bootstrap: each fitted value times 1 + a relative residual (y - f)/f, "
    "leverage-adjusted and centred, of a case at alpha != 0 drawn with replacement "
    "(numpy.random.default_rng(seed).integers over the cases at alpha != 0, one draw per case); "
    "the draws are the same for CL, CD and CM, so row i of the three ensembles is one joint "
    "draw; each data set refitted within the bounds"
)
#: Standard errors out from the optimum at which the profile is first evaluated.
_PROFILE_GRID = np.array([0.5, 1, 1.5, 2, 2.5, 3, 4, 6, 10, 20, 50.0])
#: Iterations of a profile refit (the intervals' accuracy depends on them) and of a bootstrap
#: refit: a resampled data set whose sum of squares still falls after that many lies in a
#: valley without a minimum (B → ∞ for Eqs 3 and 6); its last parameters, whose curve fits it
#: as well as any, are kept and counted in the log.
_PROFILE_ITERATIONS, _BOOTSTRAP_ITERATIONS = 400, 100
_EPS_ROOT = math.sqrt(np.finfo(float).eps)
#: An end of an exact profile interval found at B = B_MAX that moves by more than _MOVING of its
#: distance from the value when t = 1/(1 + B) is divided by 1/_BEYOND is open (None).
_MOVING, _BEYOND = 1e-3, 0.1

Interval = tuple[float | None, float | None]


@dataclass(frozen=True)
class Ensemble:
    """Parameter sets drawn by the bootstrap: `values` has one row per set, one column per
    name of `parameters`."""

    parameters: tuple[str, ...]
    values: np.ndarray
    method: str = ENSEMBLE_METHOD
    seed: int = BOOTSTRAP_SEED

    def as_dict(self) -> dict:
        return {
            "parameters": list(self.parameters),
            "method": self.method,
            "seed": self.seed,
            "values": self.values.tolist(),
        }


@dataclass(frozen=True)
class Spread:
    """A fit's uncertainty: per parameter its 95 % interval, whether the data bound it on both
    sides (`identifiable`) and whether the interval excludes 0 (`significant`); the bootstrap
    ensemble; and how the refits behind them converged."""

    intervals: dict[str, Interval]
    interval_method: str
    identifiable: dict[str, bool]
    significant: dict[str, bool]
    ensemble: Ensemble
    convergence: projection.Convergence


def analyse(
    spec: ModelSpec,
    independent: Mapping[str, np.ndarray],
    data: np.ndarray,
    values: Mapping[str, float],
    bounds: Mapping[str, tuple[float, float]],
    steps: Mapping[str, float | None],
    draws: np.ndarray | None = None,
    pool: np.ndarray | None = None,
) -> Spread:
    """Intervals and ensemble of the fit `values` of `spec` to `data` at `independent`, within
    `bounds`; `steps` (a scale per parameter, its standard error) start the profile search;
    `draws` and `pool` make the bootstrap joint (:func:`bootstrap`)."""
    ensemble, drawn = bootstrap(spec, independent, data, values, bounds, draws, pool)
    intervals, closed, profiled = profile_intervals(spec, independent, data, values, bounds, steps)
    identifiable = dict(closed)
    significant = {p: _excludes_zero(intervals[p]) for p in spec.parameters}
    for p, known in identifiable.items():
        if not known:
            log.warning(
                "%s: parameter %s = %.6g is not identifiable from the data: its profile does "
                "not close inside its bounds (95 %% interval %s); use the ensemble, not the "
                "value alone",
                spec.name, p, values[p], _interval_text(intervals[p]),
            )  # fmt: skip
    return Spread(
        intervals, INTERVAL_METHOD, identifiable, significant, ensemble, drawn.plus(profiled)
    )


def profile_intervals(spec, independent, data, values, bounds, steps):
    """The 95 % profile-likelihood interval of each parameter (module docstring); whether each
    closes (crosses the threshold inside the bounds on both sides); the refits' convergence.

    Exact for a built-in candidate (:func:`exact_profile_intervals`; no refits to count). For a
    user expression the profile is searched outward from the optimum over :data:`_PROFILE_GRID`
    standard errors (clipped to the bounds), each point's refit starting from the last one's; the
    crossing is bracketed three times more on grids 8 times finer and interpolated linearly.
    The parameters and directions still searching are refitted together (:func:`refit_many`).
    """
    from scipy import stats  # here: the figures import this module for the bands only

    names = spec.parameters
    best = np.array([values[p] for p in names], float)
    low, high = (np.array([bounds[p][i] for p in names]) for i in (0, 1))
    residual = evaluate_many(spec, independent, best[None, :])[0] - data
    held = np.array([best[j] in (low[j], high[j]) for j in range(len(names))])
    nfree = data.size - (len(names) - held.sum())  # a parameter at its bound is not free
    ratio = variance_ratio(spec, independent, data, best, high, held)
    rise = stats.f.ppf(CONFIDENCE, 1, nfree) / nfree
    if projection.applies(spec):
        base = float(residual @ residual)
        limits = base * (1.0 + ratio * rise)
        near = None
        if spec.denominator is not None:
            limits, near = _boundary_limits(spec, independent, data, values, bounds, ratio, limits)
        out, closed = exact_profile_intervals(spec, independent, data, values, bounds, limits, near)
        return out, closed, projection.Convergence(0, 0, 0.0)
    threshold = float(residual @ residual) * (1.0 + np.repeat(ratio, 2) * rise)  # per ray
    scale = np.array([steps.get(p) or max(0.2 * abs(values[p]), 1e-3) for p in names])
    rays = [(j, d) for j in range(len(names)) for d in (-1.0, 1.0)]
    ends = np.array([np.clip(best[j] + d * scale[j] * _PROFILE_GRID[-1], low[j], high[j])
                     for j, d in rays])  # fmt: skip
    inner = np.array([best[j] for j, _ in rays])
    cost_inner = np.full(len(rays), float(residual @ residual))
    cost_end = np.full(len(rays), np.nan)  # NaN: not crossed
    sets_inner = np.tile(best, (len(rays), 1))
    searching = np.ones(len(rays), bool)
    convergence = projection.Convergence(0, 0, 0.0 if projection.applies(spec) else None)
    for fractions in (_PROFILE_GRID / _PROFILE_GRID[-1], *[np.linspace(0, 1, 9)[1:-1]] * 3):
        trial = inner[:, None] + (ends - inner)[:, None] * fractions[None, :]
        sets = sets_inner.copy()
        for f in range(trial.shape[1]):  # continuation: each point starts from the last
            if not searching.any():
                break
            at = np.flatnonzero(searching)
            cost, sets[at], done = _profile_costs(
                spec, independent, data, sets[at], bounds, [rays[i] for i in at], trial[at, f]
            )
            convergence = convergence.plus(done)
            below = cost <= threshold[at]
            move, cross = at[below], at[~below]
            inner[move], sets_inner[move] = trial[move, f], sets[move]
            cost_inner[move] = cost[below]
            ends[cross], cost_end[cross] = trial[cross, f], cost[~below]
            searching[cross] = False
        searching = np.isfinite(cost_end)  # the next rounds refine the bracketed rays
    out, closed = {}, {}
    for j, p in enumerate(names):
        found = []
        closed[p] = bool(np.isfinite(cost_end[2 * j]) and np.isfinite(cost_end[2 * j + 1]))
        for i in (2 * j, 2 * j + 1):
            limit = low[j] if rays[i][1] < 0 else high[j]
            if np.isfinite(cost_end[i]):  # the threshold lies between inner and end
                share = (threshold[i] - cost_inner[i]) / (cost_end[i] - cost_inner[i])
                found.append(float(inner[i] + share * (ends[i] - inner[i])))
            else:
                found.append(float(limit) if inner[i] == limit else None)
        out[p] = (found[0], found[1])
    return out, closed, convergence


def variance_ratio(spec: ModelSpec, independent, data, best, high, held=None) -> np.ndarray:
    """Per parameter, c = (the variance of the unweighted least-squares estimate under the
    relative error model, Var y_i = σ²·f_i²) / (the variance s²·[(JᵀJ)⁻¹] that the unweighted
    F-test assumes, constant Var y_i): with H = (JᵀJ)⁻¹,

        c_p = [H·Jᵀ diag(f²) J·H]_pp · Σ((y − f)/f)² / ([H]_pp · Σ(y − f)²),

    J the Jacobian at the optimum `best` over all parameters (the sandwich variance of a
    misweighted least-squares fit, White 1980, with the error variance the model's, σ²f², and
    σ² estimated from the relative residuals on the same n − k as s²). The profile's threshold
    rise is scaled by c (:func:`profile_intervals`): for a model linear in its parameters that
    interval is exactly the estimate ± t·√(c_p·s²·H_pp), the Student-t interval with the
    estimate's variance under relative errors. Where JᵀJ is singular and parameters are `held`
    at a bound (C_M's optimum at B = B_MAX, where A/(B + √(1 − M²)) and D·α are nearly one
    term), the ratios of the free parameters come from their own columns (the fit with the
    held ones fixed) and a held parameter takes the largest of them (its own variance does not
    exist there; in a re-simulation of the example, tests/test_coverage.py, the ratio 1 taken
    before covered the truth in 36 % of those data sets). 1 where the fit is exact or no
    Jacobian is regular."""
    fitted = evaluate_many(spec, independent, best[None, :])[0]
    residual = data - fitted
    jacobian = _optimum_jacobian(spec, independent, best, fitted, high)
    sse = float(residual @ residual)
    ones = np.ones(len(spec.parameters))
    if sse == 0 or not (fitted != 0).all():
        return ones
    relative = float(np.sum((residual / fitted) ** 2))
    ratio = _sandwich_ratio(jacobian, fitted)
    if ratio is not None:
        return ratio * relative / sse
    free = ~np.asarray(held, bool) if held is not None else np.ones(ones.size, bool)
    if free.all() or not free.any():
        return ones
    ratio = _sandwich_ratio(jacobian[:, free], fitted)
    if ratio is None:
        return ones
    out = np.full(ones.size, float(np.max(ratio)))
    out[free] = ratio
    return out * relative / sse


def _sandwich_ratio(jacobian, fitted) -> np.ndarray | None:
    """diag(H·Jᵀ diag(f²) J·H) / diag(H), H = (JᵀJ)⁻¹ (columns scaled to unit norm, which the
    ratio does not depend on); None if JᵀJ is singular (condition above 1e14 when scaled)."""
    scale = np.linalg.norm(jacobian, axis=0)
    if not np.all(scale > 0):
        return None
    scaled = jacobian / scale
    normal = scaled.T @ scaled
    if np.linalg.cond(normal) > 1e14:
        return None
    inverse = np.linalg.inv(normal)
    sandwich = inverse @ (scaled.T * fitted**2) @ scaled @ inverse
    return np.diag(sandwich) / np.diag(inverse)


def _boundary_limits(spec, independent, data, values, bounds, ratio, limits):
    """The thresholds `limits` of a built-in candidate's profiles, calibrated for the bound
    B ≥ 0 of its denominator parameter, which the F-test does not know (docs/uncertainty.md).
    With z₀ = √((S(B = 0) − S₀)/(c_B·S₀/(n − k))) the signed root of B's profile at the bound
    (how many standard errors B̂ is above it; k all the parameters) and c₀ = F₀.₉₅(1, n − k):

    - a linear parameter's rise is c·c₀/(n − k) times its factor of :func:`boundary_factors`
      at B δ = max(z₀ − √c₀, 0) standard errors above the bound (the lower end of B's own
      interval: 0 where that interval reaches it), at least 1 (the factor far from the bound):
      the least favourable B the data allow, if the factor falls as B moves away from the
      bound (so the interval is a little conservative where the true B lies inside). Where no
      draw of that simulation reaches the bound the factor is 1 and the threshold unchanged;
    - B's threshold on its side towards the bound is S₀ + (T_B − S₀)·r²/c₀, r the signed root
      at which r² = c₀·κ(z₀ − r) (:func:`_bound_factor` κ: the test of a B that lies z₀ − r
      standard errors above the bound, the signed root taken as linear in B); the whole side
      where z₀² ≤ c₀·κ(0).

    The thresholds and B's threshold towards its bound (None: its own T_B, where B's standard
    end lies t₀.₉₇₅(n − k) or more standard errors above the bound, or B̂ = 0, whose side
    ends at the bound). Unchanged where there is no error estimate or JᵀJ is singular (Eq 6 at
    B = B_MAX, whose thresholds tests/test_coverage.py measured as they are)."""
    from scipy import optimize, stats

    names = spec.parameters
    b = names.index(spec.denominator)
    best = np.array([values[p] for p in names], float)
    high = np.array([bounds[p][1] for p in names])
    nu = data.size - len(names)
    fitted = evaluate_many(spec, independent, best[None, :])[0]
    if nu < 1 or not (fitted != 0).all():
        return limits, None
    jacobian = _optimum_jacobian(spec, independent, best, fitted, high)
    scale = np.linalg.norm(jacobian, axis=0)
    if not np.all(scale > 0) or np.linalg.cond(jacobian / scale) > 1e7:
        return limits, None  # JᵀJ singular (condition above 1e14)
    residual = data - fitted
    base = float(residual @ residual)
    scatter = math.sqrt(float(np.sum((residual / fitted) ** 2)) / nu)
    c0 = stats.f.ppf(CONFIDENCE, 1, nu)
    unit = ratio[b] * base / nu  # S rises by this per squared standard error of B
    bound = projection.conditional(spec, independent, data, [1.0])[1][0]
    z0 = math.sqrt(max(bound - base, 0.0) / unit)
    inverse = np.linalg.inv((jacobian / scale).T @ (jacobian / scale)) / np.outer(scale, scale)
    deviation = math.sqrt(unit * inverse[b, b])  # B̂'s standard error under relative errors
    lowest = max(z0 - math.sqrt(c0), 0.0) * deviation
    factors = boundary_factors(jacobian, fitted, b, lowest, scatter)
    limits = np.where(factors == 1.0, limits, base * (1.0 + ratio * c0 / nu * factors))
    if values[spec.denominator] <= bounds[spec.denominator][0]:
        return limits, None  # B̂ = 0: its side towards the bound is the bound
    rise = float(limits[b]) - base
    if _bound_factor(z0 - math.sqrt(c0), nu) == 1.0:
        return limits, None  # B's standard end lies far enough from the bound: unchanged
    if z0**2 <= c0 * float(_bound_factor(0.0, nu)):
        return limits, max(base + rise * float(_bound_factor(0.0, nu)), bound)
    root = optimize.brentq(lambda r: r**2 - c0 * float(_bound_factor(z0 - r, nu)), 0.0, z0)
    return limits, base + rise * root**2 / c0


#: Draws of the linearised model of :func:`boundary_factors` (a fixed seed: the same inputs give
#: the same intervals), and how many of their normal numbers it holds at a time (8 MB: its
#: memory does not grow with BOUNDARY_DRAWS × cases).
BOUNDARY_DRAWS, BOUNDARY_SEED, BOUNDARY_CHUNK = 20_000, 1987, 1 << 20


def boundary_factors(jacobian, fitted, b, lowest, scatter) -> np.ndarray:
    """Per parameter, how much the bound B ≥ 0 (B column `b` of the `jacobian`, cases ×
    parameters, at the optimum; JᵀJ nonsingular) raises the 95 % quantile of its likelihood
    ratio: in the linearised model at the optimum with its B at `lowest` and errors of relative
    standard deviation `scatter` (Var y = σ²f², f `fitted`; :data:`BOUNDARY_DRAWS` draws), the
    95 % quantile of R = S(θ_p true)/S(θ̂) − 1 with B ≥ 0 over that without the bound (the
    least squares with one inequality in closed form: the unconstrained solve, and where it has
    B < 0, the solve with B at 0). Near a bound the ratio's null distribution is not the
    F-test's (Self & Liang, JASA 82, 1987, 605–610): a parameter correlated with B has a
    heavier one (the Kármán–Tsien C_M's A and D, truth B = 0: about 1.6 times), a 1 where no
    draw reaches the bound; B's own is 1 (:func:`_bound_factor` calibrates it).

    Every sum of squares is that of a residual after projecting a draw's errors e (or
    e + lowest·J_b, the data at B = 0) onto some of J's columns, which all lie in the span of Q,
    J·diag(1/|J_j|) = QR (thin QR). So a draw is kept only as q = Qᵀe (k numbers) and
    |e − Qq|² = |e|² − |q|² (its part outside that span, the same for every subset; |q|² is
    on average k/n of |e|², so the difference loses little), computed over chunks of the
    seeded stream (:data:`BOUNDARY_CHUNK` numbers at a time; the same numbers as one call):
    with a subset's s columns of R factored R_S = PU (a k × k QR, B's column last), S is
    |e − Qq|² plus the squares of the last k − s entries of Pᵀq, and B's coefficient is entry s
    of Pᵀq over U_ss (B's own, that over |J_b|). That is the residual sum of squares of a linear
    least squares, |e|² − mᵀG⁻¹m (m = X_Sᵀe, G = X_SᵀX_S), computed by orthogonal
    transformations (Golub & Van Loan, *Matrix Computations*, 4th ed., 2013, Sec. 5.3; Björck,
    *Numerical Methods for Least Squares Problems*, 1996) rather than from the normal
    equations, whose condition is the square of the scaled J's (up to 1e14 where
    :func:`_boundary_limits` computes them)."""
    k = jacobian.shape[1]
    scale = np.linalg.norm(jacobian, axis=0)
    basis, triangle = np.linalg.qr(jacobian / scale)
    sigma = scatter * fitted
    rng = np.random.default_rng(BOUNDARY_SEED)
    rows = max(1, BOUNDARY_CHUNK // fitted.size)
    inside, outside = np.empty((BOUNDARY_DRAWS, k)), np.empty(BOUNDARY_DRAWS)
    for start in range(0, BOUNDARY_DRAWS, rows):
        part = slice(start, min(start + rows, BOUNDARY_DRAWS))
        errors = rng.standard_normal((part.stop - start, fitted.size))  # one stream, in chunks
        errors *= sigma
        inside[part] = errors @ basis
        outside[part] = np.einsum("dn,dn->d", errors, errors)
    outside -= np.einsum("dk,dk->d", inside, inside)  # |e|² − |q|²: Q's columns orthonormal
    at_bound = inside + lowest * scale[b] * triangle[:, b]  # Qᵀ(e + lowest·J_b): B at 0

    def sse(keep, bounded):
        s = len(keep)  # keep ends with b
        rotation, upper = np.linalg.qr(triangle[:, keep], mode="complete")
        w = inside @ rotation
        out = outside + np.einsum("dk,dk->d", w[:, s:], w[:, s:])
        if not bounded:
            return out
        below = w[:, s - 1] / (upper[s - 1, s - 1] * scale[b]) < -lowest  # B̂ < 0
        v = at_bound @ rotation  # the columns but B's: the first s − 1 of the rotation
        return np.where(below, outside + np.einsum("dk,dk->d", v[:, s - 1 :], v[:, s - 1 :]), out)

    factors = np.ones(k)
    every = [j for j in range(k) if j != b] + [b]
    free, bounded = sse(every, False), sse(every, True)
    for p in range(k):
        if p == b:
            continue
        keep = [j for j in every if j != p]
        plain = sse(keep, False) / free - 1.0
        ratio = sse(keep, True) / bounded - 1.0
        if np.any(ratio != plain):
            factors[p] = np.quantile(ratio, CONFIDENCE) / np.quantile(plain, CONFIDENCE)
    return np.maximum(factors, 1.0)


def _bound_factor(delta, nu: int):
    """The 95 % quantile of the likelihood ratio of a parameter δ standard errors above its
    bound (held at its true value, the estimate kept ≥ the bound) over the unbounded one, on
    Student-t errors of `nu` degrees of freedom: with z = (θ̂ − θ)/se the ratio is z² where
    z ≥ −δ, else −δ² − 2δz, so its quantile c solves P(z > √c) + P(z < −(c + δ²)/(2δ)) =
    0.05 for δ < √c₀ (c₀ the unbounded one, F₀.₉₅(1, ν)); 1 beyond. At δ = 0 it is the
    ½χ²₀ + ½χ²₁ mixture of a parameter at its bound (Self & Liang 1987, their case 1; here
    F₀.₉₀(1, ν)/F₀.₉₅(1, ν)). Interpolated from a table of 65 values of δ."""
    table = _bound_factor_table(nu)
    return np.interp(np.asarray(delta, float), table[0], table[1])


@functools.cache
def _bound_factor_table(nu: int) -> np.ndarray:
    from scipy import optimize, stats

    t = stats.t(nu)
    c0 = t.ppf(1 - (1 - CONFIDENCE) / 2) ** 2
    deltas = np.linspace(0.0, math.sqrt(c0), 65)
    factors = []
    for delta in deltas:

        def tail(c, delta=delta):
            far = t.cdf(-(c + delta**2) / (2 * delta)) if delta > 0 else 0.0
            return t.sf(math.sqrt(c)) + far - (1 - CONFIDENCE)

        factors.append(optimize.brentq(tail, 1e-9, c0) / c0 if delta < math.sqrt(c0) else 1.0)
    return np.array([deltas, factors])


def exact_profile_intervals(spec, independent, data, values, bounds, thresholds, near=None):
    """The 95 % profile intervals of a built-in candidate, exactly (variable projection): with
    its denominator parameter at B = 1/t − 1 the model is linear in the others, so B's profile
    is the conditional sum of squares S(t), and a linear parameter θ's profile is
    min_t [S(t) + (θ − θ̂(t))²/V(t)], V(t) = [(XᵀX)⁻¹]_θθ at t: its set below the threshold T
    is the union over t of θ̂(t) ± √((T − S(t))·V(t)). Per parameter (its threshold of
    `thresholds`), the connected set of t around the optimum with S(t) ≤ T is found on
    :data:`tvcaero.fit.projection.PROFILE_GRID` with its ends where S crosses T (Brent's root),
    and a linear parameter's ends are the extremes of θ̂(t) ± √((T − S(t))·V(t)) over that
    set (the grid's best, refined by Brent's bounded minimisation on its neighbours). Where the
    set reaches B = B_MAX (the B → ∞ valley): B's upper end is None (no limit), and a linear
    parameter's end found there is None if it still moves there (by more than
    :data:`_MOVING` of its distance from the value when t falls by :data:`_BEYOND`: it would go
    on as B → ∞, A and D of Eq 6), else its value (C of Eq 6 tends to a limit), and in both
    cases not closed; an end at B = 0 is that bound. A model without a denominator is linear:
    θ̂ ± √((T − S)·V). The intervals and, per parameter, whether both ends are crossings
    inside the bounds (closed). `near` (:func:`_boundary_limits`), if given, is the threshold of
    the denominator parameter on its side towards its bound B = 0."""
    names, linear = spec.parameters, spec.linear
    out, closed = {}, {}
    if spec.denominator is None:
        coefficients, sse, variance = projection.conditional(spec, independent, data, [1.0])
        for j, p in enumerate(linear):
            width = math.sqrt(max(thresholds[names.index(p)] - sse[0], 0.0) * variance[0, j])
            out[p] = (float(coefficients[0, j] - width), float(coefficients[0, j] + width))
            closed[p] = True
        return out, closed
    problem = (spec, independent, data)
    t_best = float(projection.t_of(values[spec.denominator]))
    grid = np.unique(np.append(projection.PROFILE_GRID, t_best))
    sse = projection.conditional(*problem, grid)[1]
    for p, limit in zip(names, thresholds, strict=True):
        (t_low, crossed_low), (t_high, crossed_high) = _t_set(problem, grid, sse, t_best, limit)
        if p == spec.denominator:  # B = 1/t − 1 falls with t
            if near is not None:  # the side towards B = 0 (t = 1) at its own threshold
                t_high, crossed_high = _t_set(problem, grid, sse, t_best, near)[1]
            upper = float(projection.b_of(t_low)) if crossed_low else None
            lower = float(projection.b_of(t_high)) if crossed_high else bounds[p][0]
            out[p], closed[p] = (lower, upper), crossed_low and crossed_high
            continue
        inside = (grid > t_low) & (grid < t_high)
        candidates = np.concatenate([[t_low], grid[inside], [t_high]])
        ends = [
            _linear_end(problem, linear.index(p), values[p], limit, sign, candidates, crossed_low)
            for sign in (-1.0, 1.0)
        ]
        out[p] = tuple(None if moving else value for value, _, moving in ends)
        closed[p] = not any(beyond for _, beyond, _ in ends)
    return out, closed


def _t_set(problem, grid, sse, t_best, limit):
    """The ends of the connected set of t around `t_best` where S(t) ≤ `limit` (S on `grid`
    given as `sse`), each as (t, True where S crosses the limit there: Brent's root on the
    bracketing grid points; False at an end of the grid)."""
    from scipy import optimize

    below = sse <= limit
    at = int(np.searchsorted(grid, t_best))
    below[at] = True  # the optimum (its S is the threshold's base)
    ends = []
    for step in (-1, 1):
        i = at
        while 0 <= i + step < grid.size and below[i + step]:
            i += step
        if not 0 <= i + step < grid.size:
            ends.append((float(grid[i]), False))
            continue

        def excess(t):
            return projection.conditional(*problem, [t])[1][0] - limit

        if excess(grid[i]) >= 0:  # the threshold's rise is below S's rounding (noiseless data)
            ends.append((float(grid[i]), True))
            continue
        pair = sorted((grid[i], grid[i + step]))
        ends.append((float(optimize.brentq(excess, *pair, xtol=1e-15)), True))
    return ends


def _linear_end(problem, j, fitted, limit, sign, candidates, crossed_low):
    """The end (`sign` −1 lower, +1 upper) of linear parameter j's profile set below `limit`:
    the extreme of θ̂(t) ± √((T − S(t))·V(t)) over `candidates` (the t set's ends and the grid
    inside), refined by Brent's bounded search on the best one's neighbours; whether it lies at
    B = B_MAX (the lowest t, not a crossing), and then whether it still moves there, relative
    to its distance from the `fitted` value (:func:`exact_profile_intervals`). (value, beyond,
    moving)."""
    from scipy import optimize

    def ends(t):
        c, s, v = projection.conditional(*problem, t)
        return c[:, j] + sign * np.sqrt(np.maximum(limit - s, 0.0) * v[:, j])

    def end(t):
        return float(ends([t])[0])

    value = ends(candidates)
    k = int(np.argmax(sign * value))
    t_end, v_end = candidates[k], value[k]
    beyond = k == 0 and not crossed_low  # the set's extreme at B = B_MAX
    bracket = candidates[max(k - 1, 0)], candidates[min(k + 1, candidates.size - 1)]
    if bracket[1] > bracket[0]:  # the extreme may lie next to an end of the set
        refined = optimize.minimize_scalar(
            lambda t: -sign * end(t), method="bounded", bounds=bracket, options={"xatol": 1e-14}
        )
        if -refined.fun * sign > v_end * sign:
            t_end, v_end = refined.x, -refined.fun * sign
    moving = beyond and abs(end(t_end * _BEYOND) - v_end) > _MOVING * abs(v_end - fitted)
    return float(v_end), beyond, moving


def _profile_costs(spec, independent, data, start, bounds, rays, held):
    """The least sum of squares with parameter j of each ray held at its value of `held`, the
    others refitted (exactly, :func:`tvcaero.fit.projection.solve`, for a built-in candidate; from
    `start`, a parameter set per ray, otherwise); the sums, the refitted sets and their
    convergence."""
    which = np.array([j for j, _ in rays])
    if projection.applies(spec):
        targets = np.broadcast_to(data, (len(rays), data.size))
        solution = projection.solve(spec, independent, targets, held=(which, np.asarray(held)))
        return solution.sse, solution.sets, projection.Convergence.of(solution)
    rows = np.arange(len(rays))
    low = np.tile([bounds[p][0] for p in spec.parameters], (len(rays), 1))
    high = np.tile([bounds[p][1] for p in spec.parameters], (len(rays), 1))
    low[rows, which] = high[rows, which] = held
    targets = np.broadcast_to(data, (len(rays), data.size))
    sets, unconverged = refit_many(
        spec, independent, targets, np.clip(start, low, high), (low, high), _PROFILE_ITERATIONS
    )
    residual = evaluate_many(spec, independent, sets) - targets
    done = projection.Convergence(len(rays), unconverged, None)
    return np.einsum("mn,mn->m", residual, residual), sets, done


def joint_draws(pool: int, cases: int, size: int = ENSEMBLE_SIZE, seed: int = BOOTSTRAP_SEED):
    """The bootstrap's draws: for each of `size` rows and each of the `cases` cases, the index
    of a case of the pool (``numpy.random.default_rng(seed).integers``). They depend on the
    seed and the two counts only, which every coefficient of a run shares (the pool is the
    cases at α ≠ 0), so row r of C_L, C_D and C_M resamples the same cases: a joint draw."""
    return np.random.default_rng(seed).integers(0, pool, size=(size, cases))


def bootstrap(
    spec: ModelSpec,
    independent: Mapping[str, np.ndarray],
    data: np.ndarray,
    values: Mapping[str, float],
    bounds: Mapping[str, tuple[float, float]],
    draws: np.ndarray | None = None,
    pool: np.ndarray | None = None,
    seed: int = BOOTSTRAP_SEED,
) -> tuple[Ensemble, projection.Convergence]:
    """Parameter sets of `spec` from a joint residual bootstrap of the fit `values` to `data`
    (module docstring), refitted within `bounds`; seeded, so reproducible. `pool` marks the
    cases whose residuals are resampled (default: those the parameters act on) and `draws`
    (rows × cases, indices into the pool; default :func:`joint_draws`) which one each case
    gets. Residuals are relative, (y − f)/f, divided by √(1 − h) and centred: the fitted
    value f times 1 + the drawn residual is the resampled data."""
    start = np.array([values[p] for p in spec.parameters], float)
    fitted = evaluate_many(spec, independent, start[None, :])[0]
    high = np.array([bounds[p][1] for p in spec.parameters])
    jacobian = _jacobian(spec, independent, start[None, :], fitted[None, :], high)[0].T
    leverage = _leverage(jacobian)
    if pool is None:
        pool = (leverage > 1e-12) & (fitted != 0)
    pool = pool & (fitted != 0)
    relative = (data - fitted)[pool] / fitted[pool]
    residuals = relative / np.sqrt(np.clip(1.0 - leverage[pool], 1e-12, None))
    residuals -= residuals.mean()
    if draws is None:
        draws = joint_draws(residuals.size, data.size, seed=seed)
    targets = fitted * (1.0 + residuals[draws])
    size = len(draws)
    if projection.applies(spec):
        solution = projection.solve(spec, independent, targets)
        sets, convergence = solution.sets, projection.Convergence.of(solution)
    else:
        sets, unconverged = refit_many(
            spec, independent, targets, start, bounds, _BOOTSTRAP_ITERATIONS
        )
        convergence = projection.Convergence(size, unconverged, None)
    return Ensemble(tuple(spec.parameters), sets, seed=seed), convergence


#: The numerical rank of a forward-difference Jacobian: its columns carry a relative error of
#: about √ε (the step is √ε of the parameter; Nocedal & Wright 2006, Sec. 8.1), so a singular
#: value below this share of the largest is that error, not data.
_JACOBIAN_RANK_TOLERANCE = 1e-7


def _leverage(jacobian) -> np.ndarray:
    """The leverages h_ii (cases) of a forward-difference `jacobian` (cases × parameters), J·J⁺
    over its numerical rank (:data:`_JACOBIAN_RANK_TOLERANCE`; the same arithmetic as the full
    pseudo-inverse where no singular value is cut). Without the cut, a direction the data do
    not determine (B along C_M's valley towards B_MAX, whose column is rounding) gave some case
    a leverage of 1 and its resampled residual a factor 1e6."""
    pseudo = np.linalg.pinv(jacobian, rcond=_JACOBIAN_RANK_TOLERANCE)
    return np.einsum("nk,kn->n", jacobian, pseudo)


def refit_many(
    spec: ModelSpec,
    independent: Mapping[str, np.ndarray],
    targets: np.ndarray,
    start: np.ndarray,
    bounds: Mapping[str, tuple[float, float]] | tuple[np.ndarray, np.ndarray],
    max_iterations: int = _BOOTSTRAP_ITERATIONS,
    ftol: float = 1e-10,
    xtol: float = 1e-10,
) -> tuple[np.ndarray, int]:
    """Least-squares parameters of `spec` for each row of `targets` (data sets × cases), from
    `start` (one parameter set, or one per row), within `bounds` (per parameter, or arrays of
    lower and upper bounds per row and parameter); and how many rows did not converge.

    Levenberg–Marquardt with Marquardt's diagonal scaling (Nocedal & Wright, *Numerical
    Optimization*, 2nd ed., 2006, Sec. 10.3) and a forward-difference Jacobian, per row its own
    damping (:func:`_update_damping`); a step is projected onto the bounds, and a parameter at a
    bound whose gradient points out of the box is held for that step (projected Gauss–Newton). A
    row stops when an accepted step lowers its sum of squares by less than `ftol` relative, when
    a step moves the parameters by less than `xtol` relative (MINPACK's two tests), or when no
    step can."""
    low, high = _bound_arrays(spec, bounds, len(targets))
    sets = np.clip(np.broadcast_to(start, low.shape), low, high)
    residual = evaluate_many(spec, independent, sets) - targets
    cost = np.einsum("mn,mn->m", residual, residual)
    damping, growth = np.full(len(targets), 1e-6), np.full(len(targets), 2.0)
    todo = np.arange(len(targets))
    for _ in range(max_iterations):
        if not todo.size:
            break
        p, r, c, lo, hi = sets[todo], residual[todo], cost[todo], low[todo], high[todo]
        jacobian = _jacobian(spec, independent, p, r + targets[todo], hi)
        gradient = np.matmul(jacobian, r[..., None])[..., 0]
        free = ~(((p <= lo) & (gradient > 0)) | ((p >= hi) & (gradient < 0)))
        hessian = np.matmul(jacobian, jacobian.transpose(0, 2, 1))
        trial = np.clip(p + _damped_step(hessian, gradient, free, damping[todo]), lo, hi)
        r_new = evaluate_many(spec, independent, trial) - targets[todo]
        c_new = np.einsum("tn,tn->t", r_new, r_new)
        better = c_new < c
        sets[todo[better]], residual[todo[better]], cost[todo[better]] = (
            trial[better], r_new[better], c_new[better]
        )  # fmt: skip
        _update_damping(damping, growth, todo, better, (c - c_new, trial - p, gradient, hessian))
        tiny = np.linalg.norm(trial - p, axis=1) <= xtol * (np.linalg.norm(p, axis=1) + xtol)
        done = (better & (c - c_new <= ftol * c)) | tiny | (damping[todo] > 1e16)
        todo = todo[~done]
    return sets, int(todo.size)


def _update_damping(damping, growth, todo, better, step) -> None:
    """Nielsen's update of each row's damping from the gain ratio ρ, the actual over the
    predicted fall of the sum of squares (Madsen, Nielsen & Tingleff, *Methods for Non-Linear
    Least Squares Problems*, 2nd ed., 2004, Sec. 3.2): accepted, times max(1/3, 1 − (2ρ − 1)³);
    rejected, times a factor that doubles with each rejection in a row."""
    fall, move, gradient, hessian = step
    predicted = -2.0 * np.einsum("tk,tk->t", gradient, move) - np.einsum(
        "tk,tkl,tl->t", move, hessian, move
    )
    gain = fall / np.where(predicted > 0, predicted, np.inf)
    accepted = np.maximum(1.0 / 3.0, 1.0 - (2.0 * gain - 1.0) ** 3)
    damping[todo] *= np.where(better, accepted, growth[todo])
    growth[todo] = np.where(better, 2.0, growth[todo] * 2.0)


def evaluate_many(spec: ModelSpec, independent: Mapping[str, np.ndarray], sets: np.ndarray):
    """`spec` at every case of `independent` for each parameter set (row) of `sets`: an array
    of parameter sets × cases."""
    columns = {p: sets[:, [j]] for j, p in enumerate(spec.parameters)}
    shape = (len(sets), np.broadcast_shapes(*(np.shape(v) for v in independent.values()))[-1])
    arguments = {k: independent[k] for k in spec.independent}
    return np.broadcast_to(spec.function(**arguments, **columns), shape)


def band(spec: ModelSpec, sets, values, independent, t_95: float):
    """The pointwise 95 % confidence band of the fitted curve of `values` at `independent`:
    f ± t_95·s_est, s_est the standard deviation of the curves of the parameter `sets` (an
    ensemble's values) at each point and t_95 the Student-t quantile 0.975 on the fit's n − k
    (:class:`Prediction`): the prediction band without the cases' scatter. Two arrays, low and
    high. (The ensemble's 2.5 and 97.5 percentiles, the band before, covered the true curve
    89–91 % of the time in tests/test_coverage.py: a normal quantile on 8–16 degrees of
    freedom.)"""
    curve = evaluate_many(spec, independent, np.array([[values[p] for p in spec.parameters]]))[0]
    spread = evaluate_many(spec, independent, np.asarray(sets, float)).std(axis=0, ddof=1)
    return curve - t_95 * spread, curve + t_95 * spread


def _bound_arrays(spec, bounds, rows: int) -> tuple[np.ndarray, np.ndarray]:
    """Lower and upper bounds, rows × parameters, of bounds per parameter or as arrays."""
    if isinstance(bounds, Mapping):
        bounds = tuple(np.array([bounds[p][i] for p in spec.parameters]) for i in (0, 1))
    shape = (rows, len(spec.parameters))
    return tuple(np.broadcast_to(np.asarray(b, float), shape) for b in bounds)


def _optimum_jacobian(spec, independent, best, fitted, high) -> np.ndarray:
    """The Jacobian (cases × parameters) at the optimum `best` that the intervals' thresholds
    read (:func:`variance_ratio`, :func:`_boundary_limits`): exact for a built-in candidate
    (:func:`tvcaero.fit.projection.jacobian`), else forward differences (:func:`_jacobian`).
    The thresholds of C_M's valley (B at B_MAX, a condition near 1e10) took the forward
    differences' rounding (~1e-8 of a column) into their variance ratios at 4e-5–1.2e-4, and
    moved by 4e-5 when A moved by 1e-13 relative."""
    if projection.applies(spec):
        return projection.jacobian(spec, independent, dict(zip(spec.parameters, best, strict=True)))
    return _jacobian(spec, independent, best[None, :], fitted[None, :], high)[0].T


def _jacobian(spec, independent, sets, fitted, high) -> np.ndarray:
    """Forward-difference Jacobian, sets × parameters × cases (each parameter's derivatives
    contiguous), each step away from the upper bound `high`."""
    step = _EPS_ROOT * np.maximum(np.abs(sets), 1e-3)
    step = np.where(sets + step > high, -step, step)
    jacobian = np.empty((sets.shape[0], sets.shape[1], fitted.shape[-1]))
    for j in range(sets.shape[1]):
        shifted = sets.copy()
        shifted[:, j] += step[:, j]
        np.subtract(evaluate_many(spec, independent, shifted), fitted, out=jacobian[:, j])
        jacobian[:, j] /= step[:, [j]]
    return jacobian


def _damped_step(hessian, gradient, free, damping) -> np.ndarray:
    """The Levenberg–Marquardt step of each row, zero for the parameters not `free`."""
    k = hessian.shape[-1]
    hessian = np.where(free[:, :, None] & free[:, None, :], hessian, 0.0)
    diagonal = np.diagonal(hessian, axis1=1, axis2=2)
    scale = np.where(diagonal > 0, diagonal, 1.0) * damping[:, None] + ~free
    system = hessian + scale[:, :, None] * np.eye(k)
    step = np.linalg.solve(system, -np.where(free, gradient, 0.0)[..., None])[..., 0]
    return np.where(free, step, 0.0)


def _excludes_zero(interval: Interval) -> bool:
    """The interval lies wholly on one side of 0 (an open end reaches 0 or not as its side)."""
    low, high = interval
    return (low is not None and low > 0) or (high is not None and high < 0)


def _interval_text(interval: Interval) -> str:
    low, high = ("open" if end is None else f"{end:.6g}" for end in interval)
    return f"[{low}, {high}]"


@dataclass(frozen=True)
class Prediction:
    """The scatter of a new CFD case about the fitted curve (``coefficients/<C>/prediction``):
    the cases' relative residual scatter σ (on `dof` = n − k degrees of freedom, Student-t
    quantile `t_95`) and the model-form term: `model_form_percent` [%] inside the fitted range
    (config ``fit.model_form_percent``), growing outside it by the factor 1 + g, g the
    distance outside in units of the fitted range, g = max(0, |α| − α_max)/α_max +
    max(0, M − M_max, M_min − M)/(M_max − M_min) (0 inside)."""

    relative_scatter: float
    dof: int
    t_95: float
    model_form_percent: float
    alpha_max: float
    mach_min: float
    mach_max: float

    @classmethod
    def from_block(cls, block: Mapping, validity: Mapping) -> Prediction:
        return cls(
            block["relative_scatter"], block["dof"], block["t_95"], block["model_form_percent"],
            validity["alpha_deg"]["max"], validity["mach"]["min"], validity["mach"]["max"],
        )  # fmt: skip

    def model_form(self, alpha, mach):
        """The model-form relative standard deviation at α [deg] and Mach (class docstring)."""
        alpha, mach = np.abs(np.asarray(alpha, float)), np.asarray(mach, float)
        width = max(self.mach_max - self.mach_min, 1e-12)
        grow = np.maximum(alpha - self.alpha_max, 0.0) / max(self.alpha_max, 1e-12)
        grow = grow + np.maximum(np.maximum(mach - self.mach_max, self.mach_min - mach), 0) / width
        return self.model_form_percent / 100.0 * (1.0 + grow)

    def half_width(self, curve, estimation_sd, alpha, mach):
        """The 95 % half-width of a new CFD case at α, Mach: t_95·√(s_est² + (σ·f)² +
        (σ_mf·f)²), `curve` f the fitted model there and `estimation_sd` s_est the standard
        deviation of the ensemble's curves (the estimation error of the fitted curve)."""
        relative = self.relative_scatter**2 + self.model_form(alpha, mach) ** 2
        return self.t_95 * np.sqrt(np.asarray(estimation_sd) ** 2 + relative * curve**2)


PREDICTION_METHOD = (
    "a new CFD case at (alpha, mach) is the fitted curve f times (1 + e), e of standard "
    "deviation relative_scatter (the cases' relative residual scatter, sqrt(sum(((y - f)/f)^2)"
    "/dof), dof = n - k over the informative cases) and model_form_percent/100 times (1 + g), g "
    "the distance outside the fitted range (g = max(0, |alpha| - alpha_max)/alpha_max + "
    "max(0, mach - mach_max, mach_min - mach)/(mach_max - mach_min)); the 95 % prediction "
    "half-width is t_95*sqrt(s_est^2 + (relative_scatter*f)^2 + (model_form*f)^2), s_est the "
    "standard deviation of the ensemble's curves, t_95 the Student-t quantile 0.975 on dof"
)


def relative_scatter(spec: ModelSpec, independent, data, values, free: int) -> tuple[float, int]:
    """The relative residual scatter sqrt(Σ((y − f)/f)²/(n − k)) of the fit `values` over the
    cases where f ≠ 0 (`free` = k parameters) and its degrees of freedom."""
    fitted = evaluate_many(spec, independent, np.array([[values[p] for p in spec.parameters]]))[0]
    keep = fitted != 0
    dof = int(keep.sum()) - free
    if dof < 1:
        return 0.0, max(dof, 0)
    z = (data[keep] - fitted[keep]) / fitted[keep]
    return float(math.sqrt(z @ z / dof)), dof


def prediction_band(spec: ModelSpec, sets, values, independent, prediction: Prediction):
    """The pointwise 95 % prediction band of a new CFD case (:meth:`Prediction.half_width`)
    about the fitted curve of `values`, the estimation part from the ensemble `sets`."""
    curve = evaluate_many(spec, independent, np.array([[values[p] for p in spec.parameters]]))[0]
    curves = evaluate_many(spec, independent, np.asarray(sets, float))
    spread = curves.std(axis=0, ddof=1)
    width = prediction.half_width(curve, spread, independent["alpha"], independent["mach"])
    return curve - width, curve + width


#: The half-step [deg] of the central differences of the slopes at α = 0.
_SLOPE_STEP = 1e-3


def slope_correlation(lift, drag, moment, machs) -> list[float | None]:
    """Per Mach number of `machs`, the correlation across the joint ensemble rows of
    C_Nα = ∂C_L/∂α + C_D·π/180 (the normal force's slope at α = 0, C_N = C_L cos α + C_D sin α)
    and C_mα = ∂C_M/∂α, both per degree at α = 0; `lift`, `drag`, `moment` are (spec,
    ensemble rows) of the three coefficients (rows i joint). None where a slope does not vary."""
    rows = min(len(lift[1]), len(drag[1]), len(moment[1]))
    out = []
    for mach in machs:
        at = {
            "alpha": np.array([-_SLOPE_STEP, 0.0, _SLOPE_STEP]),
            "mach": np.full(3, float(mach)),
        }
        cl = evaluate_many(lift[0], at, np.asarray(lift[1][:rows], float))
        cd = evaluate_many(drag[0], at, np.asarray(drag[1][:rows], float))
        cm = evaluate_many(moment[0], at, np.asarray(moment[1][:rows], float))
        normal = (cl[:, 2] - cl[:, 0]) / (2 * _SLOPE_STEP) + cd[:, 1] * math.pi / 180.0
        pitch = (cm[:, 2] - cm[:, 0]) / (2 * _SLOPE_STEP)
        if np.std(normal) == 0 or np.std(pitch) == 0:
            out.append(None)
        else:
            out.append(float(np.corrcoef(normal, pitch)[0, 1]))
    return out

"""The design loop measured on a known truth (issue 24): a truth the Prandtl–Glauert forms
cannot represent, CFD cases drawn from it with scatter, and the envelope-weighted error of the
fitted loads as cases are added — suggested (:func:`tvcaero.design.suggest.suggest`, one case
at a time, refitted after each), drawn at random from the feasible region, or the paper's
18-case grid (α = 0, 2.5, 5°; M = 0.2–0.7: the paper's matrix, the bundled example's cases).

The fitted load whose error is measured is the candidate of lowest AICc (the highest Akaike
weight, :func:`tvcaero.design.suggest.fit_candidates`), what a team would publish; its error is
the envelope-weighted RMS of (fit − truth) relative to the envelope RMS of the truth,
√(Σ w (f̂ − f)² / Σ w f²), and the loads' errors are combined as the RMS over the loads.
"""

from __future__ import annotations

from collections.abc import Callable
from dataclasses import dataclass

import numpy as np

from tvcaero.design.envelope import Envelope
from tvcaero.design.suggest import Cases, DesignSettings, Region, fit_candidates, suggest

#: The paper's grid: α [deg] × Mach.
GRID_ALPHAS_DEG = (0.0, 2.5, 5.0)
GRID_MACHS = (0.2, 0.3, 0.4, 0.5, 0.6, 0.7)


@dataclass(frozen=True)
class Truth:
    """The known truth of the loop: C_L and C_M at α [deg] and Mach, the relative scatter of
    a CFD case about it (1σ), and a name."""

    lift: Callable
    moment: Callable
    scatter: float = 0.005

    def __call__(self, load: str, alpha, mach):
        return {"CL": self.lift, "CM": self.moment}[load](np.asarray(alpha, float),
                                                         np.asarray(mach, float))  # fmt: skip


#: The Mach number above which the truth's compressibility rise starts.
RISE_MACH = 0.5


def _mach_rise(mach):
    """A compressibility rise the Prandtl–Glauert root cannot follow: 0 up to
    :data:`RISE_MACH`, then quadratic, ((M − 0.5)/0.2)² (1 at M = 0.7, 4 at M = 0.9)."""
    return (np.maximum(mach - RISE_MACH, 0.0) / 0.2) ** 2


def nonlinear_truth(scatter: float = 0.005) -> Truth:
    """A truth near the committed fit (C_L ≈ 0.33·α/(2.7 + √(1 − M²)), C_M ≈ 0.08·α/(0.013 +
    √(1 − M²)) + 0.02·α) with what the candidates cannot represent: the crossflow term of
    slender-body theory, ∝ sin²α ≈ α|α| (Jorgensen, NASA TR R-474, 1977, its normal force C_N =
    sin 2α cos(α/2) + η C_dc (S_p/S) sin²α), 5e-4·α|α| in C_L (whose candidates are linear in
    α but for the Kármán–Tsien and Laitone denominators), −3e-5·α³ in C_M (beyond Eq 6's
    C·α|α|, here −0.003), and a compressibility rise, × (1 + 0.6·:func:`_mach_rise`), that no
    A/(B + √(1 − M²)) follows. α in degrees."""

    def lift(alpha, mach):
        linear = 0.33 * alpha / (2.7 + np.sqrt(1.0 - mach**2))
        return linear * (1.0 + 0.6 * _mach_rise(mach)) + 5e-4 * alpha * np.abs(alpha)

    def moment(alpha, mach):
        linear = 0.08 * alpha / (0.013 + np.sqrt(1.0 - mach**2)) + 0.02 * alpha
        return (
            linear * (1.0 + 0.6 * _mach_rise(mach))
            - 0.003 * alpha * np.abs(alpha)
            - (3e-5 * alpha**3)
        )

    return Truth(lift, moment, scatter)


def draw(truth: Truth, alpha, mach, rng: np.random.Generator, loads=("CL", "CM")) -> Cases:
    """CFD cases at (α, Mach): the truth times (1 + e), e ~ N(0, scatter²) per case and load."""
    alpha, mach = np.asarray(alpha, float), np.asarray(mach, float)
    values = tuple(
        truth(load, alpha, mach) * (1.0 + truth.scatter * rng.standard_normal(alpha.shape))
        for load in loads
    )
    return Cases(alpha, mach, tuple(loads), values)


def join(a: Cases, b: Cases) -> Cases:
    return Cases(
        np.concatenate([a.alpha_deg, b.alpha_deg]),
        np.concatenate([a.mach, b.mach]),
        a.loads,
        tuple(np.concatenate([x, y]) for x, y in zip(a.values, b.values, strict=True)),
    )


def error(
    cases: Cases, truth: Truth, envelope: Envelope, settings: DesignSettings | None = None
) -> float:
    """The envelope-weighted relative RMS error of the lowest-AICc fits (module docstring),
    fitted as `settings.fit_weighting` says (default: unweighted, the paper's)."""
    settings = settings or DesignSettings()
    fitted_to = envelope if settings.fit_weighting == "envelope" else None
    squares = []
    for load in cases.loads:
        fits = fit_candidates(load, cases, fitted_to, settings.correlation)
        best = max(fits, key=lambda c: c.weight).fit
        exact = truth(load, envelope.alpha_deg, envelope.mach)
        miss = best.predict(envelope.alpha_deg, envelope.mach) - exact
        squares.append(float(envelope.weight @ miss**2) / float(envelope.weight @ exact**2))
    return float(np.sqrt(np.mean(squares)))


def grid_cases(truth: Truth, rng: np.random.Generator, loads=("CL", "CM")) -> Cases:
    """The paper's 18 cases (:data:`GRID_ALPHAS_DEG` × :data:`GRID_MACHS`)."""
    a, m = np.meshgrid(GRID_ALPHAS_DEG, GRID_MACHS)
    return draw(truth, a.ravel(), m.ravel(), rng, loads)


def seed_cases(region: Region, rng: np.random.Generator, n: int = 6) -> tuple[np.ndarray, ...]:
    """`n` distinct cases drawn uniformly from the region's candidates inside the paper's box
    (0 < α ≤ 5°, 0.2 ≤ M ≤ 0.7): where a team starts before any envelope is known."""
    a, m = region.candidates()
    inside = np.flatnonzero((a > 0) & (a <= 5.0 + 1e-9) & (m >= 0.2 - 1e-9) & (m <= 0.7 + 1e-9))
    pick = rng.choice(inside, n, replace=False)
    return a[pick], m[pick]


@dataclass(frozen=True)
class Curves:
    """Error against the number of cases (`counts`) of the suggested and random sequences
    (one row per seed, fitted as the run's settings say), and the grid's error per seed (18
    cases) with the paper's unweighted fit (`grid`) and fitted as the sequences are
    (`grid_same_fit`, equal to `grid` for an unweighted run)."""

    counts: tuple[int, ...]
    suggested: np.ndarray
    random: np.ndarray
    grid: np.ndarray
    grid_same_fit: np.ndarray


def run(
    truth: Truth,
    envelope: Envelope,
    region: Region,
    seeds: int = 20,
    budget: int = 18,
    seed_size: int = 6,
    settings: DesignSettings | None = None,
    with_random: bool = True,
) -> Curves:
    """The loop over `seeds` seeds (seed s: numpy's default generator seeded s, drawing the
    seed cases, every case's scatter and the random sequence): from `seed_size` cases to
    `budget`, error after each case (the random sequence's errors NaN without
    `with_random`)."""
    settings = settings or DesignSettings()
    counts = tuple(range(seed_size, budget + 1))
    suggested = np.zeros((seeds, len(counts)))
    random = np.zeros((seeds, len(counts)))
    grid, grid_same_fit = np.zeros(seeds), np.zeros(seeds)
    ca, cm = region.candidates()
    for s in range(seeds):
        rng = np.random.default_rng(s)
        start = draw(truth, *seed_cases(region, rng, seed_size), rng, settings.loads)
        paper = grid_cases(truth, rng, settings.loads)
        grid[s] = error(paper, truth, envelope)
        grid_same_fit[s] = error(paper, truth, envelope, settings)
        order = rng.permutation(len(ca))
        ours = theirs = start
        for i, count in enumerate(counts):
            if i:
                nxt = suggest(ours, envelope, region, 1, settings).suggestions[0]
                ours = join(ours, draw(truth, [nxt.alpha_deg], [nxt.mach], rng, settings.loads))
                pick = order[count - seed_size - 1]
                theirs = join(theirs, draw(truth, ca[[pick]], cm[[pick]], rng, settings.loads))
            suggested[s, i] = error(ours, truth, envelope, settings)
            random[s, i] = error(theirs, truth, envelope, settings) if with_random else np.nan
    return Curves(counts, suggested, random, grid, grid_same_fit)

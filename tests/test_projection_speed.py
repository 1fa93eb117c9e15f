"""The speed device of the variable projection (tvcaero.fit.gram): its premise, and its solves
against the SVD least squares of numpy (``numpy.linalg.lstsq``) computed here column by column.

Premise: a built-in candidate's basis returns the columns that do not depend on B without the
trial's dimensions, the same arrays at every B (gram factors them once per solve); the column
that depends on B does depend on it. If a basis changed that (a constant column broadcast to
the trials, or B entering α·|α|), the factoring once would be wrong and this test fails.
"""

from __future__ import annotations

import numpy as np
import pytest
from hypothesis import example, given, settings
from hypothesis import strategies as st

from tvcaero.aero.models import CANDIDATES, resolve
from tvcaero.fit import gram, projection

ALPHA = np.repeat([-2.5, 1.0, 2.5, 5.0], 6)
MACH = np.tile([0.2, 0.3, 0.4, 0.5, 0.6, 0.7], 4)
BUILT_IN = [
    (name, model)
    for name, models in CANDIDATES.items()
    for model in models
    if resolve(name, model).basis is not None
]


@pytest.mark.parametrize(("name", "model"), BUILT_IN)
def test_columns_that_do_not_depend_on_b_come_without_the_trials(name, model):
    spec = resolve(name, model)
    low, high = (spec.basis(ALPHA, MACH, np.full((2, 1), b)) for b in (0.3, 40.0))
    for j, (a, b) in enumerate(zip(low, high, strict=True)):
        if np.ndim(a) <= 1:  # factored once: must not change with B
            np.testing.assert_array_equal(np.broadcast_to(a, ALPHA.shape), b)
        else:  # one per trial: must change with B
            assert not np.allclose(a, b), (name, model, j)
    assert (spec.denominator is None) == all(np.ndim(c) <= 1 for c in low)
    assert sum(np.ndim(c) > 1 for c in low) <= 1  # gram.prepare solves for one varying column


def _reference(design, y, w, held, value):
    """Weighted least squares by numpy's SVD solver (lstsq), the held column moved to the data."""
    root = np.sqrt(w)
    free = [j for j in range(design.shape[1]) if j != held]
    data = y - (value * design[:, held] if held >= 0 else 0.0)
    c = np.zeros(design.shape[1])
    if free:
        c[free] = np.linalg.lstsq(design[:, free] * root[:, None], data * root, rcond=None)[0]
    r = (data - design[:, free] @ c[free]) * root
    return c, r @ r


@settings(max_examples=60, deadline=None)
@given(
    seed=st.integers(0, 2**32 - 1),
    model=st.sampled_from([("CM", "paper"), ("CM", "karman_tsien"), ("CL", "laitone")]),
    t=st.sampled_from([projection.T_MIN, 3e-3, 0.2, 0.7, 1.0]),
    weighted=st.booleans(),
    held=st.integers(-1, 2),
)
@example(seed=3750980, model=("CM", "paper"), t=projection.T_MIN, weighted=False, held=2)
def test_solves_equal_the_svd_least_squares(seed, model, t, weighted, held):
    """Random data sets on the example's cases at a trial B (down to B = B_MAX, where Eq 6's
    columns are nearly parallel), weighted (some weights 0) or not, with a held column or not:
    gram's coefficients and sums of squares (per data set, and the grid's for all data sets)
    equal numpy's lstsq to the accuracy the columns' condition allows."""
    spec = resolve(*model)
    k = len(spec.linear)
    held = held if held < k else -1
    rng = np.random.default_rng(seed)
    rows = 4
    design = projection._columns(spec, {"alpha": ALPHA, "mach": MACH}, np.array([t]), ALPHA.size)
    design = design[0]
    truth = (
        rng.normal(size=k) * np.linalg.norm(design, axis=0).max() / np.linalg.norm(design, axis=0)
    )
    targets = design @ truth + 0.01 * rng.normal(size=(rows, ALPHA.size))
    weights = rng.integers(0, 3, size=(rows, ALPHA.size)).astype(float) if weighted else None
    position = np.full(rows, held)
    value = rng.normal(size=rows) * (abs(truth[held]) if held >= 0 else 0.0)
    independent = {"alpha": ALPHA, "mach": MACH}
    prepared = projection._rows(spec, independent, targets, weights, position, value)
    coefficients, sse = projection._linear(
        spec, independent, prepared, np.full((rows, 1), t)
    )  # fmt: skip
    free = [j for j in range(k) if j != held]
    for r in range(rows):
        w = np.ones(ALPHA.size) if weights is None else weights[r]
        c, s = _reference(design, targets[r], w, held, value[r])
        # the least-squares perturbation bound (Golub & Van Loan, Matrix Computations, 4th ed.,
        # Thm 5.3.1): ε·(κ + κ²·tan θ), κ of the (weighted, column-scaled) free columns and
        # sin θ = |r|/|y|, times a margin of 100, and at least 1e-11 (a held column moved to
        # the data leaves a difference of larger numbers: 4.6e-13 was seen with κ near 1)
        x = design[:, free] * np.sqrt(w)[:, None]
        kappa = np.linalg.cond(x / np.linalg.norm(x, axis=0)) if free else 1.0
        sine = np.sqrt(s) / np.linalg.norm(np.sqrt(w) * targets[r])
        bound = 100 * 2.2e-16 * (kappa + kappa**2 * sine / np.sqrt(1 - min(sine, 0.99) ** 2))
        bound = max(bound, 1e-11)
        assert coefficients[r, 0] == pytest.approx(c, abs=bound * np.abs(c).max())
        assert sse[r, 0] == pytest.approx(s, rel=1e-9, abs=1e-14)
    if weights is None and spec.denominator is not None:
        grid = np.array([t, 0.5])
        shared = gram.shared_sse(projection._varying(spec, independent, grid, prepared),
                                 prepared.prepared, value)  # fmt: skip
        assert shared[:, 0] == pytest.approx(sse[:, 0], rel=1e-8, abs=1e-14)


@pytest.mark.parametrize(("name", "model"), BUILT_IN)
def test_exact_jacobian_equals_central_differences(name, model):
    """projection.jacobian (the basis, and the complex step for B) against central differences
    of the model function itself, at B = 2 and at B = 9999 (C_M's valley)."""
    spec = resolve(name, model)
    rng = np.random.default_rng(7)
    for b in (2.0, 9999.0):
        values = {p: float(rng.normal()) for p in spec.parameters}
        if spec.denominator is not None:
            values[spec.denominator] = b
        exact = projection.jacobian(spec, {"alpha": ALPHA, "mach": MACH}, values)
        arguments = {"alpha": ALPHA, "mach": MACH}
        arguments = {k: arguments[k] for k in spec.independent}
        for j, p in enumerate(spec.parameters):
            h = 1e-5 * max(abs(values[p]), 1.0)
            up = spec.function(**arguments, **{**values, p: values[p] + h})
            down = spec.function(**arguments, **{**values, p: values[p] - h})
            central = np.broadcast_to((up - down) / (2 * h), ALPHA.shape)
            scale = np.abs(central).max() + 1e-300
            np.testing.assert_allclose(exact[:, j], central, rtol=1e-6, atol=1e-7 * scale)

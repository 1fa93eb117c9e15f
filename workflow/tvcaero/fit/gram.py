"""Linear least squares of many data sets at once whose designs share the columns that do not
depend on B: the speed device of :mod:`tvcaero.fit.projection`.

Every built-in candidate's design at a trial B has columns that depend on B (one: α over the
denominator) and columns that do not (α·|α| and α of Eq 6, the constant of Eq 4). The
least squares of data y on X = [V C] is that of y⊥ on V⊥, y⊥ and V⊥ the parts orthogonal to
the columns C (the projection theorem; Björck, *Numerical Methods for Least Squares Problems*,
SIAM, 1996, Sec. 1.1.2), and C's coefficients follow from the triangular system of C's QR
factors (Householder QR; Golub & Van Loan, *Matrix Computations*, 4th ed., 2013, Sec. 5.2).
So C is factored once per solve (once per data set where the weights differ), y⊥ is formed
once per data set, and each trial B costs the projection of its one varying column and a
division: orthogonal transformations throughout, as stable as the SVD they replace (the
least-squares bound ε·(κ + κ²·tan θ) of either, κ the condition number of the columns: about 1e5
at B = B_MAX, where the columns of Eq 6's A and D are nearly parallel; θ the angle between the
data and the columns' span).

Why not the pseudo-inverse of each n × k design, as before: a bootstrap's 600 data sets × 180
trial values of B each took an SVD of an n × k matrix, 42 of the fit's 56 s at 1,800 cases.

A column held at a value (a profile) is moved to the data (y − v·x_j) and gets the
coefficient 0. Weights w multiply the squared residuals: the data and the columns are scaled
by √w. The premise of this module, which ``tests/test_projection_speed.py`` checks: the
columns that do not depend on B are the same arrays for every trial (a basis function returns
them without the trial's dimensions).
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np


@dataclass(frozen=True)
class Group:
    """The data sets of a solve that hold the same column (`held`, counted varying columns
    first; −1: none): their indices (`rows`), their data (× √w) with a held constant column
    moved to them and projected off the other constant columns (`data`, rows × cases), those
    columns' orthonormal basis Q (cases × kc', or one per data set where weighted) and
    triangular factor R (1 or rows × kc' × kc'), and Qᵀy (rows × kc')."""

    held: int
    rows: np.ndarray
    data: np.ndarray
    basis: np.ndarray
    triangle: np.ndarray
    along: np.ndarray


@dataclass(frozen=True)
class Prepared:
    """The constant columns of a solve factored for its data sets (:func:`prepare`): one
    :class:`Group` per held column, the number of varying columns `kv` and of all columns `k`."""

    groups: tuple[Group, ...]
    kv: int
    k: int


def prepare(constant, targets, weights, position, value, kv: int) -> Prepared:
    """Factor the columns `constant` (kc × cases) for the data sets `targets` (data sets ×
    cases) with `weights` (data sets × cases, or None: all 1), per data set the column
    `position` (−1: none; counted after the `kv` varying columns) held at `value`: once per
    solve, whatever the trials. At most one column may vary with B (every built-in candidate's
    α over its denominator)."""
    if kv > 1:
        raise ValueError(f"{kv} columns depend on B; the projections here solve for at most one")
    n = targets.shape[1]
    groups = []
    for j in np.unique(position):
        at = np.flatnonzero(position == j)
        y = targets[at]
        if j >= kv:  # a held constant column: moved to the data
            y = y - value[at, None] * constant[j - kv]
        others = constant[[c for c in range(len(constant)) if c != j - kv]]
        if weights is None:
            scaled = others[None]
        else:
            root = np.sqrt(weights[at])
            y = y * root
            scaled = others[None, :, :] * root[:, None, :]  # data sets × kc' × cases
        if len(others):
            basis, triangle = np.linalg.qr(scaled.swapaxes(-1, -2))
        else:
            basis, triangle = np.zeros((len(scaled), n, 0)), np.zeros((len(scaled), 0, 0))
        every = np.broadcast_to(basis, (at.size, n, basis.shape[-1]))
        along = np.einsum("rn,rnc->rc", y, every)
        y = y - np.einsum("rc,rnc->rn", along, every)
        groups.append(Group(int(j), at, y, basis[0] if weights is None else basis, triangle, along))
    return Prepared(tuple(groups), kv, kv + len(constant))


def shared_sse(varying, prepared: Prepared, value):
    """The least-squares sums of squares of the data sets of `prepared` (weights all 1) on each
    design of columns `varying` (trials × kv × cases) and the constant ones, shared by every
    data set (data sets × trials); held columns at `value` (per data set). Per trial the
    varying columns are projected off the constant ones and factored (QR), and
    S = |y⊥|² − |Q_Vᵀy⊥|²."""
    trials, kv, n = varying.shape
    sse = np.empty((sum(g.rows.size for g in prepared.groups), trials))
    for group in prepared.groups:
        j, at, y, basis = group.held, group.rows, group.data, group.basis
        v = varying - (varying @ basis) @ basis.T
        total = np.broadcast_to(np.einsum("rn,rn->r", y, y)[:, None], (at.size, trials))
        if 0 <= j < kv:  # a held varying column: y − v·x_j(t), off the other varying columns
            x, v = v[:, j], np.delete(v, j, axis=1)
            total = total + value[at, None] * (
                value[at, None] * np.einsum("tn,tn->t", x, x) - 2.0 * (y @ x.T)
            )
        q = np.linalg.qr(v.swapaxes(-1, -2))[0] if v.shape[1] else np.zeros((trials, n, 0))
        projected = np.einsum("rn,tnv->rtv", y, q)
        if 0 <= j < kv:
            projected = projected - value[at, None, None] * np.einsum("tn,tnv->tv", x, q)
        sse[at] = total - np.einsum("rtv,rtv->rt", projected, projected)
    return np.maximum(sse, 0.0)


def solve_rows(varying, prepared: Prepared, weights, value):
    """The least squares of the data sets of `prepared` with `weights` (data sets × cases, or
    None: all 1) on designs of their own per data set and trial: the columns `varying` (data
    sets × trials × kv × cases) then the constant ones; held columns at `value` (per data
    set). The coefficients (data sets × trials × k, that order) and the sums of squares (data
    sets × trials)."""
    rows, trials, kv, n = varying.shape
    k = prepared.k
    coefficients = np.zeros((rows, trials, k))
    sse = np.empty((rows, trials))
    for group in prepared.groups:
        j, at = group.held, group.rows
        every = at.size == rows  # one group: no copies of its rows
        v = varying if every else varying[at]
        if weights is not None:
            v = v * np.sqrt(weights[at, None, None, :])
        along = _apply(v, group.basis)  # the varying columns' components along C's basis
        if along.shape[-1]:
            v = v - _expand(along, group.basis)
        data = np.broadcast_to(group.data[:, None, :], (at.size, trials, n))
        if 0 <= j < kv:  # a held varying column: moved to the data
            data = data - value[at, None, None] * v[:, :, j]
        free = [i for i in range(kv) if i != j]
        c_v = _solve_columns(v[:, :, free], data)
        r = data - np.einsum("rtvn,rtv->rtn", v[:, :, free], c_v)
        # C's coefficients: R·c_C = Qᵀ(y − V·c_V), in the scaled columns of C
        moved = np.zeros((at.size, trials, kv))
        moved[:, :, free] = c_v
        if 0 <= j < kv:
            moved[:, :, j] = value[at, None]
        right = group.along[:, None, :] - np.einsum("rtvc,rtv->rtc", along, moved)
        part = np.zeros((at.size, trials, k))
        part[:, :, free] = c_v
        part[:, :, kv + np.array([c for c in range(k - kv) if c != j - kv], int)] = _triangular(
            group.triangle[:, None], right
        )
        coefficients[at] = part
        sse[at] = np.einsum("rtn,rtn->rt", r, r)
    return coefficients, sse


def _apply(v, basis):
    """Qᵀ of each column of `v` (data sets × trials × kv × cases): data sets × trials × kv × kc."""
    if basis.ndim == 2:
        return v @ basis
    return np.einsum("rtvn,rnc->rtvc", v, basis)


def _expand(along, basis):
    """Q·`along` back in the cases (data sets × trials × kv × cases)."""
    if basis.ndim == 2:
        return along @ basis.T
    return np.einsum("rtvc,rnc->rtvn", along, basis)


def _solve_columns(columns, data):
    """The least-squares coefficients of `data` (… × cases) on `columns` (… × kv × cases, kv at
    most 1: :func:`prepare`): the projection ⟨x, y⟩/⟨x, x⟩ (0 for a zero column)."""
    if columns.shape[-2] == 0:
        return np.zeros((*data.shape[:-1], 0))
    x = columns[..., 0, :]
    norm = np.einsum("...n,...n->...", x, x)
    with np.errstate(invalid="ignore", divide="ignore"):
        return np.where(norm > 0, np.einsum("...n,...n->...", x, data) / norm, 0.0)[..., None]


def _triangular(triangle, right):
    """The solution of R·c = `right` (… × kc), R upper triangular (`triangle`, … × kc × kc,
    broadcast against `right`); 0 where a diagonal element is 0."""
    kc = right.shape[-1]
    if kc == 0:
        return right
    out = np.zeros_like(right)
    for i in range(kc - 1, -1, -1):  # back substitution
        rest = np.einsum("...c,...c->...", triangle[..., i, i + 1 :], out[..., i + 1 :])
        diagonal = triangle[..., i, i]
        with np.errstate(invalid="ignore", divide="ignore"):
            out[..., i] = np.where(diagonal != 0, (right[..., i] - rest) / diagonal, 0.0)
    return out

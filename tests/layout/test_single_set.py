"""The single-set fast paths of the refinement's evaluation give the general paths' bits.

The refinement evaluates one set of four at a time (thousands of times when it falls back to
Nelder–Mead), so each quantity has a path for one set on Python floats or small fused arrays:
``evaluate_quadruples_numpy`` with one quadruple, ``nesting_margins_one`` (behind
``choose_nesting``), and ``evaluate_quadruple`` / ``nesting_reactions`` / ``choose_releasable_
nesting`` written on Python floats. Every comparison here is exact (``==`` on the floats): the
fast paths perform the same IEEE operations in the same order as the vectorised ones.
"""

from __future__ import annotations

import numpy as np
import pytest

from kcdesign.errors import InputError
from kcdesign.layout._kernel import evaluate_quadruples_numpy
from kcdesign.layout.metric import evaluate_quadruple, nesting_reactions
from kcdesign.layout.release import (
    all_nesting_margins,
    choose_nesting,
    choose_releasable_nesting,
    nesting_margins_one,
)
from kcdesign.planar import lines_of_action
from kcdesign.tolerances import HULL_INTERIOR_TOL, ICR_MERGE_RTOL, PARALLEL_SIN

AXES = np.array([[0.0, -1.0], [1.0, 0.0], [0.0, 1.0], [-1.0, 0.0]])


def _random_sets(count: int, seed: int) -> list[tuple[np.ndarray, np.ndarray]]:
    """Lines of action of four contacts: random, axis-aligned (signed zeros, parallel pairs),
    on a square's edges (mid-face points: zero release rows), and repeated directions."""
    rng = np.random.default_rng(seed)
    out = []
    for t in range(count):
        kind = t % 4
        p = rng.uniform(-0.01, 0.01, (4, 2))
        if kind == 0:
            n = rng.normal(size=(4, 2))
        elif kind == 1:
            n = AXES[rng.integers(0, 4, 4)]
        elif kind == 2:
            n = AXES.copy()
            u = np.round(rng.uniform(-9, 9, 4)) * 1e-3  # whole mm: often 0, a mid-face point
            p = np.array([[u[0], -9e-3], [9e-3, u[1]], [u[2], 9e-3], [-9e-3, u[3]]])
        else:
            n = rng.normal(size=(4, 2))
            n[1] = n[0] * rng.choice([1.0, -1.0])  # a parallel pair
        out.append(lines_of_action(p, n))
    return out


@pytest.fixture(scope="module")
def sets():
    return _random_sets(1600, seed=13)


def test_kernel_single_quadruple_equals_the_vectorised_rows(sets):
    P = np.concatenate([p for p, _ in sets])
    F = np.concatenate([f for _, f in sets])
    px, py, fx, fy = P[:, 0], P[:, 1], F[:, 0], F[:, 1]
    wz = (px * fy - py * fx) / 0.012
    idx = np.arange(len(P)).reshape(-1, 4)
    rng = np.random.default_rng(3)  # and sets mixed across the candidates
    idx = np.concatenate([idx, np.array([rng.choice(len(P), 4, replace=False) for _ in idx])])
    args = (PARALLEL_SIN, HULL_INTERIOR_TOL)
    q, closed, eps = evaluate_quadruples_numpy(px, py, fx, fy, wz, idx, *args)
    assert 0.1 < closed.mean() < 0.9  # both verdicts
    assert (q == 0).any()  # and sets of parallel lines only
    for r in range(idx.shape[0]):
        one = evaluate_quadruples_numpy(px, py, fx, fy, wz, idx[r : r + 1], *args)
        assert [a.dtype for a in one] == [q.dtype, closed.dtype, eps.dtype]
        assert (one[0][0], one[1][0], one[2][0]) == (q[r], closed[r], eps[r]), r


def test_kernel_single_quadruple_propagates_nan_as_the_arrays_do():
    px, py = np.array([0.0, 1.0, 1.0, np.nan]), np.array([0.0, 0.0, 1.0, 1.0])
    fx, fy = np.array([0.0, -1.0, 0.0, 1.0]), np.array([1.0, 0.0, -1.0, 0.0])
    wz = px * fy - py * fx
    one = evaluate_quadruples_numpy(px, py, fx, fy, wz, np.arange(4)[None], 0.01, 1e-12)
    two = evaluate_quadruples_numpy(px, py, fx, fy, wz, np.tile(np.arange(4), (2, 1)), 0.01, 1e-12)
    np.testing.assert_array_equal(np.concatenate(one), np.concatenate([a[:1] for a in two]))
    assert np.isnan(one[0][0])
    assert not one[1][0]


@pytest.mark.parametrize("zero_rows", ["block", "ignore"])
def test_nesting_margins_one_equals_all_nesting_margins(sets, zero_rows):
    P = np.array([p for p, _ in sets])
    F = np.array([f for _, f in sets])
    general = all_nesting_margins(P, F, zero_rows=zero_rows)
    fast = np.array([nesting_margins_one(p, f, zero_rows=zero_rows) for p, f in sets])
    assert (general > 0.06).any()  # releasable choices
    assert (general < 0).any()  # and not
    if zero_rows == "block":  # and choices blocked by a zero row (a mid-face contact)
        assert (general == -1).any()
    np.testing.assert_array_equal(fast, general)


def _reference_metric(p, f, L):
    """evaluate_quadruple as it was written on arrays (np.delete, np.cross, norms and dots as
    sequential reductions): the operations the scalar form repeats."""
    scale = max(float(np.max(np.abs(p))), 1e-300)
    icrs = []
    for i in range(4):
        for j in range(i + 1, 4):
            cross = f[i, 0] * f[j, 1] - f[i, 1] * f[j, 0]
            if abs(cross) < PARALLEL_SIN:
                continue
            d = p[j] - p[i]
            c = p[i] + (d[0] * f[j, 1] - d[1] * f[j, 0]) / cross * f[i]
            if all(np.sqrt(np.add.reduce((c - e) ** 2)) > ICR_MERGE_RTOL * scale for e in icrs):
                icrs.append(c)
    r = p[None] - np.array(icrs).reshape(-1, 1, 2)
    moments = np.zeros(len(icrs))
    for k in range(4):
        moments = moments + np.abs(r[:, k, 0] * f[k, 1] - r[:, k, 1] * f[k, 0])
    w = np.column_stack([f, (p[:, 0] * f[:, 1] - p[:, 1] * f[:, 0]) / L])
    signed = np.array([(-1) ** i * np.linalg.det(np.delete(w, i, axis=0)) for i in range(4)])
    facets = []
    for i in range(4):
        a, b, c = np.delete(w, i, axis=0)
        area = np.sqrt(np.add.reduce(np.cross(b - a, c - a) ** 2))
        facets.append(0.0 if area == 0 else abs(np.add.reduce(a * np.cross(b, c))) / area)
    return np.array(icrs).reshape(-1, 2), moments, signed, min(facets)


def test_evaluate_quadruple_equals_its_array_form(sets):
    closed = 0
    for p, f in sets[:800]:
        m = evaluate_quadruple(p, f, torque_length_m=0.012)
        icrs, moments, signed, eps = _reference_metric(p, f, 0.012)
        np.testing.assert_array_equal(m.icrs_m, icrs)
        np.testing.assert_array_equal(m.moments_m, moments)
        assert m.min_restoring_moment_m == (moments.min() if moments.size else 0.0)
        total = signed.sum()
        np.testing.assert_array_equal(m.barycentric, signed / total if total else np.zeros(4))
        is_closed = bool(np.all(signed > 0) or np.all(signed < 0)) and eps > HULL_INTERIOR_TOL
        assert (m.force_closed, m.epsilon) == (is_closed, eps if is_closed else 0.0)
        closed += is_closed
    assert 100 < closed < 700


def test_evaluate_quadruple_has_the_array_forms_bits_at_every_scale_and_both_lengths():
    """Random sets over three decades of size, every third on a grid with axis-aligned
    normals (parallel pairs, shared ICRs), at L_ref 1 mm and 1 m: the reference's bits."""
    rng = np.random.default_rng(7)
    closed_seen = 0
    for k in range(600):
        p = rng.normal(size=(4, 2)) * 10 ** rng.uniform(-3, 0)
        if k % 3 == 0:
            ang = rng.integers(0, 4, 4) * np.pi / 2
            p = np.round(p, 3)
        else:
            ang = rng.uniform(0, 2 * np.pi, 4)
        f = np.column_stack([np.cos(ang), np.sin(ang)])
        L = (1e-3, 1.0)[k % 2]
        got = evaluate_quadruple(p, f, torque_length_m=L)
        icrs, moments, signed, eps = _reference_metric(p, f, L)
        closed = bool((np.all(signed > 0) or np.all(signed < 0)) and eps > HULL_INTERIOR_TOL)
        bary = signed / signed.sum() if signed.sum() != 0.0 else np.zeros(4)
        assert np.array_equal(got.icrs_m, icrs)
        assert np.array_equal(got.moments_m, moments)
        assert got.min_restoring_moment_m == (float(moments.min()) if moments.size else 0.0)
        assert np.array_equal(got.barycentric, bary)
        assert got.force_closed is closed
        assert got.epsilon == (eps if closed else 0.0)
        closed_seen += closed
    assert 50 < closed_seen < 550  # both branches are exercised


@pytest.mark.parametrize("length", [0.0, -1e-3, float("nan")])
def test_evaluate_quadruple_refuses_a_torque_length_that_is_not_positive(length):
    p = np.array([[-0.9, -1.0], [-1.0, -0.9], [0.9, 1.0], [1.0, 0.9]])
    f = np.array([[0.0, 1.0], [1.0, 0.0], [0.0, -1.0], [-1.0, 0.0]])
    with pytest.raises(InputError, match="torque_length_m must be positive") as err:
        evaluate_quadruple(p, f, torque_length_m=length)
    assert err.value.parameter == "torque_length_m"


def test_choose_nesting_equals_the_general_rule(sets):
    class Options:
        nesting_force_n = 2.5
        min_release_margin = 0.06

    met = 0
    for p, f in sets:
        m = evaluate_quadruple(p, f, torque_length_m=0.012)
        if not m.force_closed:
            continue
        beta = m.barycentric
        nest = nesting_reactions(beta, 2.5, p)
        largest = 2.5 * beta.max() / beta  # S14 on arrays
        assert np.array_equal(nest.candidates, largest)
        np.testing.assert_array_equal(nest.forces_n, 2.5 * beta / beta[nest.nesting_position])
        margins = all_nesting_margins(p[None], f[None])[0]
        j = choose_releasable_nesting(nest.nesting_position, margins, largest, 0.06)
        ok = margins > 0.06
        expect = nest.nesting_position if ok[nest.nesting_position] else None
        if expect is None and ok.any():
            expect = int(np.argmin(np.where(ok, largest, np.inf)))
        assert j == expect
        choice = choose_nesting(beta, p, f, Options)
        k = nest.nesting_position if j is None else j
        assert (choice.nesting_position, choice.margin) == (k, margins[k])
        assert choice.releasable == (j is not None)
        met += j is not None and j != nest.nesting_position
    assert met > 0  # some sets nest on another contact than S14's to release

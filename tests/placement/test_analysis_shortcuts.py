"""The placement analysis's shortcuts give the plain computation's numbers, bit for bit.

Each shortcut of :mod:`kcdesign.placement.analysis` (one partition for a quantile, the count of
opening intervals from the need-th event up, the clearances on shared rotations, the memo of
the adopted offsets) is held here against the plain form it replaces.
"""

from __future__ import annotations

import math

import numpy as np
import pytest

from kcdesign.placement import analyse_placement, analysis, thesis_appendix_g_layout
from kcdesign.placement.clearance import release_translation, signed_clearances

BOTTOM = np.array(
    [[8e-3 * math.cos(a), 8e-3 * math.sin(a), 0.0] for a in np.radians([90, 210, 330])]
)


@pytest.mark.parametrize("count", [1000, 1001, 25_000])
@pytest.mark.parametrize("q", [0.997, 0.003, 0.5, 0.9])
def test_quantile_is_numpys_order_statistic(count, q):
    rng = np.random.default_rng(count)
    x = rng.standard_normal((4, count))
    x[1] = np.round(x[1], 1)  # ties
    for method in ("higher", "lower"):
        expected = np.quantile(x, q, axis=-1, method=method)
        assert np.array_equal(analysis._quantile(x, q, method=method), expected)


def _first_offset_sorted(lo, hi, need, max_offset):
    """The plain form: every end sorted, every candidate counted."""
    lo_s, hi_s = np.sort(lo), np.sort(hi)
    cand = np.concatenate([[0.0], lo_s[(lo_s > 0.0) & (lo_s <= max_offset)]])
    count = np.searchsorted(lo_s, cand, side="right") - np.searchsorted(hi_s, cand, side="right")
    hit = np.nonzero(count >= need)[0]
    return None if hit.size == 0 else float(cand[hit[0]])


@pytest.mark.parametrize("seed", range(6))
def test_first_offset_counts_as_the_sorted_ends_do(seed):
    rng = np.random.default_rng(seed)
    n = 5000
    lo = rng.normal(20e-6, 15e-6, n)
    lo[rng.random(n) < 0.1] = -np.inf  # open from the start
    lo[:50] = np.round(lo[:50], 6)  # ties between events
    hi = lo + rng.exponential(200e-6, n)
    hi[rng.random(n) < 0.5] = np.inf
    for need in (1, 2500, 4950, 4985, 5000):
        for max_offset in (1e-3, 40e-6, 1e-9):
            expected = _first_offset_sorted(lo, hi, need, max_offset)
            assert analysis._first_offset_reaching(lo, hi, need, max_offset) == expected


def test_sample_clearances_are_signed_clearances():
    pts, nrm, j = thesis_appendix_g_layout()
    lay = analysis._validate(pts, nrm, j, None)
    errors = analysis._sample_errors(5000, 10e-6, math.radians(0.007), 3)
    dm, tm = 80e-6, math.radians(0.3)
    rotation = errors.rotation(tm)
    d = analysis._sample_clearances(lay, errors, dm, rotation, None)
    t = release_translation(dm, lay.n[lay.nest], errors.xy)
    assert np.array_equal(d.T, signed_clearances(lay.p, lay.n, t, tm + errors.eth))


def test_an_adopted_offset_is_served_from_the_memo_as_computed():
    """A run that adopts the best offsets asks for the smallest δ_m at the adopted θ_m again:
    from the memo it is the value a fresh analysis computes; another θ_m is computed anew."""
    pts, nrm, j = thesis_appendix_g_layout()
    kw = {"samples": 5000, "bottom_points_m": BOTTOM}
    analysis._SEARCH_MEMO.clear()
    first = analyse_placement(pts, nrm, j, **kw)
    assert first.best_offset_rad is not None
    adopted = {"offset_m": first.best_offset_m, "offset_rad": first.best_offset_rad}
    again = analyse_placement(pts, nrm, j, **adopted, **kw)  # the memo's min_offset_m
    analysis._SEARCH_MEMO.clear()
    fresh = analyse_placement(pts, nrm, j, **adopted, **kw)
    assert repr(again.to_dict()) == repr(fresh.to_dict())
    assert again.min_offset_m is not None
    assert again.min_offset_m < first.best_offset_m  # the infimum, not the adoptable offset
    assert again.meets_target
    # a θ_m one step off the adopted one is not served from the memo
    nudged = {**adopted, "offset_rad": math.nextafter(first.best_offset_rad, 1.0)}
    off = analyse_placement(pts, nrm, j, **nudged, **kw)
    expected = analysis._min_offset(
        analysis._validate(pts, nrm, j, BOTTOM),
        analysis._sample_errors(5000, off.sigma_xy_m, off.sigma_theta_rad, off.seed),
        nudged["offset_rad"],
        math.ceil(0.997 * 5000),
    )
    assert off.min_offset_m == expected


def test_blocks_of_the_sample_give_the_whole_samples_numbers(monkeypatch):
    """The full-sample passes run block by block; the blocks' numbers are the one pass's."""
    pts, nrm, j = thesis_appendix_g_layout()
    kw = {"samples": 5000, "bottom_points_m": BOTTOM, "offset_m": 60e-6}
    analysis._SEARCH_MEMO.clear()
    whole = analyse_placement(pts, nrm, j, **kw)  # 5000 < BLOCK_SAMPLES: one block
    analysis._SEARCH_MEMO.clear()
    monkeypatch.setattr(analysis, "BLOCK_SAMPLES", 1300)  # four blocks, the last one short
    blocks = analyse_placement(pts, nrm, j, **kw)
    analysis._SEARCH_MEMO.clear()
    assert repr(blocks.to_dict()) == repr(whole.to_dict())
    assert np.array_equal(blocks.clearance_samples_m, whole.clearance_samples_m)
    assert whole.min_offset_m is not None
    assert whole.best_offset_m is not None


def _plain_search(lay, errors, need, q, theta_lim):
    """The offset search evaluating every grid point afresh (the form the θ_m memo replaces):
    (θ_m, the θ_m evaluated in order)."""
    asked = []

    def stroke_at(theta):
        asked.append(float(theta))
        rotation = errors.rotation(theta)
        rp = analysis._rotated(lay.p, *rotation)
        delta = analysis._min_offset(lay, errors, theta, need, rotation=rotation, rotated_points=rp)
        if delta is None:
            return math.inf
        side, _, bot = analysis._strokes(
            lay, errors, delta, theta, rotation=rotation, rotated_points=rp
        )
        return analysis._largest_stroke(side, bot, q)

    def search(limit):
        best = (math.inf, None)
        grid = np.linspace(-limit, limit, analysis.SEARCH_ANGLES)
        for theta in grid:
            s = stroke_at(theta)
            if s < best[0]:
                best = (s, float(theta))
        if best[1] is None:
            return None
        step = grid[1] - grid[0]
        for theta in np.linspace(best[1] - step, best[1] + step, analysis.REFINE_ANGLES):
            s = stroke_at(theta)
            if s < best[0]:
                best = (s, float(theta))
        return best[1]

    theta = search(theta_lim)
    while theta is None and theta_lim < analysis.MAX_OFFSET_FRACTION:
        theta_lim = min(4.0 * theta_lim, analysis.MAX_OFFSET_FRACTION)
        theta = search(theta_lim)
    return theta, asked


@pytest.mark.parametrize("narrow", [False, True])
def test_the_offset_search_evaluates_a_repeated_theta_once_with_the_same_answer(
    monkeypatch, narrow
):
    """A refinement (or widened) grid point that falls on an evaluated θ_m bit for bit is
    served from the search's memo: the θ_m found is the plain search's, each θ_m is evaluated
    once, and every other one is evaluated as before. ``narrow``: a ±θ_lim too small to
    release, so the grid is widened (the widened grids share the memo)."""
    pts, nrm, j = thesis_appendix_g_layout()
    lay = analysis._validate(pts, nrm, j, BOTTOM)
    opts = analysis.PlacementOptions(samples=5000).checked()
    errors = analysis._sample_errors(5000, opts.sigma_xy_m, opts.sigma_theta_rad, opts.seed)
    need, q = math.ceil(0.997 * 5000), 0.997
    limit = analysis._search_limit(lay, opts)
    if narrow:
        limit = 1e-5 * limit
    want, asked = _plain_search(lay, errors, need, q, limit)
    assert want is not None
    assert len(set(asked)) < len(asked)  # the plain search repeats some θ_m
    evaluated = []
    rotation = analysis._Errors.rotation

    def counted(self, offset_rad):
        evaluated.append(float(offset_rad))
        return rotation(self, offset_rad)

    monkeypatch.setattr(analysis._Errors, "rotation", counted)
    got = analysis._widening_search(lay, errors, need, q, limit)
    assert got == want
    assert evaluated == list(dict.fromkeys(asked))  # each once, in the plain search's order

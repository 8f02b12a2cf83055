"""The least-sensitive search's shortcuts (issue 13) give what the forms they replace gave, bit
for bit: the triples, the scores read one at a time, the shortlist (reactions of the regular
triples only, compared as −λ < −m), and the pick's memos of ε, Q and room per quadruple and of
the part check per candidate row."""

from __future__ import annotations

import itertools

import numpy as np
import pytest
import trimesh

from kcdesign.accuracy import layout as al
from kcdesign.accuracy.constraint import constraint_matrix
from kcdesign.accuracy.thermal import thermal_shifts
from kcdesign.layout.room import IndenterBody, check_room, cuts_part

BOTTOM = np.array([[0.012, 0.0, 0.0], [-0.012, 0.010, 0.0], [-0.012, -0.010, 0.0]])


def _outline(rng, n, flipped=0.0, tilt=0.05):
    """n side candidates on the faces of a 40 × 30 mm block, jittered, their outward normals
    tilted by about ``tilt`` rad (0: parallel on a face, so some triples are singular); a
    fraction ``flipped`` of them with the normal into the block (their indenter cuts it)."""
    side = rng.integers(0, 4, n)
    t = rng.uniform(-0.9, 0.9, n)
    half = np.array([0.020, 0.015])
    pts, nrm = np.zeros((n, 3)), np.zeros((n, 3))
    for k, (s, u) in enumerate(zip(side, t, strict=True)):
        axis, sign = divmod(int(s), 2)
        sign = 1.0 if sign else -1.0
        pts[k, axis] = sign * half[axis]
        pts[k, 1 - axis] = u * half[1 - axis]
        nrm[k, axis] = sign
    nrm[:, :2] += rng.normal(scale=tilt, size=(n, 2))
    nrm /= np.linalg.norm(nrm, axis=1)[:, None]
    nrm[rng.uniform(size=n) < flipped] *= -1.0
    return pts, nrm


def _score_rigid_as_it_was(g_side, heat_side, g_bot, heat_bot, scoring, length):
    """_score_rigid before its scores were computed on demand: all three, every time."""
    a_mat, c_mat = g_side[..., :3], g_side[..., 3:]
    a_inv, ok = al._inverse3(a_mat, np.array([1.0, 1.0, 1.0 / length]))
    bb_inv = np.linalg.inv(g_bot[:, 3:])
    size_u1 = -0.5 * a_inv.sum(axis=2)
    u2 = bb_inv @ heat_bot
    heat_u1 = (a_inv @ (heat_side - c_mat @ u2)[..., None])[..., 0]
    pt = np.asarray(scoring.point_m, dtype=float).reshape(3)
    p1 = np.array([[1.0, 0.0, -pt[1]], [0.0, 1.0, pt[0]]])
    p2 = np.array([[0.0, 0.0, pt[2]], [0.0, -pt[2], 0.0]])
    m1 = p1 @ a_inv
    m2 = -(m1 @ c_mat) @ bb_inv + p2 @ bb_inv
    sd = scoring.position_sd_m * np.sqrt((m1**2).sum(axis=(1, 2)) + (m2**2).sum(axis=(1, 2)))
    nan = np.where(ok, 1.0, np.nan)
    return al.LayoutScores(
        np.abs(size_u1[:, 2]) * nan,
        heat_u1[:, 2] * scoring.cte_mismatch_per_k * nan,
        sd * nan,
        ok,
        a_inv,  # carried in the reactions slot
    )


def _shortlist_as_it_was(cp, cn, b, scoring, objective):
    """_shortlist before the shortcuts: itertools triples, every score, λ of every triple."""
    bn = np.tile([0.0, 0.0, -1.0], (3, 1))
    n_c = len(cp)
    rows = constraint_matrix(cp, cn)[:, al._PERM]
    heat = thermal_shifts(cp, cn, 1.0)
    g_bot = constraint_matrix(b, bn)[:, al._PERM]
    heat_bot = thermal_shifts(b, bn, 1.0)
    length = max(float(np.abs(cp).max()), 1e-300)
    triples = np.array(list(itertools.combinations(range(n_c), 3)), dtype=np.int64)
    keep_obj, keep_t, keep_j = [], [], []
    nestable = 0
    step = max(1, al.CHUNK * 4 // n_c)
    for start in range(0, len(triples), step):
        t = triples[start : start + step]
        core = _score_rigid_as_it_was(rows[t], heat[t], g_bot, heat_bot, scoring, length)
        obj = core.objective(objective)
        lam = -(rows[None, :, :3] @ core.reactions)
        can = (core.nests & np.isfinite(obj))[:, None] & np.all(
            lam > al.MIN_REACTION_FRACTION, axis=2
        )
        can[np.arange(len(t))[:, None], t] = False
        ti, jj = np.nonzero(can)
        nestable += len(ti)
        keep_obj.append(obj[ti])
        keep_t.append(t[ti])
        keep_j.append(jj)
        if sum(len(k) for k in keep_obj) > 4 * al.SHORTLIST:
            o = np.concatenate(keep_obj)
            order = np.argsort(o, kind="stable")[: al.SHORTLIST]
            keep_obj = [o[order]]
            keep_t = [np.concatenate(keep_t)[order]]
            keep_j = [np.concatenate(keep_j)[order]]
    o = np.concatenate(keep_obj)
    order = np.argsort(o, kind="stable")[: al.SHORTLIST]
    return al._Shortlist(
        np.concatenate(keep_t)[order],
        np.concatenate(keep_j)[order],
        o[order],
        len(triples) * (n_c - 3),
        nestable,
    )


@pytest.mark.parametrize("n", [4, 5, 9, 23, 40])
def test_triples_are_itertools_combinations_in_order(n):
    want = np.array(list(itertools.combinations(range(n), 3)), dtype=np.int64)
    got = al._triples(n)
    assert got.dtype == want.dtype
    assert np.array_equal(got, want)


def _scoring(rng):
    return al.LayoutScoring(
        point_m=rng.uniform(-0.01, 0.01, 3), position_sd_m=0.7e-6, cte_mismatch_per_k=4e-6
    )


def test_scores_on_demand_are_the_scores_computed_at_once():
    rng = np.random.default_rng(11)
    cp, cn = _outline(rng, 18, tilt=0.0)
    cn[:3, :2] += rng.normal(scale=0.05, size=(3, 2))  # and some tilted ones
    rows = constraint_matrix(cp, cn)[:, al._PERM]
    heat = thermal_shifts(cp, cn, 1.0)
    bn = np.tile([0.0, 0.0, -1.0], (3, 1))
    g_bot, heat_bot = constraint_matrix(BOTTOM, bn)[:, al._PERM], thermal_shifts(BOTTOM, bn, 1.0)
    t = al._triples(18)
    scoring = _scoring(rng)
    args = (rows[t], heat[t], g_bot, heat_bot, scoring, 0.02)
    want = _score_rigid_as_it_was(*args)
    assert not want.nests.all()
    assert want.nests.any()
    for name in al.OBJECTIVES:  # each read first on a fresh object, then all of them
        assert np.array_equal(
            al._objective(al._score_rigid(*args), name), want.objective(name), equal_nan=True
        )
    got = al._score_rigid(*args)
    assert np.array_equal(got.a_inv, want.reactions)
    assert np.array_equal(got.ok, want.nests)
    for name in ("rotation_per_size_error", "rotation_per_kelvin", "point_sd_m"):
        assert np.array_equal(getattr(got, name), getattr(want, name), equal_nan=True)


@pytest.mark.parametrize("objective", al.OBJECTIVES)
@pytest.mark.parametrize(
    ("seed", "n", "chunk", "shortlist", "tilt"),
    [(1, 14, None, None, 0.05), (2, 21, 40, 25, 0.05), (4, 22, 60, 30, 0.0)],
)
def test_the_shortlist_is_the_one_scoring_every_triple_gave(
    monkeypatch, objective, seed, n, chunk, shortlist, tilt
):
    """Also in small chunks with a short list, where the list is trimmed many times and later
    sets are compared with its worst; with untilted normals, with many ties at that worst."""
    if chunk is not None:
        monkeypatch.setattr(al, "CHUNK", chunk)
        monkeypatch.setattr(al, "SHORTLIST", shortlist)
    rng = np.random.default_rng(seed)
    cp, cn = _outline(rng, n, tilt=tilt)
    scoring = _scoring(rng)
    want = _shortlist_as_it_was(cp, cn, BOTTOM, scoring, objective)
    got = al._shortlist(cp, cn, BOTTOM, scoring, objective)
    assert want.nestable >= len(want.objective) > 0
    if shortlist is not None:
        assert want.nestable > 4 * shortlist  # trimmed
    assert (got.tried, got.nestable) == (want.tried, want.nestable)
    for name in ("triples", "nesting", "objective"):
        a, b = getattr(got, name), getattr(want, name)
        assert a.dtype == b.dtype
        assert np.array_equal(a, b)


def _pick_as_it_was(short, search):
    """_pick before its memos: ε and Q from each set's own lines of action, room from each
    set's own check_room and cuts_part."""
    rejected_margin = rejected_room = cut = 0
    o = short.objective
    tie_abs = al.SENSITIVITY_TIE_RTOL * float(np.max(np.abs(o)))
    best_set, best_obj, best_q, ties = None, np.inf, -np.inf, 0
    for k in range(len(o)):
        if best_set is not None and (
            o[k] > best_obj * (1 + al.SENSITIVITY_TIE_RTOL) + tie_abs or ties >= al.MAX_TIES
        ):
            break
        local = sorted([int(x) for x in short.triples[k]] + [int(short.nesting[k])])
        pos = local.index(int(short.nesting[k]))
        idx = tuple(int(search.rows_kept[i]) for i in local)
        met = al._metric(
            search.points_m[list(idx)], search.normals[list(idx)], search.scoring.torque_length_m
        )
        if not float(met.epsilon) > search.margin:
            rejected_margin += 1
            continue
        if not check_room(search.points_m, search.normals, idx, search.body).ok:
            rejected_room += 1
            continue
        rows = list(idx)
        if cuts_part(search.points_m[rows], search.normals[rows], search.body, search.mesh).any():
            rejected_room += 1
            cut += 1
            continue
        ties += 1
        q = float(met.min_restoring_moment_m)
        if best_set is None:
            best_set, best_obj, best_q = (idx, pos), o[k], q
        elif q > best_q:
            best_set, best_q = (idx, pos), q
    return best_set, rejected_margin, rejected_room, cut


@pytest.mark.parametrize(("seed", "margin"), [(1, 0.01), (3, 0.1)])
def test_the_pick_with_its_memos_is_the_pick_checking_each_set(seed, margin):
    """On a block mesh, with some normals into the block (those candidates cut the part)."""
    rng = np.random.default_rng(seed)
    cp, cn = _outline(rng, 18, flipped=0.25)
    mesh = trimesh.creation.box((0.040, 0.030, 0.020))
    body = IndenterBody(tip_radius_m=0.002, pin_diameter_m=0.002, pin_length_m=0.01)
    rows = al._thinned_rows(len(cp))
    scoring = al.LayoutScoring()
    short = al._shortlist(cp[rows], cn[rows], BOTTOM, scoring, "rotation_per_size_error")
    search = al._Search(cp, cn, rows, BOTTOM, scoring, margin, body, mesh)
    best_set, want_margin, want_room, cut = _pick_as_it_was(short, search)
    assert best_set is not None
    assert want_room > cut > 0
    got = al._pick(short, search)
    assert (got.rejected_margin, got.rejected_room) == (want_margin, want_room)
    idx, pos = best_set
    want = al.layout_accuracy(
        cp[list(idx)], cn[list(idx)], pos, BOTTOM, indices=idx, scoring=scoring
    )
    assert got.best.to_dict() == want.to_dict()


def test_the_metric_memo_falls_back_to_each_set_for_a_row_with_no_inplane_normal():
    """A vertical normal among the rows: the memo's lines are not taken, each set's own call
    gives ε and Q (and refuses the set that holds that row, as before)."""
    rng = np.random.default_rng(9)
    cp, cn = _outline(rng, 8)
    cn[7] = [0.0, 0.0, 1.0]
    search = al._Search(cp, cn, np.arange(8), BOTTOM, al.LayoutScoring(), 0.01, None, None)
    memo = al._MetricMemo(search, range(8))
    assert memo.lines is None
    met = al._metric(cp[[0, 1, 2, 3]], cn[[0, 1, 2, 3]], 1e-3)
    assert memo((0, 1, 2, 3)) == (float(met.epsilon), float(met.min_restoring_moment_m))
    with pytest.raises(al.InputError, match="no in-plane component"):
        memo((0, 1, 2, 7))
    good = al._MetricMemo(search, range(7))
    assert good.lines is not None
    assert good((0, 1, 2, 3)) == memo((0, 1, 2, 3))


def test_the_adjugate_rows_are_np_cross_bit_for_bit():
    """_inverse3's cross products written out, on random, scaled, signed-zero and degenerate
    rows."""
    rng = np.random.default_rng(2)
    u = rng.normal(size=(500, 3)) * 10.0 ** rng.uniform(-4, 3, (500, 1))
    v = rng.normal(size=(500, 3)) * 10.0 ** rng.uniform(-4, 3, (500, 1))
    u[:50, 1] = -0.0
    v[50:100] = u[50:100] * 3.0  # parallel: zero to round-off
    v[100:110] = u[100:110]  # equal: exactly zero
    out = np.empty((500, 3))
    al._cross(u, v, out)
    assert np.array_equal(out, np.cross(u, v))
    assert np.array_equal(np.signbit(out), np.signbit(np.cross(u, v)))
    a = rng.normal(size=(300, 3, 3))
    a[:20, 2] = a[:20, 0] + a[:20, 1]  # singular
    c0, c1, c2 = a[..., 0], a[..., 1], a[..., 2]
    adj = np.stack([np.cross(c1, c2), np.cross(c2, c0), np.cross(c0, c1)], axis=-2)
    det = (c0 * adj[:, 0]).sum(axis=1)
    inv, ok = al._inverse3(a, np.array([1.0, 1.0, 50.0]))
    assert not ok[:20].any()
    assert ok[20:].all()
    safe = np.where(ok, det, 1.0)
    assert np.array_equal(inv[ok], (adj / safe[:, None, None])[ok])

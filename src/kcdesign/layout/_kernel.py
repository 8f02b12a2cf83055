"""Compiled kernels of the layout search (numba), and the numpy fallback.

Everything here works on flat float64 arrays of the candidates in metres: points (px, py), unit
in-plane forces (fx, fy) and the torque row of the wrench wz = τ_z / L_ref. The search and its
proof of exactness are described in :func:`search_pairs`; :mod:`kcdesign.layout.search` drives it
(chunks, threads, progress, a cooperative stop) and merges the per-chunk results.

State shared between the driver and the kernel (mutated in place):

* ``top_q, top_e (C,)``, ``top_idx (C, 4)``: the best feasible sets found so far (any order);
* ``fr_q, fr_e (F,)``, ``fr_idx (F, 4)``: the Pareto front of (Q, ε) over force-closed sets,
  sorted by Q ascending (so ε descending);
* ``fr_r (F,)``: the rotation per size error of each front point (×L_ref, see
  :func:`_rotation`), kept when the rotation axis is on (``rot_on``);
* ``ex_q, ex_e, ex_r (X,)``, ``ex_idx (X, 4)``: with the rotation axis on, the points of the
  three-axis front that the (Q, ε) front dominates: force-closed sets with Q ≥ the rotation
  floor that no set beats in Q, ε *and* rotation (see :func:`search_pairs`);
* ``meta = [top_n, fr_n, front_overflow, pairs_done, ex_n]``;
* ``counts``: see the ``C_*`` indices below;
* ``stop (1,) int64``: the cooperative stop flag. The driver's thread sets it (Ctrl-C, SIGTERM,
  a time limit); the kernel polls it before each pair and returns, so no signal ever has to
  reach a thread inside compiled code (:mod:`kcdesign.interrupt`).
"""

from __future__ import annotations

import math
import warnings

import numpy as np

try:  # numba is a core dependency, but the search must still run (slower) without it
    from numba import njit as _numba_njit

    HAVE_NUMBA = True
except ImportError:  # pragma: no cover - exercised by the fallback test through a flag
    HAVE_NUMBA = False
    _numba_njit = None


class NoCacheWarning(RuntimeWarning):
    """numba found no writable cache folder: the kernels are compiled afresh in every process."""


#: Whether the compiled kernels are cached on disk (False after the fallback below).
CACHING = HAVE_NUMBA


def njit(*args, cache: bool = False, **kwargs):
    """numba's ``njit``, falling back to no caching where no cache folder is writable.

    numba caches beside the source (``__pycache__``) or in the user's cache folder
    (``$XDG_CACHE_HOME``, ``~/.cache``, or ``NUMBA_CACHE_DIR``); with a read-only install and
    no writable home (a service account, a container) it raises "no locator available" when
    the function is decorated, i.e. on import. Then the kernels are compiled without a cache
    (1–3 s more per process) and one :class:`NoCacheWarning` says so. Without numba the
    function runs as plain Python.
    """
    global CACHING
    if not HAVE_NUMBA:
        if args and callable(args[0]):
            return args[0]
        return lambda fn: fn

    def decorate(fn):
        global CACHING
        if cache and CACHING:
            try:
                return _numba_njit(cache=True, **kwargs)(fn)
            except RuntimeError as exc:
                if "no locator available" not in str(exc):
                    raise
                CACHING = False
                warnings.warn(
                    "numba finds no writable cache folder (read-only install, no writable "
                    "home); the layout kernels are compiled in every run (a few seconds "
                    "more). Set NUMBA_CACHE_DIR to a writable folder to cache them.",
                    NoCacheWarning,
                    stacklevel=3,
                )
        return _numba_njit(cache=False, **kwargs)(fn)

    if args and callable(args[0]):
        return decorate(args[0])
    return decorate


# Indices of the rejection counters (int64 array).
C_COMPUTED = 0  # 4-subsets whose full metric was computed
C_NOT_FORCE_CLOSED = 1  # ... and found not force closed (or proven so by a degenerate facet)
C_EPS_LOW = 2  # force closed but ε ≤ margin
C_MIN_DISTANCE = 3  # two contacts closer than the minimum distance
C_ROOM = 4  # two indenter bodies intersect
C_BOUND = 5  # proven unable to enter the top list or the Pareto front
C_EPS_BOUND = 6  # proven: a facet within the margin, and dominated on the front
C_FEASIBLE = 7  # feasible sets met (computed and ε > margin)
N_COUNTS = 8


@njit(cache=True, nogil=True, inline="always")
def _det_and_area(ax, ay, az, bx, by, bz, cx, cy, cz):
    """det[a, b, c] and |(b − a) × (c − a)| for three wrenches (the facet through them)."""
    det = ax * (by * cz - bz * cy) - ay * (bx * cz - bz * cx) + az * (bx * cy - by * cx)
    ux, uy, uz = bx - ax, by - ay, bz - az
    vx, vy, vz = cx - ax, cy - ay, cz - az
    nx = uy * vz - uz * vy
    ny = uz * vx - ux * vz
    nz = ux * vy - uy * vx
    return det, math.sqrt(nx * nx + ny * ny + nz * nz)


@njit(cache=True, nogil=True, inline="always")
def _area(ax, ay, az, bx, by, bz, cx, cy, cz):
    """|(b − a) × (c − a)|, twice the area of the facet through three wrenches (≥ tiny)."""
    ux, uy, uz = bx - ax, by - ay, bz - az
    vx, vy, vz = cx - ax, cy - ay, cz - az
    nx = uy * vz - uz * vy
    ny = uz * vx - ux * vz
    nz = ux * vy - uy * vx
    return max(math.sqrt(nx * nx + ny * ny + nz * nz), 1e-300)


@njit(cache=True, nogil=True)
def _best(top_q, top_n):
    """Largest Q in the top list (−∞ when empty)."""
    best = -np.inf
    for i in range(top_n):
        best = max(best, top_q[i])
    return best


@njit(cache=True, nogil=True)
def _floor3(top_q, top_n, floor, rot_on, rot_fraction):
    """Smallest Q of the three-axis extras: ``rot_fraction`` × the best Q (∞: axis off)."""
    if not rot_on:
        return np.inf
    best = _best(top_q, top_n)
    if rot_fraction <= 0.0 or best == -np.inf:
        return floor
    return max(floor, rot_fraction * best)


@njit(cache=True, nogil=True)
def _facet(fx, fy, wz, i, j, k):
    """Signed det and distance from the origin to the facet plane of wrenches i, j, k."""
    det, area = _det_and_area(fx[i], fy[i], wz[i], fx[j], fy[j], wz[j], fx[k], fy[k], wz[k])
    h = abs(det) / area if area > 0.0 else 0.0
    return det, h


@njit(cache=True, nogil=True, inline="always")
def _icr(px, py, fx, fy, u, v, parallel_sin):
    """The ICR c_uv of lines u and v: (parallel, x, y); x = y = 0 for a parallel pair."""
    cr = fx[u] * fy[v] - fy[u] * fx[v]
    if abs(cr) < parallel_sin:
        return True, 0.0, 0.0
    s = ((px[v] - px[u]) * fy[v] - (py[v] - py[u]) * fx[v]) / cr
    return False, px[u] + s * fx[u], py[u] + s * fy[u]


@njit(cache=True, nogil=True)
def pair_tables(px, py, fx, fy, wz, parallel_sin, lo, hi, stop):
    """Per pair u < v: the ICR, a parallel flag and the bounds used by :func:`search_pairs`.

    Candidates are numbered by force angle θ. ``lo[u]`` is the first index with θ > θ_u + π
    and ``hi[v]`` the first with θ ≥ θ_v + π (both with the angular slack), so that in a force-
    closed set a < b < c < d the fourth satisfies ``d ≥ lo[a]`` and ``d < hi[c]`` and the third
    ``c < hi[b]`` (all angular gaps < π). With d_m(c) = ((p_m − c) × f_m)_z the moment arm of
    line m about the ICR c_uv and h(u, v, m) the distance from the origin to the plane through
    the wrenches w_u, w_v, w_m, over m > v:

    * ``A_lo, E_lo``: max of |d_m| and of h over m ≥ lo[u];
    * ``A_both, E_both``: over lo[u] ≤ m < hi[v];
    * ``A_hi, E_hi``: over m < hi[v];
    * ``A2 = min(sum of the two largest |d_m|, A_hi + A_lo)`` (c in the hi window, d in the lo
      window) and ``E2 = min(second largest h, E_hi, E_lo)``.

    Arms are ∞ for a parallel pair (no ICR, no bound). Returns
    ``par, cx, cy, A_lo, A_both, A_hi, A2, E_lo, E_both, E_hi, E2`` as (n, n) arrays
    (:func:`pair_rows` of every row). The tables take O(n³) (seconds at n = 1500), so the
    cooperative ``stop`` flag is polled per row: when it is set the tables come back
    incomplete and must not be searched.
    """
    rows = np.arange(px.size)
    return pair_rows(px, py, fx, fy, wz, parallel_sin, lo, hi, rows, stop)


@njit(cache=True, nogil=True)
def pair_rows(px, py, fx, fy, wz, parallel_sin, lo, hi, rows, stop):
    """:func:`pair_tables` for the pairs (u, v > u) of the rows u listed in ``rows`` only.

    Returns the same eleven arrays with one row per entry of ``rows`` (shape (len(rows), n)):
    a chunk of the search whose first contacts ``a`` are these rows needs no other row of
    the ``[a, ·]`` tables, so its memory is 81 bytes × len(rows) × n instead of 81 n². The
    values are the ones :func:`pair_tables` gives (the same arithmetic, bit for bit).
    """
    n = px.size
    r = rows.size
    par = np.zeros((r, n), dtype=np.bool_)
    cx = np.zeros((r, n))
    cy = np.zeros((r, n))
    A_lo = np.full((r, n), np.inf)
    A_both = np.full((r, n), np.inf)
    A_hi = np.full((r, n), np.inf)
    A2 = np.full((r, n), np.inf)
    E_lo = np.zeros((r, n))
    E_both = np.zeros((r, n))
    E_hi = np.zeros((r, n))
    E2 = np.zeros((r, n))
    for t in range(r):
        if stop[0] != 0:
            break
        u = rows[t]
        for v in range(u + 1, n):
            parallel, x, y = _icr(px, py, fx, fy, u, v, parallel_sin)
            if parallel:
                par[t, v] = True
            else:
                cx[t, v] = x
                cy[t, v] = y
            m1 = 0.0
            m2 = 0.0
            al = 0.0
            ab = 0.0
            ah = 0.0
            e1 = 0.0
            e2 = 0.0
            el = 0.0
            eb = 0.0
            eh = 0.0
            for m in range(v + 1, n):
                in_lo = m >= lo[u]
                in_hi = m < hi[v]
                if not (in_lo or in_hi):
                    continue
                h = _facet(fx, fy, wz, u, v, m)[1]
                if h > e1:
                    e2 = e1
                    e1 = h
                elif h > e2:
                    e2 = h
                if in_lo:
                    el = max(el, h)
                if in_hi:
                    eh = max(eh, h)
                if in_lo and in_hi:
                    eb = max(eb, h)
                if not parallel:
                    d = abs((px[m] - x) * fy[m] - (py[m] - y) * fx[m])
                    if d > m1:
                        m2 = m1
                        m1 = d
                    elif d > m2:
                        m2 = d
                    if in_lo:
                        al = max(al, d)
                    if in_hi:
                        ah = max(ah, d)
                    if in_lo and in_hi:
                        ab = max(ab, d)
            if not parallel:
                A_lo[t, v] = al
                A_both[t, v] = ab
                A_hi[t, v] = ah
                A2[t, v] = min(m1 + m2, ah + al)
            E_lo[t, v] = el
            E_both[t, v] = eb
            E_hi[t, v] = eh
            E2[t, v] = min(e2, min(eh, el))
    return par, cx, cy, A_lo, A_both, A_hi, A2, E_lo, E_both, E_hi, E2


@njit(cache=True, nogil=True)
def _threshold(top_q, top_n, keep, tie_rtol):
    """Smallest Q a feasible set needs to matter: the last tie or the ``keep``-th alternative."""
    if top_n == 0:
        return -np.inf
    q = np.sort(top_q[:top_n])[::-1]
    tie_lo = q[0] - tie_rtol * abs(q[0])
    n_ties = 0
    for i in range(top_n):
        if q[i] >= tie_lo:
            n_ties += 1
    needed = n_ties + keep
    if needed > top_q.size:
        return tie_lo
    if top_n < needed:
        return -np.inf
    return min(q[needed - 1], tie_lo)


@njit(cache=True, nogil=True)
def _top_insert(q, e, a, b, c, d, top_q, top_e, top_idx, meta):
    n = meta[0]
    if n < top_q.size:
        slot = n
        meta[0] = n + 1
    else:
        slot = np.argmin(top_q)
        if q <= top_q[slot]:
            return
    top_q[slot] = q
    top_e[slot] = e
    top_idx[slot, 0] = a
    top_idx[slot, 1] = b
    top_idx[slot, 2] = c
    top_idx[slot, 3] = d


@njit(cache=True, nogil=True)
def _dominated(q, e, fr_q, fr_e, fr_n, rtol):
    """True when a front point has Q ≥ q and ε ≥ e (within rtol): (q, e) cannot join the front."""
    if q == np.inf:
        return False  # an unbounded Q (parallel pair: no ICR) is dominated by nothing
    target = q - rtol * abs(q)
    lo = 0
    hi = fr_n
    while lo < hi:  # first index with fr_q >= target
        mid = (lo + hi) // 2
        if fr_q[mid] < target:
            lo = mid + 1
        else:
            hi = mid
    if lo == fr_n:
        return False
    return fr_e[lo] >= e - rtol * abs(e)


@njit(cache=True, nogil=True)
def _front_insert(q, e, r, a, b, c, d, front, meta, rtol, floor3):
    """Insert a non-dominated (q, e) into the sorted front, removing the points it dominates.

    ``front`` is ``(fr_q, fr_e, fr_r, fr_idx, ex_q, ex_e, ex_r, ex_idx)``; ``r`` the set's
    rotation (0 with the rotation axis off). A point the new one pushes off the (Q, ε) front
    with Q ≥ ``floor3`` is offered to the three-axis extras (:func:`_extra_insert`), and the
    extras the new point beats on all three axes are dropped (``floor3`` = ∞: axis off).
    """
    fr_q, fr_e, fr_r, fr_idx = front[:4]
    n = meta[1]
    kq = np.empty(n)
    ke = np.empty(n)
    kr = np.empty(n)
    ki = np.empty((n, 4), dtype=fr_idx.dtype)
    gone = np.empty(n, dtype=np.int64)
    m = 0
    g = 0
    for i in range(n):
        if fr_q[i] <= q + rtol * abs(q) and fr_e[i] <= e + rtol * abs(e):
            gone[g] = i  # dominated by the new point
            g += 1
            continue
        kq[m] = fr_q[i]
        ke[m] = fr_e[i]
        kr[m] = fr_r[i]
        ki[m, :] = fr_idx[i, :]
        m += 1
    if m >= fr_q.size:
        meta[2] = 1  # overflow: the front is larger than its buffer
        return
    dq = fr_q[gone[:g]]
    de = fr_e[gone[:g]]
    dr = fr_r[gone[:g]]
    di = fr_idx[gone[:g]]
    pos = 0
    while pos < m and kq[pos] <= q:
        pos += 1
    for i in range(pos):
        fr_q[i] = kq[i]
        fr_e[i] = ke[i]
        fr_r[i] = kr[i]
        fr_idx[i, :] = ki[i, :]
    fr_q[pos] = q
    fr_e[pos] = e
    fr_r[pos] = r
    fr_idx[pos, 0] = a
    fr_idx[pos, 1] = b
    fr_idx[pos, 2] = c
    fr_idx[pos, 3] = d
    for i in range(pos, m):
        fr_q[i + 1] = kq[i]
        fr_e[i + 1] = ke[i]
        fr_r[i + 1] = kr[i]
        fr_idx[i + 1, :] = ki[i, :]
    meta[1] = m + 1
    if floor3 == np.inf:
        return
    _drop_beaten_extras(q, e, r, front, meta, rtol)
    for i in range(g):
        if dq[i] >= floor3:
            _extra_insert(dq[i], de[i], dr[i], di[i, 0], di[i, 1], di[i, 2], di[i, 3], front,
                          meta, rtol)  # fmt: skip


#: β (barycentric volumes) within this relative difference are equal when the kernel chooses
#: the nesting contact (the value of :data:`kcdesign.layout.metric.NESTING_TIE_RTOL`).
NESTING_RTOL = 1e-9


@njit(cache=True, nogil=True)
def _nesting(px, py, ids, vols):
    """Position (0–3) of the S14 nesting contact of a force-closed set a, b, c, d.

    ``ids`` are the set's candidates a, b, c, d and ``vols`` their barycentric volumes
    (d1..d4 of :func:`search_pairs`, the det of the other three wrenches, signed): the
    contact with the largest |β| nests; among |β| equal to :data:`NESTING_RTOL` the one farthest
    to the upper right (largest x + y, then x, each rounded to 1e-9 of the part size), as
    :func:`kcdesign.layout.metric.nesting_reactions` chooses.
    """
    vol = (abs(vols[0]), abs(vols[1]), abs(vols[2]), abs(vols[3]))
    big = max(max(vol[0], vol[1]), max(vol[2], vol[3]))
    scale = 0.0
    for k in range(4):
        scale = max(scale, max(abs(px[ids[k]]), abs(py[ids[k]])))
    scale = max(scale, 1e-300) * NESTING_RTOL
    j = -1
    k1 = -np.inf
    k2 = -np.inf
    for k in range(4):
        if vol[k] < big * (1.0 - NESTING_RTOL):
            continue
        x = px[ids[k]]
        s1 = np.round((x + py[ids[k]]) / scale)
        s2 = np.round(x / scale)
        if j < 0 or s1 > k1 or (s1 == k1 and s2 > k2):
            j, k1, k2 = k, s1, s2
    return j


@njit(cache=True, nogil=True)
def _rotation(px, py, fx, fy, ids, vols):
    """Rotation per unit part size error of a force-closed set, times L_ref (dimensionless).

    A part d too large moves each rigid contact d/2 along its normal (SPEC S17); the three
    rigid side contacts (all but the nesting one, :func:`_nesting`) fix the in-plane pose
    u = (x, y, ω L_ref) from W u = −d/2 · 1, W the rows (f_x, f_y, w_z) of their wrenches
    (f = −n flips every row and leaves |ω| alone). By Cramer's rule
    |ω| L_ref = ½ |det[f_x, f_y, 1]| / |det W|: the numerator is twice the area of the triangle
    of the three force tips, (f_v − f_u) × (f_w − f_u), zero for two contacts on one face (a 2-1
    datum: a pure translation); |det W| is the nesting contact's barycentric volume. For two
    contacts on opposite faces and one between, this is 1/s with s their lever (the closed form
    of :mod:`kcdesign.accuracy.layout`), the value of the accuracy scorer for vertical side
    faces on supports with ±z normals.
    """
    a, b, c, d = ids
    j = _nesting(px, py, ids, vols)
    if j == 0:
        u, v, w = b, c, d
    elif j == 1:
        u, v, w = a, c, d
    elif j == 2:
        u, v, w = a, b, d
    else:
        u, v, w = a, b, c
    vol = vols[j]
    tips = (fx[v] - fx[u]) * (fy[w] - fy[u]) - (fy[v] - fy[u]) * (fx[w] - fx[u])
    return 0.5 * abs(tips) / abs(vol)


@njit(cache=True, nogil=True, inline="always")
def _beats(q, e, r, q2, e2, r2, rtol):
    """(q, e, r) is at least as good as (q2, e2, r2) on all three axes (Q, ε up; r down)."""
    return q >= q2 - rtol * abs(q2) and e >= e2 - rtol * abs(e2) and r <= r2 + rtol * abs(r2)


@njit(cache=True, nogil=True)
def _extra_insert(q, e, r, a, b, c, d, front, meta, rtol):
    """Add (q, e, r) to the three-axis extras unless a front or extra point beats it on all three
    axes, and drop the extras it beats (``front`` as for :func:`_front_insert`). Returns
    whether it was added."""
    fr_q, fr_e, fr_r, _, ex_q, ex_e, ex_r, ex_idx = front
    fr_n = meta[1]
    for i in range(fr_n):
        if _beats(fr_q[i], fr_e[i], fr_r[i], q, e, r, rtol):
            return False
    n = meta[4]
    for i in range(n):
        if _beats(ex_q[i], ex_e[i], ex_r[i], q, e, r, rtol):
            return False
    m = 0
    for i in range(n):
        if _beats(q, e, r, ex_q[i], ex_e[i], ex_r[i], rtol):
            continue
        ex_q[m] = ex_q[i]
        ex_e[m] = ex_e[i]
        ex_r[m] = ex_r[i]
        ex_idx[m, :] = ex_idx[i, :]
        m += 1
    if m >= ex_q.size:
        meta[4] = m
        meta[2] = 1  # overflow
        return False
    ex_q[m] = q
    ex_e[m] = e
    ex_r[m] = r
    ex_idx[m, 0] = a
    ex_idx[m, 1] = b
    ex_idx[m, 2] = c
    ex_idx[m, 3] = d
    meta[4] = m + 1
    return True


@njit(cache=True, nogil=True)
def _drop_beaten_extras(q, e, r, front, meta, rtol):
    """Drop the extras that a new (Q, ε) front point (q, e, r) beats on all three axes."""
    ex_q, ex_e, ex_r, ex_idx = front[4:]
    m = 0
    for i in range(meta[4]):
        if _beats(q, e, r, ex_q[i], ex_e[i], ex_r[i], rtol):
            continue
        ex_q[m] = ex_q[i]
        ex_e[m] = ex_e[i]
        ex_r[m] = ex_r[i]
        ex_idx[m, :] = ex_idx[i, :]
        m += 1
    meta[4] = m


@njit(cache=True, nogil=True)
def search_pairs(pair_a, pair_b, arrays, params, buffers):
    """Evaluate every 4-subset {a < b < c < d} whose first two indices are a listed pair.

    For each subset the metric is SPEC S11–S13: Q = min over the ICRs c_ij of
    M(c_ij) = |d_k(c_ij)| + |d_l(c_ij)| ({k, l} the other two contacts; the two lines through
    c_ij have no arm about it), force closure from the signs of the four barycentric volumes,
    and ε = min over the four facets of their distance from the origin. A subset is *feasible*
    when force closed with ε > margin and no two of its contacts are incompatible (``comp``).

    **Pruning and why it is exact** (``use_bounds``). A subset matters if it can enter the top
    list (feasible with Q ≥ the current threshold t, which only rises) or the Pareto front of
    (Q, ε) over force-closed sets (not dominated by a point already on the front, which only
    moves outward). For a partial set P we compute upper bounds U_Q ≥ Q(S) and U_ε ≥ ε(S) valid
    for *every* completion S ⊃ P, and skip P when (U_Q < t or U_ε ≤ margin) and (U_Q, U_ε) is
    dominated by the front; then no completion can matter, because its (Q, ε) is below
    (U_Q, U_ε) componentwise. The bounds:

    * force angles: candidates are numbered by the angle θ of their force, so a set a < b < c < d
      lists its forces in angular order; force closure needs the forces to span the plane
      positively, i.e. every angular gap < π: θ_b − θ_a < π, θ_c − θ_b < π, and
      θ_a + π < θ_d < θ_c + π. Sets outside these windows are not force closed (they are
      skipped with an angular slack, so round-off can only keep a set, never drop one).
    * pair (a, b), completions {a, b, c, d} with b < c < d: the ICR c_ab belongs to every
      completion, so Q ≤ M(c_ab) = |d_c(c_ab)| + |d_d(c_ab)| ≤ A2[a, b] (the two largest arms
      about c_ab over m > b, or the largest over c's window plus the largest over d's);
      ε ≤ min(h(abc), h(abd)) ≤ E2[a, b] (ε is the minimum over the four facets).
    * triple (a, b, c), completions with d in its window: Q ≤ |d_c(c_ab)| + A_lo[a, b],
      Q ≤ |d_b(c_ac)| + A_both[a, c], Q ≤ |d_a(c_bc)| + A_hi[b, c] (each the largest arm over a
      window of m that contains d); ε ≤ h(abc), ε ≤ h(abd) ≤ E_lo[a, b],
      ε ≤ h(acd) ≤ E_both[a, c], ε ≤ h(bcd) ≤ E_hi[b, c] (see :func:`pair_tables`).
      A facet (a, b, c) with h ≤ the interior tolerance passes through the origin or is
      degenerate: no completion is force closed.
    * an incompatible pair (too close, or indenters that collide) rejects every completion.

    **Row tables** (a chunk of a large search, issue 16): the tables may hold only the rows of
    the first contacts a of the listed pairs (:func:`pair_rows`; ``slot[a]`` is a's row in
    them). Then the ICRs c_bc, c_bd and c_cd are computed where they are needed (the same
    arithmetic as the tables') and the triple bounds over the ``[b, c]`` tables (A_hi, E_hi)
    are left out: the search is as exact, it prunes a little less.

    Parallel pairs give no ICR and so no Q bound (∞). The test suite checks the pruned search
    against plain enumeration of every 4-subset.

    **The rotation axis** (issue 14; ``rot_on``). The front then has a third axis, the rotation
    per unit part size error r (:func:`_rotation`, smaller is better), and is kept as the (Q, ε)
    front plus the *extras*: sets with Q ≥ ``floor3`` = ``rot_fraction`` × the best Q that the
    (Q, ε) front dominates but that no kept set beats on all three axes (Q, ε and r). Together
    they are the three-axis front over the force-closed sets with Q ≥ ``floor3``, and the (Q, ε)
    front below it: a set below the floor is dominated as soon as it is dominated in (Q, ε).
    (That order is transitive, so the merge of chunks gives the same front.) No partial set has
    a useful lower bound on r — r is 0 for every 2-1 datum, and which three contacts are rigid
    is decided only by the fourth — so a partial set is dropped for the front only when every
    completion is below the floor (U_Q < ``floor3``) and (U_Q, U_ε) is dominated, or when
    U_Q < ``floor``. ``floor3`` only rises during the search (with the best Q), so a set found
    below the current floor is below the final one too; the driver cuts the extras at the final
    floor. A set above the floor is computed in full, and r is evaluated for each force-closed
    set that enters the (Q, ε) front or is above the floor — the only sets that can be on the
    three-axis front.

    Parameters
    ----------
    pair_a, pair_b : (m,) int64
        The pairs (a, b) to expand, in the order they are decided.
    arrays : tuple of read-only arrays
        ``(px, py, fx, fy, wz, theta, comp, par, cx, cy, A_lo, A_both, A_hi, A2, E_lo, E_both,
        E_hi, E2, slot)``: the candidates (see the module docstring), their force angles θ
        (sorted), the incompatibility codes (0 compatible, 1 too close, 2 no room), the pair
        tables of :func:`pair_tables` (all n rows) or of :func:`pair_rows` (the rows of the
        listed pairs' first contacts) and ``slot`` (n,), the table row of each candidate.
    params : tuple of scalars
        ``(margin, keep, tie_rtol, pareto_rtol, interior_tol, use_bounds, front_fraction,
        angle_tol, rot_on, rot_fraction, parallel_sin)``.
    buffers : tuple of arrays, mutated
        ``(top_q, top_e, top_idx, fr_q, fr_e, fr_idx, meta, counts, stop, fr_r, ex_q, ex_e,
        ex_r, ex_idx)`` (module docstring).
        ``stop[0] != 0`` (set by another thread) ends the call before the next pair;
        ``meta[3]`` is then the number of pairs decided, which the driver counts as covered.
    """
    px, py, fx, fy, wz, theta, comp, par, cx, cy = arrays[:10]
    A_lo, A_both, A_hi, A2, E_lo, E_both, E_hi, E2, slot = arrays[10:]
    margin, keep, tie_rtol, pareto_rtol, interior_tol, use_bounds, front_fraction, angle_tol = (
        params[:8]
    )
    rot_on, rot_fraction, parallel_sin = params[8:]
    top_q, top_e, top_idx, fr_q, fr_e, fr_idx, meta, counts, stop = buffers[:9]
    fr_r, ex_q, ex_e, ex_r, ex_idx = buffers[9:]
    front = (fr_q, fr_e, fr_r, fr_idx, ex_q, ex_e, ex_r, ex_idx)
    n = px.size
    full = par.shape[0] == n  # every row of the tables (else the rows of the pairs' a only)
    meta[3] = pair_a.size
    thr = _threshold(top_q, meta[0], keep, tie_rtol)
    floor = front_fraction * _best(top_q, meta[0]) if front_fraction > 0 else -np.inf
    floor3 = _floor3(top_q, meta[0], floor, rot_on, rot_fraction)
    for t in range(pair_a.size):
        if stop[0] != 0:  # a cooperative stop (Ctrl-C, SIGTERM): pairs t, t+1, ... not decided
            meta[3] = t
            return
        a = pair_a[t]
        b = pair_b[t]
        sa = slot[a]
        rest = n - 1 - b
        below_pair = rest * (rest - 1) // 2
        if below_pair == 0:
            continue
        if theta[b] - theta[a] > np.pi + angle_tol:
            counts[C_NOT_FORCE_CLOSED] += below_pair  # a gap ≥ π between forces stays open
            continue
        code = comp[a, b]
        if code != 0:
            counts[C_MIN_DISTANCE if code == 1 else C_ROOM] += below_pair
            continue
        if use_bounds:
            uq = A2[sa, b]
            ue = E2[sa, b]
            if not (uq >= thr and ue > margin) and (
                uq < floor or (uq < floor3 and _dominated(uq, ue, fr_q, fr_e, meta[1], pareto_rtol))
            ):
                counts[C_EPS_BOUND if ue <= margin else C_BOUND] += below_pair
                continue
        pab = par[sa, b]
        xab = cx[sa, b]
        yab = cy[sa, b]
        d_lo0 = np.searchsorted(theta, theta[a] + np.pi - angle_tol, side="right")
        for c in range(b + 1, n - 1):
            below_triple = n - 1 - c
            if theta[c] - theta[b] > np.pi + angle_tol:
                # every later c is further round: all of them leave a gap ≥ π
                rest_c = n - 1 - c
                counts[C_NOT_FORCE_CLOSED] += rest_c * (rest_c + 1) // 2
                break
            # The fourth force must close the gap from θ_c round to θ_a: θ_a + π < θ_d < θ_c + π.
            d_lo = max(c + 1, d_lo0)
            d_hi = min(n, np.searchsorted(theta, theta[c] + np.pi + angle_tol, side="left"))
            if d_hi <= d_lo:
                counts[C_NOT_FORCE_CLOSED] += below_triple
                continue
            counts[C_NOT_FORCE_CLOSED] += below_triple - (d_hi - d_lo)
            below_triple = d_hi - d_lo
            code = max(comp[a, c], comp[b, c])
            if code != 0:
                counts[C_MIN_DISTANCE if code == 1 else C_ROOM] += below_triple
                continue
            det_abc, h_abc = _facet(fx, fy, wz, a, b, c)
            if h_abc <= interior_tol:
                counts[C_NOT_FORCE_CLOSED] += below_triple
                continue
            # Arms of the third contact about each ICR of the triple (∞: parallel, no ICR).
            t_ab = np.inf
            if not pab:
                t_ab = abs((px[c] - xab) * fy[c] - (py[c] - yab) * fx[c])
            pac = par[sa, c]
            xac = cx[sa, c]
            yac = cy[sa, c]
            t_ac = np.inf
            if not pac:
                t_ac = abs((px[b] - xac) * fy[b] - (py[b] - yac) * fx[b])
            if full:
                pbc, xbc, ybc = par[b, c], cx[b, c], cy[b, c]
                e_hi, a_hi = E_hi[b, c], A_hi[b, c]
            else:  # row tables: c_bc computed here, no [b, c] bound
                pbc, xbc, ybc = _icr(px, py, fx, fy, b, c, parallel_sin)
                e_hi, a_hi = np.inf, np.inf
            t_bc = np.inf
            if not pbc:
                t_bc = abs((px[a] - xbc) * fy[a] - (py[a] - ybc) * fx[a])
            ue_t = min(h_abc, min(E_lo[sa, b], min(E_both[sa, c], e_hi)))
            uq = np.inf
            if use_bounds:
                uq = min(t_ab + A_lo[sa, b], min(t_ac + A_both[sa, c], t_bc + a_hi))
                if not (uq >= thr and ue_t > margin) and (
                    uq < floor
                    or (uq < floor3 and _dominated(uq, ue_t, fr_q, fr_e, meta[1], pareto_rtol))
                ):
                    counts[C_EPS_BOUND if ue_t <= margin else C_BOUND] += below_triple
                    continue
            # Force closure of {a, b, c, d} needs all four barycentric volumes of one sign:
            # D4 = −det[w_a, w_b, w_c] and D1..D3 = w_d · (normals of the triple, below).
            wax, way, waz = fx[a], fy[a], wz[a]
            wbx, wby, wbz = fx[b], fy[b], wz[b]
            wcx, wcy, wcz = fx[c], fy[c], wz[c]
            n1x, n1y, n1z = wby * wcz - wbz * wcy, wbz * wcx - wbx * wcz, wbx * wcy - wby * wcx
            n2x, n2y, n2z = wcy * waz - wcz * way, wcz * wax - wcx * waz, wcx * way - wcy * wax
            n3x, n3y, n3z = way * wbz - waz * wby, waz * wbx - wax * wbz, wax * wby - way * wbx
            d4 = -det_abc
            for d in range(d_lo, d_hi):
                code = max(comp[a, d], max(comp[b, d], comp[c, d]))
                if code != 0:
                    counts[C_MIN_DISTANCE if code == 1 else C_ROOM] += 1
                    continue
                counts[C_COMPUTED] += 1
                fxd = fx[d]
                fyd = fy[d]
                wzd = wz[d]
                d1 = fxd * n1x + fyd * n1y + wzd * n1z  # det[w_b, w_c, w_d]
                d2 = fxd * n2x + fyd * n2y + wzd * n2z  # −det[w_a, w_c, w_d]
                d3 = fxd * n3x + fyd * n3y + wzd * n3z  # det[w_a, w_b, w_d]
                closed = (d1 > 0.0 and d2 > 0.0 and d3 > 0.0 and d4 > 0.0) or (
                    d1 < 0.0 and d2 < 0.0 and d3 < 0.0 and d4 < 0.0
                )
                if not closed and use_bounds:
                    counts[C_NOT_FORCE_CLOSED] += 1
                    continue
                # ε (S13b) is the smallest distance from the origin to the four facet planes, and
                # Q the smallest moment over the six ICRs. One facet and the three ICRs of the
                # triple first: they bound ε and Q and often prove the set dominated already.
                h3 = abs(d3) / _area(wax, way, waz, wbx, wby, wbz, fxd, fyd, wzd)
                ue_q = min(ue_t, h3)
                pxd = px[d]
                pyd = py[d]
                q = np.inf
                if not pab:
                    q = min(q, t_ab + abs((pxd - xab) * fyd - (pyd - yab) * fxd))
                if not pac:
                    q = min(q, t_ac + abs((pxd - xac) * fyd - (pyd - yac) * fxd))
                if not pbc:
                    q = min(q, t_bc + abs((pxd - xbc) * fyd - (pyd - ybc) * fxd))
                if (
                    use_bounds
                    and (q < thr or ue_q <= margin)
                    and (
                        q < floor
                        or (q < floor3 and _dominated(q, ue_q, fr_q, fr_e, meta[1], pareto_rtol))
                    )
                ):
                    counts[C_EPS_BOUND if ue_q <= margin else C_BOUND] += 1
                    continue
                for u, v, w in ((a, b, c), (b, a, c), (c, a, b)):  # ICRs c_ud with u < d
                    if full or u == a:  # a's row is in the tables (slot[u] = u when full)
                        su = slot[u]
                        pud, x, y = par[su, d], cx[su, d], cy[su, d]
                    else:
                        pud, x, y = _icr(px, py, fx, fy, u, d, parallel_sin)
                    if not pud:
                        m = abs((px[v] - x) * fy[v] - (py[v] - y) * fx[v]) + abs(
                            (px[w] - x) * fy[w] - (py[w] - y) * fx[w]
                        )
                        q = min(q, m)
                if q == np.inf:
                    q = 0.0  # all four lines parallel: no ICR (never force closed)
                if (
                    use_bounds
                    and (q < thr or ue_q <= margin)
                    and (
                        q < floor
                        or (q < floor3 and _dominated(q, ue_q, fr_q, fr_e, meta[1], pareto_rtol))
                    )
                ):
                    counts[C_EPS_BOUND if ue_q <= margin else C_BOUND] += 1
                    continue
                h1 = abs(d1) / _area(wbx, wby, wbz, wcx, wcy, wcz, fxd, fyd, wzd)
                h2 = abs(d2) / _area(wax, way, waz, wcx, wcy, wcz, fxd, fyd, wzd)
                eps = min(min(h1, h2), min(h3, h_abc))
                if not closed or eps <= interior_tol:
                    counts[C_NOT_FORCE_CLOSED] += 1
                    continue
                if eps > margin:
                    counts[C_FEASIBLE] += 1
                    if q >= thr:
                        _top_insert(q, eps, a, b, c, d, top_q, top_e, top_idx, meta)
                        thr = _threshold(top_q, meta[0], keep, tie_rtol)
                        floor = max(floor, front_fraction * _best(top_q, meta[0]))
                        floor3 = _floor3(top_q, meta[0], floor, rot_on, rot_fraction)
                else:
                    counts[C_EPS_LOW] += 1
                if q < floor:
                    continue
                on_front = not _dominated(q, eps, fr_q, fr_e, meta[1], pareto_rtol)
                if not (on_front or q >= floor3):
                    continue
                r = 0.0
                if rot_on:
                    r = _rotation(px, py, fx, fy, (a, b, c, d), (d1, d2, d3, d4))
                if on_front:
                    _front_insert(q, eps, r, a, b, c, d, front, meta, pareto_rtol, floor3)
                else:
                    _extra_insert(q, eps, r, a, b, c, d, front, meta, pareto_rtol)


def evaluate_quadruples_numpy(
    px: np.ndarray,
    py: np.ndarray,
    fx: np.ndarray,
    fy: np.ndarray,
    wz: np.ndarray,
    idx: np.ndarray,
    parallel_sin: float,
    interior_tol: float,
) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """Vectorised S11–S13 for many quadruples (the fallback without numba).

    Parameters
    ----------
    idx : (m, 4) int
        Candidate indices of each quadruple.

    Returns
    -------
    q : (m,) float, m — the smallest restoring moment (0 when there is no ICR)
    force_closed : (m,) bool
    eps : (m,) float — ε (0 when not force closed)

    One quadruple (the refinement's every evaluation) takes :func:`_evaluate_one`: the same
    operations in the same order on Python floats, so the same bits, ~20× faster than the arrays
    for m = 1 (tests/layout/test_single_set.py checks the equality on random sets).
    """
    if idx.shape[0] == 1 and parallel_sin > 0:
        return _evaluate_one(px, py, fx, fy, wz, idx[0], parallel_sin, interior_tol)
    P = np.stack([px[idx], py[idx]], axis=-1)  # (m, 4, 2)
    F = np.stack([fx[idx], fy[idx]], axis=-1)
    W = np.stack([fx[idx], fy[idx], wz[idx]], axis=-1)  # (m, 4, 3)
    q = np.full(idx.shape[0], np.inf)
    for i, j, k, m4 in (
        (0, 1, 2, 3),
        (0, 2, 1, 3),
        (0, 3, 1, 2),
        (1, 2, 0, 3),
        (1, 3, 0, 2),
        (2, 3, 0, 1),
    ):
        cr = F[:, i, 0] * F[:, j, 1] - F[:, i, 1] * F[:, j, 0]
        ok = np.abs(cr) >= parallel_sin
        dp = P[:, j] - P[:, i]
        s = np.where(ok, (dp[:, 0] * F[:, j, 1] - dp[:, 1] * F[:, j, 0]) / np.where(ok, cr, 1.0), 0)
        c = P[:, i] + s[:, None] * F[:, i]
        m = np.zeros(idx.shape[0])
        for t in (k, m4):
            r = P[:, t] - c
            m += np.abs(r[:, 0] * F[:, t, 1] - r[:, 1] * F[:, t, 0])
        q = np.where(ok, np.minimum(q, m), q)
    q[np.isinf(q)] = 0.0
    signed = []
    heights = []
    for i in range(4):
        a, b, c = (W[:, t] for t in range(4) if t != i)
        bc = np.cross(b, c)
        # a · (b × c) summed as numpy's einsum("ij,ij->i") sums three terms here (SIMD lanes
        # 0 + 2, then 1), written out so that _evaluate_one can repeat it on any build
        det = (a[:, 0] * bc[:, 0] + a[:, 2] * bc[:, 2]) + a[:, 1] * bc[:, 1]
        area = np.linalg.norm(np.cross(b - a, c - a), axis=1)
        heights.append(np.divide(np.abs(det), area, out=np.zeros_like(det), where=area > 0))
        signed.append((-1) ** i * det)
    S = np.stack(signed, axis=1)
    eps = np.min(np.stack(heights, axis=1), axis=1)
    closed = (np.all(S > 0, axis=1) | np.all(S < 0, axis=1)) & (eps > interior_tol)
    return q, closed, np.where(closed, eps, 0.0)


def _evaluate_one(px, py, fx, fy, wz, ids, parallel_sin, interior_tol):
    """:func:`evaluate_quadruples_numpy` for one quadruple, on Python floats.

    Every product, difference, sum, abs, sqrt and division is the vectorised path's, in its
    order (cross products and norms written out as numpy computes them for 3-vectors), and
    NaN propagates through the minima as np.minimum / np.min propagate it: bit-identical
    results. Needs ``parallel_sin > 0`` (a pair passing the test has a non-zero cross product,
    so no division by zero).
    """
    ids = [int(t) for t in ids]
    x = [float(px[t]) for t in ids]
    y = [float(py[t]) for t in ids]
    u = [float(fx[t]) for t in ids]
    v = [float(fy[t]) for t in ids]
    z = [float(wz[t]) for t in ids]
    q = math.inf
    for i, j, k, m4 in _PAIR_ORDER:
        cr = u[i] * v[j] - v[i] * u[j]
        if not abs(cr) >= parallel_sin:
            continue
        s = ((x[j] - x[i]) * v[j] - (y[j] - y[i]) * u[j]) / cr
        cx, cy = x[i] + s * u[i], y[i] + s * v[i]
        m = 0.0
        for t in (k, m4):
            m += abs((x[t] - cx) * v[t] - (y[t] - cy) * u[t])
        if q == q and (m != m or m < q):  # np.minimum: NaN wins
            q = m
    if math.isinf(q):
        q = 0.0
    same_sign = [True, True]  # all signed volumes > 0, all < 0
    eps = math.inf
    for i in range(4):
        a, b, c = ((u[t], v[t], z[t]) for t in range(4) if t != i)
        bc0 = b[1] * c[2] - b[2] * c[1]
        bc1 = b[2] * c[0] - b[0] * c[2]
        bc2 = b[0] * c[1] - b[1] * c[0]
        det = (a[0] * bc0 + a[2] * bc2) + a[1] * bc1
        e0, e1, e2 = b[0] - a[0], b[1] - a[1], b[2] - a[2]
        g0, g1, g2 = c[0] - a[0], c[1] - a[1], c[2] - a[2]
        n0 = e1 * g2 - e2 * g1
        n1 = e2 * g0 - e0 * g2
        n2 = e0 * g1 - e1 * g0
        area = math.sqrt((n0 * n0 + n1 * n1) + n2 * n2)
        height = abs(det) / area if area > 0 else 0.0
        if eps == eps and (height != height or height < eps):  # np.min: NaN wins
            eps = height
        signed = -det if i % 2 else det
        same_sign[0] = same_sign[0] and signed > 0
        same_sign[1] = same_sign[1] and signed < 0
    closed = (same_sign[0] or same_sign[1]) and eps > interior_tol
    return np.array([q]), np.array([closed]), np.array([eps if closed else 0.0])


#: The pairs (i, j) of the four lines of action and the other two (k, m), in the order the
#: vectorised path takes them.
_PAIR_ORDER = ((0, 1, 2, 3), (0, 2, 1, 3), (0, 3, 1, 2), (1, 2, 0, 3), (1, 3, 0, 2), (2, 3, 0, 1))


def rotations_numpy(
    px: np.ndarray,
    py: np.ndarray,
    fx: np.ndarray,
    fy: np.ndarray,
    wz: np.ndarray,
    idx: np.ndarray,
) -> np.ndarray:
    """:func:`_rotation` for many force-closed quadruples (vectorised; the numpy engine's).

    Parameters
    ----------
    idx : (m, 4) int
        Candidate indices of each quadruple, in the kernel's numbering.

    Returns
    -------
    (m,) float — the rotation per unit size error times L_ref (dimensionless).
    """
    if idx.shape[0] == 0:
        return np.zeros(0)
    W = np.stack([fx[idx], fy[idx], wz[idx]], axis=-1)  # (m, 4, 3)
    others = np.array([[k for k in range(4) if k != i] for i in range(4)])
    vol = np.abs(np.linalg.det(W[:, others]))  # (m, 4): |β| up to a common factor
    x, y = px[idx], py[idx]
    scale = np.maximum(np.maximum(np.abs(x), np.abs(y)).max(axis=1), 1e-300) * NESTING_RTOL
    s1 = np.round((x + y) / scale[:, None])
    s2 = np.round(x / scale[:, None])
    tied = vol >= vol.max(axis=1, keepdims=True) * (1.0 - NESTING_RTOL)
    key = np.where(tied, s1, -np.inf)
    best1 = key.max(axis=1, keepdims=True)
    key2 = np.where(tied & (key == best1), s2, -np.inf)
    j = np.argmax(key2, axis=1)  # the first of equal keys, as the kernel's loop
    rows = np.arange(idx.shape[0])
    rigid = idx[rows[:, None], others[j]]  # (m, 3)
    u, v, w = rigid[:, 0], rigid[:, 1], rigid[:, 2]
    tips = (fx[v] - fx[u]) * (fy[w] - fy[u]) - (fy[v] - fy[u]) * (fx[w] - fx[u])
    return 0.5 * np.abs(tips) / vol[rows, j]

"""Wrench hulls: force closure, the Ferrari–Canny ε and the direction of least resistance.

The wrench hull of a grasp is the convex hull of its unit contact wrenches w_i (thesis eq. 18).
The grasp is in force closure when the origin lies strictly inside it (SPEC S13a); ε, the
distance from the origin to the nearest facet, is the radius of the largest ball about the
origin inside the hull (SPEC S13b; Ferrari & Canny's L1 measure [1]): any disturbance wrench of
norm ≤ ε is resisted with a sum of contact normal forces ≤ 1. The grasp is weakest against the
disturbance −a, with a the outward unit normal of that nearest facet (thesis §5.3.3, item 1:
"the opposite direction of the vector from the origin to the nearest surface").

Two independent paths compute this:

- ``"qhull"``: :class:`scipy.spatial.ConvexHull` facets (Barber, Dobkin & Huhdanpaa [2]);
- ``"lp"``: the closure LP (max t with Σλ_i w_i = 0, Σλ_i = 1, λ_i ≥ t: t > 0 and rank d iff
  the origin is strictly inside) and, for ε, every hyperplane through d wrenches that supports
  the set, each checked by a ray-shooting LP (max s with Σλ_i w_i = s a, Σλ_i = 1, λ ≥ 0). The
  ray along the nearest facet's normal leaves the hull exactly at ε, every other ray later, so
  ε = the minimum over facets of the ray length.

qhull is used normally; the LP path is used when the set is degenerate (fewer than d + 1
wrenches, all in a hyperplane — coplanar wrenches, repeated contacts —, or qhull refuses it).
A flat set has no interior, so such a grasp is never closed and ε = 0. The closure LP is also
run on the qhull path; a grasp is reported closed only when both agree.

References
----------
.. [1] C. Ferrari, J. Canny, "Planning optimal grasps", IEEE ICRA 1992, pp. 2290–2295.
.. [2] C. B. Barber, D. P. Dobkin, H. Huhdanpaa, "The Quickhull algorithm for convex hulls",
   ACM Trans. Math. Software 22(4), 1996.
"""

from __future__ import annotations

import itertools
import math
from dataclasses import dataclass, field
from typing import Any

import numpy as np
from scipy.optimize import linprog
from scipy.spatial import ConvexHull, QhullError

from kcdesign.stability._highs import solve_lp
from kcdesign.tolerances import (
    CLOSURE_WEIGHT_TOL,
    FACET_ENUMERATION_LIMIT,
    FACET_SUPPORT_RTOL,
    HULL_INTERIOR_TOL,
    LP_FEASIBILITY_TOL,
    TIE_RTOL,
    WRENCH_RANK_RTOL,
)

#: HiGHS options for every LP here (see ``kcdesign.tolerances.LP_FEASIBILITY_TOL``).
LP_OPTIONS = {
    "primal_feasibility_tolerance": LP_FEASIBILITY_TOL,
    "dual_feasibility_tolerance": LP_FEASIBILITY_TOL,
}


@dataclass(frozen=True)
class WrenchHull:
    """The convex hull of a wrench set and its grasp measures.

    Attributes
    ----------
    wrenches : (k, d) float
        The unit contact wrenches (forces per unit normal force, moments / L_ref).
    force_closure : bool
        The origin lies strictly inside the hull (SPEC S13a).
    epsilon : float
        Ferrari–Canny ε: distance from the origin to the nearest facet (0 when not closed), in
        wrench units (N per N of total contact normal force).
    nearest_facet_normal : (d,) float
        Outward unit normal of the nearest facet (for an open grasp, of the facet the origin
        lies outside of or on).
    hull_method : str
        ``"qhull"`` or ``"lp"``: which path computed the hull and ε.
    facet_normals : (f, d) float
        Outward unit normals of the facets (merged: one row per facet plane).
    facet_offsets : (f,) float
        Offsets b of the facets, a·w ≤ b: the signed distance of the origin inside each facet.
    vertices : (v,) int
        Indices of the wrenches that are vertices of the hull.
    affine_rank : int
        Dimension of the smallest affine space holding the wrenches (d for a solid hull).
    closure_margin : float
        Optimum t of the closure LP (> 0 iff strictly inside, given full rank).
    notes : tuple of str
        What happened on the way (qhull refusal, disagreements), for the user.
    """

    wrenches: np.ndarray
    force_closure: bool
    epsilon: float
    nearest_facet_normal: np.ndarray
    hull_method: str
    facet_normals: np.ndarray
    facet_offsets: np.ndarray
    vertices: np.ndarray
    affine_rank: int
    closure_margin: float
    notes: tuple[str, ...] = field(default_factory=tuple)

    @property
    def dimension(self) -> int:
        """d: 3 for planar wrenches, 6 for spatial."""
        return int(self.wrenches.shape[1])

    @property
    def weakest_direction(self) -> np.ndarray:
        """Unit disturbance wrench the grasp resists least: −(nearest facet normal)."""
        return -self.nearest_facet_normal

    def to_dict(self) -> dict[str, Any]:
        """The measures, JSON-ready (facets and wrenches as lists)."""
        return {
            "force_closure": bool(self.force_closure),
            "epsilon": float(self.epsilon),
            "weakest_direction": self.weakest_direction.tolist(),
            "nearest_facet_normal": self.nearest_facet_normal.tolist(),
            "hull_method": self.hull_method,
            "dimension": self.dimension,
            "affine_rank": self.affine_rank,
            "closure_margin": float(self.closure_margin),
            "n_wrenches": len(self.wrenches),
            "n_facets": len(self.facet_offsets),
            "vertices": self.vertices.tolist(),
            "notes": list(self.notes),
        }


def _scale(w: np.ndarray) -> float:
    return max(1.0, float(np.abs(w).max())) if w.size else 1.0


def affine_rank(wrenches: np.ndarray) -> int:
    """Dimension of the affine hull of the rows of ``wrenches`` (−1 for an empty set)."""
    w = np.asarray(wrenches, dtype=float)
    if len(w) == 0:
        return -1
    if len(w) == 1:
        return 0
    s = np.linalg.svd(w[1:] - w[0], compute_uv=False)
    return int(np.sum(s > WRENCH_RANK_RTOL * _scale(w)))


def closure_margin(wrenches: np.ndarray) -> float:
    """Optimum t of max t s.t. Σλ_i w_i = 0, Σλ_i = 1, λ_i ≥ t (HiGHS); −inf if infeasible.

    t > 0 says the origin is a convex combination of the wrenches with every weight positive,
    i.e. it lies in the relative interior of their hull; with full affine rank that is the
    interior (force closure).
    """
    w = np.asarray(wrenches, dtype=float)
    k, d = w.shape
    c = np.zeros(k + 1)
    c[-1] = -1.0
    a_eq = np.zeros((d + 1, k + 1))
    a_eq[:d, :k] = w.T
    a_eq[d, :k] = 1.0
    b_eq = np.zeros(d + 1)
    b_eq[d] = 1.0
    a_ub = np.hstack([-np.eye(k), np.ones((k, 1))])  # t − λ_i ≤ 0
    lb, ub = np.r_[np.zeros(k), -np.inf], np.r_[np.full(k, np.inf), 1.0]
    res = solve_lp(c, a_ub, np.zeros(k), a_eq, b_eq, lb, ub, LP_OPTIONS)  # as linprog does
    return float(res.x[-1]) if res.success else -math.inf


def ray_length(wrenches: np.ndarray, direction: np.ndarray) -> float:
    """Largest s with s·u in the hull of the wrenches, by LP (HiGHS); −inf if never inside.

    ``direction`` u is normalised. For a hull holding the origin this is its radial function:
    where the ray from the origin along u leaves the hull.
    """
    w = np.asarray(wrenches, dtype=float)
    u = np.asarray(direction, dtype=float)
    u = u / np.linalg.norm(u)
    k, d = w.shape
    c = np.zeros(k + 1)
    c[-1] = -1.0
    a_eq = np.zeros((d + 1, k + 1))
    a_eq[:d, :k] = w.T
    a_eq[:d, k] = -u
    a_eq[d, :k] = 1.0
    b_eq = np.zeros(d + 1)
    b_eq[d] = 1.0
    res = linprog(
        c,
        A_eq=a_eq,
        b_eq=b_eq,
        bounds=[(0, None)] * k + [(None, None)],
        method="highs",
        options=LP_OPTIONS,
    )
    return float(res.x[-1]) if res.status == 0 else -math.inf


def _unique_rows(a: np.ndarray, scale: float) -> np.ndarray:
    """Indices of the first occurrence of each row, rows equal to ~1e-12 × scale merged."""
    key = np.round(a / (1e-12 * scale)).astype(np.int64) if len(a) else a
    _, first = np.unique(key, axis=0, return_index=True)
    return np.sort(first)


def _merge_planes(normals: np.ndarray, offsets: np.ndarray, scale: float):
    planes = np.column_stack([normals, offsets / scale])
    key = np.round(planes / 1e-9).astype(np.int64)
    _, first = np.unique(key, axis=0, return_index=True)
    first = np.sort(first)
    return normals[first], offsets[first]


def facets_by_enumeration(wrenches: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """Facet planes of a full-dimensional wrench set by brute force, without qhull.

    Every hyperplane through d affinely independent wrenches that has all wrenches on one side
    is a supporting hyperplane spanned by d points, i.e. the plane of a facet (and every facet
    plane is one). Cost C(k, d) small SVDs: for the planar checks (k ≤ 2n, d = 3) it is
    instant; the LP path uses it only below ``FACET_ENUMERATION_LIMIT`` subsets.

    Returns
    -------
    normals : (f, d) float
        Outward unit normals.
    offsets : (f,) float
        Plane offsets b (a·w ≤ b for all wrenches).
    """
    w = np.asarray(wrenches, dtype=float)
    scale = _scale(w)
    w = w[_unique_rows(w, scale)]
    k, d = w.shape
    combos = np.array(list(itertools.combinations(range(k), d)), dtype=int)
    if len(combos) == 0:
        return np.zeros((0, d)), np.zeros(0)
    pts = w[combos]  # (C, d, d)
    diffs = pts[:, 1:, :] - pts[:, :1, :]  # (C, d-1, d)
    _, s, vt = np.linalg.svd(diffs, full_matrices=True)
    ok = s[:, -1] > WRENCH_RANK_RTOL * scale if d > 1 else np.ones(len(combos), bool)
    a = vt[ok, -1, :]
    b = np.einsum("cd,cd->c", a, pts[ok, 0, :])
    proj = a @ w.T - b[:, None]  # (C', k)
    tol = FACET_SUPPORT_RTOL * scale
    below = np.all(proj <= tol, axis=1)
    above = np.all(proj >= -tol, axis=1)
    normals = np.vstack([a[below], -a[above]])
    offsets = np.concatenate([b[below], -b[above]])
    return _merge_planes(normals, offsets, scale)


def extreme_points_lp(wrenches: np.ndarray) -> np.ndarray:
    """Indices of the hull's vertices, each tested by an LP (not in the hull of the others)."""
    w = np.asarray(wrenches, dtype=float)
    keep = _unique_rows(w, _scale(w))
    u = w[keep]
    out = []
    for i in range(len(u)):
        others = np.delete(u, i, axis=0)
        if len(others) == 0:
            out.append(keep[i])
            continue
        k = len(others)
        a_eq = np.vstack([others.T, np.ones((1, k))])
        b_eq = np.concatenate([u[i], [1.0]])
        res = linprog(
            np.zeros(k), A_eq=a_eq, b_eq=b_eq, bounds=(0, None), method="highs", options=LP_OPTIONS
        )
        if res.status != 0:  # infeasible: u[i] is not a convex combination of the others
            out.append(keep[i])
    return np.array(sorted(out), dtype=int)


def epsilon_by_lp(wrenches: np.ndarray) -> tuple[float, np.ndarray]:
    """ε and the nearest facet's outward normal by the LP path (no qhull).

    ε = min over the enumerated facet normals a of the ray length along a (ray-shooting LP);
    0 when the closure LP says the origin is not strictly inside.
    """
    w = np.asarray(wrenches, dtype=float)
    normals, offsets = facets_by_enumeration(w)
    if len(offsets) == 0:
        raise ValueError("the wrench set has no facets (it is not full-dimensional)")
    nearest = int(np.argmin(offsets))
    if affine_rank(w) < w.shape[1] or closure_margin(w) <= CLOSURE_WEIGHT_TOL:
        return 0.0, normals[nearest]
    lengths = np.array([ray_length(w, a) for a in normals])
    i = int(np.argmin(lengths))
    return float(lengths[i]), normals[i]


def _flat_normal(w: np.ndarray) -> np.ndarray:
    """A unit normal of the affine hull of a flat set, oriented so the origin is not inside."""
    d = w.shape[1]
    if len(w) == 0:
        v = np.zeros(d)
        v[0] = 1.0
        return v
    centred = w - w.mean(axis=0)
    _, _, vt = np.linalg.svd(centred, full_matrices=True)
    v = vt[-1]
    return v if float(np.max(w @ v)) <= 0.0 else -v


def _flat_hull(w: np.ndarray, rank: int) -> WrenchHull:
    """The hull of a set that cannot enclose a volume: not closed, LP path, the reason noted."""
    k, d = w.shape
    reason = (
        f"{k} wrenches cannot enclose a volume in {d}-D (need at least {d + 1})"
        if k < d + 1
        else f"the wrenches lie in a {rank}-D affine subspace of the {d}-D wrench space "
        "(coplanar or repeated contacts)"
    )
    notes = [f"LP path: {reason}, so the hull is flat and the grasp is not closed"]
    verts = extreme_points_lp(w) if k else np.zeros(0, dtype=int)
    return WrenchHull(
        wrenches=w,
        force_closure=False,
        epsilon=0.0,
        nearest_facet_normal=_flat_normal(w),
        hull_method="lp",
        facet_normals=np.zeros((0, d)),
        facet_offsets=np.zeros(0),
        vertices=verts,
        affine_rank=rank,
        closure_margin=closure_margin(w) if k else -math.inf,
        notes=tuple(notes),
    )


def _facets(w: np.ndarray, notes: list[str]) -> tuple[np.ndarray, np.ndarray, np.ndarray, str]:
    """``(normals, offsets, vertices, method)`` of a full-dimensional set: qhull's facets
    (coincident planes merged), or when qhull refuses, the LP path's (enumerated facets, or
    joggled qhull for too many subsets) with the reason in ``notes``."""
    k, d = w.shape
    try:
        hull = ConvexHull(w)
        normals = hull.equations[:, :d]
        offsets = -hull.equations[:, d]
        normals, offsets = _merge_planes(normals, offsets, _scale(w))
        return normals, offsets, np.sort(hull.vertices), "qhull"
    except QhullError as exc:
        first = str(exc).strip().splitlines()[0] if str(exc).strip() else "QhullError"
        notes.append(f"qhull refused the set ({first}); LP path used")
    combos = math.comb(k, d)
    if combos <= FACET_ENUMERATION_LIMIT:
        normals, offsets = facets_by_enumeration(w)
    else:
        hull = ConvexHull(w, qhull_options="QJ")
        normals, offsets = _merge_planes(hull.equations[:, :d], -hull.equations[:, d], _scale(w))
        notes.append("too many subsets to enumerate: facets from qhull with joggled input")
    return normals, offsets, extreme_points_lp(w), "lp"


def wrench_hull(wrenches: np.ndarray) -> WrenchHull:
    """Convex hull, force closure, ε and the nearest facet of a finite wrench set.

    Parameters
    ----------
    wrenches : (k, d) float
        Unit contact wrenches (rows), e.g. from :func:`kcdesign.stability.wrench_matrix`.

    Returns
    -------
    WrenchHull
        With ``hull_method`` "qhull" normally and "lp" for degenerate sets; degenerate or
        refused sets never raise, they take the LP path and say so in ``notes``.

    Examples
    --------
    >>> import numpy as np
    >>> w = np.vstack([np.eye(3), -np.ones((1, 3)) / np.sqrt(3)])
    >>> h = wrench_hull(w)
    >>> h.force_closure, h.hull_method, round(h.epsilon, 6)
    (True, 'qhull', 0.250563)
    """
    w = np.asarray(wrenches, dtype=float)
    k, d = w.shape
    rank = affine_rank(w)
    notes: list[str] = []
    if k < d + 1 or rank < d:
        return _flat_hull(w, rank)
    margin = closure_margin(w)
    closed_lp = margin > CLOSURE_WEIGHT_TOL
    normals, offsets, vertices, method = _facets(w, notes)
    nearest = _nearest_facet(normals, offsets)
    closed_hull = bool(offsets[nearest] > HULL_INTERIOR_TOL)
    closed = closed_hull and closed_lp
    if closed_hull != closed_lp:
        notes.append(
            f"facets say {'closed' if closed_hull else 'open'} (nearest facet at "
            f"{offsets[nearest]:.3g}), the closure LP says "
            f"{'closed' if closed_lp else 'open'} (t = {margin:.3g}): reported not closed"
        )
    return WrenchHull(
        wrenches=w,
        force_closure=closed,
        epsilon=float(offsets[nearest]) if closed else 0.0,
        nearest_facet_normal=normals[nearest],
        hull_method=method,
        facet_normals=normals,
        facet_offsets=offsets,
        vertices=vertices,
        affine_rank=rank,
        closure_margin=margin,
        notes=tuple(notes),
    )


def cone_interior_margin(wrenches: np.ndarray, load: np.ndarray) -> float:
    """Optimum t of max t s.t. Σλ_i w_i = x, λ_i ≥ t, t ≤ ‖x‖ (HiGHS); −inf if infeasible.

    With full rank, t > 0 iff x lies in the interior of the cone spanned by the wrenches: the
    contacts can supply x plus any small extra wrench. Used with x = −w_g: the contacts can
    carry the part's weight and every small disturbance on top of it.
    """
    w = np.asarray(wrenches, dtype=float)
    x = np.asarray(load, dtype=float)
    k, d = w.shape
    size = float(np.linalg.norm(x))
    if size == 0.0:
        return closure_margin(w)
    c = np.zeros(k + 1)
    c[-1] = -1.0
    a_eq = np.hstack([w.T, np.zeros((d, 1))])
    a_ub = np.hstack([-np.eye(k), np.ones((k, 1))])
    lb, ub = np.r_[np.zeros(k), -np.inf], np.r_[np.full(k, np.inf), size]
    res = solve_lp(c, a_ub, np.zeros(k), a_eq, x, lb, ub, LP_OPTIONS)  # as linprog does
    return float(res.x[-1]) / size if res.success else -math.inf


def hull_section(hull: WrenchHull, axis: str = "x") -> np.ndarray:
    """Section of a planar (3-D) wrench hull through the origin, as an ordered polygon.

    ``axis="x"`` keeps (F_x, M_z/L_ref) on the plane F_y = 0 (thesis fig. 49), ``"y"`` keeps
    (F_y, M_z/L_ref) on F_x = 0 (fig. 50). Unlike the thesis's figures, which project the
    wrenches, this is the true section: a central section of the inscribed ball is a circle of
    radius ε inside it.

    Returns
    -------
    (v, 2) float
        Polygon vertices in counter-clockwise order (empty when the section is empty or the
        hull is flat).
    """
    from scipy.spatial import HalfspaceIntersection

    if hull.dimension != 3 or len(hull.facet_offsets) == 0:
        return np.zeros((0, 2))
    keep = [0, 2] if axis == "x" else [1, 2]
    a = hull.facet_normals[:, keep]
    b = hull.facet_offsets
    norm = np.linalg.norm(a, axis=1)
    live = norm > 1e-12
    if np.any(b[~live] < 0):
        return np.zeros((0, 2))
    a, b, norm = a[live], b[live], norm[live]
    res = linprog(
        [0.0, 0.0, -1.0],
        A_ub=np.column_stack([a, norm]),
        b_ub=b,
        bounds=[(None, None), (None, None), (0, None)],
        method="highs",
        options=LP_OPTIONS,
    )
    if res.status != 0 or res.x[2] <= 1e-12:
        return np.zeros((0, 2))
    hs = HalfspaceIntersection(np.column_stack([a, -b]), res.x[:2])
    pts = hs.intersections
    order = ConvexHull(pts).vertices  # counter-clockwise in 2-D
    return pts[order]


def _nearest_facet(normals: np.ndarray, offsets: np.ndarray) -> int:
    """Index of the facet nearest the origin; of tied facets (a symmetric grasp has several,
    within :data:`~kcdesign.tolerances.TIE_RTOL`) the one with the lexicographically smallest
    normal, so the reported direction does not depend on qhull's facet order or on the last bits
    of its arithmetic (which differ between CPUs)."""
    least = float(np.min(offsets))
    tied = np.flatnonzero(offsets <= least + TIE_RTOL * abs(least) + HULL_INTERIOR_TOL)
    if len(tied) == 1:
        return int(tied[0])
    rounded = np.round(normals[tied], 9)
    return int(tied[np.lexsort(rounded.T[::-1])[0]])

"""The layout metric of one set of four side contacts (SPEC S11–S14), plain and readable.

This module is the reference: one quadruple at a time, in plain Python and numpy, written to be
read beside SPEC.md. The search (:mod:`kcdesign.layout.search`) evaluates the same quantities in
a compiled kernel; the tests check that both agree.

Conventions (SPEC §0): points in the part frame, origin at the centre of mass, metres; outward
unit normals n; a contact pushes along f = −n. Only the in-plane (x, y) part of f acts in the
contact plane: a normal with n_z ≠ 0 is projected onto the plane and renormalised, so every line
of action carries a unit in-plane force. (A tilted face also pushes the part up or down; the three
bottom supports take that, and the layout metric ignores it, as the thesis does.)
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from kcdesign.defaults import TORQUE_LENGTH_M
from kcdesign.errors import InputError
from kcdesign.planar import lines_of_action, planar_wrenches
from kcdesign.tolerances import (
    HULL_INTERIOR_TOL,
    ICR_MERGE_RTOL,
    PARALLEL_SIN,
)

__all__ = [
    "DEFAULT_TORQUE_LENGTH_M",
    "lines_of_action",
    "planar_wrenches",
]

#: Default torque reference length L_ref, m (:data:`kcdesign.defaults.TORQUE_LENGTH_M`).
DEFAULT_TORQUE_LENGTH_M = TORQUE_LENGTH_M


def facet_distance(a: np.ndarray, b: np.ndarray, c: np.ndarray) -> float:
    """Distance from the origin to the plane through three wrenches (0 if they are collinear)."""
    return _facet_distance(
        np.asarray(a, dtype=float).tolist(),
        np.asarray(b, dtype=float).tolist(),
        np.asarray(c, dtype=float).tolist(),
    )


def _facet_distance(a, b, c) -> float:
    """:func:`facet_distance` of three 3-sequences of floats.

    np.cross and np.linalg.norm / np.dot written out: the same products and differences, and
    the sums in numpy's order for 3-vectors (x0 x0 + x1 x1, then + x2 x2), so the same bits;
    on arrays these calls cost most of :func:`evaluate_quadruple`.
    """
    a0, a1, a2 = a
    b0, b1, b2 = b
    c0, c1, c2 = c
    u0, u1, u2 = b0 - a0, b1 - a1, b2 - a2
    v0, v1, v2 = c0 - a0, c1 - a1, c2 - a2
    n0, n1, n2 = u1 * v2 - u2 * v1, u2 * v0 - u0 * v2, u0 * v1 - u1 * v0
    area2 = math.sqrt((n0 * n0 + n1 * n1) + n2 * n2)
    if area2 == 0.0:
        return 0.0
    bc0, bc1, bc2 = b1 * c2 - b2 * c1, b2 * c0 - b0 * c2, b0 * c1 - b1 * c0
    return abs((a0 * bc0 + a1 * bc1) + a2 * bc2) / area2


@dataclass(frozen=True)
class QuadrupleMetric:
    """The metric of one set of four side contacts (SPEC S11–S13).

    Attributes
    ----------
    icrs_m : (m, 2) float, m
        Distinct instantaneous centres of rotation (pairwise intersections of the lines of
        action; parallel pairs have none; coincident ones are counted once), m ≤ 6.
    moments_m : (m,) float, N·m per N
        Restoring moment M(c) = Σ_k |((p_k − c) × f_k)_z| about each ICR (S11).
    min_restoring_moment_m : float, N·m per N
        Q = min over the ICRs of M(c) (S12); 0 when there is no ICR (all lines parallel).
    force_closed : bool
        The origin lies strictly inside the hull of the four planar wrenches (S13a).
    epsilon : float
        Distance from the origin to the nearest facet of that hull (S13b), in wrench units
        (force per unit force, torque per L_ref); 0 when not force closed.
    barycentric : (4,) float
        λ with Σ λ_k w_k = 0, Σ λ_k = 1 (all > 0 iff force closed); used for the reactions (S14).
    """

    icrs_m: np.ndarray
    moments_m: np.ndarray
    min_restoring_moment_m: float
    force_closed: bool
    epsilon: float
    barycentric: np.ndarray


def evaluate_quadruple(
    points_xy: np.ndarray,
    forces_xy: np.ndarray,
    *,
    torque_length_m: float = DEFAULT_TORQUE_LENGTH_M,
) -> QuadrupleMetric:
    """Evaluate SPEC S11–S13 for four contacts, one step at a time (the reference).

    Parameters
    ----------
    points_xy : (4, 2) float, m
        Contact points relative to the centre of mass.
    forces_xy : (4, 2) float
        Unit in-plane force directions f = −n (see :func:`lines_of_action`).
    torque_length_m : float, m
        L_ref of the wrench's torque row.

    Returns
    -------
    QuadrupleMetric

    Raises
    ------
    InputError
        ``torque_length_m`` is not positive.

    References
    ----------
    .. [1] M. Kortman, MSc thesis, TU Delft 2023, §5.2 eqs. 7–8, §5.3.3 eqs. 18–19.
    .. [2] C. Ferrari, J. Canny, "Planning optimal grasps", Proc. IEEE ICRA 1992.

    Examples
    --------
    One contact on each edge of a 2 × 2 square, near opposite corners:

    >>> import numpy as np
    >>> p = np.array([[-0.9, -1.0], [-1.0, -0.9], [0.9, 1.0], [1.0, 0.9]])
    >>> f = np.array([[0.0, 1.0], [1.0, 0.0], [0.0, -1.0], [-1.0, 0.0]])
    >>> m = evaluate_quadruple(p, f, torque_length_m=1.0)
    >>> round(m.min_restoring_moment_m, 12), m.force_closed
    (3.6, True)
    """
    if not torque_length_m > 0:  # before any work (NaN too)
        raise InputError(
            f"torque_length_m must be positive, got {torque_length_m}", parameter="torque_length_m"
        )
    p = np.asarray(points_xy, dtype=float)
    f = np.asarray(forces_xy, dtype=float)
    # Python floats, one contact at a time: the arithmetic of the arrays, without their
    # per-call cost (this runs once per evaluation of the refinement)
    px, py = p[:, 0].tolist(), p[:, 1].tolist()
    fx, fy = f[:, 0].tolist(), f[:, 1].tolist()
    icrs = _distinct_icrs(p, f)
    moments = []
    for cx, cy in icrs:
        m = 0.0
        for k in range(4):
            m += abs((px[k] - cx) * fy[k] - (py[k] - cy) * fx[k])
        moments.append(m)
    moments = np.array(moments)
    q = float(moments.min()) if moments.size else 0.0

    # the planar wrenches (planar_wrenches' arithmetic), and the facet opposite each
    rows = [(fx[k], fy[k], (px[k] * fy[k] - py[k] * fx[k]) / torque_length_m) for k in range(4)]
    facets_w = [[rows[t] for t in others] for others in _OTHERS_LIST]
    # Barycentric coordinates of the origin in the tetrahedron w0..w3: λ_i ∝ the signed volume
    # with w_i replaced by the origin, (−1)^i det of the other three
    signed = np.linalg.det(np.array(facets_w)) * _ALTERNATE
    total = signed.sum()
    bary = signed / total if total != 0.0 else np.zeros(4)
    facets = [_facet_distance(*tri) for tri in facets_w]
    eps = min(facets)
    volumes = signed.tolist()
    closed = (all(v > 0 for v in volumes) or all(v < 0 for v in volumes)) and (
        eps > HULL_INTERIOR_TOL
    )
    return QuadrupleMetric(
        icrs_m=np.array(icrs).reshape(-1, 2),
        moments_m=moments,
        min_restoring_moment_m=q,
        force_closed=closed,
        epsilon=eps if closed else 0.0,
        barycentric=bary,
    )


#: The three others of each of the four (the facet opposite wrench i), and the sign (−1)^i.
_OTHERS_LIST = tuple(tuple(t for t in range(4) if t != i) for i in range(4))
_ALTERNATE = np.array([1.0, -1.0, 1.0, -1.0])


def _distinct_icrs(p: np.ndarray, f: np.ndarray) -> list[tuple[float, float]]:
    """The pairwise intersections of the four lines of action (S11's ICRs): none for a parallel
    pair, and one of those closer than ICR_MERGE_RTOL of the part size."""
    sizes = [abs(v) for v in p.ravel().tolist()]
    top = math.nan if any(v != v for v in sizes) else max(sizes)  # np.max: NaN wins
    scale = max(top, 1e-300)
    merge = ICR_MERGE_RTOL * scale
    px, py = p[:, 0].tolist(), p[:, 1].tolist()
    fx, fy = f[:, 0].tolist(), f[:, 1].tolist()
    icrs: list[tuple[float, float]] = []
    for i in range(4):
        for j in range(i + 1, 4):
            cross = fx[i] * fy[j] - fy[i] * fx[j]
            if abs(cross) < PARALLEL_SIN:
                continue  # parallel lines of action: no instantaneous centre
            s = ((px[j] - px[i]) * fy[j] - (py[j] - py[i]) * fx[j]) / cross
            cx, cy = px[i] + s * fx[i], py[i] + s * fy[i]
            # |c − e| as np.linalg.norm takes it (sqrt of the sum of squares)
            if all(math.sqrt((cx - ex) * (cx - ex) + (cy - ey) * (cy - ey)) > merge
                   for ex, ey in icrs):  # fmt: skip
                icrs.append((cx, cy))
    return icrs


@dataclass(frozen=True)
class NestingReactions:
    """Which side contact nests and what every side contact carries (SPEC S14).

    Attributes
    ----------
    nesting_position : int
        Position (0–3) in the quadruple of the contact that pushes with the nesting force.
    forces_n : (4,) float, N
        Contact force of each of the four side contacts (the nesting one carries F_n).
    candidates : (4,) float, N
        The largest reaction if contact k were the nesting one (inf where it cannot nest).
    """

    nesting_position: int
    forces_n: np.ndarray
    candidates: np.ndarray

    @property
    def max_force_n(self) -> float:
        """Largest side-contact force, N (feeds the indenter sizing)."""
        return float(self.forces_n.max())


def nesting_reactions(
    barycentric: np.ndarray, nesting_force_n: float, points_xy: np.ndarray | None = None
) -> NestingReactions:
    """Choose the nesting contact and solve the reactions of the other three (SPEC S14).

    With contact j pushing with F_n, the other three carry λ_k from
    Σ_{k≠j} λ_k w_k + F_n w_j = 0. Four wrenches in force closure span R³ with a one-dimensional
    null space, Σ β_k w_k = 0 with every β_k > 0 (the barycentric coordinates of the origin), so
    λ_k = F_n β_k / β_j: every contact can nest, all reactions are positive, and the largest
    reaction F_n max_k β_k / β_j is smallest for the contact with the largest β_j (whether or not
    the nesting contact's own F_n counts among the "reactions": the same j wins).

    Parameters
    ----------
    barycentric : (4,) float
        β of :class:`QuadrupleMetric` (Σ β_k w_k = 0, Σ β_k = 1).
    nesting_force_n : float, N
        F_n, the force the nesting contact pushes with.
    points_xy : (4, 2) float, optional, m
        The contact points: among contacts whose β are equal up to round-off (a symmetric set),
        the one farthest towards the upper right (largest x + y, then x) nests, so the choice
        does not depend on the order of the four (without points: the first).

    Returns
    -------
    NestingReactions

    Raises
    ------
    InputError
        When the barycentric coordinates are not all positive (not force closed).
    """
    beta = np.asarray(barycentric, dtype=float)
    b = beta.tolist()  # Python floats: the same arithmetic, without numpy's per-call cost
    if not all(v > 0 for v in b):
        raise InputError("the contacts are not in force closure, so no contact can nest (S14)")
    top = nesting_force_n * max(b)
    largest = [top / v for v in b]
    # np.argmin: the first NaN, else the first smallest
    j = next((k for k, v in enumerate(largest) if v != v), None)
    if j is None:
        j = min(range(len(b)), key=largest.__getitem__)
    if points_xy is not None:
        floor = b[j] * (1 - NESTING_TIE_RTOL)
        tied = np.array([k for k, v in enumerate(b) if v >= floor])
        if tied.size > 1:
            pts = np.asarray(points_xy, dtype=float)[:, :2]
            scale = max(float(np.abs(pts).max()), 1e-300) * NESTING_TIE_RTOL
            key = np.round((pts[tied, 0] + pts[tied, 1]) / scale), np.round(pts[tied, 0] / scale)
            j = int(tied[np.lexsort((-key[1], -key[0]))[0]])
    return NestingReactions(
        nesting_position=j, forces_n=nesting_force_n * beta / beta[j], candidates=np.array(largest)
    )


#: β within this relative difference are equal when choosing the nesting contact (S14).
NESTING_TIE_RTOL = 1e-9


def count_subsets(n: int, k: int = 4) -> int:
    """C(n, k) as an int (0 when n < k)."""
    return math.comb(n, k) if n >= k else 0

"""Can the part be released into a side layout? The first-order test, closed form (issue 11).

The release model is the placement stage's (:mod:`kcdesign.placement.clearance`): the part is
released shifted by δ along the nesting contact's outward normal n_j (δ ≥ 0: away from the
rigid contacts, so the nesting force pushes it home) and rotated by θ about the centre of mass.
To first order the clearance of rigid contact k (f_k = −n_k, p_k about the centre of mass) is

    d_k ≈ f_k · (δ n_j) + θ (p_k × f_k)_z = a_k · x,
    a_k = [−n_k · n_j, (p_k × f_k)_z / L],   x = (δ, L θ).

A layout with its nesting choice is **releasable** when some x with δ ≥ 0 makes every d_k > 0:
the three rows (and the half-plane δ ≥ 0) lie in an open half-plane. It is a property of the
layout, not of the offsets: when no such x exists no offset, however large, releases the part
without touching a rigid contact (a plate held on its two long faces, two rigid contacts below
and one above: d1 = δ + 17θ, d2 = δ − 17θ, d3 = −δ + 17θ in mm cannot all be positive).

The **margin** is max over unit x (δ ≥ 0) of min_k a_k · x / |a_k|: the sine of the angle by
which the best release direction clears the nearest row's boundary, so a value near 0 is
"barely releasable" (errors of the robot close a contact) and a negative one how far from
releasable. The maximum of a minimum of cosines over an arc is at one of finitely many angles
(a row's own direction, the bisectors of two rows, an end of the arc); all are evaluated, so
the answer is exact. The verdict does not depend on L; the margin is taken with L the set's own
size (the largest distance of a contact from the centre of mass), so it is the same at any
scale, and a rigid motion of the part (points, normals and centre of mass moved together)
changes neither.

>>> import numpy as np
>>> p = np.array([[17, -12.5], [-17, -12.5], [-17, 12.5], [17, 12.5]]) * 1e-3
>>> n = np.array([[0, -1], [0, -1], [0, 1], [0, 1.0]])
>>> check_release(p, n, 3).releasable   # the plate of issue 11
False
>>> die_p = np.array([[-8.5, -9], [9, 8.5], [5.65, 9], [-9, -5.65]]) * 1e-3
>>> die_n = np.array([[0, -1], [1, 0], [0, 1], [-1, 0.0]])
>>> r = check_release(die_p, die_n, 1)   # the case study's pinwheel
>>> r.releasable, round(r.margin, 3)
(True, 0.541)
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from typing import Any

import numpy as np

from kcdesign.planar import lines_of_action

#: A layout is releasable when its margin exceeds this (the sine of an angle, so 1e-9 rad):
#: a margin at round-off is a direction that only just touches a row's boundary, where the
#: first-order clearance is zero — a touch, not a release.
RELEASE_MARGIN_TOL = 1e-9
#: A row shorter than this (relative to the largest of the set) is zero: the contact's
#: clearance does not change to first order with δ or θ, so it cannot be opened.
ZERO_ROW_RTOL = 1e-9


@dataclass(frozen=True)
class Releasability:
    """The first-order release test of one side layout with its nesting contact.

    Attributes
    ----------
    releasable : bool
        Some release (δ ≥ 0, θ) opens every rigid side contact to first order.
    margin : float
        max over unit (δ, Lθ), δ ≥ 0, of min_k a_k · x / |a_k| (positive iff releasable;
        near 0: barely).
    offset_direction : (2,) float
        The best unit x = (δ, L θ): the release direction with that margin.
    rows : (3, 2) float
        a_k of the rigid contacts, in the order of the four without the nesting one.
    nesting_position : int
        Which of the four nests (0 … 3).
    """

    releasable: bool
    margin: float
    offset_direction: np.ndarray
    rows: np.ndarray
    nesting_position: int

    def to_dict(self) -> dict[str, Any]:
        """JSON-ready."""
        return {
            "releasable": self.releasable,
            "margin": self.margin,
            "offset_direction": self.offset_direction.tolist(),
            "nesting_position": self.nesting_position,
        }


def release_rows(points_xy_m, forces_xy, nesting_position, length_m: float | None = None
                 ) -> np.ndarray:  # fmt: skip
    """The rows a_k = [f_k · n_j, (p_k × f_k)_z / L] of the three rigid contacts.

    Parameters
    ----------
    points_xy_m : (..., 4, 2) float, m
        In-plane contact points about the centre of mass.
    forces_xy : (..., 4, 2) float
        Unit force directions f = −n (:func:`kcdesign.planar.lines_of_action`).
    nesting_position : (...) int
        The nesting contact of each set.
    length_m : float, optional, m
        L, the scale of the rotation column; default the set's own size, the largest distance
        of its four contacts from the centre of mass (so the margin is the same at any scale).

    Returns
    -------
    (..., 3, 2) float
    """
    p = np.asarray(points_xy_m, dtype=float)
    f = np.asarray(forces_xy, dtype=float)
    j = np.asarray(nesting_position, dtype=np.int64)
    others = np.array([[k for k in range(4) if k != i] for i in range(4)])[j]  # (..., 3)
    nj = -np.take_along_axis(f, j[..., None, None], axis=-2)  # (..., 1, 2): n_j = −f_j
    pk = np.take_along_axis(p, others[..., None], axis=-2)
    fk = np.take_along_axis(f, others[..., None], axis=-2)
    shift = np.sum(fk * nj, axis=-1)
    if length_m is None:
        length = np.max(np.linalg.norm(p, axis=-1), axis=-1)[..., None]
    else:
        length = np.asarray(length_m, dtype=float)
    turn = (pk[..., 0] * fk[..., 1] - pk[..., 1] * fk[..., 0]) / np.maximum(length, 1e-300)
    return np.stack([shift, turn], axis=-1)


def release_margins(rows: Any, *, zero_rows: str = "block") -> tuple[np.ndarray, np.ndarray]:
    """The margin and the best direction of each set of rows (exact; see the module).

    Parameters
    ----------
    rows : (..., k, 2) float
        a_k per set (:func:`release_rows`).
    zero_rows : {"block", "ignore"}
        A zero row (a contact whose line runs through the centre of mass across n_j: no
        release opens it to first order, and to second order a turn closes it) blocks the set
        (margin −1), or is left out (the candidate grid's mid-face points, which the
        refinement moves off; the search ranks with "ignore" and the refined set is checked
        with "block").

    Returns
    -------
    margin : (...) float
        max over unit x with x_0 ≥ 0 of min_k a_k · x / |a_k|; −1 when a row is zero (a
        contact that no release opens to first order).
    direction : (..., 2) float
        The maximising unit x.
    """
    a = np.asarray(rows, dtype=float)
    length = np.linalg.norm(a, axis=-1)
    small = length <= ZERO_ROW_RTOL * np.max(length, axis=-1, keepdims=True)
    zero = np.max(length, axis=-1) == 0
    if zero_rows == "ignore":  # a copy of the longest row in its place leaves the minimum
        longest = np.take_along_axis(a, np.argmax(length, axis=-1)[..., None, None], axis=-2)
        a = np.where(small[..., None], longest, a)
    else:
        zero |= np.any(small, axis=-1)
    phi = np.arctan2(a[..., 1], a[..., 0])  # (..., k)
    k = phi.shape[-1]
    i, m = np.triu_indices(k, 1)
    mid = 0.5 * (phi[..., i] + phi[..., m])
    ends = np.broadcast_to(np.array([-0.5, 0.5]) * np.pi, (*phi.shape[:-1], 2))
    psi = np.concatenate([phi, mid, mid + np.pi, ends], axis=-1)  # (..., c) candidates
    x = np.stack([np.cos(psi), np.sin(psi)], axis=-1)
    allowed = x[..., 0] >= -1e-12  # δ ≥ 0
    score = np.min(np.cos(psi[..., :, None] - phi[..., None, :]), axis=-1)  # (..., c)
    score = np.where(allowed, score, -np.inf)
    best = np.argmax(score, axis=-1)
    margin = np.take_along_axis(score, best[..., None], axis=-1)[..., 0]
    direction = np.take_along_axis(x, best[..., None, None], axis=-2)[..., 0, :]
    margin = np.where(zero, -1.0, margin)
    return margin, direction


def check_release(
    points_m: Any,
    normals: Any,
    nesting_position: int,
    *,
    length_m: float | None = None,
    centre_m: Any = None,
    min_margin: float = RELEASE_MARGIN_TOL,
) -> Releasability:
    """The first-order release test of four side contacts with contact ``nesting_position``
    nesting (see the module for the model).

    Parameters
    ----------
    points_m : (4, 2) or (4, 3) float, m
        Contact points (part frame).
    normals : (4, 2) or (4, 3) float
        Outward normals (projected onto the plane, as the layout does).
    nesting_position : int
        Which of the four nests (0 … 3).
    length_m : float, optional, m
        L of the rotation column (the margin's scale; the verdict does not depend on it);
        default the set's size (:func:`release_rows`).
    centre_m : (2,) or (3,) float, optional, m
        The centre of mass the part turns about (default the origin: the part frame's).
    min_margin : float
        Releasable means a margin above this (the layout search uses its S13 margin).

    Returns
    -------
    Releasability
    """
    pxy, fxy = lines_of_action(points_m, normals)
    if centre_m is not None:
        pxy = pxy - np.asarray(centre_m, dtype=float)[:2]
    rows = release_rows(pxy, fxy, int(nesting_position), length_m)
    margin, direction = release_margins(rows)
    return Releasability(
        releasable=bool(margin > max(min_margin, RELEASE_MARGIN_TOL)),
        margin=float(margin),
        offset_direction=direction,
        rows=rows,
        nesting_position=int(nesting_position),
    )


def all_nesting_margins(
    points_xy_m, forces_xy, length_m: float | None = None, *, zero_rows: str = "block"
) -> np.ndarray:
    """The release margin of each set for each of its four possible nesting contacts.

    Parameters
    ----------
    points_xy_m, forces_xy : (S, 4, 2) float
        As :func:`release_rows`.
    length_m : float, optional, m
        As :func:`release_rows` (default each set's size).
    zero_rows : {"block", "ignore"}
        As :func:`release_margins`.

    Returns
    -------
    (S, 4) float
    """
    p = np.asarray(points_xy_m, dtype=float)
    f = np.asarray(forces_xy, dtype=float)
    s = p.shape[0]
    # the four choices at once (rows of each choice as a batch axis): the same products, sums and
    # angles as one choice at a time, so the same bits, in one pass of small numpy calls
    # instead of four (the refinement and the search call this once per set, thousands of µs)
    p4 = np.broadcast_to(p[:, None], (s, 4, *p.shape[1:]))
    f4 = np.broadcast_to(f[:, None], (s, 4, *f.shape[1:]))
    rows = release_rows(p4, f4, np.broadcast_to(_CHOICES, (s, 4)), length_m)
    return release_margins(rows, zero_rows=zero_rows)[0]


_CHOICES = np.arange(4, dtype=np.int64)


#: The three rigid contacts of each nesting choice j (the four without j, in order).
_OTHERS = np.array([[k for k in range(4) if k != j] for j in range(4)])
#: The pairs of rows whose bisectors are candidates (np.triu_indices(3, 1)).
_PAIR_I, _PAIR_M = np.triu_indices(3, 1)
_ENDS = np.broadcast_to(np.array([-0.5, 0.5]) * np.pi, (4, 2))
_FOUR = np.arange(4)
_ROW_J = _FOUR[:, None]


def nesting_margins_one(points_xy_m, forces_xy, *, zero_rows: str = "block") -> np.ndarray:
    """:func:`all_nesting_margins` of one set, its four choices in one pass of small arrays.

    The same elementwise operations as :func:`release_rows` and :func:`release_margins` (so
    the same bits: tests/layout/test_single_set.py), without their general-shape machinery
    (index tables, take_along_axis, the offset direction), which costs ~50× the arithmetic on
    one set; the refinement checks one set per evaluation.

    Parameters
    ----------
    points_xy_m, forces_xy : (4, 2) float
        As :func:`release_rows`, one set; L is the set's size.
    zero_rows : {"block", "ignore"}
        As :func:`release_margins`.

    Returns
    -------
    (4,) float
    """
    # ufuncs and their reduce directly (np.sum, np.max, np.linalg.norm(axis=-1) are these
    # reductions behind Python wrappers); f_k · n_j and (p_k × f_k)_z / L of all sixteen pairs
    # first, then the three rigid rows of each choice picked out
    p = np.asarray(points_xy_m, dtype=float)
    f = np.asarray(forces_xy, dtype=float)
    table = np.empty((4, 4, 2))
    np.add.reduce(f[None, :, :] * -f[:, None, :], axis=-1, out=table[..., 0])  # [j, k]
    length = np.maximum(np.maximum.reduce(np.sqrt(np.add.reduce(p * p, axis=-1))), 1e-300)
    table[..., 1] = (p[:, 0] * f[:, 1] - p[:, 1] * f[:, 0]) / length
    a = table[_ROW_J, _OTHERS]  # (4, 3, 2): the rows of each choice
    size = np.sqrt(np.add.reduce(a * a, axis=-1))  # (4, 3)
    longest = np.maximum.reduce(size, axis=-1)
    small = size <= ZERO_ROW_RTOL * longest[:, None]
    zero = longest == 0
    if zero_rows == "ignore":
        a = np.where(small[..., None], a[_FOUR, np.argmax(size, axis=-1)][:, None, :], a)
    else:
        zero |= np.logical_or.reduce(small, axis=-1)
    phi = np.arctan2(a[..., 1], a[..., 0])  # (4, 3)
    psi = np.empty((4, 11))  # candidates: the rows, the bisectors and their opposites, the ends
    psi[:, :3] = phi
    np.multiply(0.5, phi[:, _PAIR_I] + phi[:, _PAIR_M], out=psi[:, 3:6])
    np.add(psi[:, 3:6], np.pi, out=psi[:, 6:9])
    psi[:, 9:] = _ENDS
    score = np.minimum.reduce(np.cos(psi[..., :, None] - phi[..., None, :]), axis=-1)
    score[~(np.cos(psi) >= -1e-12)] = -np.inf  # δ ≥ 0 only (NaN: not allowed, as there)
    margin = score[_FOUR, np.argmax(score, axis=-1)]
    margin[zero] = -1.0
    return margin


def choose_releasable_nesting(
    preferred: int, margins: Any, largest_reaction: Any, min_margin: float = RELEASE_MARGIN_TOL
) -> int | None:
    """The nesting contact of a set under the release rule, or None when none releases.

    S14's choice (``preferred``: the smallest largest reaction) when it is releasable; else
    the releasable one with the smallest largest reaction (all four have positive reactions in
    force closure, S14); None when no choice is releasable.

    Parameters
    ----------
    preferred : int
        S14's nesting position.
    margins : (4,) float
        Release margin of each choice (:func:`all_nesting_margins`).
    largest_reaction : (4,) float
        The largest contact force with each choice nesting (``NestingReactions.candidates``).
    min_margin : float
        Releasable means a margin above this.
    """
    least = max(min_margin, RELEASE_MARGIN_TOL)
    ok = [m > least for m in np.asarray(margins, dtype=float).tolist()]
    if ok[preferred]:
        return int(preferred)
    if not any(ok):
        return None
    largest = np.asarray(largest_reaction, dtype=float).tolist()
    cost = [r if good else math.inf for r, good in zip(largest, ok, strict=True)]
    return _first_smallest(cost)


def _first_smallest(values: list[float]) -> int:
    """np.argmin of a list: the first smallest, or the first NaN."""
    for k, v in enumerate(values):
        if v != v:
            return k
    return min(range(len(values)), key=values.__getitem__)


@dataclass(frozen=True)
class NestingChoice:
    """The nesting contact of a force-closed set under the release rule, with its forces.

    Attributes
    ----------
    nesting_position : int
        0 … 3 (S14's choice when the part can be released into the set with it).
    forces_n : (4,) float, N
        Contact forces for the run's nesting force (S14: F_n β_k / β_j).
    margin : float
        The release margin with that nesting contact.
    releasable : bool
        Some choice is releasable (else ``nesting_position`` is S14's and ``margin`` its).
    """

    nesting_position: int
    forces_n: np.ndarray
    margin: float
    releasable: bool


def choose_nesting(
    barycentric: Any, points_xy_m: Any, forces_xy: Any, options: Any, *, zero_rows: str = "block"
) -> NestingChoice:
    """S14's nesting contact, or the releasable one with the smallest largest reaction.

    Parameters
    ----------
    barycentric : (4,) float
        β of the set's wrenches (all positive: force closed).
    points_xy_m, forces_xy : (4, 2) float
        The lines of action (:func:`kcdesign.planar.lines_of_action`).
    options : kcdesign.layout.search.LayoutOptions
        Its ``nesting_force_n`` and ``min_release_margin`` (None: S14's choice).
    zero_rows : {"block", "ignore"}
        As :func:`release_margins` ("ignore": a grid set the refinement will move).
    """
    from kcdesign.layout.metric import nesting_reactions

    pxy = np.asarray(points_xy_m, dtype=float)
    fxy = np.asarray(forces_xy, dtype=float)
    nesting_force_n = float(options.nesting_force_n)
    nest = nesting_reactions(barycentric, nesting_force_n, pxy)
    margins = nesting_margins_one(pxy, fxy, zero_rows=zero_rows)
    least = release_min_margin(options)
    if least is None:  # the rule is off: S14's choice
        k = nest.nesting_position
        return NestingChoice(k, nest.forces_n, float(margins[k]), bool(margins[k] > 0))
    j = choose_releasable_nesting(nest.nesting_position, margins, nest.candidates, least)
    if j is None or j == nest.nesting_position:
        k = nest.nesting_position
        return NestingChoice(k, nest.forces_n, float(margins[k]), j is not None)
    beta = np.asarray(barycentric, dtype=float)
    return NestingChoice(j, nesting_force_n * beta / beta[j], float(margins[j]), True)


#: The release margin a layout search asks of a set by default (``LayoutOptions.
#: min_release_margin``): sin 3.4°. The first-order test is exact, but the placement stage
#: releases with offsets of a few σ of the robot's errors (thesis §6.6.2), so a direction that
#: clears a rigid contact's boundary by a sliver opens it by less than the errors. Measured on
#: the plate of issue 11 (40 × 25 mm, default errors 10 µm and 0.007°, offsets adopted by the
#: run): a set with margin 0.040 released in 48 % of the placements; sets with 0.0998 (coarse
#: export) and 0.1006 (fine) in the required 99.7 %. 0.06 lies between, below both exports'
#: set so the choice does not change with the tessellation; the examples' chosen sets have
#: 0.54 (the case study), 0.46 (L-bracket) and 0.16 (hex holder).
MIN_RELEASE_MARGIN = 0.06


def release_min_margin(options: Any) -> float | None:
    """The release margin a search asks of a set (``options.min_release_margin``; None: the
    release rule is off)."""
    return getattr(options, "min_release_margin", MIN_RELEASE_MARGIN)

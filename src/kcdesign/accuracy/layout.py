"""Accuracy in the layout: the tolerance sensitivity of candidate side layouts (SPEC S17, S18).

For each set of four side contacts and a choice of the nesting contact, the three others and
the three bottom supports are the rigid contacts of S16. A set is scored by

- the rotation per µm of part size error, |ω_z| per metre of size error (S17's size error);
- the rotation per kelvin for a given CTE mismatch (S18);
- the in-plane pose σ at a point for an independent σ per contact (S17);

and it can nest when a nesting force at its nesting contact is carried by positive reactions of
the three rigid side contacts (S14, here from the 6 × 6 constraint matrix: ``Gᵀ λ = −g_j``).
Everything is vectorised over the sets (stacks of 6 × 6 solves).

:func:`find_least_sensitive_layout` enumerates every quadruple of a candidate set with every
nesting choice and returns the least sensitive one that nests, with ε above the margin and
(when an indenter body is given) room for the indenters. On a part whose shape lets one nesting
contact push into a corner, that is a 2-1 datum (two contacts on one face, one on the adjacent
face), which turns a size error into a pure translation; on a plain box no single side contact
can push into a corner, and the least sensitive layout is the one with the longest lever
between the contacts on opposite faces.
"""

from __future__ import annotations

import functools
import math
from dataclasses import dataclass
from typing import Any

import numpy as np

from kcdesign.accuracy.constraint import constraint_matrix, point_jacobian
from kcdesign.accuracy.thermal import thermal_shifts
from kcdesign.errors import InputError

#: A rigid side contact's reaction must exceed this fraction of the nesting force for the set to
#: nest (a reaction of 1e-9 F_n is a contact that barely touches: not a layout).
MIN_REACTION_FRACTION = 1e-6

#: A 6 × 6 constraint matrix whose reciprocal condition number is below this is singular here
#: (a free motion); its scores are NaN.
SINGULAR_RCOND = 1e-12

#: Sets per vectorised chunk (memory ~ chunk × 4 nesting choices × 6 × 6 floats × a few).
CHUNK = 20_000

#: Two sets are equally sensitive (a tie) within this relative difference: contact positions
#: from a mesh carry float32 round-off (~1e-7 relative), which TIE_RTOL (1e-9) would separate.
SENSITIVITY_TIE_RTOL = 1e-6

#: Equally sensitive sets (ties within SENSITIVITY_TIE_RTOL) compared for the largest restoring
#: moment; a 2-1 datum on a part with long faces has thousands of ties, and Q varies smoothly.
MAX_TIES = 200

#: The largest number of (quadruple, nesting) sets the search scores (~15 s on the shared
#: 2-core machine for 4.3e7); above it the candidates are thinned evenly (and the result says so).
MAX_SETS = 50_000_000

OBJECTIVES = ("rotation_per_size_error", "rotation_per_kelvin", "point_sd")

#: How many nestable sets, best first, :func:`find_least_sensitive_layout` checks for margin
#: and room.
SHORTLIST = 2000


@dataclass(frozen=True)
class LayoutScoring:
    """What a side layout is scored for (S17, S18) and the L_ref of its ε (S13b).

    Attributes
    ----------
    point_m : (3,) float, m
        The point whose σ is scored.
    position_sd_m : float, m
        σ per contact along its normal.
    cte_mismatch_per_k : float, 1/K
        α_carrier − α_part, for the rotation per kelvin.
    torque_length_m : float, m
        L_ref of Q and ε (thesis 1 mm).
    """

    point_m: Any = (0.0, 0.0, 0.0)
    position_sd_m: float = 1e-6
    cte_mismatch_per_k: float = 0.0
    torque_length_m: float = 1e-3


@dataclass(frozen=True)
class LayoutScores:
    """Sensitivity of many layouts; arrays of shape (S,) (NaN where a layout is singular).

    Attributes
    ----------
    rotation_per_size_error : float, rad per m of size error (µrad/µm numerically)
    rotation_per_kelvin : float, rad/K, signed, for the given CTE mismatch
    point_sd_m : float, m
        In-plane σ at the point, √(σ_x² + σ_y²), for ``position_sd_m`` per contact.
    nests : bool
        The rigid side contacts carry the nesting force with positive reactions.
    reactions : (S, 3) float
        Their reactions per unit nesting force.
    """

    rotation_per_size_error: np.ndarray
    rotation_per_kelvin: np.ndarray
    point_sd_m: np.ndarray
    nests: np.ndarray
    reactions: np.ndarray

    def objective(self, name: str) -> np.ndarray:
        """The named score, smaller is better (the rotation per kelvin by magnitude)."""
        return _objective(self, name)


def _objective(scores: Any, name: str) -> np.ndarray:
    """:meth:`LayoutScores.objective` of anything with its three score fields (a
    :class:`_RigidScores` reads only the one asked for)."""
    if name == "rotation_per_size_error":
        return scores.rotation_per_size_error
    if name == "rotation_per_kelvin":
        return np.abs(scores.rotation_per_kelvin)
    if name == "point_sd":
        return scores.point_sd_m
    raise InputError(f"accuracy objective must be one of {', '.join(OBJECTIVES)}, got {name!r}")


def score_layouts(
    side_points_m: Any,
    side_normals: Any,
    nesting_position: Any,
    bottom_points_m: Any,
    *,
    bottom_normals: Any | None = None,
    point_m: Any = (0.0, 0.0, 0.0),
    position_sd_m: float = 1e-6,
    cte_mismatch_per_k: float = 0.0,
) -> LayoutScores:
    """Score stacks of side layouts by their tolerance sensitivity (vectorised).

    Parameters
    ----------
    side_points_m : (S, 4, 3) float, m
    side_normals : (S, 4, 3) float
        Outward unit normals.
    nesting_position : (S,) int
        Which of the four (0–3) nests; the other three are rigid.
    bottom_points_m : (3, 3) float, m
        The bottom supports (shared by all sets).
    bottom_normals : (3, 3) float, optional
        Default −z.
    point_m : (3,) float, m
        The point whose σ is scored.
    position_sd_m : float, m
        σ per contact along its normal.
    cte_mismatch_per_k : float, 1/K
        α_carrier − α_part, for the rotation per kelvin.

    Returns
    -------
    LayoutScores
    """
    p = np.asarray(side_points_m, dtype=float)
    n = np.asarray(side_normals, dtype=float)
    j = np.asarray(nesting_position, dtype=int)
    if p.ndim != 3 or p.shape[1:] != (4, 3) or n.shape != p.shape or j.shape != p.shape[:1]:
        raise InputError(
            "side layouts: give (S, 4, 3) points and normals and (S,) nesting positions, got "
            f"{p.shape}, {n.shape}, {j.shape}"
        )
    if np.any((j < 0) | (j > 3)):
        raise InputError("nesting positions must be 0..3")
    b = np.asarray(bottom_points_m, dtype=float).reshape(3, 3)
    bn = np.tile([0.0, 0.0, -1.0], (3, 1)) if bottom_normals is None else bottom_normals
    bn = np.asarray(bn, dtype=float).reshape(3, 3)
    s = p.shape[0]
    keep = np.array([[k for k in range(4) if k != jj] for jj in range(4)])[j]  # (S, 3)
    rows = np.arange(s)[:, None]
    rp, rn = p[rows, keep], n[rows, keep]  # (S, 3, 3)
    g_side = constraint_matrix(rp, rn)[..., _PERM]  # columns x, y, rz | z, rx, ry
    g_bot = constraint_matrix(b, bn)[:, _PERM]
    g_nest = constraint_matrix(p[np.arange(s), j], n[np.arange(s), j])[:, _PERM]  # (S, 6)
    scoring = LayoutScoring(point_m, position_sd_m, cte_mismatch_per_k)
    heat_side, heat_bot = thermal_shifts(rp, rn, 1.0), thermal_shifts(b, bn, 1.0)
    length = max(float(np.abs(p).max()), 1e-300)
    if np.abs(g_bot[:, :3]).max() > 0.0:  # tilted supports couple the plane: 6 x 6 solves
        return _score_general(g_side, heat_side, g_bot, heat_bot, g_nest, scoring, length)
    core = _score_rigid(g_side, heat_side, g_bot, heat_bot, scoring, length)
    lam = -(g_nest[:, None, :3] @ core.a_inv)[:, 0]  # Aᵀ λ = −g_j (in-plane rows)
    return LayoutScores(
        rotation_per_size_error=core.rotation_per_size_error,
        rotation_per_kelvin=core.rotation_per_kelvin,
        point_sd_m=core.point_sd_m,
        nests=core.ok & np.all(lam > MIN_REACTION_FRACTION, axis=1),
        reactions=lam,
    )


class _RigidScores:
    """Scores of stacks of three rigid side rows (see :func:`_score_rigid`): ``a_inv`` and
    ``ok`` at once, each score when first read (the shortlist reads one of the three; each is
    the same expression whenever it is computed, so the same bits)."""

    def __init__(
        self,
        a_inv: np.ndarray,
        ok: np.ndarray,
        parts: tuple[np.ndarray, np.ndarray, np.ndarray, np.ndarray, LayoutScoring],
    ) -> None:
        self.a_inv, self.ok = a_inv, ok
        self._c_mat, self._heat_side, self._g_bot, self._heat_bot, self._scoring = parts

    @functools.cached_property
    def _nan(self) -> np.ndarray:
        return np.where(self.ok, 1.0, np.nan)

    @functools.cached_property
    def _bb_inv(self) -> np.ndarray:
        return np.linalg.inv(self._g_bot[:, 3:])

    @functools.cached_property
    def rotation_per_size_error(self) -> np.ndarray:
        size_u1 = -0.5 * self.a_inv.sum(axis=2)  # S17: every side face d/2 further out
        return np.abs(size_u1[:, 2]) * self._nan

    @functools.cached_property
    def rotation_per_kelvin(self) -> np.ndarray:
        u2 = self._bb_inv @ self._heat_bot
        heat_u1 = (self.a_inv @ (self._heat_side - self._c_mat @ u2)[..., None])[..., 0]
        return heat_u1[:, 2] * self._scoring.cte_mismatch_per_k * self._nan

    @functools.cached_property
    def point_sd_m(self) -> np.ndarray:
        pt = np.asarray(self._scoring.point_m, dtype=float).reshape(3)
        p1 = np.array([[1.0, 0.0, -pt[1]], [0.0, 1.0, pt[0]]])
        p2 = np.array([[0.0, 0.0, pt[2]], [0.0, -pt[2], 0.0]])
        bb_inv = self._bb_inv
        m1 = p1 @ self.a_inv  # (S, 2, 3): in-plane motion of the point per side-contact shift
        m2 = -(m1 @ self._c_mat) @ bb_inv + p2 @ bb_inv  # ... per support shift
        sd = self._scoring.position_sd_m * np.sqrt(
            (m1**2).sum(axis=(1, 2)) + (m2**2).sum(axis=(1, 2))
        )
        return sd * self._nan


def _score_rigid(
    g_side: np.ndarray,
    heat_side: np.ndarray,
    g_bot: np.ndarray,
    heat_bot: np.ndarray,
    scoring: LayoutScoring,
    length: float,
) -> _RigidScores:
    """Scores of stacks of three rigid side rows (S, 3, 6; column order :data:`_PERM`) with the
    three supports (whose rows touch only z, rx, ry); ``heat_*`` their thermal shifts per unit
    strain, ``length`` the scale of the rotation column.

    G = [[A, C], [0, Bb]] is block triangular, so G⁻¹ = [[A⁻¹, −A⁻¹ C Bb⁻¹], [0, Bb⁻¹]] and
    only the 3 × 3 A differs between sets.
    """
    a_mat, c_mat = g_side[..., :3], g_side[..., 3:]
    a_inv, ok = _inverse3(a_mat, np.array([1.0, 1.0, 1.0 / length]))
    return _RigidScores(a_inv, ok, (c_mat, heat_side, g_bot, heat_bot, scoring))


#: Column order of the block form: in-plane (x, y, rz), then out-of-plane (z, rx, ry).
_PERM = np.array([0, 1, 5, 2, 3, 4])


def _inverse3(a: np.ndarray, col_scale: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """Stacked 3 × 3 inverses by the adjugate, and which are regular.

    A matrix counts as singular when |det| of its column-scaled form is below
    :data:`SINGULAR_RCOND` times the product of its row norms (Hadamard's bound); its inverse
    is replaced by the identity (its scores become NaN).
    """
    c0, c1, c2 = a[..., :, 0], a[..., :, 1], a[..., :, 2]
    adj = np.empty(a.shape)
    _cross(c1, c2, adj[:, 0])
    _cross(c2, c0, adj[:, 1])
    _cross(c0, c1, adj[:, 2])
    det = (c0 * adj[:, 0]).sum(axis=1)
    scaled = a * col_scale
    bound = np.prod(np.linalg.norm(scaled, axis=-1), axis=-1)
    ok = np.abs(det * np.prod(col_scale)) > SINGULAR_RCOND * bound
    safe = np.where(ok, det, 1.0)
    inv = adj / safe[:, None, None]
    return np.where(ok[:, None, None], inv, np.eye(3)), ok


def _cross(u: np.ndarray, v: np.ndarray, out: np.ndarray) -> None:
    """``out[:] = np.cross(u, v)`` for (S, 3) rows: the products and differences np.cross
    forms (u₁v₂ − u₂v₁, u₂v₀ − u₀v₂, u₀v₁ − u₁v₀), so the same bits, without its per-call
    axis handling and copies."""
    u0, u1, u2 = u[:, 0], u[:, 1], u[:, 2]
    v0, v1, v2 = v[:, 0], v[:, 1], v[:, 2]
    np.subtract(u1 * v2, u2 * v1, out=out[:, 0])
    np.subtract(u2 * v0, u0 * v2, out=out[:, 1])
    np.subtract(u0 * v1, u1 * v0, out=out[:, 2])


def _score_general(
    g_side: np.ndarray,
    heat_side: np.ndarray,
    g_bot: np.ndarray,
    heat_bot: np.ndarray,
    g_nest: np.ndarray,
    scoring: LayoutScoring,
    length: float,
) -> LayoutScores:
    """The same scores with stacked 6 × 6 solves (supports whose normals are not ±z)."""
    s = g_side.shape[0]
    g = np.empty((s, 6, 6))
    g[:, :3], g[:, 3:] = g_side, g_bot
    scale = np.r_[1.0, 1.0, 1.0 / length, 1.0, 1.0 / length, 1.0 / length]
    gs = g * scale
    det = np.linalg.det(gs)
    ok = np.abs(det) > SINGULAR_RCOND * np.prod(np.linalg.norm(gs, axis=-1), axis=-1)
    g = np.where(ok[:, None, None], g, np.eye(6))
    inv = np.linalg.inv(g)
    size = np.r_[np.full(3, -0.5), np.zeros(3)]
    heat = np.concatenate([heat_side, np.tile(heat_bot, (s, 1))], axis=1)
    q_size = inv @ size
    q_heat = np.einsum("sij,sj->si", inv, heat)
    lam = -np.einsum("sji,sj->si", inv, g_nest)
    pt = np.asarray(scoring.point_m, dtype=float).reshape(3)
    bp = point_jacobian(pt)[:2][:, _PERM]
    m = np.einsum("ij,sjk->sik", bp, inv)
    sd = scoring.position_sd_m * np.sqrt(np.einsum("sik,sik->s", m, m))
    nan = np.where(ok, 1.0, np.nan)
    return LayoutScores(
        rotation_per_size_error=np.abs(q_size[:, 2]) * nan,
        rotation_per_kelvin=q_heat[:, 2] * scoring.cte_mismatch_per_k * nan,
        point_sd_m=sd * nan,
        nests=ok & np.all(lam[:, :3] > MIN_REACTION_FRACTION, axis=1),
        reactions=lam[:, :3],
    )


@dataclass(frozen=True)
class LayoutAccuracy:
    """The accuracy of one side layout and what it gives up (the report's comparison row).

    Attributes
    ----------
    indices : tuple of 4 int
        Candidate rows (for a search result) or 0..3 (for a given layout).
    nesting_index : int
        Row of the nesting contact (one of ``indices``).
    points_m, normals : (4, 3) float
    rotation_per_size_error : float, rad/m (µrad per µm)
    rotation_per_kelvin : float, rad/K
    point_sd_m : float, m
    min_restoring_moment_m : float, N·m per N
        Q of the set (S12).
    epsilon : float
        ε of the set (S13b) with the given L_ref.
    """

    indices: tuple[int, ...]
    nesting_index: int
    points_m: np.ndarray
    normals: np.ndarray
    rotation_per_size_error: float
    rotation_per_kelvin: float
    point_sd_m: float
    min_restoring_moment_m: float
    epsilon: float

    def to_dict(self) -> dict[str, Any]:
        return {
            "indices": list(self.indices),
            "nesting_index": self.nesting_index,
            "points_mm": (self.points_m * 1e3).tolist(),
            "normals": self.normals.tolist(),
            "rotation_urad_per_um": self.rotation_per_size_error,
            "rotation_urad_per_k": self.rotation_per_kelvin * 1e6,
            "point_sd_um": self.point_sd_m * 1e6,
            "min_restoring_moment": self.min_restoring_moment_m * 1e3,
            "min_restoring_moment_unit": "N*mm per N",
            "epsilon": self.epsilon,
        }


def _metric(points_m, normals, torque_length_m):
    from kcdesign.layout.metric import evaluate_quadruple, lines_of_action

    pxy, fxy = lines_of_action(points_m, normals)
    return evaluate_quadruple(pxy, fxy, torque_length_m=torque_length_m)


def layout_accuracy(
    side_points_m: Any,
    side_normals: Any,
    nesting_position: int,
    bottom_points_m: Any,
    *,
    indices: tuple[int, ...] = (0, 1, 2, 3),
    scoring: LayoutScoring | None = None,
) -> LayoutAccuracy:
    """Sensitivity, Q and ε of one side layout (four contacts, one of them nesting).

    ``scoring`` (default :class:`LayoutScoring` ()) gives the point, σ per contact, CTE
    mismatch and L_ref; ``indices`` names the four contacts (candidate rows).
    """
    scoring = LayoutScoring() if scoring is None else scoring
    p = np.asarray(side_points_m, dtype=float).reshape(4, 3)
    n = np.asarray(side_normals, dtype=float).reshape(4, 3)
    sc = score_layouts(
        p[None],
        n[None],
        [nesting_position],
        bottom_points_m,
        point_m=scoring.point_m,
        position_sd_m=scoring.position_sd_m,
        cte_mismatch_per_k=scoring.cte_mismatch_per_k,
    )
    met = _metric(p, n, scoring.torque_length_m)
    return LayoutAccuracy(
        indices=tuple(int(i) for i in indices),
        nesting_index=int(indices[nesting_position]),
        points_m=p,
        normals=n,
        rotation_per_size_error=float(sc.rotation_per_size_error[0]),
        rotation_per_kelvin=float(sc.rotation_per_kelvin[0]),
        point_sd_m=float(sc.point_sd_m[0]),
        min_restoring_moment_m=float(met.min_restoring_moment_m),
        epsilon=float(met.epsilon),
    )


@dataclass(frozen=True)
class LeastSensitiveLayout:
    """Result of :func:`find_least_sensitive_layout`.

    Attributes
    ----------
    best : LayoutAccuracy or None
        None when no set qualifies; ``message`` says why.
    objective : str
    sets_tried : int
        Quadruples × nesting choices scored.
    nestable : int
        Of those, the ones whose rigid side contacts carry the nesting force.
    rejected_margin, rejected_room : int
        Shortlisted sets dropped for ε ≤ margin or for indenters without room.
    message : str
    candidates_used : int
        Candidates searched (fewer than given when thinned to :data:`MAX_SETS` sets).
    """

    best: LayoutAccuracy | None
    objective: str
    sets_tried: int
    nestable: int
    rejected_margin: int
    rejected_room: int
    message: str = ""
    candidates_used: int = 0

    def to_dict(self) -> dict[str, Any]:
        return {
            "best": None if self.best is None else self.best.to_dict(),
            "objective": self.objective,
            "sets_tried": self.sets_tried,
            "nestable": self.nestable,
            "rejected_margin": self.rejected_margin,
            "rejected_room": self.rejected_room,
            "message": self.message,
            "candidates_used": self.candidates_used,
        }


def find_least_sensitive_layout(
    candidate_points_m: Any,
    candidate_normals: Any,
    bottom_points_m: Any,
    *,
    objective: str = "rotation_per_size_error",
    scoring: LayoutScoring | None = None,
    margin: float = 0.01,
    body: Any = None,
    mesh: Any = None,
) -> LeastSensitiveLayout:
    """The least sensitive side layout among all quadruples of the candidates that nests.

    Every C(n, 4) quadruple with each of its four nesting choices is scored with
    :func:`score_layouts`; the :data:`SHORTLIST` best that nest are then checked in order of
    the objective for ε > ``margin`` (S13b) and, when ``body`` (an
    :class:`~kcdesign.layout.room.IndenterBody`) is given, for room (S15); the first that
    passes wins.

    Parameters
    ----------
    candidate_points_m : (n, 3) float, m
    candidate_normals : (n, 3) float
    bottom_points_m : (3, 3) float, m
    objective : {"rotation_per_size_error", "rotation_per_kelvin", "point_sd"}
    scoring : LayoutScoring, optional
        The point, σ per contact and CTE mismatch (as in :func:`score_layouts`) and L_ref
        (default :class:`LayoutScoring` ()).
    margin : float
        ε margin (the layout search's; thesis 0.01 with L_ref = 1 mm).
    body, mesh : optional
        Indenter body and posed part for the room check.
    """
    if objective not in OBJECTIVES:
        raise InputError(
            f"accuracy objective must be one of {', '.join(OBJECTIVES)}, got {objective!r}"
        )
    scoring = LayoutScoring() if scoring is None else scoring
    cp = np.asarray(candidate_points_m, dtype=float)
    cn = np.asarray(candidate_normals, dtype=float)
    if cp.ndim != 2 or cp.shape[1] != 3 or cn.shape != cp.shape or len(cp) < 4:
        raise InputError(f"side candidates: give (n >= 4, 3) points and normals, got {cp.shape}")
    b = np.asarray(bottom_points_m, dtype=float).reshape(3, 3)
    rows_kept = _thinned_rows(len(cp))
    short = _shortlist(cp[rows_kept], cn[rows_kept], b, scoring, objective)
    pick = _pick(short, _Search(cp, cn, rows_kept, b, scoring, margin, body, mesh))
    n_all, n_c, tried, nestable = len(cp), len(rows_kept), short.tried, short.nestable
    if pick.best is not None:
        note = "" if n_c == n_all else f"candidates thinned evenly from {n_all} to {n_c}"
        rejected = (pick.rejected_margin, pick.rejected_room)
        return LeastSensitiveLayout(pick.best, objective, tried, nestable, *rejected, note, n_c)
    why = (
        f"none of the {nestable} nestable sets (of {tried}) in the shortlist of "
        f"{len(short.objective)} has epsilon > {margin:g}"
        + (" and room for the indenters" if body is not None else "")
    )
    if nestable == 0:
        why = f"no set of the {tried} tried can nest with positive reactions"
    return LeastSensitiveLayout(
        None, objective, tried, nestable, pick.rejected_margin, pick.rejected_room, why, n_c
    )


def _thinned_rows(n_all: int) -> np.ndarray:
    """The candidate rows searched: all, or thinned evenly to at most :data:`MAX_SETS` sets."""
    n_c = n_all
    while n_c > 4 and math.comb(n_c, 3) * (n_c - 3) > MAX_SETS:
        n_c -= 1
    if n_c < n_all:  # thin evenly; indices below refer to the given candidates
        return np.unique(np.linspace(0, n_all - 1, n_c).round().astype(int))
    return np.arange(n_all)


@dataclass(frozen=True)
class _Shortlist:
    """The best nestable sets, best first: rigid triples (k, 3) and nesting rows (k,) (rows of
    the searched candidates), their objective (k,), and how many sets were tried / nest."""

    triples: np.ndarray
    nesting: np.ndarray
    objective: np.ndarray
    tried: int
    nestable: int


def _shortlist(
    cp: np.ndarray, cn: np.ndarray, b: np.ndarray, scoring: LayoutScoring, objective: str
) -> _Shortlist:
    """Score every rigid triple of the candidates once and keep the :data:`SHORTLIST` best
    (triple, nesting contact) sets that nest.

    The scores depend only on the three rigid side contacts; a quadruple with its nesting
    choice is a triple plus one more contact: C(n, 3) (n − 3) = 4 C(n, 4) sets.
    """
    bn = np.tile([0.0, 0.0, -1.0], (3, 1))
    n_c = len(cp)
    rows = constraint_matrix(cp, cn)[:, _PERM]
    heat = thermal_shifts(cp, cn, 1.0)
    g_bot = constraint_matrix(b, bn)[:, _PERM]
    heat_bot = thermal_shifts(b, bn, 1.0)
    length = max(float(np.abs(cp).max()), 1e-300)
    triples = _triples(n_c)
    side3 = rows[None, :, :3]
    keep_obj, keep_t, keep_j = [], [], []
    nestable = 0
    bound: float | None = None  # the worst objective kept once SHORTLIST sets are
    kept = 0
    step = max(1, CHUNK * 4 // n_c)
    for start in range(0, len(triples), step):
        t = triples[start : start + step]
        core = _score_rigid(rows[t], heat[t], g_bot, heat_bot, scoring, length)
        obj = _objective(core, objective)
        # The reactions λ = −g_j A⁻¹ when j nests, (T', n, 3), of the regular triples only (a
        # singular one or a NaN objective nests nowhere); λ > m is −λ < −m, so −λ is not formed.
        valid = np.flatnonzero(core.ok & np.isfinite(obj))
        minus_lam = side3 @ core.a_inv[valid]
        over = minus_lam < -MIN_REACTION_FRACTION
        can = over[..., 0] & over[..., 1] & over[..., 2]
        tv = t[valid]
        can[np.arange(len(tv))[:, None], tv] = False  # a rigid contact cannot also nest
        nestable += int(np.count_nonzero(can))
        ov = obj[valid]
        if bound is None:
            ti, jj = np.nonzero(can)
        else:  # only a set better than the list's worst can still enter it
            near = np.flatnonzero(ov < bound)
            ti, jj = np.nonzero(can[near])
            ti = near[ti]
        keep_obj.append(ov[ti])
        keep_t.append(tv[ti])
        keep_j.append(jj)
        kept += len(ti)
        if kept > 4 * SHORTLIST:  # bounded memory
            o = np.concatenate(keep_obj)
            order = np.argsort(o, kind="stable")[:SHORTLIST]
            keep_obj = [o[order]]
            keep_t = [np.concatenate(keep_t)[order]]
            keep_j = [np.concatenate(keep_j)[order]]
            # the list holds SHORTLIST sets, the worst at bound: a later set with an objective
            # ≥ bound sorts after every one of them (the sort is stable), so it never enters
            bound, kept = float(keep_obj[0][-1]), len(order)
    o = np.concatenate(keep_obj)
    order = np.argsort(o, kind="stable")[:SHORTLIST]
    return _Shortlist(
        np.concatenate(keep_t)[order],
        np.concatenate(keep_j)[order],
        o[order],
        len(triples) * (n_c - 3),
        nestable,
    )


def _triples(n: int) -> np.ndarray:
    """``itertools.combinations(range(n), 3)`` as a (C(n, 3), 3) int64 array, in its order:
    the triples starting at i are i with each pair (j, k), i < j < k, of the lexicographic
    pairs of range(n), whose pairs with j > i are a suffix of that list."""
    j, k = np.triu_indices(n, 1)
    first = np.searchsorted(j, np.arange(n))  # where the pairs with j ≥ i start
    out = np.empty((math.comb(n, 3), 3), dtype=np.int64)
    at = 0
    for i in range(n - 2):
        tail = slice(first[i + 1], len(j))
        m = len(j) - first[i + 1]
        out[at : at + m, 0] = i
        out[at : at + m, 1] = j[tail]
        out[at : at + m, 2] = k[tail]
        at += m
    return out


@dataclass(frozen=True)
class _Search:
    """The given candidates, the rows searched, the supports, and what a set must pass."""

    points_m: np.ndarray
    normals: np.ndarray
    rows_kept: np.ndarray
    bottom_points_m: np.ndarray
    scoring: LayoutScoring
    margin: float
    body: Any
    mesh: Any


@dataclass(frozen=True)
class _Pick:
    best: LayoutAccuracy | None
    rejected_margin: int
    rejected_room: int


#: Most candidates whose pairwise room :class:`_RoomMemo` checks in one table (the shortlist's
#: candidates; more, and each set is checked on its own).
_ROOM_TABLE_MAX = 256


class _RoomMemo:
    """S15 room of a shortlisted set: bodies against each other (one table of the shortlist's
    pairs) and each body against the part (:func:`~kcdesign.layout.room.cuts_part`, whose
    collider remembers each contact's answer: the shortlist meets the same candidates
    thousands of times, and on a fine mesh one BVH query costs milliseconds)."""

    def __init__(self, search: _Search, rows: Any = None) -> None:
        self.search = search
        self.hits: set[tuple[int, int]] | None = None
        self.verdicts: dict[tuple[int, ...], bool] = {}  # a quadruple recurs (other nesting)
        self.cuts: dict[int, bool] = {}  # cuts_part is contact by contact: one row's answer
        self.collider: Any = None
        if rows is not None and search.body is not None:
            self.hits = self._colliding(sorted({int(i) for i in rows}))

    def _colliding(self, rows: list[int]) -> set[tuple[int, int]] | None:
        """The colliding pairs among ``rows``, in one :func:`check_room` of them all: a pair's
        test reads only its two contacts, so a set has room iff none of its pairs is here."""
        from kcdesign.layout.room import check_room

        if not rows or len(rows) > _ROOM_TABLE_MAX:
            return None
        s = self.search
        return set(check_room(s.points_m, s.normals, rows, s.body).colliding_pairs)

    def __call__(self, idx: tuple[int, ...]) -> bool:
        verdict = self.verdicts.get(idx)
        if verdict is None:
            verdict = self.verdicts[idx] = self._has_room(idx)
        return verdict

    def _has_room(self, idx: tuple[int, ...]) -> bool:
        from kcdesign.layout.room import check_room

        s = self.search
        if self.hits is not None:
            rows = sorted(idx)
            pairs = ((a, b) for k, a in enumerate(rows) for b in rows[k + 1 :])
            if any(pair in self.hits for pair in pairs):
                return False
        elif not check_room(s.points_m, s.normals, idx, s.body).ok:
            return False
        if s.mesh is None:
            return True
        return not any(self._cuts(int(i)) for i in idx)

    def _cuts(self, row: int) -> bool:
        """:func:`~kcdesign.layout.room.cuts_part` of one candidate row (each contact of a set
        is checked on its own there, so a set cuts the part iff one of its rows does)."""
        from kcdesign.layout.room import cuts_part, part_collider

        cut = self.cuts.get(row)
        if cut is None:
            s = self.search
            if self.collider is None:  # once, not per set (its lookup hashes the mesh)
                self.collider = part_collider(s.mesh)
            one = [row]
            cut = self.cuts[row] = bool(
                cuts_part(s.points_m[one], s.normals[one], s.body, self.collider)[0]
            )
        return cut


class _MetricMemo:
    """ε and Q (S12, S13b) of a shortlisted quadruple, given as its four sorted candidate rows:
    once per quadruple (the shortlist holds most quadruples with more than one nesting
    contact), from lines of action taken once per row (:func:`lines_of_action` works row by
    row, so each row's are the same numbers)."""

    def __init__(self, search: _Search, rows: Any) -> None:
        from kcdesign.planar import lines_of_action

        self.search = search
        self.memo: dict[tuple[int, ...], tuple[float, float]] = {}
        self.lines: tuple[dict[int, int], np.ndarray, np.ndarray] | None = None
        rows = sorted({int(i) for i in rows})
        try:
            pxy, fxy = lines_of_action(search.points_m[rows], search.normals[rows])
        except InputError:  # a row with no in-plane normal: the set that holds it says so
            return
        self.lines = ({r: k for k, r in enumerate(rows)}, pxy, fxy)

    def __call__(self, idx: tuple[int, ...]) -> tuple[float, float]:
        """(ε, Q) of the set of rows ``idx``."""
        from kcdesign.layout.metric import evaluate_quadruple

        got = self.memo.get(idx)
        if got is None:
            s, length = self.search, self.search.scoring.torque_length_m
            if self.lines is None:
                p = np.asarray(s.points_m[list(idx)], dtype=float).reshape(4, 3)
                n = np.asarray(s.normals[list(idx)], dtype=float).reshape(4, 3)
                met = _metric(p, n, length)
            else:
                at, pxy, fxy = self.lines
                k = [at[i] for i in idx]
                met = evaluate_quadruple(pxy[k], fxy[k], torque_length_m=length)
            got = self.memo[idx] = (float(met.epsilon), float(met.min_restoring_moment_m))
        return got


def _pick(short: _Shortlist, search: _Search) -> _Pick:
    """The first shortlisted set, best first, with ε above the margin and room; among its ties
    (within :data:`SENSITIVITY_TIE_RTOL`, at most :data:`MAX_TIES`) the largest Q."""
    sets_t, sets_j, o = short.triples, short.nesting, short.objective
    cp_all, cn_all, rows_kept = search.points_m, search.normals, search.rows_kept
    rejected_margin = rejected_room = 0
    used = np.unique(np.concatenate([sets_t.ravel(), sets_j.ravel()])).astype(int)
    has_room = _RoomMemo(search, rows_kept[used] if len(o) else None)
    metric = _MetricMemo(search, rows_kept[used])
    best: LayoutAccuracy | None = None
    best_obj = np.inf
    ties = 0
    tie_abs = (
        SENSITIVITY_TIE_RTOL * float(np.max(np.abs(o))) if o.size else 0.0
    )  # round-off near zero
    # A set's ε and Q come first (its metric); its sensitivity scores only for the one picked:
    # the shortlist has them already as its order, and most sets fail room or tie.
    best_set: tuple[tuple[int, ...], int] | None = None
    best_q = -np.inf
    for k in range(len(o)):
        if best_set is not None and (
            o[k] > best_obj * (1 + SENSITIVITY_TIE_RTOL) + tie_abs or ties >= MAX_TIES
        ):
            break  # past the ties of the best passing set
        local = sorted([int(x) for x in sets_t[k]] + [int(sets_j[k])])
        pos = local.index(int(sets_j[k]))
        idx = tuple(int(rows_kept[i]) for i in local)
        eps, q = metric(idx)
        if not eps > search.margin:
            rejected_margin += 1
            continue
        if search.body is not None and not has_room(idx):
            rejected_room += 1
            continue
        # Among equally sensitive sets (ties), the one with the largest restoring moment.
        ties += 1
        if best_set is None:
            best_set, best_obj, best_q = (idx, pos), o[k], q
        elif q > best_q:
            best_set, best_q = (idx, pos), q
    if best_set is not None:
        idx, pos = best_set
        best = layout_accuracy(
            cp_all[list(idx)],
            cn_all[list(idx)],
            pos,
            search.bottom_points_m,
            indices=idx,
            scoring=search.scoring,
        )
    return _Pick(best, rejected_margin, rejected_room)

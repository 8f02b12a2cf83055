"""Continuous refinement of the chosen side layout along its faces (issue 11, SPEC S11–S15).

The exact search (:func:`kcdesign.layout.find_layout`) finds the best set of four among the
candidate points, so its optimum sits where the candidate grid happens to put a point. This
module moves each of the four contacts along its own face — the stretch of the part's section at
the contact height between two sharp corners, less the edge clearance — to the local optimum of
the same objective: maximise Q = min over the ICRs of the restoring moment (S12) subject to
force closure with ε > margin (S13), the minimum contact distance and the exclusion boxes of the
search, and room for the indenters (S15: bodies clear of each other and of the part, checked
with :mod:`kcdesign.layout.room`). The result no longer depends on the candidate spacing.

The objective is a minimum over the ICRs and the room constraint a yes/no test, so the problem
is put in a smooth form for SLSQP (:func:`scipy.optimize.minimize`; forward-difference gradients
with scipy's own steps, evaluated in one batch) — maximise t with every ICR's moment ≥ t, every
facet of the wrench tetrahedron at least the margin from the origin, the bodies' capsule gaps ≥
0 and the contacts inside their faces — which lands on the active constraints; two restarts
nudged off symmetry escape the saddle a symmetric start can stop on. Its answer is kept only
when it passes every exact check (:meth:`_Problem.evaluate`, including the room check against
the part); otherwise bounded Nelder–Mead on the exact checks (infeasible positions as a barrier)
searches from the grid point. Only positions that raise Q are kept, so refinement never lowers
Q.
:func:`refine_search` refines the search's four best sets and keeps the best result: the
refinement is local, and a coarse grid can put its optimum in another basin.

A face is described by :class:`FacePath` (points along the face at the contact height, normals
at those points, the usable arc-length interval); :func:`face_paths` builds them from a mesh
section (any objects with ``points_m``, ``faces`` and ``closed``, such as
:func:`kcdesign.geometry.section.section_contours`' contours) and the mesh's face normals.
Normals between the section's vertices are interpolated from vertex normals that average the
two adjacent facets of a smooth face, weighted by their lengths (exact on a flat face, the
bisector on a regular arc, where it is the circle's normal at the vertex).
"""

from __future__ import annotations

import math
from collections.abc import Sequence
from dataclasses import dataclass, replace
from typing import Any

import numpy as np

from kcdesign.errors import InputError
from kcdesign.layout._kernel import evaluate_quadruples_numpy
from kcdesign.layout.metric import evaluate_quadruple, lines_of_action
from kcdesign.layout.release import choose_nesting
from kcdesign.layout.room import (
    IndenterBody,
    colliding_pairs,
    cuts_part,
    indenter_gaps,
    pair_gaps,
    part_collider,
)
from kcdesign.layout.search import Layout, LayoutOptions
from kcdesign.planar import FacePath, face_paths  # noqa: F401 (moved to planar, issue 12)
from kcdesign.tolerances import HULL_INTERIOR_TOL, MIN_INPLANE_NORMAL, PARALLEL_SIN

#: A layout contact lies on a face path when it is within this fraction of the path's length of
#: it (candidates are placed on the section polylines, so the distance is round-off).
ON_PATH_RTOL = 1e-6
#: Nelder–Mead stops when the simplex is smaller than this, in units of the step (the candidate
#: spacing): 1e-6 of a 1 mm spacing is 1 nm, far below any machining tolerance.
XATOL = 1e-6
#: Relative improvement of Q below which a restart is not worth another one.
IMPROVE_RTOL = 1e-10
#: Most objective evaluations per Nelder–Mead run (four variables converge in a few hundred).
MAX_EVALUATIONS = 300
#: Rounds of nudged SLSQP restarts (see :func:`_optimise`), and the nudge in step units.
SADDLE_RESTARTS = 1
SADDLE_NUDGE = 0.2
_NUDGES = (np.array([1.0, -1.0, 1.0, -1.0]), np.array([-1.0, 1.0, 1.0, -1.0]))
#: How many of the search's best sets :func:`refine_search` starts from.
REFINE_STARTS = 4
#: A smooth constraint (in units of R for the room) below this is active at SLSQP's answer.
SMOOTH_ACTIVE_RTOL = 1e-6
#: Iterations of SLSQP on the smooth form (each costs five evaluations for the gradient, made
#: in one batch: :meth:`_Problem.smooth_jacobian`).
SLSQP_ITERATIONS = 40
#: Simplex sizes of the successive Nelder–Mead polishes, in units of the step.
SIMPLEX_STEPS = (0.5, 0.05, 0.005)
#: A contact is at a constraint when a step of this many step units along its face (in one
#: direction) makes the layout infeasible or leaves the face.
ACTIVE_PROBE = 1e-5


@dataclass(frozen=True)
class Refinement:
    """The grid optimum and the refined layout, side by side (issue 11).

    Attributes
    ----------
    grid : Layout
        The search's optimum (on the candidate grid).
    refined : Layout
        The locally optimal layout along the faces (``indices`` are the candidate rows the
        contacts started from); equal to ``grid`` when nothing better was found.
    moved_m : (4,) float, m
        How far each contact moved along its face (arc length, signed by the face's direction).
    active : tuple of 4 str
        What stops each contact: ``"edge clearance"``, ``"indenter room"``, ``"part"``,
        ``"margin"``, ``"min distance"``, ``"excluded region"``, ``"not on a face"``,
        ``"indenter room (outer bound)"`` (slender pins: the conservative smooth bound, see
        :func:`_optimise`) or ``"free"`` (a local optimum of the objective itself).
    evaluations : int
        Objective evaluations used.
    message : str
    """

    grid: Layout
    refined: Layout
    moved_m: np.ndarray
    active: tuple[str, ...]
    evaluations: int
    message: str

    @property
    def gain(self) -> float:
        """Relative gain in Q, ≥ 0."""
        q0 = self.grid.min_restoring_moment_m
        return (self.refined.min_restoring_moment_m - q0) / q0 if q0 > 0 else 0.0

    def to_dict(self) -> dict[str, Any]:
        return {
            "grid_min_restoring_moment": self.grid.min_restoring_moment_m * 1e3,
            "refined_min_restoring_moment": self.refined.min_restoring_moment_m * 1e3,
            "grid_epsilon": self.grid.epsilon,
            "refined_epsilon": self.refined.epsilon,
            "relative_gain": self.gain,
            "moved_mm": (self.moved_m * 1e3).tolist(),
            "active": list(self.active),
            "grid_points_mm": (self.grid.points_m * 1e3).tolist(),
            "evaluations": self.evaluations,
            "message": self.message,
        }


@dataclass(frozen=True)
class _Start:
    """Where the four contacts start: the face each lies on (None: on none, it stays), its arc
    length there, the grid points and normals, the step h (x = 1 is one step along the face)
    and the bounds of x along each face."""

    paths: list[FacePath | None]
    s0: np.ndarray
    h: float
    fixed_p: np.ndarray
    fixed_n: np.ndarray
    bounds: list[tuple[float, float]]

    @property
    def lo_b(self) -> np.ndarray:
        return np.array([b[0] for b in self.bounds])

    @property
    def hi_b(self) -> np.ndarray:
        return np.array([b[1] for b in self.bounds])


class _Problem:
    """Positions → feasibility and Q for one layout on its faces (evaluations counted)."""

    def __init__(self, start: _Start, options, body, collider, q_scale, rotation_bound=None):
        self.paths, self.s0, self.h = start.paths, start.s0, start.h
        self.opts, self.body, self.collider = options, body, collider
        self.fixed_p, self.fixed_n = start.fixed_p, start.fixed_n
        self.q_scale = max(float(q_scale), 1e-300)
        self.evaluations = 0
        self.rotation_bound = rotation_bound
        self.orientation = 1.0  # of the grid layout's wrench tetrahedron, set by _optimise
        self._last: tuple[bytes, np.ndarray] | None = None  # smooth_constraints' last point
        # (lower, upper) of SLSQP's variables, set by _slsqp: with them smooth_constraints
        # evaluates the Jacobian's finite-difference points in the same batch as its point
        self.smooth_bounds: tuple[np.ndarray, np.ndarray] | None = None
        self._ahead: tuple[bytes, np.ndarray, np.ndarray] | None = None  # (key, steps, rows)
        self._table: _PathTable | None = None  # the four faces as one table (geometry_batch)

    def geometry(self, x: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        pts, nrm = [], []
        for k, path in enumerate(self.paths):
            if path is None:
                pts.append(self.fixed_p[k])
                nrm.append(self.fixed_n[k])
                continue
            p, n = path.at(self.s0[k] + x[k] * self.h)
            pts.append(p)
            nrm.append(n)
        return np.array(pts), np.array(nrm)

    def evaluate(self, x: np.ndarray):
        """(reason or None, metric, points, normals)."""
        self.evaluations += 1
        for k, path in enumerate(self.paths):
            if path is not None and not path.loop:
                s = self.s0[k] + x[k] * self.h
                if s < path.lo_m - 1e-12 * path.length_m or s > path.hi_m + 1e-12 * path.length_m:
                    return "edge clearance", None, None, None
        p, n = self.geometry(x)
        pxy, fxy = lines_of_action(p, n)
        wz = (pxy[:, 0] * fxy[:, 1] - pxy[:, 1] * fxy[:, 0]) / self.opts.torque_length_m
        q, closed, eps = evaluate_quadruples_numpy(
            pxy[:, 0], pxy[:, 1], fxy[:, 0], fxy[:, 1], wz, _ONE, PARALLEL_SIN, HULL_INTERIOR_TOL
        )
        m = _Metric(float(q[0]), float(eps[0]))
        if not (closed[0] and eps[0] > self.opts.margin):
            return "margin", m, p, n
        if self.opts.min_distance_m > 0:
            d = np.linalg.norm(p[:, None] - p[None], axis=2) + np.eye(4) * np.inf
            if d.min() < self.opts.min_distance_m:
                return "min distance", m, p, n
        for b in self.opts.exclude_boxes_m:
            if _in_boxes(p, b).any():
                return "excluded region", m, p, n
        if self.rotation_bound is not None:
            score, limit, j = self.rotation_bound
            rot = float(np.asarray(score(p[None], n[None], np.array([j])))[0])
            if not rot <= limit:
                return "rotation per size error", m, p, n
        if getattr(self.opts, "min_release_margin", None) is not None:
            fin = evaluate_quadruple(pxy, fxy, torque_length_m=self.opts.torque_length_m)
            if not (fin.force_closed and _releasable(fin, pxy, fxy, self.opts)):
                return "release", m, p, n  # no offset opens every rigid contact (issue 11)
        if self.body is not None:
            if colliding_pairs(p, n, self.body).any():
                return "indenter room", m, p, n
            if self.collider is not None and cuts_part(p, n, self.body, self.collider).any():
                return "part", m, p, n
        return None, m, p, n

    def objective(self, x: np.ndarray) -> float:
        why, m, _, _ = self.evaluate(np.asarray(x, dtype=float))
        return 1.0 if why is not None else -m.min_restoring_moment_m / self.q_scale

    def geometry_batch(self, xs: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        """:meth:`geometry` of each row of ``xs`` (b, 4): points and normals (b, 4, 3), the
        same bits (:class:`_PathTable`)."""
        if self._table is None:
            self._table = _PathTable(self.paths, self.fixed_p, self.fixed_n)
        return self._table.at(self.s0 + xs * self.h)

    def smooth_constraints(self, z: np.ndarray) -> np.ndarray:
        """The problem as smooth inequalities g(z) ≥ 0 in z = (x, t/Q_grid), for SLSQP.

        max t subject to: M_ij ≥ t for the ICR of every non-parallel pair of lines (S11–S12,
        so t ≤ Q); the signed distance from the origin to each facet of the wrench tetrahedron
        ≥ margin (S13: force closure with ε > margin, orientation of the grid layout); the gap
        between the bodies' outer capsules ≥ 0 (exact for full balls, a lower bound for slender
        pins, S15); contact distances ≥ the minimum distance.

        The last point's values are kept (SLSQP asks for the constraints and then their
        Jacobian at the same point, :meth:`smooth_jacobian`).
        """
        z = np.asarray(z, dtype=float)
        key = z.tobytes()
        if self._last is None or self._last[0] != key:
            self._ahead = None
            ahead = self._difference_points(z)
            if ahead is None:
                self._last = (key, self.smooth_constraints_batch(z[None])[0])
            else:
                # SLSQP asks for the Jacobian at most points it asks the constraints at, so
                # its five points go in this batch (one pass instead of two; a row's bits do
                # not depend on the batch); counted as evaluations only when it is asked for
                h, points = ahead
                rows = self.smooth_constraints_batch(np.concatenate([z[None], points]))
                self.evaluations -= len(points)
                self._last = (key, rows[0])
                self._ahead = (key, h, rows[1:])
        return self._last[1]

    def _difference_points(self, z: np.ndarray) -> tuple[np.ndarray, np.ndarray] | None:
        """The steps and points (5, 5) of :meth:`smooth_jacobian` at ``z``, or None when it
        would not difference at ``z`` itself (no bounds given, or ``z`` outside them)."""
        if self.smooth_bounds is None:
            return None
        lower, upper = self.smooth_bounds
        if (z < lower).any() or (z > upper).any():
            return None
        h = _forward_steps(z, lower, upper)
        points = np.repeat(z[None], len(z), axis=0)
        diagonal = np.arange(len(z))
        points[diagonal, diagonal] = z + h
        return h, points

    def smooth_constraints_batch(self, zs: np.ndarray) -> np.ndarray:
        """:meth:`smooth_constraints` at each row of ``zs`` (b, 5), in one pass: (b, m).

        Every value is the same sequence of products and sums as for one point alone, so a
        row's bits do not depend on the batch (tests/layout/test_refine.py checks it).
        """
        zs = np.asarray(zs, dtype=float)
        self.evaluations += len(zs)
        x, t = zs[:, :4], zs[:, 4]
        p, n = self.geometry_batch(x)
        pxy, fxy = _lines_of_action_batch(p, n)
        first, second, third, fourth = _PAIR_COLUMNS
        fi, fj = fxy[:, first], fxy[:, second]
        cr = fi[..., 0] * fj[..., 1] - fi[..., 1] * fj[..., 0]
        d = pxy[:, second] - pxy[:, first]
        with np.errstate(divide="ignore", invalid="ignore"):
            c = (
                pxy[:, first]
                + ((d[..., 0] * fj[..., 1] - d[..., 1] * fj[..., 0]) / cr)[..., None] * fi
            )
            arms = [
                np.abs(
                    (pxy[:, r, 0] - c[..., 0]) * fxy[:, r, 1]
                    - (pxy[:, r, 1] - c[..., 1]) * fxy[:, r, 0]
                )
                for r in (third, fourth)
            ]
            moments = np.where(
                np.abs(cr) < PARALLEL_SIN, 1e3, (arms[0] + arms[1]) / self.q_scale - t[:, None]
            )
        out = [moments]
        L = self.opts.torque_length_m
        torque = (pxy[..., 0] * fxy[..., 1] - pxy[..., 1] * fxy[..., 0]) / L
        w = np.concatenate([fxy, torque[..., None]], axis=-1)
        scale = max(self.opts.margin, 1e-3)
        tri = w[:, _OTHERS]  # (b, 4, 3, 3): the facet opposite each wrench
        det = np.linalg.det(tri) * _ALTERNATE * self.orientation
        u = tri[:, :, 1] - tri[:, :, 0]
        v = tri[:, :, 2] - tri[:, :, 0]
        c0 = u[..., 1] * v[..., 2] - u[..., 2] * v[..., 1]  # u × v written out (np.cross's
        c1 = u[..., 2] * v[..., 0] - u[..., 0] * v[..., 2]  # products, its bits, a tenth of
        c2 = u[..., 0] * v[..., 1] - u[..., 1] * v[..., 0]  # its time on 3-vectors)
        area = np.sqrt(c0 * c0 + c1 * c1 + c2 * c2)
        with np.errstate(divide="ignore", invalid="ignore"):
            height = np.where(area > 0, det / np.where(area > 0, area, 1.0), -1.0)
        out.append((height - self.opts.margin) / scale)
        if self.body is not None:
            gaps = pair_gaps(p, n, self.body, *_UPPER)
            out.append(gaps / self.body.tip_radius_m)
        if self.opts.min_distance_m > 0:
            dist = np.linalg.norm(p[:, _UPPER[0]] - p[:, _UPPER[1]], axis=-1)
            out.append(dist / self.opts.min_distance_m - 1.0)
        return np.concatenate(out, axis=1)

    def smooth_jacobian(self, z: np.ndarray, lower: np.ndarray, upper: np.ndarray) -> np.ndarray:
        """The forward-difference Jacobian of :meth:`smooth_constraints` at ``z``, (m, 5).

        The steps are those SLSQP takes when it is given no Jacobian (scipy's 2-point rule
        with its absolute step √ε, :func:`_forward_steps`), so the matrix is the same to the
        last bit; the five perturbed points are evaluated in one batch instead of five calls.
        """
        z = np.asarray(z, dtype=float)
        if (z < lower).any() or (z > upper).any():
            z = np.clip(z, lower, upper)  # SLSQP may overshoot a bound by an ulp
        f0 = self.smooth_constraints(z)
        ahead, self._ahead = self._ahead, None
        key = z.tobytes()
        same_bounds = self.smooth_bounds is not None and all(
            np.array_equal(a, b) for a, b in zip(self.smooth_bounds, (lower, upper), strict=True)
        )
        if ahead is not None and ahead[0] == key and same_bounds:
            h, rows = ahead[1], ahead[2]
            self.evaluations += len(rows)
        else:
            h = _forward_steps(z, lower, upper)
            points = np.repeat(z[None], len(z), axis=0)
            diagonal = np.arange(len(z))
            points[diagonal, diagonal] = z + h
            rows = self.smooth_constraints_batch(points)
        dx = (z + h) - z
        with np.errstate(divide="ignore", invalid="ignore"):
            return ((rows - f0) / dx[:, None]).T


def _forward_steps(z: np.ndarray, lower: np.ndarray, upper: np.ndarray) -> np.ndarray:
    """The one-sided finite-difference steps of SLSQP without a Jacobian (scipy ≥ 1.11).

    SLSQP differentiates the constraints with an absolute step h = √ε (ε the float64 epsilon)
    forward, falling back to √ε · max(1, |z|) (signed as z, + at 0) where z + h rounds to z,
    and turned backward where the forward step leaves the bounds; where neither fits, the step
    runs to the farther bound. Matching it keeps the refinement's path to the last bit.
    """
    h = np.full(z.shape, _FD_STEP)
    sign = (z >= 0).astype(float) * 2 - 1
    h = np.where((z + h) - z == 0, _FD_STEP * sign * np.maximum(1.0, np.abs(z)), h)
    if np.all((lower == -np.inf) & (upper == np.inf)):
        return h
    below, above = z - lower, upper - z
    leaves = ((z + h) < lower) | ((z + h) > upper)
    fits = np.abs(h) <= np.maximum(below, above)
    h = np.where(leaves & fits, -h, h)
    h = np.where(~fits & (above >= below), above, h)
    return np.where(~fits & (above < below), -below, h)


#: SLSQP's finite-difference step (scipy.optimize's ``_epsilon``).
_FD_STEP = float(np.sqrt(np.finfo(np.float64).eps))


class _PathTable:
    """The faces of the four contacts as one table: :meth:`FacePath.at` for all four at many
    arc lengths in one pass of numpy calls (the same operations element by element, the
    normal's length as n·n summed in order, which is what ``n @ n`` does on a 3-vector, so the
    same bits). A contact on no face keeps its fixed point and normal."""

    def __init__(self, paths: Sequence[FacePath | None], fixed_p, fixed_n) -> None:
        self.paths = list(paths)
        on = [k for k, path in enumerate(self.paths) if path is not None]
        self.on = np.array(on, dtype=np.int64)
        self.fixed_p, self.fixed_n = np.asarray(fixed_p, float), np.asarray(fixed_n, float)
        sizes = [len(self.paths[k].cumlength_m) for k in on]
        self.offset = np.cumsum([0, *sizes[:-1]]).astype(np.int64)
        self.last = np.array(sizes, dtype=np.int64) - 2
        self.cum = np.concatenate([self.paths[k].cumlength_m for k in on]) if on else None
        self.points = np.concatenate([self.paths[k].points_m for k in on]) if on else None
        self.normals = np.concatenate([self.paths[k].normals for k in on]) if on else None
        self.length = np.array([float(self.paths[k].cumlength_m[-1]) for k in on])
        self.wraps = np.array([bool(self.paths[k].loop) for k in on]) & (self.length > 0)

    def at(self, s_m: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        """Points and unit normals (b, 4, 3) at arc lengths ``s_m`` (b, 4) along each face."""
        b = len(s_m)
        p = np.broadcast_to(self.fixed_p, (b, *self.fixed_p.shape)).copy()
        n = np.broadcast_to(self.fixed_n, (b, *self.fixed_n.shape)).copy()
        if not len(self.on):
            return p, n
        s = s_m[:, self.on]
        length = self.length
        with np.errstate(invalid="ignore", divide="ignore"):
            s = np.where(self.wraps, np.mod(s, length), np.minimum(np.maximum(s, 0.0), length))
        local = np.column_stack(
            [
                np.searchsorted(self.paths[k].cumlength_m, s[:, c], side="right")
                for c, k in enumerate(self.on)
            ]
        )
        i = np.minimum(np.maximum(local - 1, 0), self.last) + self.offset
        span = self.cum[i + 1] - self.cum[i]
        with np.errstate(invalid="ignore", divide="ignore"):
            t = np.where(span > 0, (s - self.cum[i]) / np.where(span > 0, span, 1.0), 0.0)
        t = t[..., None]
        a, e = self.points[i], self.points[i + 1]
        m = (1.0 - t) * self.normals[i] + t * self.normals[i + 1]
        size = np.sqrt(m[..., 0] * m[..., 0] + m[..., 1] * m[..., 1] + m[..., 2] * m[..., 2])
        p[:, self.on] = a + t * (e - a)
        n[:, self.on] = m / size[..., None]
        return p, n


def _lines_of_action_batch(p: np.ndarray, n: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """:func:`lines_of_action` of (b, 4, 3) points and normals (the same bits)."""
    f = -n[..., :2]
    length = np.hypot(f[..., 0], f[..., 1])
    if not np.all(length > MIN_INPLANE_NORMAL):
        bad = int(np.flatnonzero(~np.all(length > MIN_INPLANE_NORMAL, axis=1))[0])
        lines_of_action(p[bad], n[bad])  # raises its InputError for that set
    return p[..., :2], f / length[..., None]


_ONE = np.arange(4, dtype=np.int64)[None]
_PAIRS = ((0, 1, 2, 3), (0, 2, 1, 3), (0, 3, 1, 2), (1, 2, 0, 3), (1, 3, 0, 2), (2, 3, 0, 1))
_UPPER = np.triu_indices(4, 1)
_PAIR_COLUMNS = tuple(np.array(column) for column in zip(*_PAIRS, strict=True))
_OTHERS = np.array([[r for r in range(4) if r != i] for i in range(4)])
_ALTERNATE = np.array([1.0, -1.0, 1.0, -1.0])


@dataclass(frozen=True)
class _Metric:
    """Q and ε of one evaluation (the vectorised kernel's numbers, S12–S13)."""

    min_restoring_moment_m: float
    epsilon: float


def _in_boxes(p: np.ndarray, b: Sequence[float]) -> np.ndarray:
    inside = (p[:, 0] >= b[0]) & (p[:, 0] <= b[1]) & (p[:, 1] >= b[2]) & (p[:, 1] <= b[3])
    if len(b) >= 6:
        inside &= (p[:, 2] >= b[4]) & (p[:, 2] <= b[5])
    return inside


def refine_layout(
    layout: Layout,
    paths: Sequence[FacePath],
    *,
    options: LayoutOptions | None = None,
    body: IndenterBody | None = None,
    mesh: Any = None,
    step_m: float | None = None,
    sensitivity: Any = None,
) -> Refinement:
    """Move each contact of ``layout`` along its face to the local optimum of Q (issue 11).

    Parameters
    ----------
    layout : Layout
        The grid optimum (its points lie on the faces).
    paths : sequence of FacePath
        The part's side faces at the contact height (:func:`face_paths`).
    options : LayoutOptions, optional
        The search's options: margin and L_ref, minimum distance, exclusion boxes, nesting force.
    body : IndenterBody, optional
        The indenter body: the moved bodies must clear each other (and the part, with ``mesh``).
    mesh : trimesh.Trimesh or PartCollider, optional
        The part (m, part frame) for the room check against the part.
    step_m : float, optional, m
        Scale of the first simplex (default 1 % of the largest face); use the candidate spacing.
    sensitivity : callable, optional
        The accuracy scorer of :func:`kcdesign.layout.find_layout`: with
        ``options.max_rotation_rad_per_m`` the moved layout must stay within that bound.

    Returns
    -------
    Refinement
        ``refined`` has Q ≥ ``grid``'s Q and meets every constraint the grid optimum met.

    Raises
    ------
    InputError
        No face paths.

    Examples
    --------
    The doctest square of :func:`kcdesign.layout.find_layout` (contacts 1 mm in from the
    corners of an 18 mm square, 5 mm apart on a grid) moves to its edge clearance, 0.5 mm:

    >>> import numpy as np
    >>> from kcdesign.layout import find_layout
    >>> s = np.linspace(-8e-3, 8e-3, 5)
    >>> pts = np.concatenate([np.column_stack([s, np.full(5, -9e-3)]),
    ...                       np.column_stack([s, np.full(5, 9e-3)]),
    ...                       np.column_stack([np.full(5, -9e-3), s]),
    ...                       np.column_stack([np.full(5, 9e-3), s])])
    >>> nrm = np.repeat([[0, -1.0], [0, 1.0], [-1.0, 0], [1.0, 0]], 5, axis=0)
    >>> best = find_layout(pts, nrm).best
    >>> paths = square_paths(9e-3, edge_clearance_m=0.5e-3)
    >>> r = refine_layout(best, paths, step_m=4e-3)
    >>> [round(v.min_restoring_moment_m * 1e3, 6) for v in (best, r.refined)]
    [32.0, 34.0]
    >>> r.active
    ('edge clearance', 'edge clearance', 'edge clearance', 'edge clearance')
    """
    r, active = _refine_pending(layout, paths, options, body, mesh, step_m, sensitivity)
    return r if active is None else replace(r, active=active())


def _refine_pending(layout, paths, options, body, mesh, step_m, sensitivity):
    """:func:`refine_layout` without its last step: ``(refinement, active)``, where ``active``
    (None when the grid is kept) computes what stops each contact. :func:`refine_search` asks
    it of the start it keeps only (the probes are exact evaluations, a part query each)."""
    opts = (options if options is not None else LayoutOptions()).checked()
    if not paths:
        raise InputError("refinement: no side faces to move the contacts along")
    start = _start_on_faces(layout, paths, step_m)
    bound = None  # (scorer, limit, nesting position): the moved layout keeps the bound
    if opts.max_rotation_rad_per_m is not None and sensitivity is not None:
        nest_pos = layout.indices.index(layout.nesting_index)
        bound = (sensitivity, opts.max_rotation_rad_per_m, nest_pos)
    collider = part_collider(mesh) if (mesh is not None and body is not None) else None
    prob, x_best, evaluations = _search_positions(layout, start, opts, body, collider, bound)
    final = None if x_best is None else _checked_metric(prob, x_best, layout, opts)
    if final is None or not _releasable(final, *lines_of_action(*prob.geometry(x_best)), opts):
        return _grid_kept(layout, start, evaluations, final), None
    return _refinement(layout, prob, start, x_best, final, evaluations)


def _grid_kept(layout: Layout, start: _Start, evaluations: int, final) -> Refinement:
    """The refinement that keeps the grid optimum: none better along the faces, or (``final``
    given) the better one cannot be released into (issue 11)."""
    why = tuple("free" if path is not None else "not on a face" for path in start.paths)
    message = "the grid optimum is already a local optimum along its faces"
    if final is not None:  # the move would close a rigid contact at release
        message = (
            f"the optimum along the faces (Q {final.min_restoring_moment_m * 1e3:.4g} N·mm/N) "
            "cannot be released into (kcdesign.layout.release): the grid optimum is kept"
        )
    return Refinement(layout, layout, np.zeros(4), why, evaluations, message)


def _start_on_faces(layout: Layout, paths: Sequence[FacePath], step_m: float | None) -> _Start:
    """Each grid contact on the face it lies on (the nearest within ON_PATH_RTOL), and the
    bounds of its moves in steps of ``step_m`` (default 1 % of the largest face)."""
    grid_p, grid_n = np.asarray(layout.points_m, float), np.asarray(layout.normals, float)
    on: list[FacePath | None] = []
    s0 = np.zeros(4)
    for k in range(4):
        best = None
        for path in paths:
            s, d = path.locate(grid_p[k])
            if d <= ON_PATH_RTOL * max(path.length_m, 1e-300) and (best is None or d < best[2]):
                best = (path, s, d)
        if best is None:
            on.append(None)
        else:
            path, s, _ = best
            on.append(path)
            s0[k] = min(max(s, path.lo_m), path.hi_m) if not path.loop else s
    if step_m is None:
        step_m = 0.01 * max(p.length_m for p in paths)
    h = float(step_m)
    bounds = []
    for k, path in enumerate(on):
        if path is None:
            bounds.append((0.0, 0.0))
        elif path.loop:
            half = path.length_m / 2 / h
            bounds.append((-half, half))
        else:
            bounds.append(((path.lo_m - s0[k]) / h, (path.hi_m - s0[k]) / h))
    return _Start(on, s0, h, grid_p, grid_n, bounds)


def _search_positions(layout, start: _Start, opts, body, collider, bound):
    """The best positions: ``(problem, x or None, evaluations)``.

    Phase 1 leaves the room check against the part (the costly one, a BVH query per contact)
    out of the search and checks the answer; only when the answer cuts the part does phase 2
    search again with it. Either way the result meets every constraint.
    """
    prob = _Problem(start, opts, body, None, layout.min_restoring_moment_m, bound)
    x_best = _optimise(prob, start.bounds, start.lo_b, start.hi_b)
    evaluations = prob.evaluations
    if x_best is not None and collider is not None:
        prob = _Problem(start, opts, body, collider, prob.q_scale, bound)
        if prob.evaluate(x_best)[0] is not None:
            x_best = _optimise(prob, start.bounds, start.lo_b, start.hi_b)
        evaluations += prob.evaluations
    return prob, x_best, evaluations


def _checked_metric(prob: _Problem, x_best: np.ndarray, layout: Layout, opts):
    """The reference metric (S11–S13) at ``x_best``, or None when it does not confirm a
    feasible layout with a larger Q than the grid's (a disagreement at round-off)."""
    p, n = prob.geometry(x_best)
    pxy, fxy = lines_of_action(p, n)
    final = evaluate_quadruple(pxy, fxy, torque_length_m=opts.torque_length_m)
    if not (
        final.force_closed
        and final.epsilon > opts.margin
        and final.min_restoring_moment_m > layout.min_restoring_moment_m
    ):
        return None  # the reference metric disagrees at round-off: keep the grid
    return final


def _releasable(final, pxy, fxy, opts) -> bool:
    """The part can be released into the moved set (:mod:`kcdesign.layout.release`), or the
    release rule is off."""
    if getattr(opts, "min_release_margin", None) is None:
        return True
    return choose_nesting(final.barycentric, pxy, fxy, opts).releasable


def _refinement(layout: Layout, prob: _Problem, start: _Start, x_best, final, evaluations):
    """The moved layout (its S14 nesting and forces) and the message, with the function that
    says what stopped each contact (``active`` of the refinement is empty until then)."""
    opts, h = prob.opts, start.h
    p, n = prob.geometry(x_best)
    pxy, fxy = lines_of_action(p, n)
    nest = choose_nesting(final.barycentric, pxy, fxy, opts)
    refined = replace(
        layout,
        points_m=p,
        normals=n,
        min_restoring_moment_m=float(final.min_restoring_moment_m),
        epsilon=float(final.epsilon),
        icrs_m=final.icrs_m,
        moments_m=final.moments_m,
        nesting_index=int(layout.indices[nest.nesting_position]),
        forces_n=nest.forces_n,
        release_margin=nest.margin,
    )
    lo_b, hi_b = start.lo_b, start.hi_b

    def active() -> tuple[str, ...]:
        return tuple(_active(prob, x_best, k, lo_b[k], hi_b[k], start.paths[k]) for k in range(4))

    gain = (refined.min_restoring_moment_m - layout.min_restoring_moment_m) / prob.q_scale
    message = (
        f"refined along the faces: Q {layout.min_restoring_moment_m * 1e3:.4g} → "
        f"{refined.min_restoring_moment_m * 1e3:.4g} N·mm/N ({100 * gain:+.2f} %), contacts "
        "moved " + ", ".join(f"{abs(v) * 1e3:.3g}" for v in x_best * h) + " mm"
    )
    return Refinement(layout, refined, x_best * h, (), evaluations, message), active


def _optimise(prob: _Problem, bounds, lo_b, hi_b) -> np.ndarray | None:
    """The best feasible positions that beat the grid's Q, or None.

    SLSQP on the smooth form (:meth:`_Problem.smooth_constraints`, finite-difference
    gradients) goes straight to the active constraints. Its answer is kept when it passes
    every exact check; when it does not (it cuts the part, or lies in an excluded region),
    bounded Nelder–Mead on the exact yes/no constraints searches from the grid point instead,
    restarted with smaller simplices. Only exactly feasible positions that raise Q are kept.

    For slender pins (D < 2R) the smooth room constraint is the outer capsules' gap, a lower
    bound on the bodies' (see :mod:`kcdesign.layout.room`): the contacts may stop before the
    bodies touch (:attr:`Refinement.active` says ``"indenter room (outer bound)"``). Polishing
    against the exact body test costs tens of milliseconds an evaluation and is not done.
    """
    best = _Best(prob, lo_b, hi_b)
    p0, n0 = prob.geometry(np.zeros(4))
    pxy, fxy = lines_of_action(p0, n0)
    w = np.column_stack([fxy, (pxy[:, 0] * fxy[:, 1] - pxy[:, 1] * fxy[:, 0])])
    prob.orientation = 1.0 if np.linalg.det(w[1:]) > 0 else -1.0  # sign of (−1)^0 det(w1..w3)
    prob._last = prob._ahead = None  # the constraints depend on the orientation
    _slsqp_starts(best, bounds)
    if best.x is not None:
        return best.x  # exactly feasible: the answer
    _nelder_mead(best, bounds)
    return best.x


class _Best:
    """The best exactly feasible positions so far. The grid's own Q is the value to beat (the
    start, on the paths' normals, may differ from the candidates' by round-off): refinement
    never lowers Q."""

    def __init__(self, prob: _Problem, lo_b: np.ndarray, hi_b: np.ndarray):
        self.prob, self.lo_b, self.hi_b = prob, lo_b, hi_b
        self.f, self.x = -1.0, None

    def consider(self, x: np.ndarray) -> None:
        x = np.clip(np.asarray(x, dtype=float), self.lo_b, self.hi_b)
        f = float(self.prob.objective(x))
        if f < self.f - IMPROVE_RTOL * abs(self.f):
            self.f, self.x = f, x


def _slsqp(best: _Best, bounds, x0: np.ndarray) -> None:
    """One SLSQP run on the smooth form from ``x0``; its answer is considered."""
    from scipy.optimize import minimize

    bounds = [*bounds, (0.0, None)]
    lower = np.array([-np.inf if lo is None else float(lo) for lo, _ in bounds])
    upper = np.array([np.inf if hi is None else float(hi) for _, hi in bounds])
    prob = best.prob
    prob.smooth_bounds = (lower, upper)
    with np.errstate(all="ignore"):
        res = minimize(
            lambda z: -z[4],
            np.r_[np.clip(x0, best.lo_b, best.hi_b), -best.f],
            jac=lambda z: np.r_[np.zeros(4), -1.0],
            method="SLSQP",
            bounds=bounds,
            constraints=[
                {
                    "type": "ineq",
                    "fun": prob.smooth_constraints,
                    "jac": lambda z: prob.smooth_jacobian(z, lower, upper),
                }
            ],
            options={"maxiter": SLSQP_ITERATIONS, "ftol": 1e-12},
        )
    if np.all(np.isfinite(res.x)):
        best.consider(res.x[:4])


def _slsqp_starts(best: _Best, bounds) -> None:
    """SLSQP from the grid point, then restarts off symmetry.

    A symmetric start can stop SLSQP on a saddle of Q along an active constraint (two balls
    touching at a corner: the symmetric point is a minimum of Q along their contact circle).
    Restarting from the answer nudged off symmetry in two opposite patterns escapes it.
    """
    _slsqp(best, bounds, np.zeros(4))
    for _ in range(SADDLE_RESTARTS):
        before = best.f
        base = np.zeros(4) if best.x is None else best.x
        for pattern in _NUDGES:
            _slsqp(best, bounds, base + SADDLE_NUDGE * pattern)
        if best.f >= before - IMPROVE_RTOL * abs(before):
            break


def _nelder_mead(best: _Best, bounds) -> None:
    """Bounded Nelder–Mead on the exact constraints, restarted with smaller simplices."""
    from scipy.optimize import minimize

    lo_b, hi_b = best.lo_b, best.hi_b
    for step in SIMPLEX_STEPS:
        x0 = np.zeros(4) if best.x is None else best.x
        simplex = [x0.copy()]
        for k in range(4):
            v = x0.copy()
            up, down = hi_b[k] - x0[k], x0[k] - lo_b[k]
            if up > 0 or down > 0:
                v[k] = x0[k] + (min(step, up) if up >= down else -min(step, down))
            simplex.append(v)
        res = minimize(
            best.prob.objective,
            x0,
            method="Nelder-Mead",
            bounds=bounds,
            options={
                "initial_simplex": np.array(simplex),
                "xatol": XATOL,
                "fatol": IMPROVE_RTOL,
                "maxfev": MAX_EVALUATIONS,
            },
        )
        before = best.f
        best.consider(res.x)
        if best.x is not None and before - best.f <= IMPROVE_RTOL * abs(best.f):
            break  # the polish found nothing more


def _room_bound_active(prob: _Problem, x: np.ndarray, k: int) -> bool:
    """Is contact k of slender pins stopped by the outer-capsule bound (not the bodies)?

    For full balls (D = 2R) the outer capsules are the bodies: the bound is exact.
    """
    body = prob.body
    if body is None or math.isclose(body.pin_diameter_m, 2 * body.tip_radius_m):
        return False
    p, n = prob.geometry(x)
    gaps = indenter_gaps(p, n, body)[k]
    return bool(gaps.min() < SMOOTH_ACTIVE_RTOL * body.tip_radius_m)


def refine_search(
    result: Any,
    paths: Sequence[FacePath],
    *,
    body: IndenterBody | None = None,
    mesh: Any = None,
    step_m: float | None = None,
    starts: int | None = None,
    sensitivity: Any = None,
) -> Refinement:
    """Refine several of a search's best layouts and keep the best refined one.

    The refinement is local: from the grid optimum it reaches the optimum of that optimum's
    basin, and a coarser grid can put its optimum in another basin. Starting from the
    ``starts`` best distinct sets (the ties, then the alternatives, in the search's order) and
    keeping the highest refined Q (the earliest start among equals) makes the answer depend far
    less on the spacing. The best grid set is always among the starts, so the result's Q is at
    least the grid optimum's.

    Parameters
    ----------
    result : LayoutResult
        A feasible search (``best`` not None), with the options it ran with.
    paths, body, mesh, step_m
        As for :func:`refine_layout`.
    starts : int, optional
        How many sets to start from (default :data:`REFINE_STARTS`).
    sensitivity : callable, optional
        As for :func:`refine_layout`: with the search's ``max_rotation_rad_per_m`` every
        refined start stays within that bound.

    Returns
    -------
    Refinement
        ``grid`` is the start the refined layout came from (``result.best`` unless another
        start refined higher); ``message`` names the start.
    """
    if result.best is None:
        raise InputError("refinement: the search found no layout to refine")
    k = REFINE_STARTS if starts is None else int(starts)
    pool = [result.best, *(t for t in result.ties[1:]), *result.alternatives][: max(k, 1)]
    best: Refinement | None = None
    best_active = None
    evaluations = 0
    for lay in pool:
        r, active = _refine_pending(lay, paths, result.options, body, mesh, step_m, sensitivity)
        evaluations += r.evaluations
        if (
            best is None
            or r.refined.min_restoring_moment_m
            > best.refined.min_restoring_moment_m * (1 + IMPROVE_RTOL)
        ):
            best, best_active = r, active
    assert best is not None
    if best_active is not None:
        best = replace(best, active=best_active())
    note = (
        ""
        if best.grid is result.best
        else (
            f" (from the grid set {list(best.grid.indices)}, Q "
            f"{best.grid.min_restoring_moment_m * 1e3:.4g}; the grid optimum "
            f"{list(result.best.indices)} refines lower)"
        )
    )
    return replace(best, evaluations=evaluations, message=best.message + note)


def _active(prob: _Problem, x: np.ndarray, k: int, lo: float, hi: float, path) -> str:
    """What stops contact k: the constraint met by a small step along its face, else free."""
    if path is None:
        return "not on a face"
    if _room_bound_active(prob, x, k):
        return "indenter room (outer bound)"
    reasons = []
    for sign in (-1.0, 1.0):
        v = x.copy()
        v[k] += sign * ACTIVE_PROBE
        if not path.loop and (v[k] < lo or v[k] > hi):
            reasons.append("edge clearance")
            continue
        why, _m, _, _ = prob.evaluate(v)
        if why is not None:
            reasons.append(why)
    return reasons[0] if reasons else "free"


def square_paths(half_m: float, *, edge_clearance_m: float) -> tuple[FacePath, ...]:
    """The four faces of a square of half-width ``half_m`` about the origin (examples, tests)."""
    c = [(-half_m, -half_m), (half_m, -half_m), (half_m, half_m), (-half_m, half_m)]
    out = []
    for i in range(4):
        a, b = np.r_[c[i], 0.0], np.r_[c[(i + 1) % 4], 0.0]
        d = b - a
        n = np.array([d[1], -d[0], 0.0]) / np.linalg.norm(d)
        L = float(np.linalg.norm(d))
        out.append(
            FacePath(np.array([a, b]), np.array([n, n]), edge_clearance_m, L - edge_clearance_m)
        )
    return tuple(out)

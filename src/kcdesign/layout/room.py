"""Indenter room (SPEC S15, not in the thesis): indenter bodies must not collide.

Each side contact at p with outward unit normal n is touched by a spherical tip of radius R,
centre c = p + R n, at the end of a pin of diameter D ≤ 2R running away from the part along +n;
the body reaches a length L from the contact point. For D = 2R (the default) the body is a full
ball on a pin as thick: the capsule of radius R around the segment [c, p + L n]. For a slender
pin (D < 2R, e.g. a 5 mm tip radius ground on a 1 mm pin) the tip is the spherical cap of the
ball inside the pin: the body is {ρ ≤ D/2, z ≤ L, and z ≥ h₀ or |x − c| ≤ R}, with z the axial
and ρ the radial coordinate from p and h₀ = R − √(R² − D²/4) the height of the cap.

Two bodies are tested in three steps, each exact about what it decides:

1. an *outer* capsule of radius r = D/2 around [p + h₀ n, p + L n] contains the body (the cap of
   the flatter sphere lies inside the hemisphere of radius r on the rim circle); if the outer
   capsules are clear (segment–segment distance ≥ 2r, closest points of two segments after
   C. Ericson, *Real-Time Collision Detection*, Morgan Kaufmann 2005, §5.1.9), so are the bodies;
2. an *inner* capsule around [p + r n, p + (L − r) n] lies inside the body; if the inner capsules
   intersect, so do the bodies (for D = 2R inner and outer are the same capsule: exact);
3. otherwise (slender pins near one another) points on one body's surface, spaced δ = r/16, are
   tested against the other body grown by δ, and vice versa: this never misses an intersection
   and may report one at most δ early.

With a part mesh, a body that meets the part (a tip cutting into a concave corner, a pin through
a flange) is refused, exactly: the tip is clear iff its centre p + R n is outside the part and
at least R(1 − tol) from it (the touching contact is at distance R by construction); the pin is a
cylinder whose contact with the mesh comes from a bounding-volume hierarchy (coal), so a check
costs O(log faces), never faces × samples (:class:`PartCollider`).

Two full balls on the two faces of a convex 90° corner, each at distance d from the corner,
have centres √2 (R + d) apart, so they intersect unless d ≥ (√2 − 1) R.
"""

from __future__ import annotations

import math
from collections.abc import Sequence
from dataclasses import dataclass
from typing import Any

import numpy as np

from kcdesign.contact.indenter import pin_length_m as default_pin_length_m
from kcdesign.errors import InputError, require_finite
from kcdesign.tolerances import PART_ROOM_RTOL, ROOM_RTOL

#: Default body length (from the contact point along +n) as a multiple of the tip radius.
DEFAULT_PIN_LENGTH_FACTOR = 5.0
#: Surface-sample spacing of the fine check, as a fraction of the pin radius.
SAMPLE_FRACTION = 1 / 16


@dataclass(frozen=True)
class IndenterBody:
    """The solid of one side indenter: a spherical tip on a pin (SPEC S15).

    Attributes
    ----------
    tip_radius_m : float, m
        R of the spherical tip.
    pin_diameter_m : float, m
        D of the pin, 0 < D ≤ 2R (2R: a full ball on a pin as thick).
    pin_length_m : float, m
        Length of the body from the contact point along +n (tip and pin), ≥ the cap height.
    """

    tip_radius_m: float
    pin_diameter_m: float
    pin_length_m: float

    @classmethod
    def make(
        cls,
        tip_radius_m: float,
        *,
        pin_diameter_m: float | None = None,
        pin_length_m: float | None = None,
        reach_m: float | None = None,
    ) -> IndenterBody:
        """Checked constructor; D defaults to 2R; L to the reach when ``reach_m`` is given.

        ``reach_m`` (:func:`kcdesign.contact.indenter.pin_reach`): the length from the contact
        to the fixture's frame; L is then that reach, at least the tip's own length
        (:func:`kcdesign.contact.indenter.pin_length_m`). Without it, L defaults to 5R.
        """
        R = require_finite(tip_radius_m, "indenter tip radius", positive=True)
        D = 2 * R if pin_diameter_m in (None, 0, 0.0) else float(pin_diameter_m)
        D = require_finite(D, "indenter pin diameter", positive=True)
        if D > 2 * R * (1 + 1e-12):
            raise InputError(
                f"indenter pin diameter {D * 1e3:g} mm is larger than the tip's 2R = "
                f"{2 * R * 1e3:g} mm; the pin must not be wider than the ball"
            )
        if pin_length_m is not None:
            L = pin_length_m
        elif reach_m is not None:
            L = default_pin_length_m(
                R, D, require_finite(reach_m, "indenter reach", nonnegative=True)
            )
        else:
            L = DEFAULT_PIN_LENGTH_FACTOR * R
        L = require_finite(L, "indenter pin length", positive=True)
        body = cls(R, D, L)
        if body.cap_height_m + D / 2 > L:
            raise InputError(
                f"indenter pin length {L * 1e3:g} mm is shorter than its tip; give at least "
                f"{(body.cap_height_m + D / 2) * 1e3:.3g} mm"
            )
        return body

    @property
    def pin_radius_m(self) -> float:
        """r = D/2, m."""
        return self.pin_diameter_m / 2

    @property
    def cap_height_m(self) -> float:
        """h₀ = R − √(R² − r²): height of the spherical cap at the pin's rim, m (R for a ball)."""
        R, r = self.tip_radius_m, self.pin_radius_m
        return R - math.sqrt(max(R * R - r * r, 0.0))

    @property
    def model(self) -> str:
        """One line naming the body model (for the report)."""
        if math.isclose(self.pin_diameter_m, 2 * self.tip_radius_m):
            return (
                f"full ball R = {self.tip_radius_m * 1e3:g} mm on a pin as thick, "
                f"{self.pin_length_m * 1e3:g} mm long (capsule)"
            )
        return (
            f"ball R = {self.tip_radius_m * 1e3:g} mm on a pin D = "
            f"{self.pin_diameter_m * 1e3:g} mm (spherical cap on a cylinder), "
            f"{self.pin_length_m * 1e3:g} mm long"
        )

    def to_dict(self) -> dict[str, Any]:
        return {
            "tip_radius_mm": self.tip_radius_m * 1e3,
            "pin_diameter_mm": self.pin_diameter_m * 1e3,
            "pin_length_mm": self.pin_length_m * 1e3,
            "model": self.model,
        }


def _unit(normals: Any) -> np.ndarray:
    n = np.asarray(normals, dtype=float)
    if n.ndim == 2 and n.shape[1] == 2:
        n = np.column_stack([n, np.zeros(len(n))])
    length = np.linalg.norm(n, axis=1)
    if not np.all(length > 0):
        raise InputError("indenter room: every normal must be non-zero")
    return n / length[:, None]


def _points3(points_m: Any) -> np.ndarray:
    p = np.asarray(points_m, dtype=float)
    if p.ndim == 2 and p.shape[1] == 2:
        p = np.column_stack([p, np.zeros(len(p))])
    return p


def segment_distances(P0, P1, Q0, Q1) -> np.ndarray:
    """Distances between segments [P0, P1] and [Q0, Q1], broadcast over leading axes (m).

    Closest points of two segments by clamping the line parameters (Ericson 2005, §5.1.9);
    degenerate (zero-length) segments are points.
    """
    d1 = P1 - P0
    d2 = Q1 - Q0
    r = P0 - Q0
    a = np.einsum("...i,...i->...", d1, d1)
    e = np.einsum("...i,...i->...", d2, d2)
    f = np.einsum("...i,...i->...", d2, r)
    c = np.einsum("...i,...i->...", d1, r)
    b = np.einsum("...i,...i->...", d1, d2)
    a_safe = np.where(a > 0, a, 1.0)
    e_safe = np.where(e > 0, e, 1.0)
    denom = a * e - b * b
    general = denom > 1e-12 * a * e  # not parallel
    s = np.where(general, (b * f - c * e) / np.where(general, denom, 1.0), 0.0)
    s = np.where(e > 0, s, -c / a_safe)  # second segment a point
    s = np.where(a > 0, np.clip(s, 0.0, 1.0), 0.0)  # first segment a point
    t = np.where(e > 0, (b * s + f) / e_safe, 0.0)
    t_c = np.clip(t, 0.0, 1.0)
    s = np.where((t_c != t) & (a > 0), np.clip((t_c * b - c) / a_safe, 0.0, 1.0), s)
    diff = (P0 + s[..., None] * d1) - (Q0 + t_c[..., None] * d2)
    return np.linalg.norm(diff, axis=-1)


def _capsule_gaps(p, n, r, z0, z1) -> np.ndarray:
    """Clearance between the capsules of radius r around [p + z0 n, p + z1 n], (n, n) m."""
    a = p + z0 * n
    b = p + z1 * n
    A0 = np.broadcast_to(a[:, None], (len(p), len(p), 3))
    A1 = np.broadcast_to(b[:, None], (len(p), len(p), 3))
    B0 = np.broadcast_to(a[None], (len(p), len(p), 3))
    B1 = np.broadcast_to(b[None], (len(p), len(p), 3))
    return segment_distances(A0, A1, B0, B1) - 2 * r


def _frame(n: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """Two unit vectors completing n to an orthonormal frame."""
    helper = np.array([0.0, 0.0, 1.0]) if abs(n[2]) < 0.9 else np.array([1.0, 0.0, 0.0])
    u = np.cross(n, helper)
    u /= np.linalg.norm(u)
    return u, np.cross(n, u)


def body_surface_points(p, n, body: IndenterBody, spacing_m: float) -> np.ndarray:
    """Points on the surface of one indenter body (cap, side, end), spaced about ``spacing_m``."""
    R, r, h0, L = body.tip_radius_m, body.pin_radius_m, body.cap_height_m, body.pin_length_m
    u, v = _frame(n)
    n_ang = max(8, math.ceil(2 * math.pi * r / spacing_m))
    ang = np.linspace(0, 2 * np.pi, n_ang, endpoint=False)
    rings = np.linspace(0, r, max(2, math.ceil(r / spacing_m) + 1))
    rho = np.repeat(rings, n_ang)
    phi = np.tile(ang, rings.size)
    z_cap = R - np.sqrt(np.maximum(R * R - rho * rho, 0.0))
    zs = np.linspace(h0, L, max(2, math.ceil((L - h0) / spacing_m) + 1))
    side_z = np.repeat(zs, n_ang)
    side_phi = np.tile(ang, zs.size)
    rho_all = np.concatenate([rho, np.full(side_z.size, r), rho])
    phi_all = np.concatenate([phi, side_phi, phi])
    z_all = np.concatenate([z_cap, side_z, np.full(rho.size, L)])
    return (
        p
        + z_all[:, None] * n
        + (rho_all * np.cos(phi_all))[:, None] * u
        + (rho_all * np.sin(phi_all))[:, None] * v
    )


def _inside_body(x, p, n, body: IndenterBody, grow_m: float) -> np.ndarray:
    """Points inside the body grown by ``grow_m`` (a superset of its δ-neighbourhood)."""
    d = x - p
    z = d @ n
    rho = np.linalg.norm(d - z[:, None] * n, axis=1)
    c = p + body.tip_radius_m * n
    in_ball = np.linalg.norm(x - c, axis=1) <= body.tip_radius_m + grow_m
    return (
        (rho <= body.pin_radius_m + grow_m)
        & (z <= body.pin_length_m + grow_m)
        & ((z >= body.cap_height_m - grow_m) | in_ball)
    )


def _bodies_intersect(p1, n1, p2, n2, body: IndenterBody) -> bool:
    """The fine check (step 3): surface samples of each body inside the other grown by δ."""
    delta = body.pin_radius_m * SAMPLE_FRACTION
    s1 = body_surface_points(p1, n1, body, delta)
    if np.any(_inside_body(s1, p2, n2, body, delta)):
        return True
    s2 = body_surface_points(p2, n2, body, delta)
    return bool(np.any(_inside_body(s2, p1, n1, body, delta)))


def colliding_pairs(points_m: Any, normals: Any, body: IndenterBody) -> np.ndarray:
    """Which pairs of candidates have intersecting indenter bodies (SPEC S15).

    Parameters
    ----------
    points_m : (n, 3) or (n, 2) float, m
        Contact points in the part frame.
    normals : (n, 3) or (n, 2) float
        Their outward normals (normalised here; zero is refused).
    body : IndenterBody
        Tip radius R, pin diameter D and length (tip centre at p + R n, pin along +n).

    Returns
    -------
    (n, n) bool
        Symmetric; True where the bodies of candidates i and j intersect (touching within
        :data:`~kcdesign.tolerances.ROOM_RTOL` × R does not count).

    Raises
    ------
    InputError
        A zero normal.
    """
    p = _points3(points_m)
    n = _unit(normals)
    r, h0, L = body.pin_radius_m, body.cap_height_m, body.pin_length_m
    tol = ROOM_RTOL * body.tip_radius_m
    outer = _capsule_gaps(p, n, r, h0, L)
    hit = np.zeros(outer.shape, dtype=bool)
    ambiguous = outer < -tol
    if 2 * r <= L:
        inner = _capsule_gaps(p, n, r, r, L - r)
        hit = inner < -tol
        ambiguous &= ~hit
    np.fill_diagonal(hit, False)
    np.fill_diagonal(ambiguous, False)
    for i, j in zip(*np.nonzero(np.triu(ambiguous)), strict=True):
        hit[i, j] = hit[j, i] = _bodies_intersect(p[i], n[i], p[j], n[j], body)
    return hit


def indenter_gaps(points_m: Any, normals: Any, body: IndenterBody) -> np.ndarray:
    """Clearance between the outer capsules of every two bodies, (n, n) m (diagonal ∞).

    Equal to the clearance of the bodies for full balls (D = 2R); a lower bound otherwise.
    """
    p = _points3(points_m)
    n = _unit(normals)
    gaps = _capsule_gaps(p, n, body.pin_radius_m, body.cap_height_m, body.pin_length_m)
    np.fill_diagonal(gaps, np.inf)
    return gaps


def pair_gaps(points_m: Any, normals: Any, body: IndenterBody, first: Any, second: Any
              ) -> np.ndarray:  # fmt: skip
    """Clearance between the outer capsules of the pairs (first[k], second[k]), batched (m).

    The numbers of :func:`indenter_gaps` ``[first, second]`` (the same products and sums),
    for many sets of contacts at once and only for the pairs asked for: the refinement
    evaluates its six pairs at every finite-difference point of SLSQP.

    Parameters
    ----------
    points_m : (..., n, 3) float, m
    normals : (..., n, 3) float
        Non-zero (normalised here, as :func:`indenter_gaps` does).
    body : IndenterBody
    first, second : (k,) int
        The pairs.

    Returns
    -------
    (..., k) float, m
    """
    p = np.asarray(points_m, dtype=float)
    n = np.asarray(normals, dtype=float)
    length = np.linalg.norm(n, axis=-1)
    if not np.all(length > 0):
        raise InputError("indenter room: every normal must be non-zero")
    n = n / length[..., None]
    a = p + body.cap_height_m * n
    b = p + body.pin_length_m * n
    i, j = np.asarray(first), np.asarray(second)
    d = segment_distances(a[..., i, :], b[..., i, :], a[..., j, :], b[..., j, :])
    return d - 2 * body.pin_radius_m


#: Internal length unit of the collision model: millimetres. The narrow phase of the collision
#: library (GJK) works to an absolute tolerance, so the part is built at a scale where the
#: tolerance below is far under any length that matters (1e-9 mm).
_MODEL_SCALE = 1e3
_GJK_TOLERANCE = 1e-9


class PartCollider:
    """The part mesh in a bounding-volume hierarchy for the exact room check (SPEC S15).

    Built once per mesh (O(F log F)); each query then costs O(log F) plus the triangles it
    touches. The hierarchy is coal's OBBRSS tree (coal 3, the maintained successor of FCL;
    J. Pan, S. Chitta, D. Manocha, "FCL: a general purpose library for collision and proximity
    queries", ICRA 2012); the choice against python-fcl is measured in ``docs/benchmarks.md``.
    Inside/outside of a point comes from the nearest triangle and the angle-weighted
    pseudo-normal of the nearest feature (J. A. Bærentzen and H. Aanæs, "Signed distance
    computation using the angle weighted pseudonormal", IEEE TVCG 11(3), 2005), exact on a
    closed, consistently oriented mesh.

    Parameters
    ----------
    mesh : trimesh.Trimesh
        The part, metres, watertight with outward face normals.
    """

    def __init__(self, mesh: Any) -> None:
        import coal

        self.vertices = np.asarray(mesh.vertices, dtype=float) * _MODEL_SCALE
        self.faces = np.asarray(mesh.faces, dtype=np.int64)
        self.face_normals = np.asarray(mesh.face_normals, dtype=float)
        self.vertex_normals = np.asarray(mesh.vertex_normals, dtype=float)
        model = coal.BVHModelOBBRSS()
        model.beginModel(len(self.faces), len(self.vertices))
        model.addVertices(self.vertices)
        model.addTriangles(self.faces)
        model.endModel()
        self.model = model
        self._identity = coal.Transform3s()
        #: :func:`cuts_part`'s answers per contact (point, normal, body, tolerance) on this part.
        self.cuts_memo: dict[tuple, bool] = {}
        # edges sorted by key for the edge pseudo-normal: (v_lo * V + v_hi) -> the two faces
        adj = np.asarray(mesh.face_adjacency, dtype=np.int64)
        edges = np.sort(np.asarray(mesh.face_adjacency_edges, dtype=np.int64), axis=1)
        keys = edges[:, 0] * len(self.vertices) + edges[:, 1]
        order = np.argsort(keys)
        self._edge_keys = keys[order]
        self._edge_faces = adj[order]

    def _edge_normal(self, face: int, a: int, b: int) -> np.ndarray:
        lo, hi = min(a, b), max(a, b)
        key = lo * len(self.vertices) + hi
        k = int(np.searchsorted(self._edge_keys, key))
        if k < len(self._edge_keys) and self._edge_keys[k] == key:
            f, g = self._edge_faces[k]
            return self.face_normals[f] + self.face_normals[g]
        return self.face_normals[face]  # a boundary edge (open mesh): the face's own normal

    def _pseudo_normal(self, face: int, point_mm: np.ndarray) -> np.ndarray:
        """Angle-weighted pseudo-normal of the feature of ``face`` nearest ``point_mm``."""
        tri = self.vertices[self.faces[face]]
        bary = trimesh_barycentric(tri, point_mm)
        size = float(np.max(np.ptp(tri, axis=0))) or 1.0
        small = np.abs(bary) * size < 1e-9 * max(size, 1.0) + 1e-12
        on = np.flatnonzero(~small)
        if len(on) == 3:
            return self.face_normals[face]
        if len(on) == 2:
            a, b = self.faces[face][on]
            return self._edge_normal(face, int(a), int(b))
        return self.vertex_normals[self.faces[face][int(np.argmax(bary))]]

    def ball_clear(self, centre_m: np.ndarray, radius_m: float) -> tuple[bool, float]:
        """Is the open ball outside the part and clear of its surface? And the centre's distance.

        Returns (clear, distance from the centre to the surface, m; negative when the centre
        is inside the part; NaN when the ball meets the surface).
        """
        import coal

        c = np.asarray(centre_m, dtype=float) * _MODEL_SCALE
        req = coal.DistanceRequest()
        req.gjk_tolerance = _GJK_TOLERANCE
        res = coal.DistanceResult()
        shape = coal.Sphere(radius_m * _MODEL_SCALE)
        gap = coal.distance(
            self.model, self._identity, shape, coal.Transform3s(np.eye(3), c), req, res
        )
        if gap <= 0:
            return False, float("nan")
        q = np.asarray(res.getNearestPoint1(), dtype=float)
        face = int(res.b1)
        side = float((c - q) @ self._pseudo_normal(face, q))
        dist = (gap / _MODEL_SCALE + radius_m) * (1.0 if side > 0 else -1.0)
        return side > 0, dist

    def touching_faces(self, centre_m: np.ndarray, radius_m: float) -> np.ndarray:
        """Faces that meet the ball (broad phase of the slender tip's cap test), (k,) int."""
        import coal

        req = coal.CollisionRequest()
        req.num_max_contacts = len(self.faces)
        req.enable_contact = True
        req.gjk_tolerance = _GJK_TOLERANCE
        res = coal.CollisionResult()
        c = np.asarray(centre_m, dtype=float) * _MODEL_SCALE
        shape = coal.Sphere(radius_m * _MODEL_SCALE)
        coal.collide(self.model, self._identity, shape, coal.Transform3s(np.eye(3), c), req, res)
        return np.unique([int(k.b1) for k in res.getContacts()]).astype(int)

    def cylinder_collides(
        self, base_m: np.ndarray, axis: np.ndarray, radius_m: float, length_m: float
    ) -> bool:
        """Does the solid cylinder from ``base_m`` along ``axis`` meet the part's surface?"""
        import coal

        if length_m <= 0:
            return False
        u, v = _frame(axis)
        rot = np.column_stack([u, v, axis])
        centre = (np.asarray(base_m, dtype=float) + 0.5 * length_m * axis) * _MODEL_SCALE
        req = coal.CollisionRequest()
        req.gjk_tolerance = _GJK_TOLERANCE
        res = coal.CollisionResult()
        shape = coal.Cylinder(radius_m * _MODEL_SCALE, length_m * _MODEL_SCALE)
        hit = coal.collide(
            self.model, self._identity, shape, coal.Transform3s(rot, centre), req, res
        )
        return bool(hit)


def trimesh_barycentric(tri: np.ndarray, point: np.ndarray) -> np.ndarray:
    """Barycentric coordinates of ``point`` (on the triangle's plane) in ``tri`` (3, 3)."""
    import trimesh

    return trimesh.triangles.points_to_barycentric(tri[None], point[None])[0]


def _polygon_clipped(tri: np.ndarray, origin: np.ndarray, n: np.ndarray, h: float) -> np.ndarray:
    """The part of a triangle with (x − origin)·n ≤ h (Sutherland–Hodgman, one plane)."""
    out = []
    z = (tri - origin) @ n - h
    for i in range(3):
        a, b = tri[i], tri[(i + 1) % 3]
        za, zb = z[i], z[(i + 1) % 3]
        if za <= 0:
            out.append(a)
        if (za < 0 < zb) or (zb < 0 < za):
            out.append(a + (b - a) * (za / (za - zb)))
    return np.array(out).reshape(-1, 3)


def _point_polygon_distance(x: np.ndarray, poly: np.ndarray) -> float:
    """Distance from a point to a convex planar polygon (k ≥ 1 vertices) in 3-D."""
    if len(poly) == 1:
        return float(np.linalg.norm(x - poly[0]))
    best = min(
        float(segment_distances(x, x, poly[i], poly[(i + 1) % len(poly)])) for i in range(len(poly))
    )
    if len(poly) >= 3:
        nrm = np.cross(poly[1] - poly[0], poly[2] - poly[0])
        for k in range(3, len(poly)):
            nrm = nrm + np.cross(poly[k - 1] - poly[0], poly[k] - poly[0])
        length = np.linalg.norm(nrm)
        if length > 0:
            nrm = nrm / length
            y = x - ((x - poly[0]) @ nrm) * nrm
            sides = [
                np.cross(poly[(i + 1) % len(poly)] - poly[i], y - poly[i]) @ nrm
                for i in range(len(poly))
            ]
            if all(s >= 0 for s in sides) or all(s <= 0 for s in sides):
                best = min(best, abs(float((x - poly[0]) @ nrm)))
    return best


def _cap_cut(collider: PartCollider, p, n, body: IndenterBody, radius: float) -> bool:
    """Does the part meet the spherical cap {|x − c| < radius, (x − p)·n ≤ h₀} (slender tip)?"""
    c = p + body.tip_radius_m * n
    scale = _MODEL_SCALE
    for face in collider.touching_faces(c, radius):
        tri = collider.vertices[collider.faces[face]] / scale
        poly = _polygon_clipped(tri, p, n, body.cap_height_m)
        if len(poly) and _point_polygon_distance(c, poly) < radius:
            return True
    return False


def part_collider(mesh: Any) -> PartCollider:
    """The :class:`PartCollider` of ``mesh``, built once and kept in the mesh's cache.

    trimesh's cache is cleared whenever the mesh's vertices or faces change, so a stale
    hierarchy is never reused.
    """
    if isinstance(mesh, PartCollider):
        return mesh
    cache = getattr(mesh, "_cache", None)
    key = "kcdesign_part_collider"
    if cache is not None:
        cache.verify()  # clears the cache when the mesh changed
        if key in cache:
            return cache[key]
    collider = PartCollider(mesh)
    if cache is not None:
        cache[key] = collider
    return collider


@dataclass(frozen=True)
class PartClearance:
    """The room check of one indenter body against the part (SPEC S15), exact.

    ``tip_clear``: the tip centre c = p + R n is outside the part and at least R(1 − tol)
    from its surface (a slender pin's tip: the spherical cap meets no part of the surface);
    ``pin_clear``: the pin (the cylinder of radius D/2 from the cap to the body's end, shrunk
    by tol) meets the part nowhere. ``tip_distance_m`` is the distance from c to the part
    (negative inside; NaN when the full ball meets the surface).
    """

    tip_clear: bool
    pin_clear: bool
    tip_distance_m: float

    @property
    def clear(self) -> bool:
        return self.tip_clear and self.pin_clear


def part_clearance(
    collider: PartCollider, p: np.ndarray, n: np.ndarray, body: IndenterBody, *, tol: float
) -> PartClearance:
    """Check one indenter body at contact ``p`` (m) with outward unit normal ``n`` (SPEC S15).

    The tip: the ball of radius R(1 − tol) about c = p + R n must be outside the part and
    meet no surface (the touching contact is at distance R by construction, so a clear tip
    has its distance in [R(1 − tol), ∞)). For a slender pin (D < 2R) only the spherical cap
    {|x − c| ≤ R, (x − p)·n ≤ h₀} is material: when the full ball is not clear, the cap is
    tested against the triangles that meet the ball (exact, clipped triangle to point
    distance). The pin: the cylinder of radius (D/2)(1 − tol) from height h₀ to L along n.
    """
    R = body.tip_radius_m
    c = p + R * n
    shrunk = R * (1.0 - tol)
    ok, dist = collider.ball_clear(c, shrunk)
    tip = ok
    if not ok and body.pin_radius_m < R * (1 - 1e-12):
        # the ball meets the part somewhere; is it inside the cap? (c must still be outside)
        tip = not _cap_cut(collider, p, n, body, shrunk) and _centre_outside(collider, p, n, body)
    pin = not collider.cylinder_collides(
        p + body.cap_height_m * n,
        n,
        body.pin_radius_m * (1.0 - tol),
        body.pin_length_m - body.cap_height_m,
    )
    return PartClearance(bool(tip), bool(pin), dist)


def _centre_outside(collider: PartCollider, p, n, body: IndenterBody) -> bool:
    """The slender tip's cap is clear: is it outside? Its lowest point p + η n must be."""
    eta = body.cap_height_m * 0.5
    ok, _ = collider.ball_clear(p + eta * n, 0.0 if eta <= 0 else eta * 1e-3)
    return ok


def facet_tolerance(collider: PartCollider, p, n, body: IndenterBody) -> float:
    """Relative tolerance of a tip at ``p``: PART_ROOM_RTOL + (1 − n·n_facet).

    A contact on a tessellated curved face carries the surface's (smooth) normal n, not its
    facet's: its ball, tangent to the true surface, sinks R(1 − n·n_facet) into its own facet,
    which is a chord of that surface. The facet is the one through ``p`` closest in normal to
    n, if it lies on the same smooth surface (within SHARP_CORNER_DEG); otherwise (a flat face,
    the other wall of a corner) the tolerance is PART_ROOM_RTOL alone.
    """
    from kcdesign.tolerances import SHARP_CORNER_DEG

    faces = collider.touching_faces(p, PART_ROOM_RTOL * body.tip_radius_m)
    if len(faces) == 0:
        return PART_ROOM_RTOL
    cos = float(np.max(collider.face_normals[faces] @ n))
    if cos < math.cos(math.radians(SHARP_CORNER_DEG)):
        return PART_ROOM_RTOL
    return PART_ROOM_RTOL + max(0.0, 1.0 - cos)


def cuts_part(
    points_m: Any,
    normals: Any,
    body: IndenterBody,
    mesh: Any,
    *,
    tolerances: Any = None,
) -> np.ndarray:
    """(n,) bool: the indenter body of each candidate reaches into the part mesh (SPEC S15).

    Exact, in a bounding-volume hierarchy (:class:`PartCollider`): no surface sampling, cost
    O(log faces) per candidate after an O(F log F) build. See :func:`part_clearance`.

    Parameters
    ----------
    points_m : (n, 3) float, m
        Contact points in the part frame (on the mesh).
    normals : (n, 3) float
        Outward unit normals (the surface's: a smooth normal on a curved face).
    body : IndenterBody
    mesh : trimesh.Trimesh or PartCollider
        The part in the part frame, metres, watertight.
    tolerances : (n,) float, optional
        Relative tolerance of each candidate's tip (default :func:`facet_tolerance`).
    """
    p = _points3(points_m)
    n = _unit(normals)
    collider = part_collider(mesh)
    given = None if tolerances is None else np.asarray(tolerances, dtype=float)
    out = np.zeros(len(p), dtype=bool)
    for i in range(len(p)):
        tol = None if given is None else float(given[i])
        out[i] = _cuts_part_at(collider, p[i], n[i], body, tol)
    return out


def _cuts_part_at(
    collider: PartCollider, p: np.ndarray, n: np.ndarray, body: IndenterBody, tol: float | None
) -> bool:
    """One contact of :func:`cuts_part`, remembered by the collider: a search checks the same
    candidate in many layouts (the accuracy search's shortlist: hundreds of sets of 64
    candidates), and the answer is a pure function of the point, normal, body and tolerance."""
    key = (p.tobytes(), n.tobytes(), body, tol)
    memo = collider.cuts_memo
    if key not in memo:
        t = facet_tolerance(collider, p, n, body) if tol is None else tol
        memo[key] = not part_clearance(collider, p, n, body, tol=float(t)).clear
    return memo[key]


@dataclass(frozen=True)
class RoomCheck:
    """Which indenters of one layout collide (SPEC S15)."""

    indices: tuple[int, ...]
    colliding_pairs: tuple[tuple[int, int], ...]
    cutting_part: tuple[int, ...]
    smallest_gap_m: float

    @property
    def ok(self) -> bool:
        return not self.colliding_pairs and not self.cutting_part

    def to_dict(self) -> dict[str, Any]:
        return {
            "ok": self.ok,
            "colliding_pairs": [list(p) for p in self.colliding_pairs],
            "cutting_part": list(self.cutting_part),
            "smallest_gap_mm": self.smallest_gap_m * 1e3,
        }


def check_room(
    points_m: Any,
    normals: Any,
    indices: Sequence[int],
    body: IndenterBody,
    *,
    mesh: Any = None,
) -> RoomCheck:
    """Check the indenters of the contacts ``indices`` against each other and the part (S15).

    Parameters
    ----------
    points_m : (n, 3) float, m
        Candidate points in the part frame.
    normals : (n, 3) float
        Their outward normals.
    indices : sequence of int
        Rows of the contacts to check (a layout's ``indices``).
    body : IndenterBody
        The indenter body model.
    mesh : trimesh.Trimesh, optional
        The posed part, m; when given, bodies that cut into it are reported too.

    Returns
    -------
    RoomCheck
        The colliding pairs, the contacts whose body cuts the part, and the smallest gap
        between outer capsules (m).
    """
    idx = [int(i) for i in indices]
    p = _points3(points_m)[idx]
    n = _unit(np.asarray(normals, dtype=float)[idx])
    gaps = indenter_gaps(p, n, body)
    hit = colliding_pairs(p, n, body)
    pairs = tuple(
        (idx[i], idx[j]) for i in range(len(idx)) for j in range(i + 1, len(idx)) if hit[i, j]
    )
    cutting: tuple[int, ...] = ()
    if mesh is not None:
        cutting = tuple(i for i, b in zip(idx, cuts_part(p, n, body, mesh), strict=True) if b)
    return RoomCheck(tuple(idx), pairs, cutting, float(np.min(gaps)))


def check_layout_room(layout: Any, body: IndenterBody, *, mesh: Any = None) -> RoomCheck:
    """:func:`check_room` of a layout's own points and normals, named by its ``indices``.

    A refined layout (:mod:`kcdesign.layout.refine`) has its contacts between the candidates,
    so its room is checked where they are, not at the candidate rows it started from.
    """
    local = check_room(layout.points_m, layout.normals, range(len(layout.indices)), body, mesh=mesh)
    rows = tuple(int(i) for i in layout.indices)
    return RoomCheck(
        rows,
        tuple((rows[a], rows[b]) for a, b in local.colliding_pairs),
        tuple(rows[a] for a in local.cutting_part),
        local.smallest_gap_m,
    )


@dataclass(frozen=True)
class RoomLayoutResult:
    """The best layout whose indenters have room, beside the unconstrained optimum.

    Attributes
    ----------
    layout : LayoutResult
        The search with colliding pairs and part-cutting candidates excluded (exact).
    unconstrained : LayoutResult
        The search without the room check (the thesis's problem).
    body : IndenterBody
    unconstrained_room : RoomCheck or None
        The room check of the unconstrained optimum (None when infeasible).
    """

    layout: Any
    unconstrained: Any
    body: IndenterBody
    unconstrained_room: RoomCheck | None

    @property
    def moved(self) -> dict[str, float]:
        """How far the room check moved the optimum: ΔQ (N·mm/N and relative), Δε, and the
        largest distance from a constrained contact to the nearest unconstrained one (mm)."""
        a, b = self.unconstrained.best, self.layout.best
        if a is None or b is None:
            return {}
        dq = b.min_restoring_moment_m - a.min_restoring_moment_m
        shift = np.max(
            np.min(np.linalg.norm(b.points_m[:, None] - a.points_m[None], axis=2), axis=1)
        )
        return {
            "delta_min_restoring_moment": dq * 1e3,
            "relative_change": dq / a.min_restoring_moment_m if a.min_restoring_moment_m else 0.0,
            "delta_epsilon": b.epsilon - a.epsilon,
            "largest_contact_shift_mm": float(shift) * 1e3,
        }

    def to_dict(self) -> dict[str, Any]:
        return {
            "body": self.body.to_dict(),
            "unconstrained_best": (
                list(self.unconstrained.best.indices) if self.unconstrained.best else None
            ),
            "unconstrained_room": (
                self.unconstrained_room.to_dict() if self.unconstrained_room else None
            ),
            "moved": self.moved,
        }


def find_layout_with_room(
    points_m: Any,
    normals: Any,
    body: IndenterBody,
    options: Any = None,
    *,
    mesh: Any = None,
    unconstrained: Any = None,
    progress: Any = None,
    sensitivity: Any = None,
) -> RoomLayoutResult:
    """The best layout whose indenter bodies intersect neither each other nor the part (S15).

    Exact: every pair of candidates whose bodies intersect is forbidden in the search and every
    candidate whose body cuts into the part is dropped, so the search returns the optimum over
    the layouts that have room (not merely the first one down a ranked list).

    Parameters
    ----------
    points_m, normals : (n, 3) float
        Side candidates (m) and outward normals, as for :func:`find_layout`.
    body : IndenterBody
    mesh : trimesh.Trimesh, optional
        The part (m, part frame) for the part-intersection check.
    unconstrained : LayoutResult, optional
        An existing search without the room check (computed when not given).
    options : LayoutOptions, optional
        Options of :func:`kcdesign.layout.find_layout` (margin, top, nesting_force_n, ...).
    progress, sensitivity : callable, optional
        As for :func:`kcdesign.layout.find_layout`.
    """
    from kcdesign.layout.search import find_layout

    blocked_pairs = colliding_pairs(points_m, normals, body)
    blocked = cuts_part(points_m, normals, body, mesh) if mesh is not None else None
    if unconstrained is None:
        unconstrained = find_layout(
            points_m, normals, options, progress=progress, sensitivity=sensitivity
        )
    constrained = find_layout(
        points_m,
        normals,
        options,
        blocked_pairs=blocked_pairs,
        blocked_candidates=blocked,
        progress=progress,
        sensitivity=sensitivity,
    )
    room = None
    if unconstrained.best is not None:
        room = check_room(points_m, normals, unconstrained.best.indices, body, mesh=mesh)
    return RoomLayoutResult(constrained, unconstrained, body, room)

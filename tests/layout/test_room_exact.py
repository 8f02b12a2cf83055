"""The exact indenter-room check against the part (SPEC S15) against brute-force references.

Each reference is independent of the collision library: the tip against the exact distance
from a point to every triangle of a small mesh (trimesh's closed-form point–triangle distance,
all faces, no hierarchy) and trimesh's ray-parity containment; the pin against the closed-form
gap between a cylinder and a plane. Verdicts are compared at distances just inside and just
outside the bound (±1e-4 of the radius, far above the check's 1e-6 tolerance and the
collision library's 1e-9 mm GJK tolerance, far below anything a designer would notice).
"""

from __future__ import annotations

import numpy as np
import pytest
import trimesh

from kcdesign.layout.room import (
    IndenterBody,
    PartCollider,
    cuts_part,
    indenter_gaps,
    pair_gaps,
    part_clearance,
)
from kcdesign.tolerances import PART_ROOM_RTOL

MARGIN = 1e-4  # relative distance from the bound of the cases compared


def brute_distance(mesh: trimesh.Trimesh, x: np.ndarray) -> float:
    """Distance from x to the mesh surface: every triangle, closed form."""
    tri = mesh.triangles
    closest = trimesh.triangles.closest_point(tri, np.tile(x, (len(tri), 1)))
    return float(np.min(np.linalg.norm(closest - x, axis=1)))


def _l_plate() -> trimesh.Trimesh:
    """An L-shaped plate 2 mm thick (m): inner corner at the origin, faces y = 0 and x = 0."""
    ring = np.array([(-10, -10), (10, -10), (10, 0), (0, 0), (0, 10), (-10, 10)], float) * 1e-3
    poly = trimesh.path.polygons.Polygon(ring)
    mesh = trimesh.creation.extrude_polygon(poly, 2e-3)
    mesh.apply_translation((0, 0, -1e-3))
    assert mesh.is_watertight
    return mesh


def test_tip_verdict_matches_brute_force_at_random_points():
    """Balls about random centres near a small mesh: clear iff outside and distance ≥ radius."""
    mesh = trimesh.creation.icosphere(subdivisions=2, radius=5e-3)
    mesh = mesh.union(trimesh.creation.box((8e-3, 3e-3, 3e-3)))  # a concave part
    collider = PartCollider(mesh)
    rng = np.random.default_rng(7)
    checked = {True: 0, False: 0}
    for _ in range(150):
        x = rng.uniform(-9e-3, 9e-3, 3)
        d = brute_distance(mesh, x)
        inside = bool(mesh.contains(x[None])[0])
        for rel in (1 - MARGIN, 1 + MARGIN):
            radius = d / rel  # distance = radius·rel: just outside (rel > 1) or inside the bound
            expect = (not inside) and d >= radius
            ok, dist = collider.ball_clear(x, radius)
            assert ok == expect, (x, d, radius, inside)
            if ok:
                assert dist == pytest.approx(d, rel=1e-7)
            checked[expect] += 1
    assert min(checked.values()) > 50  # both verdicts exercised


def test_tip_at_a_concave_corner_just_inside_and_outside_the_bound():
    """A full ball on face y = 0 at distance d from the wall x = 0 cuts it iff d < R."""
    mesh = _l_plate()
    R = 2e-3
    body = IndenterBody.make(R)
    for rel, cut in ((1 - MARGIN, True), (1 + MARGIN, False)):
        p = np.array([[R * rel, 0.0, 0.0]])
        assert cuts_part(p, [[0.0, 1.0, 0.0]], body, mesh).tolist() == [cut]
        assert brute_distance(mesh, p[0] + [0, R, 0]) == pytest.approx(min(R, R * rel))


def test_slender_tip_cap_just_inside_and_outside_the_bound():
    """A slender pin's cap (radius r at height h₀) reaches the wall x = 0 iff d < r."""
    mesh = _l_plate()
    R, D = 2e-3, 1e-3
    body = IndenterBody.make(R, pin_diameter_m=D, pin_length_m=8e-3)
    collider = PartCollider(mesh)
    for rel, cut in ((1 - MARGIN, True), (1 + MARGIN, False)):
        p = np.array([D / 2 * rel, 0.0, 0.0])
        res = part_clearance(collider, p, np.array([0.0, 1.0, 0.0]), body, tol=PART_ROOM_RTOL)
        assert res.tip_clear is not cut
        assert res.pin_clear is not cut  # the pin (radius r) grazes the wall at the same d
    # the full ball of the same tip radius is cut at that distance: the cap is what matters
    p = np.array([[D / 2 * 1.5, 0.0, 0.0]])
    assert not cuts_part(p, [[0, 1.0, 0]], body, mesh)[0]
    assert cuts_part(p, [[0, 1.0, 0]], IndenterBody.make(R), mesh)[0]


def test_pin_verdict_matches_the_closed_form_gap_to_a_face():
    """Tilted cylinders above the top face of a large box: collide iff the support gap < 0.

    Gap of a cylinder (axis a, centre x, radius r, length ℓ) to the plane z = h with normal
    m = +z: m·x − h − (|a·m| ℓ/2 + r √(1 − (a·m)²)), the support function of the cylinder.
    """
    h = 5e-3
    mesh = trimesh.creation.box((200e-3, 200e-3, 2 * h))
    collider = PartCollider(mesh)
    rng = np.random.default_rng(3)
    for _ in range(60):
        a = rng.normal(size=3)
        a[2] = abs(a[2]) + 0.2
        a /= np.linalg.norm(a)
        r, ell = rng.uniform(0.5e-3, 3e-3), rng.uniform(2e-3, 15e-3)
        reach = abs(a[2]) * ell / 2 + r * np.sqrt(max(1 - a[2] ** 2, 0.0))
        for rel, hit in ((-MARGIN, True), (MARGIN, False)):
            gap = rel * r
            centre = np.array([0.0, 0.0, h + reach + gap])
            base = centre - a * ell / 2
            assert collider.cylinder_collides(base, a, r, ell) is hit


def test_flipped_normal_puts_the_tip_inside_and_is_refused():
    """A normal pointing into a thick part puts the tip centre inside: never clear."""
    mesh = trimesh.creation.box((40e-3, 40e-3, 40e-3))
    body = IndenterBody.make(2e-3)
    p = np.array([[20e-3, 0.0, 0.0], [20e-3, 0.0, 0.0]])
    n = np.array([[1.0, 0.0, 0.0], [-1.0, 0.0, 0.0]])
    assert cuts_part(p, n, body, mesh).tolist() == [False, True]
    ok, dist = PartCollider(mesh).ball_clear(p[1] - 5e-3 * np.array([1, 0, 0]), 1e-3)
    assert not ok
    assert dist == pytest.approx(-5e-3)


def test_pair_gaps_of_a_batch_are_the_gap_table_to_the_last_bit():
    """pair_gaps (the refinement's batched room constraint) gives indenter_gaps' entries, for
    full balls and slender pins, and a pair of full balls touching on a 90° corner has gap 0."""
    rng = np.random.default_rng(5)
    pts = rng.uniform(-10e-3, 10e-3, size=(30, 4, 3))
    nrm = rng.normal(size=(30, 4, 3))
    i, j = np.triu_indices(4, 1)
    for body in (IndenterBody.make(3e-3), IndenterBody.make(3e-3, pin_diameter_m=1e-3)):
        got = pair_gaps(pts, nrm, body, i, j)
        assert got.shape == (30, 6)
        for k in range(30):
            assert np.array_equal(got[k], indenter_gaps(pts[k], nrm[k], body)[i, j])
    R = 2e-3
    d = (np.sqrt(2) - 1) * R  # the module's corner rule: balls at d from the corner touch
    corner = np.array([[[d, 0.0, 0.0], [0.0, d, 0.0]]])
    normals = np.array([[[0.0, -1.0, 0.0], [-1.0, 0.0, 0.0]]])
    gap = pair_gaps(corner, normals, IndenterBody.make(R, pin_length_m=2 * R), [0], [1])
    assert gap[0, 0] == pytest.approx(0.0, abs=1e-15)

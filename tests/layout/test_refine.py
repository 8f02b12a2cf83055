"""Continuous refinement of the chosen layout along its faces (issue 11, kcdesign.layout.refine).

References are brute-force grids of contact positions far finer than the candidates, evaluated
with the search's own vectorised metric (S11–S13) and the closed-form room of full balls (S15).
"""

from __future__ import annotations

import dataclasses
import functools
import importlib.util
import itertools
from pathlib import Path

import numpy as np
import pytest

from kcdesign.geometry import box_part, find_candidates, mesh_part
from kcdesign.geometry.section import section_contours
from kcdesign.layout import find_layout
from kcdesign.layout._kernel import evaluate_quadruples_numpy
from kcdesign.layout.refine import (
    FacePath,
    face_paths,
    refine_layout,
    refine_search,
    square_paths,
)
from kcdesign.layout.room import IndenterBody, colliding_pairs, cuts_part, find_layout_with_room
from kcdesign.layout.search import LayoutOptions
from kcdesign.tolerances import HULL_INTERIOR_TOL, PARALLEL_SIN

from ._shapes import hexagon, square

ROOT = Path(__file__).resolve().parents[2]
_spec = importlib.util.spec_from_file_location("_parts", ROOT / "tests" / "_parts.py")
_parts = importlib.util.module_from_spec(_spec)
_spec.loader.exec_module(_parts)

HALF = 9e-3  # the case study's 18 mm square die
CLEARANCE = 0.5e-3


def _paths_of(part, cand):
    return face_paths(
        section_contours(part.mesh, cand.contact_height_m),
        part.mesh.face_normals,
        edge_clearance_m=cand.edge_clearance_m,
        max_abs_normal_z=cand.max_abs_normal_z,
    )


def _case_study(max_candidates=64):
    part = box_part(2 * HALF, 2 * HALF, 0.7e-3, mass_kg=0.52e-3)
    cand = find_candidates(part, max_candidates=max_candidates)
    return part, cand


def _brute_q(px, py, fx, fy, margin, torque_length_m=1e-3, ball_radius_m=None):
    """Q of many quadruples (rows), -1 where infeasible (S13, and S15 for full balls)."""
    m = px.shape[0]
    wz = (px * fy - py * fx) / torque_length_m
    idx = np.arange(4 * m).reshape(m, 4)
    q, closed, eps = evaluate_quadruples_numpy(
        px.ravel(), py.ravel(), fx.ravel(), fy.ravel(), wz.ravel(), idx, PARALLEL_SIN,
        HULL_INTERIOR_TOL,
    )  # fmt: skip
    ok = closed & (eps > margin)
    if ball_radius_m is not None:  # ball centres p + R n = p − R f at least 2R apart
        cx, cy = px - ball_radius_m * fx, py - ball_radius_m * fy
        for i, j in itertools.combinations(range(4), 2):
            ok &= np.hypot(cx[:, i] - cx[:, j], cy[:, i] - cy[:, j]) >= 2 * ball_radius_m
    return np.where(ok, q, -1.0)


def test_face_paths_of_a_box_and_of_a_disc():
    part, cand = _case_study()
    paths = _paths_of(part, cand)
    assert len(paths) == 4
    for p in paths:
        assert p.length_m == pytest.approx(2 * HALF, rel=1e-12)
        assert (p.lo_m, p.hi_m) == pytest.approx((CLEARANCE, 2 * HALF - CLEARANCE), rel=1e-12)
        # a flat face: one normal everywhere, perpendicular to the face
        _, n = p.at(0.3 * p.length_m)
        assert np.allclose(p.normals, n, atol=1e-12)
        assert abs(n @ (p.points_m[-1] - p.points_m[0])) < 1e-15
    disc = mesh_part(_parts.round_disc(8), density_kg_m3=2700.0)
    loops = face_paths(
        section_contours(disc.mesh, 0.0), disc.mesh.face_normals, edge_clearance_m=CLEARANCE,
        max_abs_normal_z=0.8,
    )  # fmt: skip
    assert len(loops) == 1
    assert loops[0].loop
    # vertex normals of a regular polygon inscribed in a circle are radial (exact; inside a facet
    # they are its end normals interpolated, not renormalised: planar.vertex_normals)
    v = loops[0].points_m[:, :2]
    n = loops[0].normals[:, :2]
    assert np.allclose(
        n / np.linalg.norm(n, axis=1)[:, None], v / np.linalg.norm(v, axis=1)[:, None], atol=1e-12
    )


def test_square_without_bodies_reaches_the_brute_force_optimum_at_the_edge_clearance():
    pts, nrm = square(4)  # 3.6 mm apart, 1.8 mm... 5.4 mm from the centre of each edge
    best = find_layout(pts, nrm).best
    paths = square_paths(HALF, edge_clearance_m=CLEARANCE)
    r = refine_layout(best, paths, step_m=3.6e-3)
    assert r.refined.min_restoring_moment_m > best.min_restoring_moment_m
    assert r.active == ("edge clearance",) * 4
    # every contact is at the end of its face: 0.5 mm from a corner
    assert np.allclose(np.sort(np.abs(r.refined.points_m[:, :2]), axis=1), [HALF - CLEARANCE, HALF])
    # brute force over a 4-D grid of positions (17 per face, ends included) on the same faces
    s = np.linspace(CLEARANCE, 2 * HALF - CLEARANCE, 17)
    on = [min(paths, key=lambda f, p=p: f.locate(p)[1]) for p in best.points_m]
    grid = np.array(list(itertools.product(range(17), repeat=4)))
    P = np.empty((*grid.shape, 2))
    F = np.empty((*grid.shape, 2))
    for k, f in enumerate(on):
        pn = [f.at(v) for v in s]
        P[:, k] = np.array([p[:2] for p, _ in pn])[grid[:, k]]
        F[:, k] = -np.array([n[:2] for _, n in pn])[grid[:, k]]
    q = _brute_q(P[..., 0], P[..., 1], F[..., 0], F[..., 1], 0.01)
    assert r.refined.min_restoring_moment_m == pytest.approx(q.max(), rel=1e-9)
    assert r.to_dict()["moved_mm"] == pytest.approx(r.moved_m * 1e3)


def test_case_study_square_with_5_mm_balls_ends_where_the_constraints_stop_it():
    """Issue 11: each corner's pair ends with one contact at its edge clearance and the two
    bodies just touching (S15), Q above the grid's 27.2 N·mm/N and at least the best of a
    fine brute-force grid."""
    part, cand = _case_study()
    body = IndenterBody.make(5e-3)  # full balls on pins as thick
    grid = find_layout_with_room(
        cand.side_points_m, cand.side_normals, body, mesh=part.mesh
    ).layout.best
    assert grid.min_restoring_moment_m * 1e3 == pytest.approx(27.2, rel=1e-9)
    r = refine_layout(grid, _paths_of(part, cand), body=body, mesh=part.mesh, step_m=cand.spacing_m)
    lay = r.refined
    assert lay.min_restoring_moment_m > grid.min_restoring_moment_m
    assert not colliding_pairs(lay.points_m, lay.normals, body).any()
    assert not cuts_part(lay.points_m, lay.normals, body, part.mesh).any()
    # pair the contacts by corner; in each pair one is at the clearance, the balls touch
    R = body.tip_radius_m
    centres = lay.points_m + R * lay.normals
    corner_of = np.sign(lay.points_m[:, :2]).round()
    from_corner = HALF - np.abs(lay.points_m[:, :2]).min(axis=1)
    pairs = [
        (i, j) for i, j in itertools.combinations(range(4), 2)
        if np.array_equal(corner_of[i], corner_of[j])
    ]  # fmt: skip
    assert len(pairs) == 2
    for i, j in pairs:
        assert np.linalg.norm(centres[i] - centres[j]) == pytest.approx(2 * R, rel=1e-9)
        assert min(from_corner[i], from_corner[j]) == pytest.approx(CLEARANCE, rel=1e-6)
    assert sorted(r.active) == ["edge clearance"] * 2 + ["indenter room"] * 2
    # brute force: the grid's pattern (bottom and left faces near one corner, top and right
    # near the opposite one, mirror images in y = −x) on a 0.05 mm grid of both distances
    d = np.linspace(CLEARANCE, 2 * HALF - CLEARANCE, 341)
    da, db = (v.ravel() for v in np.meshgrid(d, d, indexing="ij"))
    a = HALF
    px = np.stack([-a + da, np.full_like(da, -a), np.full_like(da, a), a - db], 1)
    py = np.stack([np.full_like(da, -a), -a + db, a - da, np.full_like(da, a)], 1)
    fx = np.tile([0.0, 1.0, -1.0, 0.0], (len(da), 1))
    fy = np.tile([1.0, 0.0, 0.0, -1.0], (len(da), 1))
    q = _brute_q(px, py, fx, fy, 0.01, ball_radius_m=R)
    assert q.max() > grid.min_restoring_moment_m
    assert lay.min_restoring_moment_m >= q.max() * (1 - 1e-12)
    assert lay.min_restoring_moment_m == pytest.approx(q.max(), rel=5e-3)


def test_refined_q_no_longer_depends_on_the_candidate_spacing():
    body = IndenterBody.make(5e-3)
    out = {}
    for n in (32, 64):
        part, cand = _case_study(n)
        res = find_layout_with_room(cand.side_points_m, cand.side_normals, body).layout
        r = refine_search(res, _paths_of(part, cand), body=body, step_m=cand.spacing_m)
        assert r.refined.min_restoring_moment_m >= res.best.min_restoring_moment_m
        out[n] = (res.best.min_restoring_moment_m, r.refined.min_restoring_moment_m)
    assert abs(out[32][0] / out[64][0] - 1) > 0.01  # the grid optimum moves with the spacing
    assert out[32][1] == pytest.approx(out[64][1], rel=1e-6)  # the refined one does not


@pytest.mark.parametrize(
    ("shape", "radius_m"),
    [(square(5), None), (square(5), 3e-3), (hexagon(3), None), (hexagon(2), 2e-3)],
)
def test_refinement_never_lowers_q_and_keeps_every_constraint(shape, radius_m):
    pts, nrm = shape
    opts = LayoutOptions(margin=0.01)
    body = None if radius_m is None else IndenterBody.make(radius_m)
    if body is None:
        grid = find_layout(pts, nrm, opts).best
    else:
        grid = find_layout_with_room(pts, nrm, body, opts).layout.best
    ring = pts[:, :2]
    # the faces: the polygon through the candidates' edges (the shapes' outlines)
    if len(shape[0]) == 20:
        paths = square_paths(HALF, edge_clearance_m=CLEARANCE)
    else:
        ang = np.arange(6) * np.pi / 3
        v = 10e-3 * np.column_stack([np.cos(ang), np.sin(ang)])
        paths = tuple(
            FacePath(
                np.array([[*v[i], 0.0], [*v[(i + 1) % 6], 0.0]]),
                np.tile(nrm[i * (len(ring) // 6)], (2, 1)),
                CLEARANCE,
                10e-3 - CLEARANCE,
            )
            for i in range(6)
        )
    r = refine_layout(grid, paths, options=opts, body=body, step_m=1e-3)
    lay = r.refined
    assert lay.min_restoring_moment_m >= grid.min_restoring_moment_m
    assert lay.epsilon > opts.margin
    if body is not None:
        assert not colliding_pairs(lay.points_m, lay.normals, body).any()
    for k in range(4):  # each contact stays on its own face, inside the clearance
        f = min(paths, key=lambda f, p=grid.points_m[k]: f.locate(p)[1])
        s, dist = f.locate(lay.points_m[k])
        assert dist < 1e-12
        assert f.lo_m - 1e-12 <= s <= f.hi_m + 1e-12


def test_a_grid_optimum_already_at_its_constraints_is_kept():
    e = HALF - CLEARANCE
    pts = np.array([[-e, -HALF, 0], [-HALF, -e, 0], [e, HALF, 0], [HALF, e, 0.0]])
    nrm = np.array([[0, -1.0, 0], [-1.0, 0, 0], [0, 1.0, 0], [1.0, 0, 0]])
    grid = find_layout(pts, nrm).best
    r = refine_layout(grid, square_paths(HALF, edge_clearance_m=CLEARANCE), step_m=1e-3)
    assert r.refined.min_restoring_moment_m == grid.min_restoring_moment_m
    assert np.array_equal(r.moved_m, np.zeros(4))
    assert r.gain == 0.0


def test_l_bracket_coarse_and_fine_agree_after_refinement():
    """Issue 11: the same part at two tessellations gives Q within 2 % (the grid optima of the
    full design run were 4 % apart)."""
    q = {}
    opts = LayoutOptions(torque_length_m=10e-3)
    body = IndenterBody.make(3e-3)
    for level in (_parts.COARSE, _parts.FINE):
        part = mesh_part(_parts.l_bracket(level), density_kg_m3=2700.0)
        cand = find_candidates(part, max_candidates=24)
        res = find_layout_with_room(
            cand.side_points_m, cand.side_normals, body, opts, mesh=part.mesh
        ).layout
        r = refine_search(res, _paths_of(part, cand), body=body, mesh=part.mesh,
                          step_m=cand.spacing_m)  # fmt: skip
        assert r.refined.min_restoring_moment_m >= res.best.min_restoring_moment_m
        assert not cuts_part(r.refined.points_m, r.refined.normals, body, part.mesh).any()
        q[level] = r.refined.min_restoring_moment_m
    assert q[_parts.FINE] == pytest.approx(q[_parts.COARSE], rel=0.02)


def test_design_layout_stage_refines_and_says_how_far_each_contact_moved():
    from kcdesign.pipeline.options import DesignOptions
    from kcdesign.pipeline.stages import candidates_from_spec, design_layout, part_from_spec
    from kcdesign.spec import load_example

    spec = load_example("wafer-die")
    part = part_from_spec(spec.part, spec)
    cand = candidates_from_spec(part, spec.candidates)
    mass = float(part.mass_kg) + 0.015
    material = DesignOptions.from_spec(spec).part_material
    cd = design_layout(spec, part, cand, material, mass)
    ref = cd.side.refinement
    assert ref is not None
    assert cd.side.best is ref.refined
    d = cd.to_dict()["layout"]["refinement"]
    assert d["grid_min_restoring_moment"] == pytest.approx(27.2, rel=1e-9)
    assert d["refined_min_restoring_moment"] > 27.2
    assert len(d["moved_mm"]) == 4
    assert max(map(abs, d["moved_mm"])) > 0.1
    off = dataclasses.replace(spec, layout=dataclasses.replace(spec.layout, refine=False))
    plain = design_layout(off, part, cand, material, mass)
    assert plain.side.refinement is None
    assert plain.side.best.min_restoring_moment_m * 1e3 == pytest.approx(27.2, rel=1e-9)


def test_refinement_refuses_no_faces_and_no_layout():
    from kcdesign.errors import InputError

    s = np.linspace(-8e-3, 8e-3, 5)
    lo, hi = np.full(5, -9e-3), np.full(5, 9e-3)
    pts = np.concatenate([np.c_[s, lo], np.c_[s, hi], np.c_[lo, s], np.c_[hi, s]])
    nrm = np.repeat([[0, -1.0], [0, 1.0], [-1.0, 0], [1.0, 0]], 5, axis=0)
    found = find_layout(pts, nrm)
    with pytest.raises(InputError, match="no side faces to move the contacts along"):
        refine_layout(found.best, ())
    none = find_layout(pts, nrm, LayoutOptions(margin=10.0))  # no ε reaches 10: infeasible
    assert none.best is None
    with pytest.raises(InputError, match="the search found no layout to refine"):
        refine_search(none, square_paths(9e-3, edge_clearance_m=0.5e-3))


def _ellipse_paths(a_m=12e-3, b_m=7e-3, k=64):
    """An elliptic rim as one loop face: a polygon on the ellipse with the ellipse's normals
    (they miss the centre, so four contacts on it restrain the rotation)."""
    ang = np.linspace(0.0, 2 * np.pi, k + 1)
    ang[-1] = 0.0
    pts = np.column_stack([a_m * np.cos(ang), b_m * np.sin(ang), np.zeros(k + 1)])
    nrm = np.column_stack([np.cos(ang) / a_m, np.sin(ang) / b_m, np.zeros(k + 1)])
    nrm /= np.linalg.norm(nrm, axis=1)[:, None]
    path = FacePath(pts, nrm, 0.0, 0.0, loop=True)
    return (dataclasses.replace(path, hi_m=path.length_m),)


@functools.lru_cache(maxsize=1)
def _smooth_problems():
    """Refinement problems (square faces and an elliptic loop; slender pins, minimum distance)."""
    from kcdesign.layout.refine import _Problem, _start_on_faces

    body = IndenterBody.make(2e-3, pin_diameter_m=1.5e-3, pin_length_m=8e-3)
    pts, nrm = square(4)
    opts = LayoutOptions(min_distance_m=2e-3)
    square_best = find_layout(pts, nrm, opts).best
    rim_paths = _ellipse_paths()
    on_rim = [rim_paths[0].at(s) for s in np.arange(24) * rim_paths[0].length_m / 24 + 1e-4]
    rim_p = np.array([p for p, _ in on_rim])
    rim_n = np.array([n for _, n in on_rim])
    rim_best = find_layout(rim_p, rim_n, opts).best
    out = []
    for best, paths in (
        (square_best, square_paths(HALF, edge_clearance_m=CLEARANCE)),
        (rim_best, rim_paths),
    ):
        start = _start_on_faces(best, paths, 1e-3)
        assert all(p is not None for p in start.paths)
        prob = _Problem(start, opts, body, None, best.min_restoring_moment_m)
        out.append((prob, start))
    return out


def test_smooth_constraints_of_a_batch_are_those_of_each_point_to_the_last_bit():
    """The batch evaluation (SLSQP's finite-difference points in one call) gives each row the
    bits of that point alone, so the refinement's path does not depend on the batching."""
    rng = np.random.default_rng(3)
    for prob, start in _smooth_problems():
        z = np.column_stack(
            [rng.uniform(start.lo_b, start.hi_b, size=(40, 4)), rng.uniform(0, 1.2, 40)]
        )
        rows = prob.smooth_constraints_batch(z)
        assert rows.shape == (40, 6 + 4 + 6 + 6)
        p, n = prob.geometry_batch(z[:, :4])  # the faces' table against FacePath.at
        for k in range(40):
            pk, nk = prob.geometry(z[k, :4])
            assert np.array_equal(p[k], pk)
            assert np.array_equal(n[k], nk)
        for k in range(40):
            prob._last = None
            assert np.array_equal(prob.smooth_constraints(z[k]), rows[k])
        # the values themselves: t enters the six moment rows with slope −1, nothing else
        dz = z.copy()
        dz[:, 4] += 0.25
        diff = prob.smooth_constraints_batch(dz) - rows
        finite = rows[:, :6] < 1e3 - 10  # a parallel pair's row is the constant 1e3
        assert np.allclose(diff[:, :6][finite], -0.25, rtol=0, atol=1e-12)
        assert np.array_equal(diff[:, 6:], np.zeros_like(diff[:, 6:]))


def test_slsqp_with_the_refinements_jacobian_takes_scipys_own_steps():
    """Given :meth:`_Problem.smooth_jacobian`, SLSQP ends on the very point it reaches with its
    own finite differences (the same steps, turned at the bounds), on a face and on a loop."""
    import warnings

    from scipy.optimize import minimize

    for prob, start in _smooth_problems():
        bounds = [*start.bounds, (0.0, None)]
        lower = np.array([b[0] for b in start.bounds] + [0.0])
        upper = np.array([b[1] for b in start.bounds] + [np.inf])
        x0 = np.r_[np.clip(np.array([0.3, -0.2, 0.1, -0.4]), start.lo_b, start.hi_b), 0.5]
        x0[0] = start.hi_b[0]  # one contact starts at its edge: the step there turns back
        runs = []
        for jac in (None, functools.partial(prob.smooth_jacobian, lower=lower, upper=upper)):
            con = {"type": "ineq", "fun": prob.smooth_constraints}
            if jac is not None:
                con["jac"] = jac
            with np.errstate(all="ignore"), warnings.catch_warnings():
                warnings.simplefilter("ignore", RuntimeWarning)  # scipy's clip at a bound
                res = minimize(
                    lambda z: -z[4],
                    x0,
                    jac=lambda z: np.r_[np.zeros(4), -1.0],
                    method="SLSQP",
                    bounds=bounds,
                    constraints=[con],
                    options={"maxiter": 40, "ftol": 1e-12},
                )
            runs.append(res)
        assert runs[0].nit == runs[1].nit > 1
        assert np.array_equal(runs[0].x, runs[1].x)


def test_forward_steps_turn_at_a_bound_and_scale_with_large_values():
    from kcdesign.layout.refine import _forward_steps

    h = np.sqrt(np.finfo(float).eps)
    lower = np.array([-1.0, -1.0, 2.0, -np.inf, 0.0])
    upper = np.array([1.0, 1.0, 2.0, np.inf, np.inf])
    z = np.array([0.5, 1.0, 2.0, 1e10, 0.0])
    # inside: +h; at the upper bound: −h; a fixed variable: 0 (no room either way); where
    # z + h rounds to z: h·|z|; at the lower bound 0 of t: +h
    assert _forward_steps(z, lower, upper).tolist() == [h, -h, 0.0, h * 1e10, h]


def _spread_scorer(points, normals, nesting):
    """A stand-in accuracy score that grows as the contacts move out from the centre (1/m)."""
    return np.linalg.norm(np.asarray(points)[..., :2], axis=-1).sum(axis=-1)


def test_refine_search_keeps_the_rotation_bound_of_the_search():
    """With ``max_rotation_rad_per_m``, no refined start may leave the bound the search kept
    (refine_search passed no scorer on, and the contacts ran out to the corners)."""
    pts, nrm = square(4)
    free = find_layout(pts, nrm, sensitivity=_spread_scorer)
    j = list(free.best.indices).index(free.best.nesting_index)
    bound = float(_spread_scorer(free.best.points_m, free.best.normals, j)) * (1 + 1e-9)
    result = find_layout(
        pts, nrm, LayoutOptions(max_rotation_rad_per_m=bound), sensitivity=_spread_scorer
    )
    paths = square_paths(HALF, edge_clearance_m=CLEARANCE)
    unbounded = refine_search(result, paths, step_m=3.6e-3)
    assert _spread_scorer(unbounded.refined.points_m, None, None) > bound  # it would move out
    r = refine_search(result, paths, step_m=3.6e-3, sensitivity=_spread_scorer)
    assert _spread_scorer(r.refined.points_m, None, None) <= bound
    assert r.refined.min_restoring_moment_m >= result.best.min_restoring_moment_m


def _slsqp_run(prob, start, *, ahead: bool):
    """SLSQP on ``prob``'s smooth form as :func:`kcdesign.layout.refine._slsqp` runs it, with
    or without the Jacobian's points batched ahead: (result, Jacobians, evaluations)."""
    import warnings

    from scipy.optimize import minimize

    bounds = [*start.bounds, (0.0, None)]
    lower = np.array([b[0] for b in start.bounds] + [0.0])
    upper = np.array([b[1] for b in start.bounds] + [np.inf])
    prob._last = prob._ahead = None
    prob.smooth_bounds = (lower, upper) if ahead else None
    prob.evaluations = 0
    jacobians = []

    def jac(z):
        jacobians.append(prob.smooth_jacobian(z, lower, upper).copy())
        return jacobians[-1]

    x0 = np.r_[np.clip(np.array([0.3, -0.2, 0.1, -0.4]), start.lo_b, start.hi_b), 0.5]
    x0[0] = start.hi_b[0]  # at a bound: the steps turn there
    with np.errstate(all="ignore"), warnings.catch_warnings():
        warnings.simplefilter("ignore", RuntimeWarning)
        res = minimize(
            lambda z: -z[4],
            x0,
            jac=lambda z: np.r_[np.zeros(4), -1.0],
            method="SLSQP",
            bounds=bounds,
            constraints=[{"type": "ineq", "fun": prob.smooth_constraints, "jac": jac}],
            options={"maxiter": 40, "ftol": 1e-12},
        )
    prob.smooth_bounds = None
    return res, jacobians, prob.evaluations


def test_jacobian_points_batched_with_the_constraints_change_no_bit_of_slsqps_path():
    """With ``smooth_bounds`` set, :meth:`_Problem.smooth_constraints` evaluates the five
    finite-difference points of the Jacobian in the batch of its own point (SLSQP asks for
    both at most points): every Jacobian is the two-pass one bit for bit, SLSQP ends on the
    same point after as many iterations, and the evaluations counted are the same."""
    for prob, start in _smooth_problems():
        plain, plain_jac, plain_evals = _slsqp_run(prob, start, ahead=False)
        fast, fast_jac, fast_evals = _slsqp_run(prob, start, ahead=True)
        assert plain.nit == fast.nit > 1
        assert np.array_equal(plain.x, fast.x)
        assert len(plain_jac) == len(fast_jac) > 1
        for a, b in zip(plain_jac, fast_jac, strict=True):
            assert a.tobytes() == b.tobytes()
        assert plain_evals == fast_evals
        # a point SLSQP overshot by an ulp is clipped first: differenced at the clipped point
        lower = np.array([b[0] for b in start.bounds] + [0.0])
        upper = np.array([b[1] for b in start.bounds] + [np.inf])
        z = np.r_[np.nextafter(start.hi_b[0], np.inf), 0.0, 0.0, 0.0, 0.5]
        prob._last = prob._ahead = None
        want = prob.smooth_jacobian(z, lower, upper)
        prob.smooth_bounds = (lower, upper)
        prob._last = prob._ahead = None
        prob.smooth_constraints(z)  # outside the bounds: nothing batched ahead
        assert prob._ahead is None
        assert prob.smooth_jacobian(z, lower, upper).tobytes() == want.tobytes()
        prob.smooth_bounds = None

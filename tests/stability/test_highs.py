"""The capacity LPs through scipy's HiGHS binding (kcdesign.stability._highs) give what
linprog(method="highs") gave, bit for bit: each LP as the capacity code used to call linprog,
and every capacity of a grasp with the binding and with linprog alone (issue 13)."""

from __future__ import annotations

import numpy as np
import pytest
from scipy.optimize import linprog

from kcdesign.constants import STANDARD_GRAVITY
from kcdesign.stability import CapacityProblem, _highs, disturbance_capacities, force_directions
from kcdesign.stability.hull import LP_OPTIONS
from kcdesign.stability.wrenches import wrench_matrix

from .conftest import C3_NORMALS, C3_POINTS_MM, DIE_MASS_KG, die_contacts


def _die_problem(friction, limits=0.1, mass_kg=DIE_MASS_KG, bottom=True):
    side, side_n, b, b_n = die_contacts()
    p = np.vstack([side, b]) if bottom else side
    n = np.vstack([side_n, b_n]) if bottom else side_n
    f, ci = force_directions(p, n, friction=friction, cone_edges=8)
    w = wrench_matrix(p, f, ci, torque_length_m=1e-3)
    g = np.array([0, 0, -mass_kg * STANDARD_GRAVITY, 0, 0, 0])
    return CapacityProblem(w, ci, np.broadcast_to(limits, len(p)).astype(float), g, 1e-3)


def _c3_problem():
    """The thesis's C.3 rectangle in the plane (μ = 0.2): 3-column wrenches [f_x, f_y, τ/L]
    of the two friction edges of each contact (unit normal component), no gravity."""
    p, n = C3_POINTS_MM[:, :2] * 1e-3, C3_NORMALS[:, :2]
    t = np.column_stack([-n[:, 1], n[:, 0]])
    f = np.concatenate([-n + 0.2 * t, -n - 0.2 * t])
    pp = np.concatenate([p, p])
    w = np.column_stack([f, (pp[:, 0] * f[:, 1] - pp[:, 1] * f[:, 0]) / 1e-3])
    return CapacityProblem(w, np.r_[0:4, 0:4], np.ones(4), np.zeros(3), 1e-3)


PROBLEMS = {
    "die, friction 0.5": lambda: _die_problem(0.5),
    "die, frictionless": lambda: _die_problem(0.0),
    "die, one weak support": lambda: _die_problem(0.0, [0.1] * 4 + [0.01, 0.1, 0.1]),
    "die, no supports (gravity not carried)": lambda: _die_problem(0.0, bottom=False),
    "die, too heavy for the limits": lambda: _die_problem(0.3, 1e-4),
    "C.3 in the plane": _c3_problem,
}


def _rows(problem, cols):
    a_ub = np.zeros((len(problem.max_force_n), cols))
    a_ub[problem.contact_index, np.arange(len(problem.wrenches))] = 1.0
    return a_ub


def _solve_as_it_was(problem, e):
    k = len(problem.wrenches)
    c = np.zeros(k + 1)
    c[-1] = -1.0
    return linprog(
        c,
        A_ub=_rows(problem, k + 1),
        b_ub=problem.max_force_n,
        A_eq=np.hstack([problem.wrenches.T, e[:, None]]),
        b_eq=-problem.gravity_wrench,
        bounds=(0, None),
        method="highs",
        options=LP_OPTIONS,
    )


def _support_as_it_was(problem, u):
    k, d = problem.wrenches.shape
    nf = 2 if problem.planar else 3
    return linprog(
        np.concatenate([np.zeros(k), -np.asarray(u, dtype=float)[:nf]]),
        A_ub=_rows(problem, k + nf),
        b_ub=problem.max_force_n,
        A_eq=np.hstack([problem.wrenches.T, np.eye(d)[:, :nf]]),
        b_eq=-problem.gravity_wrench,
        bounds=[(0, None)] * k + [(None, None)] * nf,
        method="highs",
        options=LP_OPTIONS,
    )


def _gravity_as_it_was(problem):
    k = len(problem.wrenches)
    return linprog(
        np.zeros(k),
        A_ub=_rows(problem, k),
        b_ub=problem.max_force_n,
        A_eq=problem.wrenches.T,
        b_eq=-problem.gravity_wrench,
        bounds=(0, None),
        method="highs",
        options=LP_OPTIONS,
    )


def _same(got, want):
    assert got.success is (want.status == 0)
    if want.status == 0:
        assert np.array_equal(got.x, want.x)
        assert np.array_equal(got.ineq_marginals, want.ineqlin.marginals)


@pytest.mark.parametrize("name", sorted(PROBLEMS))
def test_each_lp_is_the_one_linprog_solved(name):
    problem = PROBLEMS[name]()
    rng = np.random.default_rng(5)
    _same(problem._program(problem.wrenches.T).solve(np.zeros(len(problem.wrenches))),
          _gravity_as_it_was(problem))  # fmt: skip
    outcomes = set()
    for u in rng.normal(size=(12, 3)):
        got = problem._support_program.solve(
            np.concatenate([np.zeros(len(problem.wrenches)), -u[: 2 if problem.planar else 3]])
        )
        _same(got, _support_as_it_was(problem, u))
        kind = "torque" if u[0] > 0.8 else "force"
        e = problem.disturbance(u, kind)
        want = _solve_as_it_was(problem, e)
        _same(problem.solve(e), want)
        outcomes.add(want.status)
    assert (0 in outcomes) is problem.carries_gravity or 2 in outcomes  # solved, and refused


@pytest.mark.parametrize("name", sorted(PROBLEMS))
def test_capacities_are_those_of_linprog_alone(monkeypatch, name):
    """Without the binding (as with a scipy that lacks it) every solve calls linprog; the
    capacities, the refined weakest direction among them, are the same floats."""
    fast = [c.to_dict() for c in disturbance_capacities(PROBLEMS[name](), samples=16)]
    monkeypatch.setattr(_highs, "_h", None)
    slow = [c.to_dict() for c in disturbance_capacities(PROBLEMS[name](), samples=16)]
    assert fast == slow
    carried = PROBLEMS[name]().carries_gravity
    assert any(c["saturating_contact"] is not None for c in fast) is carried


def test_an_infeasible_and_an_unbounded_lp_are_not_a_success():
    """x ≥ 0, x ≤ −1 has no solution; min −x, x ≥ 0 has no minimum; min x, 1 ≤ x ≤ 2 is 1."""
    one = np.ones((1, 1))
    args = (np.zeros((0, 1)), np.zeros(0))
    tol = {"primal_feasibility_tolerance": 1e-9, "dual_feasibility_tolerance": 1e-9}
    infeasible = _highs.LinearProgram(one, [-1.0], *args, [0.0], [np.inf], **tol)
    assert infeasible.solve([1.0]) == _highs.LPSolution(False, None, None)
    unbounded = _highs.LinearProgram(np.zeros((0, 1)), np.zeros(0), *args, [0.0], [np.inf], **tol)
    assert not unbounded.solve([-1.0]).success
    bounded = _highs.LinearProgram(one, [2.0], *args, [1.0], [np.inf], **tol)
    got = bounded.solve([1.0])
    assert got.success
    assert got.x.tolist() == [1.0]


def _closure_as_it_was(w):
    k, d = w.shape
    c = np.zeros(k + 1)
    c[-1] = -1.0
    a_eq = np.zeros((d + 1, k + 1))
    a_eq[:d, :k] = w.T
    a_eq[d, :k] = 1.0
    b_eq = np.zeros(d + 1)
    b_eq[d] = 1.0
    res = linprog(
        c,
        A_ub=np.hstack([-np.eye(k), np.ones((k, 1))]),
        b_ub=np.zeros(k),
        A_eq=a_eq,
        b_eq=b_eq,
        bounds=[(0, None)] * k + [(None, 1.0)],
        method="highs",
        options=LP_OPTIONS,
    )
    return float(res.x[-1]) if res.status == 0 else -np.inf


def _cone_margin_as_it_was(w, x):
    k, d = w.shape
    size = float(np.linalg.norm(x))
    c = np.zeros(k + 1)
    c[-1] = -1.0
    res = linprog(
        c,
        A_ub=np.hstack([-np.eye(k), np.ones((k, 1))]),
        b_ub=np.zeros(k),
        A_eq=np.hstack([w.T, np.zeros((d, 1))]),
        b_eq=x,
        bounds=[(0, None)] * k + [(None, size)],
        method="highs",
        options=LP_OPTIONS,
    )
    return float(res.x[-1]) / size if res.status == 0 else -np.inf


@pytest.mark.parametrize("name", sorted(PROBLEMS))
def test_the_hull_lps_are_the_ones_linprog_solved(name):
    """closure_margin and cone_interior_margin (the stage's other LPs), also where they fail
    (no supports: the origin is outside, −w_g is not in the cone)."""
    from kcdesign.stability.hull import closure_margin, cone_interior_margin

    problem = PROBLEMS[name]()
    w, g = problem.wrenches, problem.gravity_wrench
    assert closure_margin(w) == _closure_as_it_was(w)
    if np.any(g):
        assert cone_interior_margin(w, -g) == _cone_margin_as_it_was(w, -g)
        # the cone has no force limits: only the grasp without supports cannot carry −w_g
        assert (cone_interior_margin(w, -g) > 0) is ("no supports" not in name)

"""Disturbance capacity: the largest external load the grasp resists with bounded contact forces.

Each contact i carries a normal force N_i = Σ_j λ_ij (its friction-edge forces λ_ij ≥ 0 each
have a unit normal component, so friction stays inside the cone) bounded by a limit F_i — by
default the force at which its spherical indenter reaches the allowable Hertz pressure,
F = π³ R² p_allow³ / (6 E*²) (SPEC S10b solved for F). Equilibrium with gravity w_g (the weight
m g along −z at the centre of mass) and a disturbance s·e reads

    Σ λ_ij w_ij + w_g + s e = 0,   0 ≤ N_i ≤ F_i,   λ ≥ 0,

and the capacity along e is the largest s (HiGHS LP). For a force e = [d, 0] (d a unit vector)
s is in newtons; for a torque about z, e carries 1/L_ref in the M_z row and s is in N·m.

The capacity in the weakest direction is min over unit d of the largest resistible force along
d. The resistible forces form a convex polytope R (a linear image of the polytope of admissible
contact forces), this is its radial function, and its minimum is the distance from the origin
to R's nearest facet (R's inradius about the origin). :func:`weakest_force_direction` finds it
exactly by outer-inner refinement: support points of R (one LP each) span an inner polytope;
its nearest facet is either confirmed as a facet of R by one more LP — then its distance is the
answer — or a new vertex of R is found and added. The result is never above any axis capacity.

The model treats every contact as able to carry any force in [0, F_i]: rigid contacts react to
whatever pushes into them; squeezing (friction grip) is limited only by F_i, not by the nesting
preload. Against lifting (+z) with friction this is an upper bound on what a coupling whose only
preload is the nesting force can give; use ``friction=0`` for the conservative figure.

References
----------
.. [1] K. L. Johnson, *Contact Mechanics*, Cambridge University Press, 1985, §4.2.
.. [2] R. M. Murray, Z. Li, S. S. Sastry, *A Mathematical Introduction to Robotic
   Manipulation*, CRC Press, 1994, §5.3 (grasp equilibrium with bounded contact forces).
"""

from __future__ import annotations

import functools
import math
from dataclasses import dataclass
from typing import Any

import numpy as np

from kcdesign.contact import effective_modulus, maximum_force
from kcdesign.contact.indenter import (
    DEFAULT_BRITTLE_SAFETY_FACTOR,
    DEFAULT_PRESSURE_RATIO,
    allowable_pressure,
)
from kcdesign.errors import require_finite
from kcdesign.materials import Material, get_material
from kcdesign.stability._highs import LinearProgram, LPSolution
from kcdesign.stability.hull import LP_OPTIONS
from kcdesign.tolerances import FACET_SUPPORT_RTOL, SATURATION_RTOL

#: Most refinement steps of :func:`weakest_force_direction` (each adds one vertex of R).
_REFINE_STEPS = 500


def hertz_force_limit(
    radius_m: float,
    indenter: str | Material,
    part: str | Material,
    *,
    pressure_ratio: float = DEFAULT_PRESSURE_RATIO,
) -> float:
    """Normal force at which a sphere of radius R on the part reaches the allowable pressure, N.

    p_max = (6 F E*² / (π³ R²))^(1/3) = p_allow (SPEC S10b) gives F = π³ R² p_allow³ / (6 E*²)
    with p_allow the sizing's allowable: the lower of the two bodies' by failure mode —
    ``pressure_ratio`` × strength for a ductile one (SPEC S2), the ring-crack limit for a brittle
    one (SPEC S22, :func:`kcdesign.contact.indenter.allowable_pressure`).

    Examples
    --------
    >>> round(hertz_force_limit(5e-3, "aluminium", "silicon"), 4)
    0.1336
    """
    r = require_finite(radius_m, "indenter radius (m)", positive=True)
    ratio = require_finite(pressure_ratio, "pressure ratio", positive=True)
    a, b = get_material(indenter), get_material(part)
    e_star = effective_modulus(
        a.youngs_modulus_pa, a.poisson_ratio, b.youngs_modulus_pa, b.poisson_ratio
    )
    p_allow = min(
        allowable_pressure(
            m, pressure_ratio=ratio, brittle_safety_factor=DEFAULT_BRITTLE_SAFETY_FACTOR
        )
        for m in (a, b)
    )
    return maximum_force(r, e_star, p_allow)


@dataclass(frozen=True)
class Capacity:
    """The largest disturbance the grasp resists along one direction.

    Attributes
    ----------
    name : str
        ``"weakest"``, ``"+x"`` … ``"-z"`` (forces at the centre of mass) or ``"+Mz"``, ``"-Mz"``
        (torques about the vertical axis through it).
    kind : str
        ``"force"`` (value in N) or ``"torque"`` (value in N·m).
    direction : (3,) float
        Unit direction of the disturbance force, or of the torque vector.
    value : float
        The capacity, N or N·m (0 when the contacts cannot even carry gravity).
    saturating_contact : int or None
        Index of the contact whose force limit binds hardest at the capacity (largest LP dual),
        or None when no force limit binds (the load is limited by a contact separating).
    limited_by : str
        In words: which limit ends the capacity.
    contact_forces_n : (n,) float
        Normal force of every contact at the capacity, N.
    """

    name: str
    kind: str
    direction: np.ndarray
    value: float
    saturating_contact: int | None
    limited_by: str
    contact_forces_n: np.ndarray

    @property
    def unit(self) -> str:
        """``"N"`` or ``"N·m"``."""
        return "N" if self.kind == "force" else "N·m"

    def to_dict(self) -> dict[str, Any]:
        """JSON-ready fields (``value_n`` or ``value_n_m`` by kind)."""
        key = "value_n" if self.kind == "force" else "value_n_m"
        return {
            "name": self.name,
            "kind": self.kind,
            "direction": self.direction.tolist(),
            key: float(self.value),
            "saturating_contact": self.saturating_contact,
            "limited_by": self.limited_by,
            "contact_forces_n": self.contact_forces_n.tolist(),
        }


@dataclass(frozen=True)
class CapacityProblem:
    """The fixed part of the capacity LP: wrenches, contact grouping, limits and gravity.

    Attributes
    ----------
    wrenches : (k, d) float
        Unit contact wrenches, moments / L_ref (d = 3 planar, 6 spatial).
    contact_index : (k,) int
        Contact of each wrench.
    max_force_n : (n,) float
        Normal-force limit of each contact, N.
    gravity_wrench : (d,) float
        External load always present, same units (zero in the plane).
    torque_length_m : float
        L_ref, m.
    """

    wrenches: np.ndarray
    contact_index: np.ndarray
    max_force_n: np.ndarray
    gravity_wrench: np.ndarray
    torque_length_m: float

    @property
    def planar(self) -> bool:
        return self.wrenches.shape[1] == 3

    def disturbance(self, direction: np.ndarray, kind: str) -> np.ndarray:
        """Wrench-space vector e of a 1 N force along ``direction`` or a 1 N·m torque about it."""
        d = self.wrenches.shape[1]
        e = np.zeros(d)
        u = np.asarray(direction, dtype=float)
        u = u / np.linalg.norm(u)
        if kind == "force":
            e[: 2 if self.planar else 3] = u[: 2 if self.planar else 3]
        else:
            e[d - 1 if self.planar else 3 : d] = (
                u[2:3] if self.planar else u
            ) / self.torque_length_m
        return e

    def _program(self, a_eq: np.ndarray, free: int = 0) -> LinearProgram:
        """The LP over (λ, then ``a_eq``'s other columns) with Σ λ w + … = −w_g, N_i ≤ F_i,
        λ ≥ 0, the last ``free`` columns unbounded and the others ≥ 0."""
        k, cols = len(self.wrenches), a_eq.shape[1]
        a_ub = np.zeros((len(self.max_force_n), cols))
        a_ub[self.contact_index, np.arange(k)] = 1.0
        lb = np.zeros(cols)
        lb[cols - free :] = -np.inf
        return LinearProgram(
            a_ub,
            self.max_force_n,
            a_eq,
            -self.gravity_wrench,
            lb,
            np.full(cols, np.inf),
            **LP_OPTIONS,
        )

    def solve(self, e: np.ndarray) -> LPSolution:
        """The LP max s s.t. Σ λ w + w_g + s e = 0, N_i ≤ F_i, λ ≥ 0, s ≥ 0 (HiGHS, as linprog
        solves it: :mod:`kcdesign.stability._highs`)."""
        c = np.zeros(len(self.wrenches) + 1)
        c[-1] = -1.0
        return self._program(np.hstack([self.wrenches.T, e[:, None]])).solve(c)

    @functools.cached_property
    def carries_gravity(self) -> bool:
        """The contacts hold the part under gravity alone: Σ λ w + w_g = 0 is feasible.

        The disturbances s ≥ 0 resisted along any e form an interval (the LP's feasible set is
        convex); it starts at 0 only when gravity is carried. Without this test a load that
        merely cancels gravity (a lift of exactly m g when nothing carries the part) would
        count as a capacity.
        """
        return self._program(self.wrenches.T).solve(np.zeros(len(self.wrenches))).success

    @functools.cached_property
    def _support_program(self) -> LinearProgram:
        """The LP of :meth:`support_point` but its cost: the same for every direction."""
        d = self.wrenches.shape[1]
        nf = 2 if self.planar else 3
        return self._program(np.hstack([self.wrenches.T, np.eye(d)[:, :nf]]), free=nf)

    def value(self, direction: np.ndarray, kind: str = "force") -> float:
        """The capacity along ``direction`` (N or N·m); 0 when gravity alone is not carried."""
        if not self.carries_gravity:
            return 0.0
        res = self.solve(self.disturbance(direction, kind))
        return max(0.0, float(res.x[-1])) if res.success else 0.0  # no −0.0

    def support_point(self, direction: np.ndarray) -> np.ndarray | None:
        """The resistible force f farthest along ``direction`` (max u·f over R), N; None if R
        is empty (the contacts cannot carry gravity). One LP over (λ, f)."""
        k = len(self.wrenches)
        nf = 2 if self.planar else 3
        u = np.asarray(direction, dtype=float)[:nf]
        res = self._support_program.solve(np.concatenate([np.zeros(k), -u]))
        if not res.success or not self.carries_gravity:
            return None
        f = np.zeros(3)
        f[:nf] = res.x[k:]
        return f

    def capacity(self, name: str, direction: np.ndarray, kind: str = "force") -> Capacity:
        """The capacity with its limiting contact."""
        u = np.asarray(direction, dtype=float)
        u = u / np.linalg.norm(u)
        res = self.solve(self.disturbance(u, kind))
        n = len(self.max_force_n)
        if not res.success or not self.carries_gravity:
            return Capacity(
                name, kind, u, 0.0, None, "the contacts cannot carry gravity", np.zeros(n)
            )
        lam = res.x[:-1]
        forces = np.bincount(self.contact_index, weights=lam, minlength=n)
        duals = np.abs(np.asarray(res.ineq_marginals))
        saturated = forces >= (1.0 - SATURATION_RTOL) * self.max_force_n
        if np.any(duals > 1e-9) and np.any(saturated):
            j = int(np.argmax(np.where(saturated, duals, -1.0)))
            limited = f"contact {j} reaches its force limit {self.max_force_n[j]:.4g} N"
            sat: int | None = j
        else:
            sat, limited = None, "a contact separates (its force falls to zero)"
        return Capacity(name, kind, u, max(0.0, float(res.x[-1])), sat, limited, forces)


def _fibonacci_sphere(count: int) -> np.ndarray:
    i = np.arange(count) + 0.5
    z = 1.0 - 2.0 * i / count
    r = np.sqrt(1.0 - z**2)
    phi = math.pi * (1.0 + math.sqrt(5.0)) * i
    return np.column_stack([r * np.cos(phi), r * np.sin(phi), z])


def _sample_directions(planar: bool, samples: int) -> np.ndarray:
    """±x, ±y (±z) and ``samples`` more: never fewer points than a full-dimensional start."""
    if planar:
        angles = np.linspace(0.0, 2.0 * math.pi, samples, endpoint=False)
        axes = np.array([[1.0, 0, 0], [0, 1.0, 0], [-1.0, 0, 0], [0, -1.0, 0]])
        return np.vstack([axes, np.column_stack([np.cos(angles), np.sin(angles), 0 * angles])])
    return np.vstack([np.eye(3), -np.eye(3), _fibonacci_sphere(samples)])


def weakest_force_direction(problem: CapacityProblem, *, samples: int = 32) -> np.ndarray:
    """Unit force direction with the smallest capacity (see the module docstring).

    R, the set of resistible forces, is a convex polytope known only through LPs. Its support
    points along ``samples`` directions span an inner polytope P ⊂ R (qhull). Take P's facet
    nearest the origin, normal a at distance b, and ask R for its support value h_R(a): if
    h_R(a) = b, that plane is a facet plane of R as well, and since R ⊇ P the inradius of R is
    exactly b, reached along a; otherwise the new support point is added to P and the step
    repeats (the outer-inner refinement of Lassez & Lassez [3]). It ends after finitely many
    steps, as R has finitely many vertices. When R is flat or empty, the smallest capacity over
    the sampled rays is returned instead.

    References
    ----------
    .. [3] C. Lassez, J.-L. Lassez, "Quantifier elimination for conjunctions of linear
       constraints via a convex hull algorithm", in *Symbolic and Numerical Computation for
       Artificial Intelligence*, Academic Press, 1992.
    """
    from scipy.spatial import ConvexHull, QhullError

    dirs = _sample_directions(problem.planar, samples)
    nf = 2 if problem.planar else 3
    points = [problem.support_point(d) for d in dirs]
    if any(p is None for p in points):
        return dirs[0]
    pts = np.array(points)[:, :nf]
    scale = max(1e-300, float(np.abs(pts).max()))
    tol = FACET_SUPPORT_RTOL * scale
    for _ in range(_REFINE_STEPS):
        try:
            hull = ConvexHull(pts)
        except QhullError:
            break
        offsets = -hull.equations[:, nf]
        i = int(np.argmin(offsets))
        a, b = hull.equations[i, :nf], float(offsets[i])
        if b <= tol:
            break  # the origin is on or outside R's boundary: some capacity is zero
        u = np.zeros(3)
        u[:nf] = a
        v = problem.support_point(u)
        if v is None:
            break
        if float(a @ v[:nf]) <= b + tol:
            return u  # a facet plane of R: b is the inradius, reached along a
        pts = np.vstack([pts, v[:nf]])
    values = [problem.value(d) for d in dirs]
    return dirs[int(np.argmin(values))]


def disturbance_capacities(problem: CapacityProblem, *, samples: int = 32) -> tuple[Capacity, ...]:
    """Capacities in the weakest direction, along ±x, ±y (±z in 3-D) and about ±z.

    Parameters
    ----------
    problem : CapacityProblem
        Wrenches, limits and gravity.
    samples : int
        Directions sampled before refinement (on the sphere, or the circle in the plane).
    """
    out = [problem.capacity("weakest", weakest_force_direction(problem, samples=samples))]
    axes = ["x", "y"] if problem.planar else ["x", "y", "z"]
    for i, ax in enumerate(axes):
        for sign in (1.0, -1.0):
            d = np.zeros(3)
            d[i] = sign
            out.append(problem.capacity(f"{'+' if sign > 0 else '-'}{ax}", d))
    out.extend(
        problem.capacity(f"{'+' if s > 0 else '-'}Mz", np.array([0.0, 0.0, s]), "torque")
        for s in (1.0, -1.0)
    )
    return tuple(out)

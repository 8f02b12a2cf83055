"""Stresses under a sliding sphere: Hertz pressure plus Coulomb traction (Hamilton 1983).

A sphere sliding (or on the verge of sliding) along x over a flat carries, besides the Hertz
pressure ``p = p₀ √(1 − r²/a²)``, a tangential traction ``q = μ p`` in the same direction. The
traction adds a tension behind the contact and shear beneath it, so the peak von Mises stress
rises and moves to the surface as μ grows, and the ring-crack stress of SPEC S22 becomes
(Hamilton [1]_, his eq. for the trailing edge x = −a)

    σ_x,max = p₀ [ (1 − 2ν)/3 + π (4 + ν) μ / 8 ].

The pressure's field is Hamilton's [1]_ closed form (Huber's solution rewritten in Cartesian
coordinates), equal on the axis to the Hertz field of :mod:`kcdesign.contact.hertz` (Johnson
[2]_ eq. 3.72). The traction's field is the superposition of Cerruti's point-force solution
(Johnson [2]_ eq. 2.18) over the contact, integrated numerically: rays from the field point's
foot across the contact circle, with the square-root edge of the traction removed by a change
of variable. It is tested against the traction boundary condition, the global equilibrium of a
plane below the contact and Hamilton's trailing-edge closed form above.

Coordinates are dimensionless inside: lengths in units of a, stresses in units of p₀; z is the
depth into the flat; tension is positive.

References
----------
.. [1] G. M. Hamilton, "Explicit equations for the stresses beneath a sliding spherical
   contact", Proc. Instn Mech. Engrs 197C (1983) 53–59; G. M. Hamilton and L. E. Goodman,
   "The stress field created by a circular sliding contact", J. Appl. Mech. 33 (1966) 371–376.
.. [2] K. L. Johnson, *Contact Mechanics*, Cambridge University Press, 1985, §2.2 (eq. 2.18),
   §3.4 (eq. 3.72), §7.1.
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from functools import cache
from typing import Any

import numpy as np
from scipy.optimize import minimize, minimize_scalar

from kcdesign.errors import InputError, require_finite

#: Depth of the shallowest grid row, in units of a: the surface itself is a limit the
#: quadrature approaches (the Cerruti kernel is singular on it); 1e-3 a changes the surface
#: stresses by less than 1e-3 p₀.
SURFACE_DEPTH = 1e-3


def normal_stress(x, y, z, nu: float) -> np.ndarray:
    """Stress tensor of the Hertz pressure (a = p₀ = 1) at points (x, y, z), (..., 3, 3).

    Hamilton's [1]_ closed form of the pressure's field; on the axis, Johnson [2]_ eq. 3.72.
    """
    x, y, z = np.broadcast_arrays(*(np.asarray(v, dtype=float) for v in (x, y, z)))
    r2 = x**2 + y**2
    a_ = r2 + z**2 - 1.0
    s = np.sqrt(a_**2 + 4.0 * z**2)
    m = np.sqrt(np.maximum((s + a_) / 2.0, 0.0))
    n = np.sqrt(np.maximum((s - a_) / 2.0, 0.0))
    phi = np.arctan2(1.0, m)
    g = m**2 - n**2 + z * m - n
    h = 2.0 * m * n + m + z * n
    axis = r2 < 1e-8  # within 1e-4 a of the axis: the axis limit (error O(r²))
    r2s = np.where(axis, 1.0, r2)
    ss = np.where(s == 0.0, 1.0, s)
    common = (1.0 - nu) * n * z**2 - (1.0 - 2.0 * nu) / 3.0 * (n * s + 2.0 * a_ * n + 1.0)
    common = common - nu * m * z
    sxx = (1.0 + nu) * z * phi + (
        (y**2 - x**2) / r2s * common - n * (x**2 + 2.0 * nu * y**2) - m * x**2 * z / ss
    ) / r2s
    syy = (1.0 + nu) * z * phi + (
        (x**2 - y**2) / r2s * common - n * (y**2 + 2.0 * nu * x**2) - m * y**2 * z / ss
    ) / r2s
    szz = -n + z * m / ss
    sxy = x * y * (1.0 - 2.0 * nu) / r2s**2 * (
        -n * r2 + 2.0 / 3.0 * n * (s + 2.0 * a_) - z * (z * n + m) + 2.0 / 3.0
    ) + x * y * z / r2s**2 * (-m * r2 / ss - z * n + m)
    gh = g**2 + h**2
    ghs = np.where(gh == 0.0, 1.0, gh)
    sxz = -z * (x * n / ss - x * z * h / ghs)
    syz = -z * (y * n / ss - y * z * h / ghs)
    # On the axis the closed form is 0/0: its limit (Johnson eq. 3.72).
    za = np.where(axis, z, 1.0)
    s_r = (1.0 + nu) * (za * np.arctan2(1.0, za) - 1.0) + 1.0 / (2.0 * (1.0 + za**2))
    sxx = np.where(axis, s_r, sxx)
    syy = np.where(axis, s_r, syy)
    szz = np.where(axis, -1.0 / (1.0 + za**2), szz)
    sxy, sxz, syz = (np.where(axis, 0.0, v) for v in (sxy, sxz, syz))
    return _tensor(sxx, syy, szz, sxy, sxz, syz)


def _tensor(sxx, syy, szz, sxy, sxz, syz) -> np.ndarray:
    # one copy into (..., 9), then a view as (..., 3, 3) (row-major: the same layout)
    full = np.stack([sxx, sxy, sxz, sxy, syy, syz, sxz, syz, szz], axis=-1)
    return full.reshape(*full.shape[:-1], 3, 3)


def _cerruti_stress(x, y, z, nu: float) -> np.ndarray:
    """Stress of a unit tangential force along x at the origin, (..., 3, 3) (Johnson [2]_
    eq. 2.19; the tests check it against the strains of his displacements, eq. 2.18)."""
    # Each product below is formed once and reused, in the order the formulas read (the same
    # floating-point operations as writing them out); z may be a scalar (one field point).
    x2, y2 = x**2, y**2
    rho2 = x2 + y2 + z**2
    rho = np.sqrt(rho2)
    rz = rho + z
    k = (1.0 - 2.0 * nu) / rz**2
    c = 1.0 / (2.0 * math.pi * rho**3)
    cx = c * x
    x2_rho2 = -3.0 * x2 / rho2
    two_rho = 2.0 * rho
    two_rho_x2 = two_rho * x2 / rz
    sxx = cx * (x2_rho2 + k * (rho2 - y2 - two_rho * y2 / rz))
    syy = cx * (-3.0 * y2 / rho2 + k * (3.0 * rho2 - x2 - two_rho_x2))
    sxy = c * y * (x2_rho2 + k * (-rho2 + x2 + two_rho_x2))
    f = -3.0 * x * z / (2.0 * math.pi * rho**5)
    return _tensor(sxx, syy, f * z, sxy, f * x, f * y)


@cache
def _rule(n: int) -> tuple[np.ndarray, np.ndarray]:
    t, w = np.polynomial.legendre.leggauss(n)
    return (t + 1.0) / 2.0, w / 2.0


def tangential_stress(x, y, z, nu: float, *, angles: int = 64, radial: int = 16) -> np.ndarray:
    """Stress tensor of the traction q = √(1 − r²) along x (a = p₀ = 1, μ = 1), (n, 3, 3).

    The quadrature runs compiled (:mod:`kcdesign.contact._cerruti_kernel`, numba): the nodes
    and weights of :func:`_tangential_stress_numpy`, its numpy form, to round-off.

    Parameters
    ----------
    x, y, z : (n,) float
        Field points, units of a; z > 0 (depth).
    nu : float
        Poisson ratio of the flat.
    angles, radial : int
        Quadrature nodes per field point: directions, and nodes on each of the two radial
        pieces (near the foot, and on to the edge).
    """
    kernel = _compiled_kernel()
    if kernel is None:
        return _tangential_stress_numpy(x, y, z, nu, angles=angles, radial=radial)
    x, y, z = np.broadcast_arrays(*(np.atleast_1d(np.asarray(v, dtype=float)) for v in (x, y, z)))
    if np.any(z <= 0.0):
        raise InputError("field points must lie below the surface (z > 0)")
    s, ws = _rule(radial)
    v, wv = _rule(angles)
    flat = [np.ascontiguousarray(a.ravel()) for a in (x, y, z)]
    return kernel(*flat, float(nu), s, ws, v, wv)


@cache
def _compiled_kernel():
    """The compiled quadrature, or None where numba is missing or finds no writable cache
    folder (then the numpy form runs: the same numbers to round-off, ~6× slower)."""
    try:
        from kcdesign.contact._cerruti_kernel import tangential_tensors
    except ImportError:
        return None
    except RuntimeError as exc:  # numba: "no locator available" (read-only install)
        if "no locator available" not in str(exc):
            raise
        return None
    return tangential_tensors


def _tangential_stress_numpy(
    x, y, z, nu: float, *, angles: int = 64, radial: int = 16
) -> np.ndarray:
    """:func:`tangential_stress` in numpy, one field point at a time: the reference the
    compiled kernel is tested against (``tests/contact/test_traction_kernel.py``).

    Parameters
    ----------
    x, y, z : (n,) float
        Field points, units of a; z > 0 (depth).
    nu : float
        Poisson ratio of the flat.
    angles, radial : int
        Quadrature nodes per field point: directions, and nodes on each of the two radial
        pieces (near the foot, and on to the edge).
    """
    x, y, z = (np.atleast_1d(np.asarray(v, dtype=float)) for v in (x, y, z))
    if np.any(z <= 0.0):
        raise InputError("field points must lie below the surface (z > 0)")
    out = np.empty((x.size, 3, 3))
    s, ws = _rule(radial)
    v, wv = _rule(angles)
    # what does not depend on the field point, once: the even directions of a point inside the
    # contact, and the cosine-spaced nodes' trigonometry
    even = 2.0 * math.pi * np.arange(angles) / angles
    even_w = np.full(angles, 2.0 * math.pi / angles)
    even_d = np.stack([np.cos(even), np.sin(even)], axis=-1)
    cos_v, sin_v = np.cos(math.pi * v), np.sin(math.pi * v)
    cos_s, sin_s = np.cos(math.pi * s[None, :]), np.sin(math.pi * s[None, :])
    for f in range(x.size):
        c = np.array([x[f], y[f]])
        dist = float(np.hypot(*c))
        if dist < 1.0:
            wtheta, d = even_w, even_d
        else:
            alpha = math.asin(1.0 / dist)
            base = math.atan2(-c[1], -c[0])
            theta = base - alpha * cos_v
            wtheta = alpha * math.pi * sin_v * wv
            d = np.stack([np.cos(theta), np.sin(theta)], axis=-1)
        cd = d @ c
        disc = np.sqrt(np.maximum(cd**2 - dist**2 + 1.0, 0.0))
        r_lo, r_hi = -cd - disc, -cd + disc
        if dist < 1.0:
            radius, weight = _inside_ray_nodes(r_hi, z[f], s, ws)
        else:
            mid, half = (r_lo + r_hi) / 2.0, (r_hi - r_lo) / 2.0
            radius = mid[:, None] - half[:, None] * cos_s
            weight = half[:, None] * math.pi * sin_s * ws[None, :]
        traction = np.sqrt(np.maximum((radius - r_lo[:, None]) * (r_hi[:, None] - radius), 0.0))
        area = radius * weight * wtheta[:, None] * traction
        # Source point ξ = c + R d; the field point relative to it is −R d at depth z.
        dx = -radius * d[:, 0:1]
        dy = -radius * d[:, 1:2]
        sig = _cerruti_stress(dx.ravel(), dy.ravel(), np.full(dx.size, z[f]), nu)
        out[f] = np.tensordot(area.ravel(), sig, axes=(0, 0))
    return out


def _inside_ray_nodes(r_hi, depth, s, ws):
    """Radial nodes and weights on [0, r_hi] for a field point at ``depth`` above the ray's
    start: three pieces — [0, r1] with R = r1 s² (the kernel's peak, r1 ≈ 8 depth), [r1, r2]
    geometric (its 1/R³ tail), [r2, r_hi] with R = r_hi − (r_hi − r2) t² (the √ edge)."""
    r1 = np.minimum(0.25 * r_hi, max(8.0 * depth, 1e-6))
    r2 = r1 + 0.5 * (r_hi - r1)
    ra = r1[:, None] * s[None, :] ** 2
    wa = 2.0 * r1[:, None] * s[None, :] * ws[None, :]
    log = np.log(r2 / r1)[:, None]
    rb = r1[:, None] * np.exp(log * s[None, :])
    wb = rb * log * ws[None, :]
    span = (r_hi - r2)[:, None]
    rc = r_hi[:, None] - span * s[None, :] ** 2
    wc = 2.0 * span * s[None, :] * ws[None, :]
    return np.concatenate([ra, rb, rc], axis=1), np.concatenate([wa, wb, wc], axis=1)


_IDENTITY = np.eye(3)
_IDENTITY.flags.writeable = False


def von_mises(stress: np.ndarray) -> np.ndarray:
    """Von Mises equivalent stress of tensors (..., 3, 3)."""
    dev = stress - np.trace(stress, axis1=-2, axis2=-1)[..., None, None] * _IDENTITY / 3.0
    return np.sqrt(1.5 * np.sum(dev**2, axis=(-2, -1)))


def trailing_edge_tension(nu: float, friction: float) -> float:
    """Largest tensile stress under a sliding sphere over p₀ (Hamilton [1]_).

    ``(1 − 2ν)/3 + π (4 + ν) μ / 8`` at the trailing edge x = −a of the surface; at μ = 0 the
    ring-crack stress of SPEC S22.
    """
    return (1.0 - 2.0 * nu) / 3.0 + math.pi * (4.0 + nu) * friction / 8.0


def stress(x, y, z, nu: float, friction: float) -> np.ndarray:
    """Total stress (pressure + traction μ p) at points below the surface, units of p₀."""
    total = normal_stress(x, y, z, nu)
    if friction:
        total = total + friction * tangential_stress(x, y, z, nu)
    return total


@dataclass(frozen=True)
class SlidingContactStress:
    """Peak stresses under a sphere sliding with friction μ (Hamilton 1983).

    Attributes
    ----------
    poisson_ratio, friction : float
    peak_pressure_pa : float
        p₀, Pa.
    von_mises_ratio : float
        Peak von Mises stress / p₀.
    von_mises_at : (float, float)
        Where it is, (x/a, z/a) in the plane of sliding.
    tensile_ratio : float
        Peak tensile stress / p₀ (at the trailing edge of the surface).
    """

    poisson_ratio: float
    friction: float
    peak_pressure_pa: float
    von_mises_ratio: float
    von_mises_at: tuple[float, float]
    tensile_ratio: float

    @property
    def von_mises_pa(self) -> float:
        return self.von_mises_ratio * self.peak_pressure_pa

    @property
    def tensile_pa(self) -> float:
        return self.tensile_ratio * self.peak_pressure_pa

    @property
    def at_surface(self) -> bool:
        """True when the von Mises peak sits at the surface (μ above about 0.3)."""
        return self.von_mises_at[1] <= 10 * SURFACE_DEPTH

    def to_dict(self) -> dict[str, Any]:
        return {
            "poisson_ratio": self.poisson_ratio,
            "friction": self.friction,
            "p0_mpa": self.peak_pressure_pa / 1e6,
            "von_mises_ratio": self.von_mises_ratio,
            "von_mises_mpa": self.von_mises_pa / 1e6,
            "von_mises_x_over_a": self.von_mises_at[0],
            "von_mises_z_over_a": self.von_mises_at[1],
            "von_mises_at_surface": self.at_surface,
            "tensile_ratio": self.tensile_ratio,
            "tensile_mpa": self.tensile_pa / 1e6,
        }


def sliding_contact_stress(
    peak_pressure_pa: float, poisson_ratio: float, friction: float
) -> SlidingContactStress:
    """Peak von Mises and tensile stress under a sphere sliding with μ (Hamilton 1983).

    The von Mises peak is searched in the plane of sliding (y = 0): a grid of x/a ∈ [−1.2, 1.2]
    and z/a ∈ [10⁻³, 1], then refined by Nelder–Mead. At μ = 0 it is the Hertz axis value of
    :func:`kcdesign.contact.hertz.max_subsurface_shear` (twice τ₁, at z ≈ 0.48 a for ν = 0.3).

    Raises
    ------
    InputError
        A negative or non-finite μ or p₀, or ν outside (−1, 0.5).
    """
    p0 = require_finite(peak_pressure_pa, "peak pressure (Pa)", nonnegative=True)
    mu = require_finite(friction, "friction coefficient", nonnegative=True)
    nu = require_finite(poisson_ratio, "Poisson ratio")
    if not -1.0 < nu < 0.5:
        raise InputError(f"Poisson ratio must lie in (-1, 0.5), got {nu}")
    xs = np.linspace(-1.2, 1.2, 13) if mu else np.array([0.0])
    zs = np.geomspace(SURFACE_DEPTH, 1.0, 10)
    gx, gz = (g.ravel() for g in np.meshgrid(xs, zs))
    vm = von_mises(stress(gx, np.zeros_like(gx), gz, nu, mu))
    best = int(np.argmax(vm))

    def objective(v: np.ndarray) -> float:
        zz = min(max(float(v[1]), SURFACE_DEPTH), 2.0)
        xx = float(v[0]) if mu else 0.0
        # stress(x, 0, z, ν, μ) at the one point: _stress_at without a stuck centre is the
        # Hertz field plus μ times the traction's, the same bits (tests/contact/
        # test_traction_point.py), on floats instead of ~60 calls on arrays of one
        return -float(von_mises(_stress_at(xx, zz, nu, mu, 0.0))[0])

    res = minimize(
        objective,
        np.array([gx[best], gz[best]]),
        method="Nelder-Mead",
        options={"xatol": 1e-6, "fatol": 1e-10, "maxiter": 200},
    )
    x_best = float(res.x[0]) if mu else 0.0
    z_best = min(max(float(res.x[1]), SURFACE_DEPTH), 2.0)
    peak = max(-float(res.fun), float(vm[best]))
    return SlidingContactStress(
        poisson_ratio=nu,
        friction=mu,
        peak_pressure_pa=p0,
        von_mises_ratio=peak,
        von_mises_at=(x_best, z_best),
        tensile_ratio=trailing_edge_tension(nu, mu),
    )


def partial_slip_stress(x, y, z, nu: float, friction: float, stick_ratio: float) -> np.ndarray:
    """Stress (units of p₀) under a Hertz contact that sticks in its centre (Cattaneo–Mindlin).

    A tangential force Q < μP leaves a stuck centre of radius c = a (1 − Q/μP)^{1/3} (SPEC
    S21). The traction is Cattaneo's superposition (Johnson [2]_ eq. 7.38 and §7.2)

        q(r) = μ p₀ √(1 − r²/a²) − μ p₀ (c/a) √(1 − r²/c²)   (the second term for r < c),

    i.e. full sliding at μ minus a smaller full-sliding traction of radius c. A traction
    q₀ √(1 − r²/c²) has the field q₀ T(x/c) of the unit one (:func:`tangential_stress`), so the
    stress is ``σ_Hertz + μ [T(x) − (c/a) T(x a/c)]``: exactly the Hertz field at c = a (Q = 0)
    and Hamilton's sliding field at c = 0 (Q = μP).

    Parameters
    ----------
    x, y, z : (n,) float
        Field points, units of a; z > 0.
    nu, friction : float
        Poisson ratio of the body and μ of the pair.
    stick_ratio : float
        c/a in [0, 1].
    """
    x, y, z = (np.atleast_1d(np.asarray(v, dtype=float)) for v in (x, y, z))
    total = normal_stress(x, y, z, nu)
    if not friction or stick_ratio >= 1.0:
        return total
    traction = tangential_stress(x, y, z, nu)
    if stick_ratio > 0.0:
        k = stick_ratio
        traction = traction - k * tangential_stress(x / k, y / k, z / k, nu)
    return total + friction * traction


def _normal_stress_at(x: float, y: float, z: float, nu: float) -> np.ndarray:
    """:func:`normal_stress` at one point, (1, 3, 3): its operations in its order on floats
    (``x**2`` there is ``x * x``; ``np.arctan2`` the same ufunc), without ~60 array calls."""
    x2, y2, z2 = x * x, y * y, z * z
    r2 = x2 + y2
    if r2 < 1e-8:  # the axis limit (Johnson eq. 3.72)
        s_r = (1.0 + nu) * (z * float(np.arctan2(1.0, z)) - 1.0) + 1.0 / (2.0 * (1.0 + z2))
        return _tensor(s_r, s_r, -1.0 / (1.0 + z2), 0.0, 0.0, 0.0)[None]
    a_ = r2 + z2 - 1.0
    s = math.sqrt(a_ * a_ + 4.0 * z2)
    m = math.sqrt(max((s + a_) / 2.0, 0.0))
    n = math.sqrt(max((s - a_) / 2.0, 0.0))
    phi = float(np.arctan2(1.0, m))
    g = m * m - n * n + z * m - n
    h = 2.0 * m * n + m + z * n
    ss = 1.0 if s == 0.0 else s
    common = (1.0 - nu) * n * z2 - (1.0 - 2.0 * nu) / 3.0 * (n * s + 2.0 * a_ * n + 1.0)
    common = common - nu * m * z
    sxx = (1.0 + nu) * z * phi + (
        (y2 - x2) / r2 * common - n * (x2 + 2.0 * nu * y2) - m * x2 * z / ss
    ) / r2
    syy = (1.0 + nu) * z * phi + (
        (x2 - y2) / r2 * common - n * (y2 + 2.0 * nu * x2) - m * y2 * z / ss
    ) / r2
    szz = -n + z * m / ss
    r4 = r2 * r2
    sxy = x * y * (1.0 - 2.0 * nu) / r4 * (
        -n * r2 + 2.0 / 3.0 * n * (s + 2.0 * a_) - z * (z * n + m) + 2.0 / 3.0
    ) + x * y * z / r4 * (-m * r2 / ss - z * n + m)
    gh = g * g + h * h
    ghs = 1.0 if gh == 0.0 else gh
    sxz = -z * (x * n / ss - x * z * h / ghs)
    syz = -z * (y * n / ss - y * z * h / ghs)
    return _tensor(sxx, syy, szz, sxy, sxz, syz)[None]


def _stress_at(x: float, z: float, nu: float, friction: float, stick_ratio: float) -> np.ndarray:
    """:func:`partial_slip_stress` at one point (x, 0, z) of the plane of Q, (1, 3, 3): the
    same numbers, with both traction fields in one call of the compiled kernel (each field
    point's quadrature is its own, so two points in one call are the two calls' values)."""
    kernel = _compiled_kernel()
    if kernel is None:
        return partial_slip_stress(x, 0.0, z, nu, friction, stick_ratio)
    total = _normal_stress_at(x, 0.0, z, nu)
    if not friction or stick_ratio >= 1.0:
        return total
    s, ws = _rule(16)
    v, wv = _rule(64)
    k = stick_ratio
    if k > 0.0:
        xs, zs = np.array([x, x / k]), np.array([z, z / k])
    else:
        xs, zs = np.array([x]), np.array([z])
    t = kernel(xs, np.zeros(xs.size), zs, float(nu), s, ws, v, wv)
    traction = t[:1] if k <= 0.0 else t[:1] - k * t[1:]
    return total + friction * traction


def _largest_principal(stress: np.ndarray) -> np.ndarray:
    return np.linalg.eigvalsh(stress)[..., -1]


@dataclass(frozen=True)
class TractiveContactStress:
    """Peak stresses under a Hertz contact carrying a tangential force Q (Hamilton; Mindlin).

    Attributes
    ----------
    poisson_ratio, friction : float
        ν of the body and μ of the pair.
    load_ratio : float
        Q/(μP); 1 (or more) means the contact slides.
    peak_pressure_pa : float
        p₀, Pa.
    von_mises_ratio, tensile_ratio : float
        Peak von Mises and peak tensile stress over p₀.
    von_mises_at : (float, float)
        Where the von Mises peak is, (x/a, z/a) in the plane of Q.
    """

    poisson_ratio: float
    friction: float
    load_ratio: float
    peak_pressure_pa: float
    von_mises_ratio: float
    von_mises_at: tuple[float, float]
    tensile_ratio: float

    @property
    def slides(self) -> bool:
        return self.load_ratio >= 1.0

    @property
    def stick_ratio(self) -> float:
        """c/a, the stuck centre's radius over the contact radius (0 when it slides)."""
        return 0.0 if self.slides else (1.0 - self.load_ratio) ** (1.0 / 3.0)

    @property
    def von_mises_pa(self) -> float:
        return self.von_mises_ratio * self.peak_pressure_pa

    @property
    def tensile_pa(self) -> float:
        return self.tensile_ratio * self.peak_pressure_pa

    def to_dict(self) -> dict[str, Any]:
        return {
            "poisson_ratio": self.poisson_ratio,
            "friction": self.friction,
            "load_ratio": self.load_ratio,
            "slides": self.slides,
            "stick_ratio": self.stick_ratio,
            "p0_mpa": self.peak_pressure_pa / 1e6,
            "von_mises_ratio": self.von_mises_ratio,
            "von_mises_mpa": self.von_mises_pa / 1e6,
            "von_mises_x_over_a": self.von_mises_at[0],
            "von_mises_z_over_a": self.von_mises_at[1],
            "tensile_ratio": self.tensile_ratio,
            "tensile_mpa": self.tensile_pa / 1e6,
        }


#: Depth of the surface line on which the tensile peak is sought, units of a: the trailing-edge
#: tension has an infinite gradient in depth, and at 10⁻⁶ a it is within 4·10⁻⁴ of Hamilton's
#: closed form (at :data:`SURFACE_DEPTH` it is 5 % low).
TENSION_DEPTH = 1e-6
_GRID_X = np.linspace(-1.2, 1.2, 13)
_GRID_Z = np.geomspace(SURFACE_DEPTH, 1.0, 10)
_LINE_X = np.linspace(-1.2, 1.2, 97)
#: Quadrature of the grid that only locates the von Mises peak of a stuck contact.
_LOCATOR_NODES = {"angles": 32, "radial": 8}


@cache
def _unit_fields(nu: float) -> tuple[np.ndarray, np.ndarray, np.ndarray, np.ndarray]:
    """Hertz and unit-traction fields on the search grid and the surface line (per ν)."""
    gx, gz = (g.ravel() for g in np.meshgrid(_GRID_X, _GRID_Z))
    lz = np.full_like(_LINE_X, TENSION_DEPTH)
    return (
        normal_stress(gx, np.zeros_like(gx), gz, nu),
        tangential_stress(gx, np.zeros_like(gx), gz, nu),
        normal_stress(_LINE_X, np.zeros_like(_LINE_X), lz, nu),
        tangential_stress(_LINE_X, np.zeros_like(_LINE_X), lz, nu),
    )


@cache
def _tractive_ratios(nu: float, mu: float, load_ratio: float) -> tuple[float, float, float, float]:
    """(von Mises ratio, x/a, z/a, tensile ratio) of :func:`tractive_contact_stress`."""
    if mu == 0.0 or load_ratio == 0.0:
        s = sliding_contact_stress(1.0, nu, 0.0)
        return s.von_mises_ratio, s.von_mises_at[0], s.von_mises_at[1], s.tensile_ratio
    return (*_tractive_von_mises(nu, mu, load_ratio), _tractive_tension(nu, mu, load_ratio))


def _stick_ratio(load_ratio: float) -> float:
    """c/a of Cattaneo–Mindlin (0 once the contact slides)."""
    return 0.0 if load_ratio >= 1.0 else (1.0 - load_ratio) ** (1.0 / 3.0)


@cache
def _surface_line(nu: float, mu: float, k: float) -> np.ndarray:
    """The stress on the surface line (97 points at :data:`TENSION_DEPTH`) at stick ratio k;
    both peaks search it, so a search that needs only one of them computes it once."""
    _, _, line_p, line_t = _unit_fields(nu)
    lz = np.full_like(_LINE_X, TENSION_DEPTH)
    line = line_p + mu * line_t
    if k > 0.0:
        line = line - mu * k * tangential_stress(_LINE_X / k, np.zeros_like(lz), lz / k, nu)
    return line


def _refine_on_line(values: np.ndarray, measure, nu: float, mu: float, k: float):
    """The line's peak of ``measure``, refined between its grid neighbours: (peak, x/a)."""

    def f(x: float) -> float:
        return -float(measure(_stress_at(x, TENSION_DEPTH, nu, mu, k))[0])

    i = int(np.argmax(values))
    lo, hi = _LINE_X[max(i - 1, 0)], _LINE_X[min(i + 1, _LINE_X.size - 1)]
    r = minimize_scalar(f, bounds=(lo, hi), method="bounded", options={"xatol": 1e-5})
    if -float(r.fun) > float(values[i]):
        return -float(r.fun), float(r.x)
    return float(values[i]), float(_LINE_X[i])


# The peaks depend on the load ratio only through the stick ratio c/a: the searches below are
# keyed on it, so load ratios an ulp apart (a bound Q/(μP) recomputed from Q = λ μP, the same λ
# asked with and without the slip cap) that round to the same c/a are computed once.


def _tractive_tension(nu: float, mu: float, load_ratio: float) -> float:
    """The tensile ratio of :func:`_tractive_ratios` (0 < load_ratio, μ > 0)."""
    return _tension_at_stick(nu, mu, _stick_ratio(load_ratio))


def _tractive_von_mises(nu: float, mu: float, load_ratio: float) -> tuple[float, float, float]:
    """(von Mises ratio, x/a, z/a) of :func:`_tractive_ratios` (0 < load_ratio, μ > 0)."""
    return _von_mises_at_stick(nu, mu, _stick_ratio(load_ratio))


@cache
def _tension_at_stick(nu: float, mu: float, k: float) -> float:
    """:func:`_tractive_tension` at stick ratio k = c/a."""
    line = _surface_line(nu, mu, k)
    return _refine_on_line(_largest_principal(line), _largest_principal, nu, mu, k)[0]


@cache
def _von_mises_at_stick(nu: float, mu: float, k: float) -> tuple[float, float, float]:
    """:func:`_tractive_von_mises` at stick ratio k = c/a."""
    grid_p, grid_t, _, _ = _unit_fields(nu)
    gx, gz = (g.ravel() for g in np.meshgrid(_GRID_X, _GRID_Z))
    grid = grid_p + mu * grid_t
    if k > 0.0:
        # The grid only locates the peak: its stuck-centre term on a coarser quadrature (a
        # quarter of the nodes); the located point is evaluated in full below.
        coarse = tangential_stress(gx / k, np.zeros_like(gx), gz / k, nu, **_LOCATOR_NODES)
        grid = grid - mu * k * coarse
    vm_grid = von_mises(grid)

    def objective(v: np.ndarray) -> float:
        zz = min(max(float(v[1]), SURFACE_DEPTH), 2.0)
        one = _stress_at(float(v[0]), zz, nu, mu, k)
        return -float(von_mises(one)[0])

    best = int(np.argmax(vm_grid))
    at_best = np.array([gx[best], gz[best]])
    candidates = [(-objective(at_best), float(gx[best]), float(gz[best]))]
    if gz[best] > SURFACE_DEPTH:  # a subsurface peak (small traction): refine it in (x, z);
        # on the shallowest row the peak is on the surface, which the line below resolves
        res = minimize(
            objective,
            at_best,
            method="Nelder-Mead",
            options={"xatol": 1e-6, "fatol": 1e-10, "maxiter": 200},
        )
        z_res = min(max(float(res.x[1]), SURFACE_DEPTH), 2.0)
        candidates.append((-float(res.fun), float(res.x[0]), z_res))
    line = _surface_line(nu, mu, k)
    line_vm, line_vm_x = _refine_on_line(von_mises(line), von_mises, nu, mu, k)
    candidates.append((line_vm, line_vm_x, TENSION_DEPTH))
    peak, x_at, z_at = max(candidates)
    return peak, x_at, z_at


def tractive_contact_stress(
    peak_pressure_pa: float,
    poisson_ratio: float,
    friction: float,
    load_ratio: float,
) -> TractiveContactStress:
    """Peak von Mises and tensile stress under a Hertz contact carrying Q = load_ratio · μP.

    ``load_ratio`` ≥ 1: the contact slides, Hamilton's full-sliding field at μ (as
    :func:`sliding_contact_stress`); 0 < ratio < 1: it sticks in its centre and slips in an
    annulus, Cattaneo–Mindlin's traction (:func:`partial_slip_stress`) with the pair's μ in the
    slip annulus; 0: the Hertz field. The von Mises peak is searched in the plane of Q as in
    :func:`sliding_contact_stress`, and along the surface line; the tensile peak is the largest
    principal stress along the surface (x/a ∈ [−1.2, 1.2], 97 points at depth
    :data:`TENSION_DEPTH`), which at full sliding is Hamilton's trailing-edge closed form
    (:func:`trailing_edge_tension`) to 4·10⁻⁴.

    Raises
    ------
    InputError
        A negative or non-finite p₀, μ or load ratio, or ν outside (−1, 0.5).

    Examples
    --------
    >>> s = tractive_contact_stress(100e6, 0.3, 0.5, 0.0)  # no traction: Hertz
    >>> round(s.von_mises_ratio, 4), round(s.tensile_ratio, 4)
    (0.62, 0.1333)
    """
    p0 = require_finite(peak_pressure_pa, "peak pressure (Pa)", nonnegative=True)
    mu = require_finite(friction, "friction coefficient", nonnegative=True)
    ratio = require_finite(load_ratio, "tangential load ratio Q/(μP)", nonnegative=True)
    nu = require_finite(poisson_ratio, "Poisson ratio")
    if not -1.0 < nu < 0.5:
        raise InputError(f"Poisson ratio must lie in (-1, 0.5), got {nu}")
    vm, x_at, z_at, tension = _tractive_ratios(nu, mu, min(ratio, 1.0))
    return TractiveContactStress(
        poisson_ratio=nu,
        friction=mu,
        load_ratio=ratio,
        peak_pressure_pa=p0,
        von_mises_ratio=vm,
        von_mises_at=(x_at, z_at),
        tensile_ratio=tension,
    )


def tractive_stress_ratio(
    poisson_ratio: float, friction: float, load_ratio: float, *, tensile: bool = False
) -> float:
    """One peak of :func:`tractive_contact_stress` over p₀, computing only that one.

    The von Mises peak (default) or, with ``tensile``, the peak tensile stress: the same
    number as ``tractive_contact_stress(p0, ν, μ, load_ratio).von_mises_ratio`` (or
    ``.tensile_ratio``), for a search that holds one of them against a limit
    (:func:`kcdesign.contact.traction_limit.largest_load_ratio`).

    Raises
    ------
    InputError
        A negative or non-finite μ or load ratio, or ν outside (−1, 0.5).
    """
    mu = require_finite(friction, "friction coefficient", nonnegative=True)
    ratio = require_finite(load_ratio, "tangential load ratio Q/(μP)", nonnegative=True)
    nu = require_finite(poisson_ratio, "Poisson ratio")
    if not -1.0 < nu < 0.5:
        raise InputError(f"Poisson ratio must lie in (-1, 0.5), got {nu}")
    lam = min(ratio, 1.0)
    if mu == 0.0 or lam == 0.0:
        both = _tractive_ratios(nu, mu, lam)
        return both[3] if tensile else both[0]
    return _tractive_tension(nu, mu, lam) if tensile else _tractive_von_mises(nu, mu, lam)[0]

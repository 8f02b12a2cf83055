"""Signed clearances of the side contacts at release (SPEC §2; thesis §6.6.2, app. G).

Frames and conventions
----------------------
The part frame has its origin at the centre of mass (CoM), z up. In the **nested pose** the part
frame and the world frame coincide and every side contact k touches the part at p_k, where the
part's outward normal is n_k (the contact pushes along f_k = −n_k). The **release pose** is
the nested pose rotated by θ about the CoM's vertical axis and then translated by t (in the
plane): a part point x is at R(θ) x + t.

The release offset: the part is released rotated by θ_m and shifted by δ_m along the nesting
contact's outward normal n_j, i.e. *against* the nesting direction f_j = −n_j (the direction
the nesting contact pushes the part). So δ_m > 0 displaces the part away from the three rigid
contacts and towards the (retracted) nesting contact; the nesting force then pushes it home.
The robot adds errors e_x, e_y ~ N(0, σ_xy²) (each axis) and e_θ ~ N(0, σ_θ²).

Signed clearance of contact k at release: the distance of the (fixed) contact point p_k from the
part's tangent plane there, positive outside the part:

    d_k = (R n_k) · (p_k − R p_k − t).

It is exact for a flat face (the thesis's square die) while the contact stays on that face, and
first order in the pose for a curved one. Appendix G of the thesis computes |d_k| (a point-to-
line distance) and so cannot tell a gap from a collision: at θ = 0.3° with no shift, its first
contact is 42 µm *inside* the part. To first order, d_k ≈ f_k · t + θ (p_k × f_k)_z: the planar
wrench of S11–S13 with L_ref = 1 — which gives the closed-form (linearised, Gaussian)
probability of :func:`linearised_success_probability`.
"""

from __future__ import annotations

import numpy as np

from kcdesign.errors import InputError, require_finite
from kcdesign.placement.orthant import orthant_probability
from kcdesign.planar import lines_of_action
from kcdesign.tolerances import NORMAL_LENGTH_TOL

#: Largest |n_z| of a side contact's normal: it must act in the plane (candidates use 0.8).
MAX_SIDE_NORMAL_Z = 0.8

#: The thesis's lever in its stroke reading δ_m + 8 mm · sin θ_m (SPEC §2), m.
THESIS_STROKE_LEVER_M = 8e-3


def planar_contacts(points_m, normals, *, what: str = "side contacts"):
    """Validate (k, 3) points (m) and outward unit normals; return their planar (k, 2) parts.

    Normals are projected onto the plane and renormalised (side contacts act in the plane).

    Raises
    ------
    InputError
        Wrong shapes, non-finite values, normals that are not unit length (beyond
        ``NORMAL_LENGTH_TOL``) or not nearly horizontal (|n_z| > 0.8).
    """
    p = np.asarray(points_m, dtype=float)
    n = np.asarray(normals, dtype=float)
    if p.ndim != 2 or p.shape[1] not in (2, 3) or n.shape != p.shape:
        raise InputError(
            f"{what}: points and normals must be (k, 3) arrays of the same shape, got "
            f"{p.shape} and {n.shape}"
        )
    if not (np.isfinite(p).all() and np.isfinite(n).all()):
        raise InputError(f"{what}: points and normals must be finite")
    length = np.linalg.norm(n, axis=1)
    if np.any(np.abs(length - 1.0) > NORMAL_LENGTH_TOL):
        raise InputError(f"{what}: normals must be unit vectors (lengths {length.round(4)})")
    if p.shape[1] == 3 and np.any(np.abs(n[:, 2] / length) > MAX_SIDE_NORMAL_Z):
        raise InputError(
            f"{what}: a side contact's normal must be nearly horizontal (|n_z| <= "
            f"{MAX_SIDE_NORMAL_Z}), got n_z {n[:, 2].round(3)}"
        )
    p2, f2 = lines_of_action(p, n)  # the layout's projection rule (SPEC §4), one home
    return p2, -f2


def _rotate(v, cos, sin):
    """Rotate (k, 2) vectors by angles given as broadcastable (..., 1) cos/sin → (..., k, 2)."""
    x, y = v[..., 0], v[..., 1]
    return np.stack([cos * x - sin * y, sin * x + cos * y], axis=-1)


def signed_clearances(points_xy_m, normals_xy, translation_m, rotation_rad):
    """Signed clearance of each contact at the release pose(s), m (positive = a gap).

    Parameters
    ----------
    points_xy_m : (k, 2) float, m
        Contact points in the nested pose (part frame, origin at the CoM).
    normals_xy : (k, 2) float
        Outward unit normals of the part at the contacts.
    translation_m : (..., 2) float, m
        Release translation(s) t.
    rotation_rad : (...) float, rad
        Release rotation(s) θ about the CoM.

    Returns
    -------
    (..., k) float, m
        d_k = (R n_k) · (p_k − R p_k − t); negative means the contact is inside the part.

    Examples
    --------
    Appendix G's first contact at θ = 0.3°, no shift: 42 µm inside the part.

    >>> d = signed_clearances([[-9e-3, 8e-3]], [[-1.0, 0.0]], [0.0, 0.0], np.radians(0.3))
    >>> round(float(d[0]) * 1e6, 1)
    -42.0
    """
    p = np.asarray(points_xy_m, dtype=float)
    n = np.asarray(normals_xy, dtype=float)
    t = np.asarray(translation_m, dtype=float)
    th = np.asarray(rotation_rad, dtype=float)
    c, s = np.cos(th)[..., None], np.sin(th)[..., None]
    rn = _rotate(n, c, s)
    rp = _rotate(p, c, s)
    return np.einsum("...kj,...kj->...k", rn, p - rp - t[..., None, :])


def release_translation(offset_m: float, nesting_normal_xy, errors_xy_m=None):
    """Release translation t = δ_m n_j + e (m): the offset along the nesting normal plus error."""
    t = offset_m * np.asarray(nesting_normal_xy, dtype=float)
    return t if errors_xy_m is None else t + np.asarray(errors_xy_m, dtype=float)


def clearance_jacobian(points_xy_m, normals_xy, translation_m, rotation_rad):
    """∂d_k/∂(t_x, t_y, θ) at one pose, (k, 3) (m/m, m/m, m/rad)."""
    p = np.asarray(points_xy_m, dtype=float)
    n = np.asarray(normals_xy, dtype=float)
    t = np.asarray(translation_m, dtype=float)
    c, s = np.cos(rotation_rad), np.sin(rotation_rad)
    rn = _rotate(n, c, s)
    rp = _rotate(p, c, s)
    # d/dθ R v = R J v with J = [[0, -1], [1, 0]], so d/dθ (R v) = (−(Rv)_y, (Rv)_x).
    drn = np.stack([-rn[:, 1], rn[:, 0]], axis=-1)
    drp = np.stack([-rp[:, 1], rp[:, 0]], axis=-1)
    dtheta = np.einsum("kj,kj->k", drn, p - rp - t) - np.einsum("kj,kj->k", rn, drp)
    return np.column_stack([-rn[:, 0], -rn[:, 1], dtheta])


def linearised_success_probability(
    points_xy_m,
    normals_xy,
    nesting_index: int,
    *,
    sigma_xy_m: float,
    sigma_theta_rad: float,
    offset_m: float,
    offset_rad: float,
) -> float:
    """Closed-form probability that release touches none of the three rigid side contacts.

    The clearances are linearised about the offset pose, d ≈ d₀ + J e with e ~ N(0,
    diag(σ_xy², σ_xy², σ_θ²)), so d is jointly Gaussian with covariance J Σ Jᵀ; the probability
    that all three are positive is a trivariate normal orthant probability, P(A z + d₀ > 0) with
    A = J diag(σ) and z ~ N(0, I) (:func:`kcdesign.placement.orthant.orthant_probability`:
    deterministic, ~1e-13; σ_θ = 0 leaves A of rank two, which it handles). An independent
    check of the Monte-Carlo of :func:`kcdesign.placement.analyse_placement` (the linearisation
    error is O(θ² |p|), ~0.1 µm for the case study).

    Raises
    ------
    InputError
        Not four contacts, or a negative or non-finite σ.
    """
    p = np.asarray(points_xy_m, dtype=float)
    n = np.asarray(normals_xy, dtype=float)
    if len(p) != 4:
        raise InputError(
            f"side contacts: give 4 (three rigid and the nesting contact), got {len(p)}",
            parameter="points_xy_m",
        )
    rigid = [k for k in range(len(p)) if k != nesting_index]
    t0 = release_translation(offset_m, n[nesting_index])
    d0 = signed_clearances(p[rigid], n[rigid], t0, offset_rad)
    jac = clearance_jacobian(p[rigid], n[rigid], t0, offset_rad)
    sxy = require_finite(sigma_xy_m, "sigma_xy_m", nonnegative=True)
    sth = require_finite(sigma_theta_rad, "sigma_theta_rad", nonnegative=True)
    sigma = np.array([sxy, sxy, sth])
    random = sigma > 0.0  # a zero σ is no random direction: drop its column
    return orthant_probability(jac[:, random] * sigma[random], d0)


def thesis_appendix_g_layout():
    """The side contacts of the thesis's appendix G, in metres: (points (4, 3), normals, j).

    Rigid contacts (−9, 8), (−8, 9), (8, −9) mm on the left, top and bottom edges of the
    18 × 18 mm die (its ``constraints`` array). The nesting contact is not in the appendix; we
    put it at (9, −8) mm on the right edge, pushing along −x, the direction its +x shift of
    80 µm implies (nesting index 3).
    """
    pts = np.array([[-9.0, 8.0, 0.0], [-8.0, 9.0, 0.0], [8.0, -9.0, 0.0], [9.0, -8.0, 0.0]]) * 1e-3
    nrm = np.array([[-1.0, 0.0, 0.0], [0.0, 1.0, 0.0], [0.0, -1.0, 0.0], [1.0, 0.0, 0.0]])
    return pts, nrm, 3

"""Compiled form of the Cerruti quadrature of :func:`kcdesign.contact.traction.tangential_stress`.

The same nodes and weights as the numpy form (``traction._tangential_stress_numpy``: rays from
the field point's foot across the contact circle, three radial pieces on a ray from a foot
inside the contact, the cosine-spaced nodes of one from outside), evaluated in one loop per
field point instead of a dozen arrays of 3 072 nodes. It differs from the numpy form in
round-off only (the sums run node by node, ρ³ and ρ⁵ are products instead of ``pow``, and
the divisions are two reciprocals per node);
``tests/contact/test_traction_kernel.py`` holds the two to 1e-12 p₀ on random points and the
peaks of the friction bound to 1e-9.

The kernels use numba's ``error_model="numpy"``: a float division is not checked for a zero
divisor (none occurs: ρ > 0 and ρ + z > 0 below the surface), which lets the loop over a ray's
nodes run on vectors; every value is the same as under the default model.

Imported by :mod:`kcdesign.contact.traction` when a traction field is first computed, so that
importing the contact package does not import numba.
"""

from __future__ import annotations

import math

import numpy as np
from numba import njit

_INV_2PI = 1.0 / (2.0 * math.pi)


@njit(cache=True, nogil=True, error_model="numpy", inline="always")
def _cerruti(rx, ry, z, nu):
    """Stress (sxx, syy, szz, sxy, sxz, syz) of a unit x force at distance (rx, ry, z)."""
    x2 = rx * rx
    y2 = ry * ry
    rho2 = x2 + y2 + z * z
    rho = math.sqrt(rho2)
    rz = rho + z
    # two divisions per node (1/ρ and 1/(ρ + z)) instead of seven: the same to round-off
    i_rho = 1.0 / rho
    i_rz = 1.0 / rz
    i_rho2 = i_rho * i_rho
    k = (1.0 - 2.0 * nu) * (i_rz * i_rz)
    c = _INV_2PI * (i_rho2 * i_rho)
    cx = c * rx
    x2_rho2 = -3.0 * x2 * i_rho2
    two_rho = 2.0 * rho
    two_rho_x2 = two_rho * x2 * i_rz
    sxx = cx * (x2_rho2 + k * (rho2 - y2 - two_rho * y2 * i_rz))
    syy = cx * (-3.0 * y2 * i_rho2 + k * (3.0 * rho2 - x2 - two_rho_x2))
    sxy = c * ry * (x2_rho2 + k * (-rho2 + x2 + two_rho_x2))
    f = -3.0 * rx * z * c * i_rho2
    return sxx, syy, f * z, sxy, f * rx, f * ry


@njit(cache=True, nogil=True, error_model="numpy", inline="always")
def _inside_ray_nodes(r_hi, depth, s, ws, radius, weight):
    """Radial nodes and weights of a ray from a foot inside the contact into radius, weight
    (``traction._inside_ray_nodes``: three pieces of ``s.size`` nodes); returns their count."""
    radial = s.size
    r1 = min(0.25 * r_hi, max(8.0 * depth, 1e-6))
    r2 = r1 + 0.5 * (r_hi - r1)
    log = math.log(r2 / r1)
    span = r_hi - r2
    for i in range(radial):
        si = s[i]
        radius[i] = r1 * si**2
        weight[i] = 2.0 * r1 * si * ws[i]
        rb = r1 * math.exp(log * si)
        radius[radial + i] = rb
        weight[radial + i] = rb * log * ws[i]
        radius[2 * radial + i] = r_hi - span * si**2
        weight[2 * radial + i] = 2.0 * span * si * ws[i]
    return 3 * radial


@njit(cache=True, nogil=True, error_model="numpy", inline="always")
def _outside_ray_nodes(r_lo, r_hi, ws, cos_s, sin_s, radius, weight):
    """Cosine-spaced radial nodes and weights of a chord [r_lo, r_hi] (a foot outside the
    contact) into radius, weight; returns their count."""
    mid = (r_lo + r_hi) / 2.0
    half = (r_hi - r_lo) / 2.0
    for i in range(ws.size):
        radius[i] = mid - half * cos_s[i]
        weight[i] = half * math.pi * sin_s[i] * ws[i]
    return ws.size


@njit(cache=True, nogil=True, error_model="numpy")
def tangential_tensors(x, y, z, nu, s, ws, v, wv):
    """(n, 3, 3) stress tensors of the unit traction √(1 − r²) along x at (x, y, z) (n,).

    ``s, ws`` and ``v, wv``: the radial and angular Gauss–Legendre rules on [0, 1] (nodes,
    weights); the number of even directions of a foot inside the contact is ``v.size``.
    """
    n = x.size
    angles = v.size
    radial = s.size
    out = np.empty((n, 3, 3))
    acc = np.zeros(6)
    cos_v = np.cos(math.pi * v)
    sin_v = np.sin(math.pi * v)
    cos_s = np.cos(math.pi * s)
    sin_s = np.sin(math.pi * s)
    radius = np.empty(3 * radial)
    weight = np.empty(3 * radial)
    terms = np.empty((6, 3 * radial))  # a ray's nodes' area × stress components
    for f in range(n):
        cx, cy, depth = x[f], y[f], z[f]
        dist = math.hypot(cx, cy)
        inside = dist < 1.0
        alpha = math.asin(1.0 / dist) if not inside else 0.0
        base = math.atan2(-cy, -cx)
        acc[:] = 0.0
        for j in range(angles):
            if inside:
                theta = 2.0 * math.pi * j / angles
                wtheta = 2.0 * math.pi / angles
            else:
                theta = base - alpha * cos_v[j]
                wtheta = alpha * math.pi * sin_v[j] * wv[j]
            d0 = math.cos(theta)
            d1 = math.sin(theta)
            cd = d0 * cx + d1 * cy
            disc = math.sqrt(max(cd * cd - dist * dist + 1.0, 0.0))
            r_lo = -cd - disc
            r_hi = -cd + disc
            if inside:
                m = _inside_ray_nodes(r_hi, depth, s, ws, radius, weight)
            else:
                m = _outside_ray_nodes(r_lo, r_hi, ws, cos_s, sin_s, radius, weight)
            # the nodes' terms first, then their sums in node order: the first loop has no
            # running sum, so it runs four nodes at a time (AVX2 sqrt and division are
            # correctly rounded: the same bits), the second is the sums of one loop
            for i in range(m):
                r = radius[i]
                traction = math.sqrt(max((r - r_lo) * (r_hi - r), 0.0))
                area = r * weight[i] * wtheta * traction
                sxx, syy, szz, sxy, sxz, syz = _cerruti(-r * d0, -r * d1, depth, nu)
                terms[0, i] = area * sxx
                terms[1, i] = area * syy
                terms[2, i] = area * szz
                terms[3, i] = area * sxy
                terms[4, i] = area * sxz
                terms[5, i] = area * syz
            a0 = a1 = a2 = a3 = a4 = a5 = 0.0
            for i in range(m):
                a0 += terms[0, i]
                a1 += terms[1, i]
                a2 += terms[2, i]
                a3 += terms[3, i]
                a4 += terms[4, i]
                a5 += terms[5, i]
            acc[0] += a0
            acc[1] += a1
            acc[2] += a2
            acc[3] += a3
            acc[4] += a4
            acc[5] += a5
        for i in range(3):
            out[f, i, i] = acc[i]
        out[f, 0, 1] = out[f, 1, 0] = acc[3]
        out[f, 0, 2] = out[f, 2, 0] = acc[4]
        out[f, 1, 2] = out[f, 2, 1] = acc[5]
    return out

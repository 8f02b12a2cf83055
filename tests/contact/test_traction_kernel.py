"""The compiled Cerruti quadrature equals its numpy form to round-off (issue 13).

:func:`kcdesign.contact.traction.tangential_stress` runs the quadrature in numba
(``contact/_cerruti_kernel.py``); ``_tangential_stress_numpy`` is the numpy form it replaced,
with the same nodes and weights. The closed forms (Hamilton's trailing edge, the traction
boundary condition, equilibrium) are tested on the compiled one in ``test_traction.py``.
"""

from __future__ import annotations

import math

import numpy as np
import pytest
from numba import njit

from kcdesign.contact import traction, traction_limit
from kcdesign.contact._cerruti_kernel import (
    _cerruti,
    _inside_ray_nodes,
    _outside_ray_nodes,
    tangential_tensors,
)

_CACHED = (
    traction._unit_fields,
    traction._tractive_ratios,
    traction._surface_line,
    traction._tension_at_stick,
    traction._von_mises_at_stick,
    traction_limit._largest_load_ratio,
)


def _clear() -> None:
    for f in _CACHED:
        f.cache_clear()


def _random_points(rng, n):
    r = rng.uniform(0.0, 1.8, n)  # feet inside and outside the contact circle
    th = rng.uniform(0.0, 2.0 * np.pi, n)
    z = 10.0 ** rng.uniform(-6.0, 0.5, n)  # from the tension line's depth to 3 a
    return r * np.cos(th), r * np.sin(th), z


@pytest.mark.parametrize("nodes", [{}, {"angles": 32, "radial": 8}])
@pytest.mark.parametrize("nu", [0.06, 0.28, 0.45])
def test_compiled_field_equals_the_numpy_form(nu, nodes):
    rng = np.random.default_rng(13)
    x, y, z = _random_points(rng, 60)
    x[:3], y[:3] = 0.0, 0.0  # on the axis
    x[3], y[3] = 1.0, 0.0  # foot on the edge
    got = traction.tangential_stress(x, y, z, nu, **nodes)
    want = traction._tangential_stress_numpy(x, y, z, nu, **nodes)
    assert got.shape == want.shape == (60, 3, 3)
    scale = np.maximum(np.abs(want).max(axis=(1, 2)), 1.0)  # units of p0
    assert np.all(np.abs(got - want).max(axis=(1, 2)) <= 1e-12 * scale)
    np.testing.assert_array_equal(got, np.swapaxes(got, 1, 2))  # symmetric tensors


def test_compiled_field_refuses_points_on_the_surface():
    with pytest.raises(traction.InputError, match="below the surface"):
        traction.tangential_stress([0.0], [0.0], [0.0], 0.3)


@pytest.fixture
def numpy_quadrature(monkeypatch):
    """The peaks computed through the numpy form (the caches cleared around it)."""
    _clear()
    monkeypatch.setattr(traction, "tangential_stress", traction._tangential_stress_numpy)
    yield
    monkeypatch.undo()
    _clear()


# (ν, μ, Q/μP): partial slip at small and large load, full sliding
_CASES = [(0.28, 2.2, 0.135), (0.22, 0.5, 0.6), (0.3, 0.8, 1.0)]


def _peaks():
    _clear()
    out = [
        (
            traction.tractive_stress_ratio(nu, mu, lam),
            traction.tractive_stress_ratio(nu, mu, lam, tensile=True),
        )
        for nu, mu, lam in _CASES
    ]
    lam_star = traction_limit.largest_load_ratio(100e6, 0.28, 2.2, 150e6)
    return np.array(out), lam_star


def test_peaks_and_the_friction_bound_equal_the_numpy_form(request):
    got, got_lam = _peaks()
    request.getfixturevalue("numpy_quadrature")
    want, want_lam = _peaks()
    assert 0.0 < want_lam < 1.0
    np.testing.assert_allclose(got, want, rtol=1e-9, atol=0.0)
    assert got_lam == pytest.approx(want_lam, rel=1e-9, abs=0.0)


@njit(cache=True, nogil=True)
def _running_sum_tensors(x, y, z, nu, s, ws, v, wv):
    """The compiled kernel as it was before its node loop was split (issue 13): each ray's
    sums run inside the loop that computes the terms, under numba's default error model; the
    same nodes (the module's own helpers)."""
    n, angles, radial = x.size, v.size, s.size
    out = np.empty((n, 3, 3))
    acc = np.zeros(6)
    cos_v, sin_v = np.cos(math.pi * v), np.sin(math.pi * v)
    cos_s, sin_s = np.cos(math.pi * s), np.sin(math.pi * s)
    radius, weight = np.empty(3 * radial), np.empty(3 * radial)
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
            d0, d1 = math.cos(theta), math.sin(theta)
            cd = d0 * cx + d1 * cy
            disc = math.sqrt(max(cd * cd - dist * dist + 1.0, 0.0))
            r_lo, r_hi = -cd - disc, -cd + disc
            if inside:
                m = _inside_ray_nodes(r_hi, depth, s, ws, radius, weight)
            else:
                m = _outside_ray_nodes(r_lo, r_hi, ws, cos_s, sin_s, radius, weight)
            a0 = a1 = a2 = a3 = a4 = a5 = 0.0
            for i in range(m):
                r = radius[i]
                q = math.sqrt(max((r - r_lo) * (r_hi - r), 0.0))
                area = r * weight[i] * wtheta * q
                sxx, syy, szz, sxy, sxz, syz = _cerruti(-r * d0, -r * d1, depth, nu)
                a0 += area * sxx
                a1 += area * syy
                a2 += area * szz
                a3 += area * sxy
                a4 += area * sxz
                a5 += area * syz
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


@pytest.mark.parametrize("nu", [0.06, 0.28, 0.45])
def test_the_split_node_loop_is_the_running_sum_bit_for_bit(nu):
    """The kernel computes a ray's terms in one loop (on vectors) and sums them in node order
    in a second: the bits of the loop that summed as it went, on random points (feet inside
    and outside the contact, depths 1e-8 a to 10 a, the axis, a foot on the edge), the search
    grid and the surface line, at both quadratures the peak searches use."""
    reference = _running_sum_tensors
    rng = np.random.default_rng(29)
    x, y, z = _random_points(rng, 120)
    z[:20] = 10.0 ** rng.uniform(-8.0, 1.0, 20)
    x[:3], y[:3] = 0.0, 0.0
    x[3], y[3] = 1.0, 0.0
    gx, gz = (g.ravel() for g in np.meshgrid(traction._GRID_X, traction._GRID_Z))
    line = traction._LINE_X / 0.95
    sets = [
        (x, y, z),
        (gx, np.zeros_like(gx), gz),
        (line, np.zeros_like(line), np.full_like(line, traction.TENSION_DEPTH / 0.95)),
    ]
    for radial, angles in ((16, 64), (8, 32)):
        s, ws = traction._rule(radial)
        v, wv = traction._rule(angles)
        for px, py, pz in sets:
            args = [np.ascontiguousarray(a, dtype=float) for a in (px, py, pz)]
            got = tangential_tensors(*args, nu, s, ws, v, wv)
            assert got.tobytes() == reference(*args, nu, s, ws, v, wv).tobytes()

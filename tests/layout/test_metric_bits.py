"""The reference metric (kcdesign.layout.metric, S11–S13) in floats gives the numpy form's bits.

evaluate_quadruple was written with numpy on (4, 2) arrays (np.delete, np.linalg.det per facet,
np.cross and np.linalg.norm); it now does the same products in Python floats and one batched
det. The numpy form is kept here as the reference, and the two must agree to the last bit on
random sets, sets on a grid (parallel pairs, coinciding ICRs) and both torque lengths.
"""

from __future__ import annotations

import numpy as np

from kcdesign.layout.metric import evaluate_quadruple, planar_wrenches
from kcdesign.tolerances import HULL_INTERIOR_TOL, ICR_MERGE_RTOL, PARALLEL_SIN


def _numpy_form(p, f, torque_length_m):
    scale = max(float(np.max(np.abs(p))), 1e-300)
    icrs = []
    for i in range(4):
        for j in range(i + 1, 4):
            cross = f[i, 0] * f[j, 1] - f[i, 1] * f[j, 0]
            if abs(cross) < PARALLEL_SIN:
                continue
            d = p[j] - p[i]
            c = p[i] + (d[0] * f[j, 1] - d[1] * f[j, 0]) / cross * f[i]
            if all(np.linalg.norm(c - e) > ICR_MERGE_RTOL * scale for e in icrs):
                icrs.append(c)
    moments = np.array(
        [sum(abs((p[k, 0] - c[0]) * f[k, 1] - (p[k, 1] - c[1]) * f[k, 0]) for k in range(4))
         for c in icrs]
    )  # fmt: skip
    w = planar_wrenches(p, f, torque_length_m)
    signed = np.array([(-1) ** i * np.linalg.det(np.delete(w, i, axis=0)) for i in range(4)])
    facets = []
    for i in range(4):
        a, b, c = np.delete(w, i, axis=0)
        area2 = float(np.linalg.norm(np.cross(b - a, c - a)))
        facets.append(0.0 if area2 == 0.0 else abs(float(np.dot(a, np.cross(b, c)))) / area2)
    eps = min(facets)
    closed = bool(np.all(signed > 0) or np.all(signed < 0)) and eps > HULL_INTERIOR_TOL
    bary = signed / signed.sum() if signed.sum() != 0.0 else np.zeros(4)
    return np.array(icrs).reshape(-1, 2), moments, bary, closed, eps


def test_evaluate_quadruple_has_the_numpy_forms_bits():
    rng = np.random.default_rng(7)
    closed_seen = 0
    for k in range(600):
        p = rng.normal(size=(4, 2)) * 10 ** rng.uniform(-3, 0)
        if k % 3 == 0:  # on a grid with axis-aligned normals: parallel pairs, shared ICRs
            ang = rng.integers(0, 4, 4) * np.pi / 2
            p = np.round(p, 3)
        else:
            ang = rng.uniform(0, 2 * np.pi, 4)
        f = np.column_stack([np.cos(ang), np.sin(ang)])
        L = (1e-3, 1.0)[k % 2]
        got = evaluate_quadruple(p, f, torque_length_m=L)
        icrs, moments, bary, closed, eps = _numpy_form(p, f, L)
        assert np.array_equal(got.icrs_m, icrs)
        assert np.array_equal(got.moments_m, moments)
        assert got.min_restoring_moment_m == (float(moments.min()) if moments.size else 0.0)
        assert np.array_equal(got.barycentric, bary)
        assert got.force_closed is closed
        assert got.epsilon == (eps if closed else 0.0)
        closed_seen += closed
    assert 50 < closed_seen < 550  # both branches are exercised

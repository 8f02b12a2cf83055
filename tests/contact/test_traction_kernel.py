"""The compiled Cerruti quadrature equals its numpy form to round-off (issue 13).

:func:`kcdesign.contact.traction.tangential_stress` runs the quadrature in numba
(``contact/_cerruti_kernel.py``); ``_tangential_stress_numpy`` is the numpy form it replaced,
with the same nodes and weights. The closed forms (Hamilton's trailing edge, the traction
boundary condition, equilibrium) are tested on the compiled one in ``test_traction.py``.
"""

from __future__ import annotations

import numpy as np
import pytest

from kcdesign.contact import traction, traction_limit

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

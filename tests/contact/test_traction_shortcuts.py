"""The peak searches under a tractive contact are keyed on c/a, bit for bit (issue 13).

The von Mises and tensile peaks at Q = λ μP depend on λ only through the stick ratio
c/a = (1 − λ)^{1/3}, so :mod:`kcdesign.contact.traction` caches them by c/a: load ratios an ulp
apart (the friction bound's λ* μP divided by μP again, the same λ asked with and without the
slip cap) share one search. Each answer must be the one its own λ gives from scratch.
"""

from __future__ import annotations

import numpy as np
import pytest

from kcdesign.contact import traction

_CACHED = (
    traction._unit_fields,
    traction._tractive_ratios,
    traction._surface_line,
    traction._tension_at_stick,
    traction._von_mises_at_stick,
)


def _clear() -> None:
    for f in _CACHED:
        f.cache_clear()


def _same_stick_neighbour(lam: float) -> float:
    """The nearest float above ``lam`` with the same c/a (a few ulps up)."""
    near = lam
    for _ in range(16):
        near = float(np.nextafter(near, 1.0))
        if traction._stick_ratio(near) == traction._stick_ratio(lam):
            return near
    raise AssertionError("no neighbour of lam with its stick ratio")


def _peaks(nu: float, mu: float, lam: float):
    return (
        traction._tractive_von_mises(nu, mu, lam),
        traction._tractive_tension(nu, mu, lam),
        traction.tractive_contact_stress(100e6, nu, mu, lam).to_dict(),
    )


@pytest.mark.parametrize(("nu", "mu", "lam"), [(0.28, 2.2, 0.13462462193134292), (0.22, 0.5, 0.6)])
def test_a_load_ratio_with_a_known_stick_ratio_gets_its_own_peaks(nu, mu, lam):
    near = _same_stick_neighbour(lam)
    assert near != lam
    _clear()
    _peaks(nu, mu, lam)
    hits = traction._von_mises_at_stick.cache_info().hits
    shared = _peaks(nu, mu, near)
    assert traction._von_mises_at_stick.cache_info().hits > hits  # the search was shared
    _clear()
    alone = _peaks(nu, mu, near)  # what λ' gives with nothing cached
    _clear()
    assert shared == alone
    assert alone[2]["load_ratio"] == near  # the result still carries its own λ


def test_load_ratios_with_different_stick_ratios_are_searched_apart():
    """An ulp step that changes c/a is a new search (the key is c/a itself, not a rounding)."""
    lam = 0.5
    above = float(np.nextafter(lam, 1.0))
    assert traction._stick_ratio(above) != traction._stick_ratio(lam)
    _clear()
    traction._tractive_von_mises(0.28, 2.2, lam)
    traction._tractive_von_mises(0.28, 2.2, above)
    assert traction._von_mises_at_stick.cache_info().misses == 2
    _clear()


def _sliding_on_arrays(nu: float, mu: float):
    """:func:`traction.sliding_contact_stress`'s search with its objective on arrays of one
    point (``stress``), the form the one-point objective replaces: (peak, x/a, z/a)."""
    from scipy.optimize import minimize

    xs = np.linspace(-1.2, 1.2, 13) if mu else np.array([0.0])
    zs = np.geomspace(traction.SURFACE_DEPTH, 1.0, 10)
    gx, gz = (g.ravel() for g in np.meshgrid(xs, zs))
    vm = traction.von_mises(traction.stress(gx, np.zeros_like(gx), gz, nu, mu))
    best = int(np.argmax(vm))

    def objective(v):
        zz = min(max(float(v[1]), traction.SURFACE_DEPTH), 2.0)
        xx = float(v[0]) if mu else 0.0
        one = traction.stress(np.array([xx]), np.zeros(1), np.array([zz]), nu, mu)
        return -float(traction.von_mises(one)[0])

    res = minimize(
        objective,
        np.array([gx[best], gz[best]]),
        method="Nelder-Mead",
        options={"xatol": 1e-6, "fatol": 1e-10, "maxiter": 200},
    )
    x_best = float(res.x[0]) if mu else 0.0
    z_best = min(max(float(res.x[1]), traction.SURFACE_DEPTH), 2.0)
    return max(-float(res.fun), float(vm[best])), x_best, z_best


@pytest.mark.parametrize(("nu", "mu"), [(0.28, 0.0), (0.3, 0.2), (0.22, 2.2)])
def test_the_sliding_peak_search_on_one_point_is_the_array_forms(nu, mu):
    """The Nelder–Mead objective of :func:`traction.sliding_contact_stress` evaluates one field
    point on floats (``_stress_at``): the peak and where it is are the array form's bits."""
    s = traction.sliding_contact_stress(1e8, nu, mu)
    assert (s.von_mises_ratio, *s.von_mises_at) == _sliding_on_arrays(nu, mu)

"""The one-point stress of the peak searches is :func:`partial_slip_stress`, bit for bit.

The Nelder–Mead and line searches of :mod:`kcdesign.contact.traction` evaluate one field point
at a time through ``_stress_at`` (the Hertz field on floats, both traction fields in one kernel
call); the peaks they find are only those of the array form if every value is the same.
"""

from __future__ import annotations

import numpy as np
import pytest

from kcdesign.contact import traction
from kcdesign.contact.traction import partial_slip_stress


@pytest.mark.parametrize("nu", [0.28, -0.3, 0.49])
@pytest.mark.parametrize("friction", [0.0, 0.5, 2.2])
@pytest.mark.parametrize("stick_ratio", [0.0, 0.37, 0.9, 1.0])
def test_one_point_is_the_array_form(nu, friction, stick_ratio):
    rng = np.random.default_rng(17)
    xs = [0.0, 5e-5, -5e-5, 1.0, -1.0, 1.2, *rng.uniform(-1.5, 1.5, 6)]
    zs = [traction.TENSION_DEPTH, traction.SURFACE_DEPTH, 0.48, *rng.uniform(1e-3, 2.0, 3)]
    for x in xs:
        for z in zs:
            one = traction._stress_at(float(x), float(z), nu, friction, stick_ratio)
            array = partial_slip_stress(x, 0.0, z, nu, friction, stick_ratio)
            assert one.shape == array.shape == (1, 3, 3)
            assert one.tobytes() == array.tobytes(), (x, z)


def test_the_axis_limit_is_hertz_on_the_axis():
    """On the axis the one-point form takes the limit (Johnson eq. 3.72): σ_z = −1/(1 + z²)."""
    s = traction._normal_stress_at(0.0, 0.0, 0.5, 0.3)
    assert s[0, 2, 2] == pytest.approx(-1.0 / 1.25, rel=1e-15)
    assert s[0, 0, 1] == s[0, 0, 2] == s[0, 1, 2] == 0.0

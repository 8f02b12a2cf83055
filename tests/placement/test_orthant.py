"""The normal orthant probability of the release (placement.orthant) against closed forms,
independent reductions, scipy's Genz QMC and Monte-Carlo, and its invariants."""

from __future__ import annotations

import itertools
import math
import os
import subprocess
import sys
from pathlib import Path

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st
from scipy import integrate
from scipy.special import ndtr

from kcdesign.errors import InputError
from kcdesign.placement import linearised_success_probability, planar_contacts
from kcdesign.placement.clearance import thesis_appendix_g_layout
from kcdesign.placement.orthant import bivariate_normal_cdf, orthant_probability

ROOT = Path(__file__).resolve().parents[2]

#: The module's accuracy target; every reference below is good to ~1e-13 or better.
TOL = 1e-12


def _phi(x: float) -> float:
    return math.exp(-0.5 * x * x) / math.sqrt(2.0 * math.pi)


def bivariate_by_quadrature(h: float, k: float, rho: float) -> float:
    """Φ₂(h, k; ρ) = ∫_{−∞}^{h} φ(x) Φ((k − ρx)/√(1−ρ²)) dx, by QUADPACK (no Owen's T).

    Near ρ = ±1 the inner Φ is a step at x = k/ρ of width w = √(1−ρ²)/|ρ|: QUADPACK is told
    where (x* and x* ± w, ± 8w), else its nodes straddle the step unseen; on [−12, h] (Φ(−12)
    is 2e-33).
    """
    s = math.sqrt(1.0 - rho * rho)
    f = lambda x: _phi(x) * float(ndtr((k - rho * x) / s))  # noqa: E731
    lo = -12.0
    step = []
    if rho != 0.0:
        w = s / abs(rho)
        step = [p for p in k / rho + w * np.array([-8.0, -1.0, 0.0, 1.0, 8.0]) if lo < p < h]
    if h <= lo:
        return 0.0
    return integrate.quad(f, lo, h, points=step or None, epsabs=1e-15, epsrel=1e-13, limit=200)[0]


def trivariate_by_plackett(h: np.ndarray, r: np.ndarray) -> float:
    """P(X < h) for a standard trivariate normal with correlation r, by Plackett's reduction.

    R. L. Plackett, "A reduction formula for normal multivariate integrals", Biometrika 41
    (1954) 351–360: along r(t) with r₁₂, r₁₃ scaled by t ∈ [0, 1], ∂P/∂r_ij = φ₂(h_i, h_j; r_ij)
    Φ((h_k − μ_k|ij)/σ_k|ij), and at t = 0 X₁ is independent: P = Φ(h₁) Φ₂(h₂, h₃; r₂₃). A
    different one-dimensional integral from the module's (over a correlation, not a variable).
    """

    def dp_dt(t: float) -> float:
        out = 0.0
        for i, j, k in ((0, 1, 2), (0, 2, 1)):
            rij = t * r[i, j]
            rik = t * r[i, k] if i == 0 else r[i, k]
            rjk = r[j, k]
            w = np.linalg.solve([[1.0, rij], [rij, 1.0]], [rik, rjk])
            mu, var = w @ [h[i], h[j]], 1.0 - w @ [rik, rjk]
            q = (h[i] ** 2 - 2.0 * rij * h[i] * h[j] + h[j] ** 2) / (1.0 - rij * rij)
            dens = math.exp(-0.5 * q) / (2.0 * math.pi * math.sqrt(1.0 - rij * rij))
            out += r[i, j] * dens * float(ndtr((h[k] - mu) / math.sqrt(var)))
        return out

    start = float(ndtr(h[0])) * bivariate_by_quadrature(h[1], h[2], r[1, 2])
    return start + integrate.quad(dp_dt, 0.0, 1.0, epsabs=1e-15, epsrel=1e-13, limit=200)[0]


def _as_orthant(a: np.ndarray, c: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """P(A z + c > 0) = P(X < h) with X = −Â z standardised: (h, correlation)."""
    norm = np.linalg.norm(a, axis=1)
    unit = a / norm[:, None]
    return c / norm, unit @ unit.T


def _random_cases(n: int, seed: int):
    rng = np.random.default_rng(seed)
    for _ in range(n):
        a = rng.normal(size=(3, 3))
        _, r = _as_orthant(a, np.ones(3))
        if np.linalg.eigvalsh(r)[0] < 0.05:  # well conditioned: the references' own accuracy
            continue
        yield a, 1.5 * rng.normal(size=3)


# --- the bivariate normal ---------------------------------------------------------------------


@pytest.mark.parametrize("rho", [-0.999999, -0.9, -0.3, 0.0, 0.5, 0.95, 0.999999])
def test_bivariate_against_quadrature(rho):
    grid = [-3.0, -0.7, -0.2, 0.0, 0.3, 1.5, 4.0]
    got = bivariate_normal_cdf(*np.meshgrid(grid, grid), rho)
    want = [[bivariate_by_quadrature(h, k, rho) for h in grid] for k in grid]
    np.testing.assert_allclose(got, want, rtol=0.0, atol=TOL)


def test_bivariate_limits_and_closed_forms():
    """Sheppard's centre, independence, the ρ = ±1 limits (and their continuity), infinities."""
    rho = np.linspace(-0.99, 0.99, 23)
    np.testing.assert_allclose(
        bivariate_normal_cdf(0.0, 0.0, rho), 0.25 + np.arcsin(rho) / (2 * math.pi), atol=1e-15
    )
    h, k = np.meshgrid([-2.0, -0.4, 0.0, 0.7], [-1.1, 0.0, 0.2, 3.0])
    np.testing.assert_allclose(bivariate_normal_cdf(h, k, 0.0), ndtr(h) * ndtr(k), atol=1e-15)
    up, down = ndtr(np.minimum(h, k)), np.maximum(ndtr(h) - ndtr(-k), 0.0)
    assert np.array_equal(bivariate_normal_cdf(h, k, 1.0), up)
    assert np.array_equal(bivariate_normal_cdf(h, k, -1.0), down)
    # a sine of 1e-9 is 1e-9 from the limit (the smoothing's scale)
    s = 1e-9
    near_up = bivariate_normal_cdf(h, k, math.sqrt(1 - s * s), sine=s)
    near_down = bivariate_normal_cdf(h, k, -math.sqrt(1 - s * s), sine=s)
    np.testing.assert_allclose(near_up, up, atol=s)
    np.testing.assert_allclose(near_down, down, atol=s)
    assert bivariate_normal_cdf(np.inf, 0.3, 0.6)[()] == pytest.approx(ndtr(0.3), abs=1e-16)
    assert bivariate_normal_cdf(-np.inf, 0.3, 0.6)[()] == 0.0


# --- three constraints ------------------------------------------------------------------------


def test_trivariate_against_plackett():
    cases = list(_random_cases(24, seed=3))
    assert len(cases) >= 15
    for a, c in cases:
        h, r = _as_orthant(a, c)
        assert orthant_probability(a, c) == pytest.approx(trivariate_by_plackett(h, r), abs=TOL)


def test_trivariate_against_scipy_genz():
    """scipy.stats.multivariate_normal.cdf (Genz's randomised lattice QMC) at its best here."""
    from scipy.stats import multivariate_normal

    for a, c in itertools.islice(_random_cases(20, seed=5), 12):
        genz = multivariate_normal.cdf(
            np.zeros(3), mean=-c, cov=a @ a.T, abseps=1e-8, releps=0.0, maxpts=60_000,
            rng=np.random.default_rng(0),
        )  # fmt: skip
        # its error at 6e4 points: 1.7e-6 at most over 20 such (2e-7 at 1e6 points, 2.8 s)
        assert orthant_probability(a, c) == pytest.approx(genz, abs=5e-6)


def test_centred_orthant_is_sheppards():
    """P = 1/8 + (asin ρ₁₂ + asin ρ₁₃ + asin ρ₂₃)/(4π), near-singular ones included."""
    rng = np.random.default_rng(11)
    for i in range(60):
        a = rng.normal(size=(3, 3))
        if i % 2:  # the third row nearly in the plane of the first two (det R down to 1e-16)
            a[2] = rng.normal() * a[0] + rng.normal() * a[1] + 10 ** -rng.uniform(2, 8) * a[2]
        _, r = _as_orthant(a, np.ones(3))
        want = 0.125 + sum(math.asin(r[i, j]) for i, j in ((0, 1), (0, 2), (1, 2))) / (4 * math.pi)
        assert orthant_probability(a, np.zeros(3)) == pytest.approx(want, abs=TOL)


def test_independent_rows_give_the_product():
    q, _ = np.linalg.qr(np.random.default_rng(2).normal(size=(3, 3)))
    a = q * np.array([[2.0], [0.5], [3.0]])  # orthogonal rows, any lengths
    for c in ([0.3, -1.0, 2.0], [-2.5, 0.1, 0.0], [4.0, 4.0, -4.0]):
        want = float(np.prod(ndtr(np.asarray(c) / np.linalg.norm(a, axis=1))))
        assert orthant_probability(a, c) == pytest.approx(want, abs=1e-14)


def test_rank_deficient_closed_forms():
    """Three constraints on two variables: a strip and a half-plane, and a repeated row."""
    h = np.array([0.4, 1.2, -0.3])
    a = np.array([[1.0, 0.0], [0.0, 1.0], [0.0, -2.0]])  # z₁ > −h₁, −h₂ < z₂ < h₃ (ρ = −1)
    want = ndtr(h[0]) * max(ndtr(h[1]) - ndtr(-h[2]), 0.0)
    assert orthant_probability(a, h * [1, 1, 2]) == pytest.approx(want, abs=TOL)
    twice = np.array([[1.0, 0.0], [0.0, 1.0], [0.0, 3.0]])  # ρ = +1: the smaller limit wins
    want = ndtr(h[0]) * ndtr(min(h[1], h[2]))
    assert orthant_probability(twice, h * [1, 1, 3]) == pytest.approx(want, abs=TOL)
    one = np.array([[1.0], [-1.0], [2.0]])  # one variable: an interval
    assert orthant_probability(one, [0.5, 1.0, 0.2]) == pytest.approx(ndtr(1.0) - ndtr(-0.1))
    assert orthant_probability(one, [0.5, -1.0, 0.2]) == 0.0  # z < −1 and z > −0.1


def test_zero_rows_are_certain_events():
    a = np.array([[1.0, 0.2, 0.0], [0.0, 0.0, 0.0], [0.3, -1.0, 0.5]])
    c = np.array([0.2, 1e-6, -0.4])
    two = orthant_probability(a[[0, 2]], c[[0, 2]])
    assert orthant_probability(a, c) == two
    assert orthant_probability(a, c * [1, -1, 1]) == 0.0
    assert orthant_probability(np.zeros((3, 0)), [1.0, 2.0, 3.0]) == 1.0
    assert orthant_probability(np.zeros((0, 3)), np.zeros(0)) == 1.0


def test_singular_release_against_monte_carlo():
    """σ_θ = 0: three clearances on two error variables, against 10⁶ draws (5 standard errors)."""
    pts, nrm, j = thesis_appendix_g_layout()
    p, n = planar_contacts(pts, nrm)
    kw = {"sigma_xy_m": 10e-6, "sigma_theta_rad": 0.0, "offset_m": 15e-6}
    kw["offset_rad"] = math.radians(0.1)
    closed = linearised_success_probability(p, n, j, **kw)
    assert 0.3 < closed < 0.9
    from kcdesign.placement import clearance_jacobian, release_translation, signed_clearances

    rigid = [k for k in range(4) if k != j]
    t0 = release_translation(kw["offset_m"], n[j])
    d0 = signed_clearances(p[rigid], n[rigid], t0, kw["offset_rad"])
    jac = clearance_jacobian(p[rigid], n[rigid], t0, kw["offset_rad"])
    e = np.random.default_rng(7).normal(size=(1_000_000, 2)) * kw["sigma_xy_m"]
    hits = np.all(d0 + e @ jac[:, :2].T > 0.0, axis=1).mean()
    assert abs(hits - closed) < 5 * math.sqrt(closed * (1 - closed) / len(e))


@settings(max_examples=30, deadline=None)
@given(seed=st.integers(0, 2**32 - 1), perm=st.permutations([0, 1, 2]))
def test_invariant_under_row_order_and_rotation(seed, perm):
    """Permuting the constraints, or rotating the normal variables (A → A Q), changes nothing."""
    rng = np.random.default_rng(seed)
    a, c = rng.normal(size=(3, 3)), rng.normal(size=3)
    q, _ = np.linalg.qr(rng.normal(size=(3, 3)))
    p = orthant_probability(a, c)
    assert orthant_probability(a[perm], c[perm]) == pytest.approx(p, abs=TOL)
    assert orthant_probability(a @ q, c) == pytest.approx(p, abs=TOL)
    assert orthant_probability(7.0 * a, 7.0 * c) == pytest.approx(p, abs=TOL)


def test_every_conditioning_order_agrees_on_near_singular_rows():
    """The module conditions on one row; each choice is a different integrand (steps where a
    row is nearly parallel to the first, kinks where the other two are), the same integral.
    Rows nearly parallel (sine 1e-3 … 1e-11) or nearly coplanar: 1e-12, and no runaway
    splitting (a near-parallel pair once split panels without end, round-off-bound)."""
    from kcdesign.placement.orthant import _lower_factor, _trivariate

    rng = np.random.default_rng(5)
    for i in range(30):
        a, c = rng.normal(size=(3, 3)), 2.0 * rng.normal(size=3)
        if i % 2:
            a[1] = rng.choice([-1.0, 1.0]) * a[0] + 10 ** -rng.uniform(3, 11) * a[1]
        else:
            a[2] = rng.normal() * a[0] + rng.normal() * a[1] + 10 ** -rng.uniform(2, 11) * a[2]
        unit = a / np.linalg.norm(a, axis=1)[:, None]
        h = c / np.linalg.norm(a, axis=1)
        orders = ([0, 1, 2], [1, 0, 2], [2, 0, 1])
        values = [_trivariate(_lower_factor(unit[o]), h[o]) for o in orders]
        assert max(values) - min(values) < TOL, (i, values)
        assert orthant_probability(a, c) == pytest.approx(values[0], abs=TOL)


@pytest.mark.parametrize(
    ("a", "c", "match"),
    [
        (np.ones((4, 3)), np.ones(4), "k <= 3"),
        (np.ones((3, 3)), np.ones(2), "shapes"),
        (np.ones(3), np.ones(3), "shapes"),
        ([[1.0, np.nan], [0.0, 1.0]], [0.0, 0.0], "finite"),
        ([[1.0, 0.0], [0.0, 1.0]], [0.0, np.inf], "finite"),
    ],
)
def test_bad_input_is_refused(a, c, match):
    with pytest.raises(InputError, match=match):
        orthant_probability(a, c)


# --- the release's probability ----------------------------------------------------------------


def test_case_study_probability_against_two_exact_reductions():
    """Appendix G's layout with the case study's errors at the thesis's offsets (P ≈ 0.99989):
    Plackett's reduction, and inclusion–exclusion over the three failures (its triple term,
    all three contacts touched at once, is below 1e-60 here), both to 1e-12.

    scipy 1.17's Genz QMC, which this replaced, gives 0.9999024 here, 1.3e-5 too high: a
    Monte-Carlo of 4·10⁷ releases gives 1 − P = 1.1055e-4 ± 0.017e-4 (this module 1.1101e-4,
    scipy 0.976e-4); on the golden wafer-die run it was 4.6e-6 high (docs/validation.md).
    """
    from kcdesign.placement import clearance_jacobian, release_translation, signed_clearances

    pts, nrm, j = thesis_appendix_g_layout()
    p, n = planar_contacts(pts, nrm)
    kw = {"sigma_xy_m": 10e-6, "sigma_theta_rad": math.radians(0.007), "offset_m": 80e-6}
    kw["offset_rad"] = math.radians(0.3)
    got = linearised_success_probability(p, n, j, **kw)
    rigid = [k for k in range(4) if k != j]
    t0 = release_translation(kw["offset_m"], n[j])
    d0 = signed_clearances(p[rigid], n[rigid], t0, kw["offset_rad"])
    sigma = [kw["sigma_xy_m"], kw["sigma_xy_m"], kw["sigma_theta_rad"]]
    a = clearance_jacobian(p[rigid], n[rigid], t0, kw["offset_rad"]) * sigma
    h, r = _as_orthant(a, d0)
    assert got == pytest.approx(trivariate_by_plackett(h, r), abs=TOL)
    pairs = [bivariate_by_quadrature(-h[i], -h[k], r[i, k]) for i, k in ((0, 1), (0, 2), (1, 2))]
    assert min(pairs) < 1e-60
    assert got == pytest.approx(1.0 - float(np.sum(ndtr(-h))) + sum(pairs), abs=TOL)
    assert 1.0 - got == pytest.approx(1.1055e-4, abs=3 * 0.017e-4)  # the Monte-Carlo above


def test_linearised_probability_refuses_bad_sigmas_and_counts():
    pts, nrm, j = thesis_appendix_g_layout()
    p, n = planar_contacts(pts, nrm)
    kw = {"sigma_xy_m": 10e-6, "sigma_theta_rad": 1e-4, "offset_m": 20e-6, "offset_rad": 1e-3}
    with pytest.raises(InputError, match="sigma_theta_rad"):
        linearised_success_probability(p, n, j, **{**kw, "sigma_theta_rad": -1e-4})
    with pytest.raises(InputError, match="sigma_xy_m"):
        linearised_success_probability(p, n, j, **{**kw, "sigma_xy_m": math.nan})
    with pytest.raises(InputError, match="give 4"):
        linearised_success_probability(p[:3], n[:3], 0, **kw)


def test_the_probability_imports_no_scipy_stats():
    """scipy.stats costs 0.3–0.9 s and 15 MB at import; the release's probability needs none of
    it (a fresh interpreter: the placement package and one call)."""
    code = (
        "import sys, math; from kcdesign.placement import linearised_success_probability as f, "
        "planar_contacts, thesis_appendix_g_layout; pts, nrm, j = thesis_appendix_g_layout(); "
        "p, n = planar_contacts(pts, nrm); "
        "v = f(p, n, j, sigma_xy_m=1e-5, sigma_theta_rad=1e-4, offset_m=2e-5, offset_rad=1e-3); "
        "print(0.0 < v < 1.0, 'scipy.stats' in sys.modules)"
    )
    env = dict(os.environ, PYTHONPATH=str(ROOT / "src"))
    run = subprocess.run(
        [sys.executable, "-c", code], env=env, capture_output=True, text=True, timeout=60,
        check=False,
    )  # fmt: skip
    assert run.returncode == 0, run.stderr
    assert run.stdout.split() == ["True", "False"]


@pytest.mark.parametrize("sine", [1.25e-8, 1e-6, 1e-4])
def test_nearly_parallel_forms_keep_their_accuracy(sine):
    """Near |ρ| = 1 the product ρh rounded 1 − ρ ≈ s²/2 away: with s = 1.25e-8 the bivariate
    was off by 1.5e-9 and the trivariate below by 7e-10 (found in review). References: the
    exact 1-D reductions, integrated by QUADPACK with the steep region as break points."""
    rho = math.sqrt(1.0 - sine * sine)
    h = k = 0.1

    def conditional(x):  # P(X < h, Y < k) = ∫_{x<h} φ(x) Φ((k − ρx)/s) dx
        return math.exp(-0.5 * x * x) / math.sqrt(2 * math.pi) * ndtr((k - rho * x) / sine)

    edge = k / rho  # where Φ((k − ρx)/s) steps, over a width ~ s
    cuts = sorted({edge + d * sine for d in (-40, -5, 0, 5)} | {0.0})
    pieces = [-12.0, *[c for c in cuts if c < h], h]
    want = sum(integrate.quad(conditional, a, b, epsabs=1e-15, epsrel=1e-12, limit=200)[0]
               for a, b in itertools.pairwise(pieces))  # fmt: skip
    assert float(bivariate_normal_cdf(h, k, rho, sine=sine)) == pytest.approx(want, abs=1e-14)

    # two nearly parallel rows and a third: P = ∫_{z>−0.1} φ(z) Φ((cos ε z + c₂)/sin ε) Φ(0.75 z)
    eps = math.asin(sine)
    c2 = 0.1 + 1e-9
    a = [[1.0, 0.0, 0.0], [math.cos(eps), math.sin(eps), 0.0], [0.6, 0.0, 0.8]]

    def integrand(z):
        return (math.exp(-0.5 * z * z) / math.sqrt(2 * math.pi)
                * ndtr((math.cos(eps) * z + c2) / math.sin(eps)) * ndtr(0.75 * z))  # fmt: skip

    step = -c2 / math.cos(eps)
    cuts = sorted(c for c in {step + d * sine for d in (-40, -5, 0, 5, 40)} | {0.0} if c > -0.1)
    pieces = [-0.1, *cuts, 12.0]
    want = sum(integrate.quad(integrand, lo, hi, epsabs=1e-15, epsrel=1e-12, limit=200)[0]
               for lo, hi in itertools.pairwise(pieces))  # fmt: skip
    assert orthant_probability(a, [0.1, c2, 0.0]) == pytest.approx(want, abs=1e-13)

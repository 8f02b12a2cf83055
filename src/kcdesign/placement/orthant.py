"""Normal orthant probabilities of up to three linear constraints, deterministic and accurate.

The release of the part misses the three rigid side contacts when d₀ + J e > 0 with Gaussian
errors e: in whitened coordinates, P(A z + c > 0) for z ~ N(0, I_m) and a (k, m) matrix A,
k ≤ 3 (:func:`orthant_probability`). Three constraints are a trivariate normal orthant
probability. It is computed here without scipy.stats (0.3–0.9 s to import, and its Genz
quasi-Monte-Carlo is randomised): an exact reduction to one dimension, integrated by adaptive
Gauss–Legendre to ~1e-13.

Method
------
Each row is normalised, â_k = a_k/|a_k| and h_k = c_k/|a_k|, so the k-th constraint is
â_k · z > −h_k (a row with a_k = 0 is the certain event c_k > 0). A QR factorisation of the
rows, Âᵀ = Q R, gives the lower-triangular L = Rᵀ of Â = L Qᵀ and the standard normal
v = Qᵀ z: the constraints become

    v₁ > −h₁,   l₂₁ v₁ + b₂ · w > −h₂,   l₃₁ v₁ + b₃ · w > −h₃,   w = (v₂, v₃),

the Cholesky ordering of Genz [1]_. Given v₁ = u, the last two are a bivariate normal orthant
with correlation r = b̂₂ · b̂₃ (Owen's formula [2]_ through Owen's T [3]_, exact), so

    P = ∫_{−h₁}^{∞} φ(u) Φ₂((h₂ + l₂₁ u)/|b₂|, (h₃ + l₃₁ u)/|b₃|; r) du,

a smooth integrand between the points where an argument crosses zero or (r = ±1) the two
arguments meet; those are the integration's breakpoints. A residual b_k = 0 (the row is
parallel to the first) makes its factor an indicator in u, which moves a limit; rank-deficient
A (fewer error components than constraints: σ_θ = 0) gives r = ±1 exactly or b_k = 0 and needs
no special case beyond these. The row conditioned on is the one least correlated with the
others, which keeps |b₂|, |b₃| as large as they can be. The tail beyond |u| = 9 carries
2 Φ(−9) ≈ 2e-19 of the measure and is dropped.

References
----------
.. [1] A. Genz, "Numerical computation of multivariate normal probabilities", J. Comput. Graph.
   Stat. 1 (1992) 141–149 (the Cholesky ordering into nested conditional integrals; here the
   outer one is integrated by quadrature and the inner two exactly).
.. [2] D. B. Owen, "Tables for computing bivariate normal probabilities", Ann. Math. Statist. 27
   (1956) 1075–1090 (Φ₂ through T(h, a)).
.. [3] M. Patefield and D. Tandy, "Fast and accurate calculation of Owen's T function",
   J. Stat. Softw. 5(5) (2000) (the algorithm of ``scipy.special.owens_t``).
"""

from __future__ import annotations

import functools
import math

import numpy as np
from scipy.special import ndtr, owens_t

from kcdesign.errors import InputError

#: A normalised row's residual (or a correlation's sine) below this is taken as exactly zero: the
#: constraint's factor becomes a step (or Φ₂ its r = ±1 limit). The error of the step is at most
#: ∫|Φ(x/s) − 1[x > 0]| dx · max φ = 2 φ(0)² s ≈ 0.32 s, i.e. < 1e-12 here.
DEGENERATE_SINE = 3e-12

#: The outer integral stops at |u| = 9, where the dropped tails weigh 2 Φ(−9) ≈ 2.3e-19.
TAIL_U = 9.0

#: Absolute error the outer quadrature aims for (its local estimates are pessimistic).
QUADRATURE_TOL = 1e-13

#: Gauss–Legendre points per panel; the panel's estimate is checked against its two halves.
_GAUSS_POINTS = 16

#: Bisection levels before the quadrature gives up (a panel 2⁻⁶⁰ of the range is below round-off).
_MAX_LEVELS = 60

#: Panels still to split at which it gives up (a smooth panel set needs tens; each costs 32 points).
_MAX_PANELS = 4096

#: A panel whose halves agree to this fraction of their size is as good as round-off allows.
_ROUNDOFF = 64 * np.finfo(float).eps

#: The integrand's round-off per unit of its arguments' amplification: a few eps times φ(0)².
_NOISE = 8 * np.finfo(float).eps / (2.0 * math.pi)


@functools.cache
def _gauss_legendre() -> tuple[np.ndarray, np.ndarray]:
    nodes, weights = np.polynomial.legendre.leggauss(_GAUSS_POINTS)
    return nodes, weights


def bivariate_normal_cdf(h, k, rho, *, sine=None) -> np.ndarray:
    """Φ₂(h, k; ρ) = P(X < h, Y < k) of a standard bivariate normal with correlation ρ.

    Owen's formula [2]_: Φ₂ = ½Φ(h) + ½Φ(k) − T(h, a_h) − T(k, a_k) − β, with
    a_h = (k − ρh)/(h √(1−ρ²)), a_k = (h − ρk)/(k √(1−ρ²)) and β = ½ if hk < 0 or (hk = 0 and
    h + k < 0), else 0; at h = k = 0 it is Sheppard's ¼ + asin(ρ)/(2π). At ρ = ±1 (sine 0) the
    limits Φ(min(h, k)) and max(0, Φ(h) − Φ(−k)).

    Parameters
    ----------
    h, k : array_like
        Upper limits (broadcast together); ±inf allowed.
    rho : array_like
        Correlation in [−1, 1].
    sine : array_like, optional
        √(1 − ρ²), when the caller has it more accurately than from ρ (near ρ = ±1 the
        probability moves like the sine, so 1 − ρ² loses the digits that matter). Below
        :data:`DEGENERATE_SINE` the ρ = ±1 limit is used.

    Returns
    -------
    ndarray
        The probability, absolute error ~1e-15.

    Examples
    --------
    >>> round(float(bivariate_normal_cdf(0.0, 0.0, 0.5)), 15)  # 1/4 + asin(1/2)/(2π) = 1/3
    0.333333333333333
    >>> round(float(bivariate_normal_cdf(1.0, -0.5, 0.0)), 12)  # independent: Φ(1) Φ(−0.5)
    0.259586437172
    """
    h, k, rho = np.broadcast_arrays(*(np.asarray(x, dtype=float) for x in (h, k, rho)))
    s = np.sqrt(np.maximum(1.0 - rho * rho, 0.0)) if sine is None else np.abs(sine)
    s = np.broadcast_to(s, h.shape)
    out = np.empty(h.shape)
    flat = s <= DEGENERATE_SINE
    if flat.any():
        hf, kf = h[flat], k[flat]
        out[flat] = np.where(
            rho[flat] > 0.0,
            ndtr(np.minimum(hf, kf)),
            np.maximum(ndtr(hf) - ndtr(-kf), 0.0),
        )
    owen = ~flat
    if owen.any():
        out[owen] = _owen(h[owen], k[owen], rho[owen], s[owen])
    return out


def _owen(h, k, rho, s):
    """Owen's formula for 0 < s = √(1−ρ²) ≤ 1 (1-D arrays)."""
    centre = (h == 0.0) & (k == 0.0)
    # k − ρh as (k − σh) + σh(1 − |ρ|), σ = sign ρ, with 1 − |ρ| = s²/(1 + |ρ|): near |ρ| = 1
    # the plain product rounds 1 − |ρ| ≈ s²/2 away (s ~ 1e-8 cost 1e-9 in the probability)
    sign = np.where(rho < 0.0, -1.0, 1.0)
    gap = s * s / (1.0 + np.abs(rho))
    with np.errstate(divide="ignore", invalid="ignore"):
        k_rho_h = (k - sign * h) + sign * h * gap
        h_rho_k = (h - sign * k) + sign * k * gap
        a_h = np.where(h == 0.0, np.copysign(np.inf, k), k_rho_h / (h * s))
        a_k = np.where(k == 0.0, np.copysign(np.inf, h), h_rho_k / (k * s))
        hk = h * k  # nan for inf * 0: that limit is Φ(0)/… below with β = 0, which is right
    a_h = np.where(centre, 0.0, a_h)  # placeholders: the centre is Sheppard's, below
    a_k = np.where(centre, 0.0, a_k)
    # T(±inf, a) = 0 and Φ(±inf) are exact; an infinite limit with a finite other needs no care
    a_h = np.where(np.isfinite(h), a_h, 0.0)
    a_k = np.where(np.isfinite(k), a_k, 0.0)
    beta = np.where((hk < 0.0) | ((hk == 0.0) & (h + k < 0.0)), 0.5, 0.0)
    value = 0.5 * (ndtr(h) + ndtr(k)) - owens_t(h, a_h) - owens_t(k, a_k) - beta
    sheppard = 0.25 + np.arctan2(rho, s) / (2.0 * math.pi)
    return np.clip(np.where(centre, sheppard, value), 0.0, 1.0)


def orthant_probability(a, c) -> float:
    """P(A z + c > 0) for z ~ N(0, I_m): all of k ≤ 3 Gaussian linear forms positive.

    Parameters
    ----------
    a : (k, m) float
        The linear forms' coefficients on standard normal variables (k ≤ 3 rows; any m ≥ 0,
        rank-deficient allowed; a zero row makes its constraint the certain event c_k > 0).
    c : (k,) float
        Their means.

    Returns
    -------
    float
        The probability, absolute error ≲ 1e-12 (the module's method; exactly 0 or 1 when every
        row is zero).

    Raises
    ------
    InputError
        More than three rows, mismatched shapes or non-finite values.

    Examples
    --------
    Three independent constraints give the product of Φ; three exchangeable ones with
    correlation ½ at the mean, Sheppard's 1/8 + 3 asin(½)/(4π) = 1/4.

    >>> round(orthant_probability(np.eye(3), [0.0, 1.0, -1.0]), 12)
    0.066741882166
    >>> a = np.array([[1.0, 0.0, 0.0], [0.5, math.sqrt(0.75), 0.0], [0.5, math.sqrt(1 / 12),
    ...     math.sqrt(2 / 3)]])
    >>> round(orthant_probability(a, np.zeros(3)), 12)
    0.25
    """
    a = np.asarray(a, dtype=float)
    c = np.asarray(c, dtype=float)
    if a.ndim != 2 or c.shape != (a.shape[0],) or a.shape[0] > 3:
        raise InputError(
            f"orthant probability: need a (k, m) matrix with k <= 3 rows and k means, got "
            f"shapes {a.shape} and {c.shape}",
            parameter="a",
        )
    if not (np.isfinite(a).all() and np.isfinite(c).all()):
        raise InputError(
            "orthant probability: coefficients and means must be finite", parameter="a"
        )
    norm = np.linalg.norm(a, axis=1) if a.shape[1] else np.zeros(a.shape[0])
    certain = norm == 0.0
    if np.any(c[certain] <= 0.0):
        return 0.0
    rows = a[~certain] / norm[~certain, None]
    h = c[~certain] / norm[~certain]
    if len(h) == 0:
        return 1.0
    if len(h) == 1:
        return float(ndtr(h[0]))
    gram = rows @ rows.T
    np.fill_diagonal(gram, 0.0)
    first = int(np.argmin(np.abs(gram).max(axis=1)))
    order = [first] + [i for i in range(len(h)) if i != first]
    low = _lower_factor(rows[order])
    h = h[order]
    if len(h) == 2:
        rho, s = low[1, 0], (abs(low[1, 1]) if low.shape[1] > 1 else 0.0)
        return float(bivariate_normal_cdf(h[0], h[1], rho, sine=s)[()])
    return _trivariate(low, h)


def _lower_factor(rows: np.ndarray) -> np.ndarray:
    """L (k, r) lower triangular with a non-negative diagonal and L Lᵀ = rows rowsᵀ (by QR)."""
    _, r = np.linalg.qr(rows.T)  # rowsᵀ = Q R, so rows z = Rᵀ (Qᵀ z) and Qᵀ z ~ N(0, I_r)
    low = r.T.copy()
    diag = np.diagonal(low)
    low *= np.where(diag < 0.0, -1.0, 1.0)  # v_j → −v_j leaves N(0, I) unchanged
    return low


def _trivariate(low: np.ndarray, h: np.ndarray) -> float:
    """The one-dimensional integral of the module docstring (rows of ``low`` have unit norm)."""
    lead = low[1:, 0]  # l₂₁, l₃₁
    res = np.zeros((2, 2))
    width = min(low.shape[1] - 1, 2)
    res[:, :width] = low[1:, 1 : 1 + width]  # b₂, b₃ in the complement of the first row
    size = np.linalg.norm(res, axis=1)
    lo, hi = max(-h[0], -TAIL_U), TAIL_U  # v₁ > −h₁ (l₁₁ = 1)
    steps = size <= DEGENERATE_SINE
    for i in np.flatnonzero(steps):  # l u > −h: a bound on u (|l| = 1 when b = 0)
        if lead[i] > 0.0:
            lo = max(lo, -h[i + 1] / lead[i])
        elif lead[i] < 0.0:
            hi = min(hi, -h[i + 1] / lead[i])
        elif h[i + 1] <= 0.0:
            return 0.0
    if lo >= hi:
        return 0.0
    if steps.all():
        return float(ndtr(hi) - ndtr(lo))
    scale = np.where(steps, 1.0, size)
    if steps.any():  # one factor left: P = ∫ φ(u) Φ((h + l u)/|b|) du over [lo, hi]
        i = int(np.flatnonzero(~steps)[0])
        rho, sine = 1.0, 0.0  # Φ₂(x, x; 1) = Φ(x)
        slope = np.array([lead[i], lead[i]]) / scale[i]
        offset = np.array([h[i + 1], h[i + 1]]) / scale[i]
    else:
        rho = float(res[0] @ res[1] / (size[0] * size[1]))
        sine = abs(res[0, 0] * res[1, 1] - res[0, 1] * res[1, 0]) / (size[0] * size[1])
        slope, offset = lead / scale, h[1:] / scale
    # Where the integrand changes on a scale shorter than the range: an argument crossing zero
    # (a Φ step of width 1/|slope| in u), and the two arguments meeting (Φ₂'s kink x = ±y, rounded
    # off over a width ~ sine). A panel that straddles such a feature unseen by all its nodes
    # would pass the halving test with a wrong value (a boundary layer at a limit does exactly
    # that), so the panels are graded towards each feature: edges at u* ± w 2^j.
    features = [(-off / sl, 1.0 / abs(sl)) for sl, off in zip(slope, offset, strict=True) if sl]
    sign = 1.0 if rho > 0.0 else -1.0
    dslope = slope[0] - sign * slope[1]
    if dslope != 0.0:
        features.append(
            (-(offset[0] - sign * offset[1]) / dslope, max(sine, DEGENERATE_SINE) / abs(dslope))
        )
    edges = np.unique(np.clip([lo, hi, *_graded(features, hi - lo)], lo, hi))

    def integrand(u: np.ndarray) -> np.ndarray:
        x = offset[0] + slope[0] * u
        y = offset[1] + slope[1] * u
        return (
            np.exp(-0.5 * u * u)
            / math.sqrt(2.0 * math.pi)
            * bivariate_normal_cdf(x, y, rho, sine=sine)
        )

    # round-off of the integrand per unit u: an argument's error eps |slope| |u|, and near the kink
    # (x − y)'s divided by the sine; times the densities (≤ φ(0) each)
    gain = float(np.max(np.abs(slope))) * max(abs(lo), abs(hi))
    noise = _NOISE * (1.0 + gain / max(min(sine, 1.0), DEGENERATE_SINE))
    return float(np.clip(_integrate(integrand, edges, noise=noise), 0.0, 1.0))


def _graded(features, span: float) -> list[float]:
    """Points u* ± w 2^j (j ≥ 0, w 2^j < span) around each feature (u*, w)."""
    out = []
    for centre, width in features:
        if not (math.isfinite(centre) and width < span):
            continue
        steps = width * 2.0 ** np.arange(math.ceil(math.log2(span / width)))
        out.extend([centre, *(centre - steps), *(centre + steps)])
    return out


def _integrate(f, edges: np.ndarray, *, noise: float = 0.0) -> float:
    """∫ f over [edges[0], edges[-1]]: adaptive bisection of Gauss–Legendre panels (vectorised).

    Each panel's estimate is compared with the sum over its two halves; a panel is kept when
    they agree to its share of :data:`QUADRATURE_TOL` (the halves' sum is kept, and is far more
    accurate than the difference for an integrand that is smooth on the panel), or to what
    round-off allows: ``noise`` (the integrand's absolute round-off) times its width, or
    :data:`_ROUNDOFF` of its value. A steep step (a near-parallel pair of rows: |b| = 1e-6
    turns u's last bit into 1e-10 of Φ) cannot be resolved below that, and splitting it further
    only multiplies panels.
    """
    nodes, weights = _gauss_legendre()

    def rule(a: np.ndarray, b: np.ndarray) -> np.ndarray:
        half, mid = 0.5 * (b - a), 0.5 * (b + a)
        u = mid[:, None] + half[:, None] * nodes
        return half * (f(u.ravel()).reshape(u.shape) @ weights)

    a, b = edges[:-1], edges[1:]
    keep = b > a
    a, b = a[keep], b[keep]
    if len(a) == 0:
        return 0.0
    span = float(b[-1] - a[0])
    whole = rule(a, b)
    total = 0.0
    for _ in range(_MAX_LEVELS):
        m = 0.5 * (a + b)
        halves = rule(np.concatenate([a, m]), np.concatenate([m, b]))
        left, right = halves[: len(a)], halves[len(a) :]
        # its share of the tolerance, or round-off (a share of 1e-13 on a 1e-9 wide panel is
        # below what the integrand's own last bits allow: it would split forever)
        floor = _ROUNDOFF * (np.abs(left) + np.abs(right)) + noise * (b - a)
        done = np.abs(left + right - whole) <= np.maximum(QUADRATURE_TOL * (b - a) / span, floor)
        total += float(np.sum((left + right)[done]))
        if done.all():
            return total
        a, m, b = a[~done], m[~done], b[~done]
        a, b = np.concatenate([a, m]), np.concatenate([m, b])
        whole = np.concatenate([left[~done], right[~done]])
        if len(a) > _MAX_PANELS:
            break
    raise RuntimeError(  # pragma: no cover - a bounded integrand converges long before
        f"orthant probability: the quadrature did not converge ({len(a)} panels left to split "
        f"after {_MAX_LEVELS} bisections at most); please report the inputs"
    )

"""Placement Monte-Carlo: success probability, smallest release offsets, required strokes.

See :mod:`kcdesign.placement.clearance` for frames, the offset convention and the signed
clearance. Every quantity here is computed over one seeded set of robot errors (common random
numbers), so the probability is a deterministic step function of the offsets and a search over
them is exact for that sample.

Required stroke (SPEC §2): the relative motion between the release pose and the nested pose at a
contact, in its compliant direction, at the ``target_probability`` quantile over the placements
(≈ 3σ for 99.7 %). The part's material point at p moves from R p + t to p:

- side contact k: the component of p_k − (R p_k + t) along the surface tangent ẑ × n_k (the
  contact is dragged along the surface; conservatively from release, not from first touch);
- nesting contact j: also its travel along f_j (the actuator's stroke after touching);
- bottom support at s (it moves with the part, no slip): |Rᵀ(s − t) − s| in the plane.

The thesis's reading, δ_m + 8 mm · sin θ_m, is reported beside it.
"""

from __future__ import annotations

import dataclasses
import math
import threading
from collections import OrderedDict
from dataclasses import dataclass
from typing import Any

import numpy as np
from numpy.typing import ArrayLike

from kcdesign.defaults import (
    PLACEMENT_SIGMA_THETA_RAD,
    PLACEMENT_SIGMA_XY_M,
    RELEASE_OFFSET_M,
    RELEASE_OFFSET_RAD,
)
from kcdesign.errors import InputError, require_finite, require_seed
from kcdesign.placement.clearance import (
    THESIS_STROKE_LEVER_M,
    linearised_success_probability,
    planar_contacts,
    release_translation,
    signed_clearances,
)

#: Default number of Monte-Carlo placements (the thesis used 10⁴; 10⁵ puts the standard error
#: of a 99.7 % probability at 0.017 %).
DEFAULT_SAMPLES = 100_000

#: The largest release shift :func:`analyse_placement` will propose, as a fraction of the largest
#: contact radius |p| (1.2 mm for the 18 mm die).
MAX_OFFSET_FRACTION = 0.1

#: Grid of the 2-D offset search: this many rotation offsets over ±θ_lim, then a refinement.
SEARCH_ANGLES = 41
REFINE_ANGLES = 21
#: The search runs on the first this-many placements (common random numbers); the chosen θ_m is
#: then evaluated on the full sample (its δ_m and stroke are exact for the full sample).
SEARCH_SAMPLES = 25_000
#: The full-sample passes run over blocks of this many placements: each value is a placement's
#: own, so a block's numbers are the whole sample's, and the (k, block) temporaries are the
#: search's size instead of ten (k, N) arrays at once.
BLOCK_SAMPLES = SEARCH_SAMPLES


@dataclass(frozen=True)
class PlacementOptions:
    """Settings of :func:`analyse_placement`, SI (the keywords it takes).

    Attributes
    ----------
    sigma_xy_m : float
        Robot translation error, standard deviation per axis, m (thesis 10 µm).
    sigma_theta_rad : float
        Robot rotation error about z, rad (thesis 0.007°).
    offset_m : float
        Release offset δ_m ≥ 0 along the nesting contact's outward normal, m (thesis 80 µm).
    offset_rad : float
        Release rotation offset θ_m about the CoM, rad, counter-clockwise (thesis 0.3°).
    target_probability : float
        Required probability of a release that touches no rigid contact (default 0.997).
    seed : int
        Seed of the placement errors.
    samples : int
        Monte-Carlo placements (default 100 000).
    search : bool
        Also run the 2-D offset search (a grid over θ_m with the exact smallest δ_m at each,
        minimising the largest required stroke; then a finer grid around the best).
    """

    sigma_xy_m: float = PLACEMENT_SIGMA_XY_M
    sigma_theta_rad: float = PLACEMENT_SIGMA_THETA_RAD
    offset_m: float = RELEASE_OFFSET_M
    offset_rad: float = RELEASE_OFFSET_RAD
    target_probability: float = 0.997
    seed: int = 1
    samples: int = DEFAULT_SAMPLES
    search: bool = True

    def checked(self) -> PlacementOptions:
        """The same settings as plain floats, validated.

        Raises
        ------
        InputError
            Negative σ or offset, target outside (0, 1), fewer than 1000 samples, a bad seed.
        """
        sxy = require_finite(self.sigma_xy_m, "sigma_xy (m)", nonnegative=True)
        sth = require_finite(self.sigma_theta_rad, "sigma_theta (rad)", nonnegative=True)
        dm = require_finite(self.offset_m, "release offset (m)", nonnegative=True)
        tm = require_finite(self.offset_rad, "release rotation offset (rad)")
        target = require_finite(self.target_probability, "target probability")
        if not 0.0 < target < 1.0:
            raise InputError(
                f"target probability must lie in (0, 1), got {self.target_probability}"
            )
        samples = self.samples
        if isinstance(samples, bool) or not isinstance(samples, int) or samples < 1000:
            raise InputError(f"samples must be an integer of at least 1000, got {samples!r}")
        seed = require_seed(self.seed, allow_none=False)
        return PlacementOptions(sxy, sth, dm, tm, target, seed, samples, self.search)


@dataclass(frozen=True)
class _Layout:
    """The planar side contacts (k, 2), the nesting index and the bottom supports (3, 2)|None."""

    p: np.ndarray
    n: np.ndarray
    nest: int
    bottom: np.ndarray | None

    @property
    def rigid(self) -> np.ndarray:
        return np.array([k for k in range(len(self.p)) if k != self.nest])

    def key(self) -> tuple:
        """Hashable identity of the layout (for the search's memo)."""
        bottom = None if self.bottom is None else self.bottom.tobytes()
        return (self.p.tobytes(), self.n.tobytes(), self.nest, bottom)


@dataclass(frozen=True)
class _Errors:
    ex: np.ndarray
    ey: np.ndarray
    eth: np.ndarray

    @property
    def xy(self) -> np.ndarray:
        return np.column_stack([self.ex, self.ey])

    def head(self, count: int) -> _Errors:
        """The first ``count`` placements (the search's common random numbers)."""
        return _Errors(self.ex[:count], self.ey[:count], self.eth[:count])

    def blocks(self):
        """(start, stop, errors) of consecutive blocks of BLOCK_SAMPLES placements."""
        count = self.ex.size
        for start in range(0, count, BLOCK_SAMPLES):
            stop = min(start + BLOCK_SAMPLES, count)
            yield (
                start,
                stop,
                _Errors(self.ex[start:stop], self.ey[start:stop], self.eth[start:stop]),
            )

    def rotation(self, offset_rad: float) -> tuple[np.ndarray, np.ndarray]:
        """cos and sin of θ_m + e_θ per placement, (N,) each."""
        th = offset_rad + self.eth
        return np.cos(th), np.sin(th)

    def translation(self, offset_m: float, nesting_normal: np.ndarray):
        """x and y (N,) of the release translation t = δ_m n_j + e (``release_translation``)."""
        return offset_m * nesting_normal[0] + self.ex, offset_m * nesting_normal[1] + self.ey


def _sample_errors(samples: int, sigma_xy_m: float, sigma_theta_rad: float, seed: int) -> _Errors:
    rng = np.random.default_rng(seed)
    e = rng.standard_normal((3, samples))
    return _Errors(e[0] * sigma_xy_m, e[1] * sigma_xy_m, e[2] * sigma_theta_rad)


# The per-placement arrays below are (k, N): a row per contact, contiguous over the placements
# (numpy's inner loops and the quantiles run along the rows). Each value is computed with the
# operations of kcdesign.placement.clearance in the same order, so it is bit for bit the same.


def _rotated(v: np.ndarray, c: np.ndarray, s: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """x and y of (k, 2) vectors rotated per placement, each (k, N) (``clearance._rotate``:
    c vx − s vy and s vx + c vy, in place after the first product)."""
    vx, vy = v[:, :1], v[:, 1:2]
    rx = c * vx
    rx -= s * vy
    ry = s * vx
    ry += c * vy
    return rx, ry


def _rotated_points(lay: _Layout, rotation, rotated_points=None):
    """The contact points rotated per placement, x and y (k, N): ``rotated_points`` when given
    (the caller rotated them once for several uses), else computed."""
    if rotated_points is not None:
        return rotated_points
    return _rotated(lay.p, *rotation)


def _strokes(
    lay: _Layout, errors: _Errors, offset_m, offset_rad, *, rotation=None, rotated_points=None
):
    """Per-placement strokes: side tangential (k, N), nesting travel (N,), bottom (3, N)|None.

    p − R p − t is a part point's motion from release to nest. ``rotation`` (cos, sin) and
    ``rotated_points`` (:func:`_rotated_points`) may be passed when already computed.
    """
    c, s = rotation if rotation is not None else errors.rotation(offset_rad)
    n, nest = lay.n, lay.nest
    tx, ty = errors.translation(offset_m, n[nest])
    rx, ry = _rotated_points(lay, (c, s), rotated_points)
    # In place, the operations of dx = p_x − rx − t_x, side = |dx (−n_y) + dy n_x| and
    # bot = √(bx² + by²) in their order (one (k, N) temporary at a time, not one per step).
    dx = np.subtract(lay.p[:, :1], rx)
    dx -= tx
    dy = np.subtract(lay.p[:, 1:2], ry)
    dy -= ty
    travel = -(dx[nest] * n[nest, 0] + dy[nest] * n[nest, 1])
    side = np.multiply(dx, -n[:, 1:2], out=dx)
    side += np.multiply(dy, n[:, :1], out=dy)
    np.abs(side, out=side)  # along the tangent ẑ × n
    del dy
    bot = None
    if lay.bottom is not None:
        sx, sy = lay.bottom[:, :1], lay.bottom[:, 1:2]
        qx, qy = sx - tx, sy - ty  # s − t
        # Rᵀ(s − t): rotate by −θ; by = −s qx + c qy − sy, as c qy − s qx (the same sum)
        bx = c * qx
        bx += s * qy
        bx -= sx
        by = c * qy
        by -= np.multiply(s, qx, out=qx)
        by -= sy
        bx *= bx
        by *= by
        bx += by
        bot = np.sqrt(bx, out=bx)
    return side, travel, bot


def _quantile(x: np.ndarray, q: float, *, method: str = "higher"):
    """Quantile over the placements (the last axis of the (k, N) arrays); "higher"/"lower" pick
    a sample on the conservative side (no interpolation).

    The value of ``np.quantile(x, q, axis=-1, method=method)`` (its order statistic
    ⌈(N − 1) q⌉ or ⌊(N − 1) q⌋; the placements hold no NaN), found by one partition along the
    rows instead of np.quantile's partition of the transposed array at two ranks (the rank and
    the last, for NaNs).
    """
    count = x.shape[-1]
    rank = (count - 1) * q
    kth = math.ceil(rank) if method == "higher" else math.floor(rank)
    # a copy: the rank's view would keep the whole partitioned (k, N) array alive
    return np.partition(x, kth, axis=-1)[..., kth].copy()


def _largest_stroke(side: np.ndarray, bot: np.ndarray | None, q: float) -> float:
    """The largest suspended contact's stroke at quantile ``q`` (sides and bottom), m."""
    s = float(np.max(_quantile(side, q)))
    return s if bot is None else max(s, float(np.max(_quantile(bot, q))))


def _opening_intervals(lay: _Layout, errors: _Errors, rotation, rotated_points=None):
    """Each placement's interval (lo, hi) of δ_m on which no rigid contact is touched.

    d_k = a_k − δ b_k is linear in δ: a_k the clearance with δ = 0 and b_k = (R n_k) · n_j.
    Returns the ends (lo, hi) of the placements whose interval is not empty, in sample order.
    """
    c, s = rotation
    rigid = lay.rigid
    p, n, nj = lay.p[rigid], lay.n[rigid], lay.n[lay.nest]
    rnx, rny = _rotated(n, c, s)
    rpx, rpy = (r[rigid] for r in _rotated_points(lay, rotation, rotated_points))
    # a = rnx (p_x − rpx − e_x) + rny (p_y − rpy − e_y), b = rnx n_jx + rny n_jy: the same
    # operations in place (the products commute exactly), without a temporary per step
    a = np.subtract(p[:, :1], rpx, out=rpx)
    a -= errors.ex
    a *= rnx
    ay = np.subtract(p[:, 1:2], rpy, out=rpy)
    ay -= errors.ey
    ay *= rny
    a += ay
    b = np.multiply(rnx, nj[0], out=rnx)
    b += np.multiply(rny, nj[1], out=rny)
    tiny = 1e-12
    with np.errstate(divide="ignore", invalid="ignore"):
        ratio = a / b
    lo = np.max(ratio, axis=0, where=b < -tiny, initial=-np.inf)
    hi = np.min(ratio, axis=0, where=b > tiny, initial=np.inf)
    blocked = np.any((np.abs(b) <= tiny) & (a <= 0.0), axis=0)
    ok = (lo < hi) & ~blocked
    return lo[ok], hi[ok]


def _min_offset(
    lay: _Layout,
    errors: _Errors,
    offset_rad: float,
    need: int,
    *,
    margin: bool = False,
    rotation=None,
    rotated_points=None,
) -> float | None:
    """Smallest δ_m ≥ 0 at which ``need`` placements touch no rigid contact, m (or None).

    The infimum, or with ``margin`` an offset that a run can adopt: halfway to the next event
    (same count, every clearance strictly positive). Each placement succeeds on an interval
    (lo, hi) of δ (:func:`_opening_intervals`); the count of successes only rises at a ``lo``,
    so the answer is the smallest such event reaching ``need``.
    """
    return _smallest_offsets(
        lay,
        errors,
        offset_rad,
        need,
        rotation=rotation,
        rotated_points=rotated_points,
        margin=margin,
    )[1 if margin else 0]


def _smallest_offsets(
    lay: _Layout,
    errors: _Errors,
    offset_rad: float,
    need: int,
    *,
    rotation=None,
    rotated_points=None,
    margin: bool = True,
    intervals=None,
) -> tuple[float | None, float | None]:
    """(infimum, adoptable offset) of :func:`_min_offset` from one set of opening intervals
    (the adoptable one None unless ``margin``): ``intervals`` (lo, hi) when the caller has
    them, else computed (on ``rotation`` when given, else block by block)."""
    if intervals is not None:
        lo, hi = intervals
    elif rotation is not None:
        lo, hi = _opening_intervals(lay, errors, rotation, rotated_points)
    else:
        lo, hi = _blockwise_intervals(lay, errors, offset_rad)
    if lo.size < need:
        return None, None
    # Offsets beyond a tenth of the part's radius are no placement margin, and the tangent-plane
    # clearance would be trusted far outside its range (a nearly parallel face "cleared" by a
    # shift of centimetres): treat them as unreachable.
    max_offset = MAX_OFFSET_FRACTION * float(np.max(np.linalg.norm(lay.p, axis=1)))
    delta = _first_offset_reaching(lo, hi, need, max_offset)
    if delta is None:
        return None, None
    # At the event itself the placement that opens there has clearance exactly 0, which the
    # Monte-Carlo counts as a touch (it needs d > 0): an adopted offset steps halfway to the
    # next event, where the count is the same and every clearance has a margin.
    if not margin:
        return delta, None
    later = np.concatenate([lo[lo > delta], hi[hi > delta]])
    step = float(later.min()) if later.size else max(2.0 * delta, 1e-9)
    return delta, min(0.5 * (delta + step), max(max_offset, delta))


def _blockwise_intervals(lay: _Layout, errors: _Errors, offset_rad: float):
    """:func:`_opening_intervals` at θ_m over the whole sample, block by block."""
    parts = [_opening_intervals(lay, e, e.rotation(offset_rad)) for _, _, e in errors.blocks()]
    if len(parts) == 1:
        return parts[0]
    return np.concatenate([p[0] for p in parts]), np.concatenate([p[1] for p in parts])


def _blockwise_strokes(lay: _Layout, errors: _Errors, offset_m: float, offset_rad: float):
    """:func:`_strokes` over the whole sample, block by block (the same (k, N) arrays)."""
    count, k = errors.ex.size, len(lay.p)
    side, travel = np.empty((k, count)), np.empty(count)
    bot = None if lay.bottom is None else np.empty((len(lay.bottom), count))
    for start, stop, e in errors.blocks():
        s_, t_, b_ = _strokes(lay, e, offset_m, offset_rad)
        side[:, start:stop], travel[start:stop] = s_, t_
        if bot is not None:
            bot[:, start:stop] = b_
    return side, travel, bot


def _first_offset_reaching(lo: np.ndarray, hi: np.ndarray, need: int, max_offset: float):
    """The smallest candidate δ (0, or an opening ``lo`` in (0, max_offset]) at which at least
    ``need`` of the intervals (lo, hi] hold it: #(lo ≤ δ) − #(hi ≤ δ) ≥ need; None if none.

    No δ below the need-th smallest ``lo`` can reach the count, so only the candidates from it
    up are sorted and counted (about 1 − target of them), and only the ``hi`` up to the largest
    candidate: the same δ as counting over the fully sorted ends, at a partition's cost.
    """
    floor = np.partition(lo, need - 1)[need - 1]
    upper = lo[lo >= floor]
    upper.sort()
    below = lo.size - upper.size  # every one of them ≤ any candidate
    cand = upper[(upper > 0.0) & (upper <= max_offset)]
    if floor <= 0.0:
        cand = np.concatenate([[0.0], cand])
    if cand.size == 0:
        return None
    closing = hi[hi <= cand[-1]]
    closing.sort()
    count = (
        below
        + np.searchsorted(upper, cand, side="right")
        - np.searchsorted(closing, cand, side="right")
    )
    hit = np.nonzero(count >= need)[0]
    return None if hit.size == 0 else float(cand[hit[0]])


@dataclass(frozen=True)
class PlacementResult:
    """Result of :func:`analyse_placement`.

    Attributes
    ----------
    side_points_m : (4, 3) float, m
        Side contacts in the part frame (origin at the CoM).
    side_normals : (4, 3) float
        Outward unit normals at the side contacts.
    nesting_index : int
        Index of the nesting contact (the other three are rigid).
    bottom_points_m : (3, 3) float or None, m
        Bottom supports.
    sigma_xy_m, sigma_theta_rad : float
        Robot error per axis (m) and about z (rad).
    offset_m, offset_rad : float
        Release offsets δ_m (along the nesting contact's outward normal) and θ_m.
    target_probability : float
        Required probability that release touches no rigid side contact.
    samples, seed : int
        Monte-Carlo placements and their seed.
    nominal_clearance_m : (4,) float, m
        Signed clearances at the offset pose without error (negative: collision; for the
        nesting contact, how far it must be retracted when negative).
    clearance_quantile_m : (4,) float, m
        The (1 − target) quantile of each clearance over the placements.
    collision_probability : (4,) float
        P(d_k ≤ 0) per contact (NaN for the nesting contact, which is retracted at release).
    success_probability : float
        Monte-Carlo fraction of placements that touch no rigid contact.
    success_probability_stderr : float
        Its binomial standard error.
    success_probability_linear : float
        Closed-form (linearised Gaussian) estimate of the same probability.
    min_offset_m : float or None, m
        Smallest δ_m ≥ 0 that reaches the target at θ_m = ``offset_rad`` (None: unreachable
        with δ_m up to a tenth of the largest contact radius).
    best_offset_m, best_offset_rad, best_stroke_m : float or None
        The 2-D search: the (δ_m, θ_m) that reach the target with the smallest required stroke.
    side_stroke_m : (4,) float, m
        Required stroke of each side contact along the surface (target quantile).
    nesting_travel_m : float, m
        The nesting contact's travel along its force after touching (target quantile).
    bottom_stroke_m : (3,) float or None, m
        Required in-plane stroke of each bottom support.
    clearance_samples_m : (n, 4) float, m
        A subsample of clearances (for plots; not in ``to_dict``).
    """

    side_points_m: np.ndarray
    side_normals: np.ndarray
    nesting_index: int
    bottom_points_m: np.ndarray | None
    sigma_xy_m: float
    sigma_theta_rad: float
    offset_m: float
    offset_rad: float
    target_probability: float
    samples: int
    seed: int
    nominal_clearance_m: np.ndarray
    clearance_quantile_m: np.ndarray
    collision_probability: np.ndarray
    success_probability: float
    success_probability_stderr: float
    success_probability_linear: float
    min_offset_m: float | None
    best_offset_m: float | None
    best_offset_rad: float | None
    best_stroke_m: float | None
    side_stroke_m: np.ndarray
    nesting_travel_m: float
    bottom_stroke_m: np.ndarray | None
    clearance_samples_m: np.ndarray

    @property
    def rigid_indices(self) -> tuple[int, ...]:
        """Indices of the three rigid side contacts."""
        return tuple(k for k in range(len(self.side_points_m)) if k != self.nesting_index)

    @property
    def meets_target(self) -> bool:
        """True when the Monte-Carlo success probability reaches the target."""
        return self.success_probability >= self.target_probability

    @property
    def required_side_stroke_m(self) -> float:
        """Largest side-contact stroke along the surface, m."""
        return float(np.max(self.side_stroke_m))

    @property
    def required_bottom_stroke_m(self) -> float:
        """Largest bottom-support stroke, m (the side value when no supports were given)."""
        if self.bottom_stroke_m is None:
            return self.required_side_stroke_m
        return float(np.max(self.bottom_stroke_m))

    @property
    def required_stroke_m(self) -> float:
        """Largest stroke of any suspended contact (bottom supports and sides), m."""
        return max(self.required_side_stroke_m, self.required_bottom_stroke_m)

    @property
    def thesis_stroke_m(self) -> float:
        """The thesis's reading δ_m + 8 mm · sin θ_m, m (SPEC §2; it quotes 120 and 80 µm)."""
        return self.offset_m + THESIS_STROKE_LEVER_M * math.sin(abs(self.offset_rad))

    def to_dict(self) -> dict[str, Any]:
        """JSON-ready summary in µm, degrees and mm (result.json's ``placement``)."""

        def um(x):
            return None if x is None else _plain(np.asarray(x) * 1e6)

        return {
            "sigma_xy_um": self.sigma_xy_m * 1e6,
            "sigma_theta_deg": math.degrees(self.sigma_theta_rad),
            "offset_um": self.offset_m * 1e6,
            "offset_deg": math.degrees(self.offset_rad),
            "target_probability": self.target_probability,
            "samples": self.samples,
            "seed": self.seed,
            "nesting_index": self.nesting_index,
            "side_points_mm": _plain(self.side_points_m * 1e3),
            "nominal_clearance_um": um(self.nominal_clearance_m),
            "clearance_quantile_um": um(self.clearance_quantile_m),
            "collision_probability": _plain(self.collision_probability),
            "success_probability": self.success_probability,
            "success_probability_stderr": self.success_probability_stderr,
            "success_probability_linear": self.success_probability_linear,
            "meets_target": self.meets_target,
            "min_offset_um": um(self.min_offset_m),
            "best_offset_um": um(self.best_offset_m),
            "best_offset_deg": None
            if self.best_offset_rad is None
            else math.degrees(self.best_offset_rad),
            "best_stroke_um": um(self.best_stroke_m),
            "side_stroke_um": um(self.side_stroke_m),
            "nesting_travel_um": self.nesting_travel_m * 1e6,
            "bottom_stroke_um": um(self.bottom_stroke_m),
            "required_side_stroke_um": self.required_side_stroke_m * 1e6,
            "required_bottom_stroke_um": self.required_bottom_stroke_m * 1e6,
            "required_stroke_um": self.required_stroke_m * 1e6,
            "thesis_stroke_um": self.thesis_stroke_m * 1e6,
        }

    def plot(self, ax=None):
        """Histograms of the rigid contacts' signed clearances at release; returns the Axes."""
        import matplotlib.pyplot as plt

        if ax is None:
            _, ax = plt.subplots(figsize=(6.4, 3.8))
        for k in self.rigid_indices:
            d_um = self.clearance_samples_m[:, k] * 1e6
            ax.hist(d_um, bins=80, histtype="step", lw=1.4, label=f"contact {k}")
        ax.axvline(0.0, color="k", lw=1.5)
        ax.set_xlabel("signed clearance at release [um] (negative: collision)")
        ax.set_ylabel("placements")
        ax.set_title(
            f"offset {self.offset_m * 1e6:.4g} um, {math.degrees(self.offset_rad):.3g} deg: "
            f"P(no touch) = {self.success_probability:.4%}",
            fontsize=9,
        )
        ax.legend(fontsize=8)
        return ax


def _plain(x: np.ndarray) -> Any:
    """A numpy array or scalar as plain Python floats/lists (NaN stays NaN; to_json nulls it)."""
    return np.asarray(x, dtype=float).tolist()


def _validate(side_points_m, side_normals, nesting_index, bottom_points_m) -> _Layout:
    p, n = planar_contacts(side_points_m, side_normals)
    if p.shape[0] != 4:
        raise InputError(f"side contacts: give 4 points, got {p.shape[0]}")
    if isinstance(nesting_index, bool) or not isinstance(nesting_index, int | np.integer):
        raise InputError(f"nesting index must be an integer 0..3, got {nesting_index!r}")
    if not 0 <= int(nesting_index) < 4:
        raise InputError(f"nesting index must be 0..3, got {nesting_index}")
    bottom = None
    if bottom_points_m is not None:
        b = np.asarray(bottom_points_m, dtype=float)
        if b.ndim != 2 or b.shape[0] != 3 or b.shape[1] not in (2, 3) or not np.isfinite(b).all():
            raise InputError(f"bottom supports: give a finite (3, 3) array, got shape {b.shape}")
        bottom = b[:, :2].copy()
    return _Layout(p, n, int(nesting_index), bottom)


def _search_limit(lay: _Layout, opts: PlacementOptions) -> float:
    """Half-width of the θ_m grid, rad: twice the spec's θ_m, or 8σ of the rigid contacts'
    rotation from the robot's errors (over the shortest lever, at least 5 % of the size)."""
    p, n, rigid = lay.p, lay.n, lay.rigid
    levers = np.abs(p[rigid, 0] * n[rigid, 1] - p[rigid, 1] * n[rigid, 0])
    scale = float(np.max(np.linalg.norm(p, axis=1)))
    lever = max(float(np.min(levers)), 0.05 * scale)
    return max(
        2.0 * abs(opts.offset_rad), 8.0 * opts.sigma_xy_m / lever + 8.0 * opts.sigma_theta_rad
    )


def _search(lay: _Layout, errors: _Errors, need: int, q: float, theta_lim: float, known=None):
    """Grid search over θ_m (with the smallest δ_m at each) for the smallest required stroke.

    ``known`` (a dict, θ_m → (stroke, δ_m)) holds the θ_m already evaluated on these errors,
    need and q: a refinement or widened grid point that falls on one bit for bit is not
    evaluated again (its stroke is a pure function of θ_m).
    """
    known = {} if known is None else known

    def stroke_at(theta):
        theta = float(theta)
        if theta not in known:
            known[theta] = _stroke_at(theta)
        return known[theta]

    def _stroke_at(theta):
        rotation = errors.rotation(theta)
        rp = _rotated(lay.p, *rotation)  # once, for the intervals and the strokes
        delta = _min_offset(lay, errors, theta, need, rotation=rotation, rotated_points=rp)
        if delta is None:
            return math.inf, None
        side, _, bot = _strokes(lay, errors, delta, theta, rotation=rotation, rotated_points=rp)
        return _largest_stroke(side, bot, q), delta

    best = (math.inf, None, None)
    grid = np.linspace(-theta_lim, theta_lim, SEARCH_ANGLES)
    for theta in grid:
        s, delta = stroke_at(theta)
        if s < best[0]:
            best = (s, delta, float(theta))
    if best[2] is None:
        return None
    step = grid[1] - grid[0]
    for theta in np.linspace(best[2] - step, best[2] + step, REFINE_ANGLES):
        s, delta = stroke_at(theta)
        if s < best[0]:
            best = (s, delta, float(theta))
    return best[2]


#: Answers of the offset search by layout, sample and grid: a design run analyses one layout
#: again with the offsets it adopted, and when the grid is the same so is the answer (a pure
#: function of the key), so the second search is not run. Each entry holds the search's θ_m and
#: what the full sample gave for it (:class:`_Best`): a handful of entries, a few floats each.
_SEARCH_MEMO: OrderedDict[tuple, _Best] = OrderedDict()
_SEARCH_MEMO_SIZE = 16
_SEARCH_MEMO_LOCK = threading.Lock()


@dataclass(frozen=True)
class _Best:
    """The smallest-stroke offsets on the full sample (Nones: none found).

    ``min_offset_m`` is the infimum δ_m at ``offset_rad`` (the adoptable ``offset_m`` steps off
    it): a run that adopts these offsets asks for exactly that value again.
    """

    offset_m: float | None = None
    offset_rad: float | None = None
    stroke_m: float | None = None
    min_offset_m: float | None = None


def _widening_search(lay: _Layout, errors: _Errors, need: int, q: float, theta_lim: float):
    """:func:`_search` over ±θ_lim, widened ×4 while it finds no θ_m, up to the rotation that
    moves a contact as far as the largest shift (MAX_OFFSET_FRACTION of |p|): a layout whose
    release cone is narrow needs θ_m/δ_m near the cone's axis, which can lie outside ±8σ."""
    known: dict[float, tuple] = {}  # θ_m → (stroke, δ_m), shared by the widened grids
    theta = _search(lay, errors, need, q, theta_lim, known)
    while theta is None and theta_lim < MAX_OFFSET_FRACTION:
        theta_lim = min(4.0 * theta_lim, MAX_OFFSET_FRACTION)
        theta = _search(lay, errors, need, q, theta_lim, known)
    return theta


def _search_key(lay: _Layout, opts: PlacementOptions) -> tuple:
    """What the search's answer depends on: the layout, the sample, the target and the grid."""
    need = math.ceil(opts.target_probability * min(SEARCH_SAMPLES, opts.samples))
    sample = (opts.samples, opts.sigma_xy_m, opts.sigma_theta_rad, opts.seed)
    return (lay.key(), sample, need, opts.target_probability, _search_limit(lay, opts))


def _best_offsets(lay: _Layout, errors: _Errors, opts: PlacementOptions, need: int) -> _Best:
    """The smallest-stroke offsets on the full sample (memoised by :func:`_search_key`).

    θ_m is searched on the first SEARCH_SAMPLES placements; its δ_m and stroke are exact for
    the full sample.
    """
    if not opts.search:
        return _Best()
    known = _remembered_best(lay, opts)
    if known is not None:
        return known
    key = _search_key(lay, opts)
    best = _search_best(lay, errors, opts, need, key[2])
    with _SEARCH_MEMO_LOCK:
        _SEARCH_MEMO[key] = best
        while len(_SEARCH_MEMO) > _SEARCH_MEMO_SIZE:
            _SEARCH_MEMO.popitem(last=False)
    return best


def _remembered_best(lay: _Layout, opts: PlacementOptions) -> _Best | None:
    """The memo's :func:`_best_offsets` for this layout and these settings, or None."""
    if not opts.search:
        return None
    key = _search_key(lay, opts)
    with _SEARCH_MEMO_LOCK:  # a study may run variants in threads
        return _SEARCH_MEMO.get(key)


def _search_best(
    lay: _Layout, errors: _Errors, opts: PlacementOptions, need: int, sub_need: int
) -> _Best:
    """:func:`_best_offsets` without the memo."""
    sub = errors.head(SEARCH_SAMPLES)
    q = opts.target_probability
    theta = _widening_search(lay, sub, sub_need, q, _search_limit(lay, opts))
    if theta is None:
        return _Best()
    infimum, delta = _smallest_offsets(lay, errors, theta, need)
    if delta is None:
        # θ_m of the subsample's smallest stroke can sit on the edge of what releases (a narrow
        # release cone): search again on the full sample, which the adopted offsets must pass
        theta = _widening_search(lay, errors, need, q, _search_limit(lay, opts))
        if theta is None:
            return _Best()
        infimum, delta = _smallest_offsets(lay, errors, theta, need)
    if delta is None:
        return _Best()
    side, _, bot = _blockwise_strokes(lay, errors, delta, theta)
    return _Best(delta, theta, _largest_stroke(side, bot, q), infimum)


def _linear_probability(lay: _Layout, opts: PlacementOptions, nominal: np.ndarray) -> float:
    """The closed-form probability (exactly 0 or 1 without errors)."""
    if opts.sigma_xy_m == 0.0 and opts.sigma_theta_rad == 0.0:
        return float(np.all(nominal[lay.rigid] > 0.0))
    return linearised_success_probability(
        lay.p,
        lay.n,
        lay.nest,
        sigma_xy_m=opts.sigma_xy_m,
        sigma_theta_rad=opts.sigma_theta_rad,
        offset_m=opts.offset_m,
        offset_rad=opts.offset_rad,
    )


def _release_statistics(
    lay: _Layout, errors: _Errors, opts: PlacementOptions, *, intervals: bool
) -> tuple[dict[str, Any], tuple[np.ndarray, np.ndarray] | None]:
    """The PlacementResult fields of the spec's offsets: clearances, probabilities, strokes;
    and, with ``intervals``, the opening intervals at θ_m (for its smallest δ_m).

    One pass block by block (:data:`BLOCK_SAMPLES`): each block's rotation and rotated points
    serve its clearances, strokes and intervals.
    """
    target, samples, dm, tm = opts.target_probability, opts.samples, opts.offset_m, opts.offset_rad
    k = len(lay.p)
    d, side, travel = np.empty((k, samples)), np.empty((k, samples)), np.empty(samples)
    bot = None if lay.bottom is None else np.empty((len(lay.bottom), samples))
    lo, hi = [], []
    for start, stop, e in errors.blocks():
        rotation = e.rotation(tm)
        rp = _rotated(lay.p, *rotation)
        d[:, start:stop] = _sample_clearances(lay, e, dm, rotation, rp)
        s_, t_, b_ = _strokes(lay, e, dm, tm, rotation=rotation, rotated_points=rp)
        side[:, start:stop], travel[start:stop] = s_, t_
        if bot is not None:
            bot[:, start:stop] = b_
        if intervals:
            lo_b, hi_b = _opening_intervals(lay, e, rotation, rp)
            lo.append(lo_b)
            hi.append(hi_b)
    prob = float(np.all(d[lay.rigid] > 0.0, axis=0).mean())
    collision = (d <= 0.0).mean(axis=1).astype(float)
    collision[lay.nest] = np.nan
    nominal = signed_clearances(lay.p, lay.n, release_translation(dm, lay.n[lay.nest]), tm)
    stats = {
        "nominal_clearance_m": nominal,
        "clearance_quantile_m": _quantile(d, 1.0 - target, method="lower"),
        "collision_probability": collision,
        "success_probability": prob,
        "success_probability_stderr": math.sqrt(max(prob * (1.0 - prob), 0.0) / samples),
        "success_probability_linear": _linear_probability(lay, opts, nominal),
        "side_stroke_m": _quantile(side, target),
        "nesting_travel_m": float(_quantile(travel, target)),
        "bottom_stroke_m": None if bot is None else _quantile(bot, target),
        "clearance_samples_m": d[:, : min(samples, 20_000)].T.copy(),
    }
    return stats, (np.concatenate(lo), np.concatenate(hi)) if intervals else None


def _sample_clearances(lay: _Layout, errors: _Errors, offset_m: float, rotation, rotated_points):
    """Signed clearance of each contact per placement, (k, N), m: ``signed_clearances`` of
    :mod:`kcdesign.placement.clearance` (d_k = (R n_k) · (p_k − R p_k − t)) with its operations
    in its order, on the rotation and rotated points the caller already has."""
    c, s = rotation
    rnx, rny = _rotated(lay.n, c, s)
    rpx, rpy = _rotated_points(lay, rotation, rotated_points)
    tx, ty = errors.translation(offset_m, lay.n[lay.nest])
    # rnx (p_x − rpx − t_x) + rny (p_y − rpy − t_y), in place (the products commute exactly)
    d = np.subtract(lay.p[:, :1], rpx)
    d -= tx
    d *= rnx
    dy = np.subtract(lay.p[:, 1:2], rpy, out=rnx)
    dy -= ty
    dy *= rny
    d += dy
    return d


def analyse_placement(
    side_points_m: ArrayLike,
    side_normals: ArrayLike,
    nesting_index: int,
    *,
    bottom_points_m: ArrayLike | None = None,
    options: PlacementOptions | None = None,
    **settings: Any,
) -> PlacementResult:
    """Clearances, success probability, smallest offsets and strokes of a release (SPEC §2).

    Parameters
    ----------
    side_points_m : (4, 3) float, m
        Side contact points in the part frame (origin at the CoM), nested pose.
    side_normals : (4, 3) float
        Outward unit normals of the part at those points (nearly horizontal).
    nesting_index : int
        Which contact applies the nesting force; the other three are rigid.
    bottom_points_m : (3, 3) float, optional, m
        Bottom supports (for their strokes).
    options : PlacementOptions, optional
        The robot's errors, the offsets, the target, the sample and the search (defaults: the
        thesis's values, 10⁵ placements, with the search).
    **settings
        Any field of :class:`PlacementOptions` by name (``sigma_xy_m``, ``sigma_theta_rad``,
        ``offset_m``, ``offset_rad``, ``target_probability``, ``seed``, ``samples``,
        ``search``); it replaces that field of ``options``. An unknown name is a TypeError.

    Returns
    -------
    PlacementResult

    Raises
    ------
    InputError
        Bad shapes or normals, nesting index outside 0..3, negative σ or offset, target outside
        (0, 1), fewer than 1000 samples.

    Examples
    --------
    >>> from kcdesign.placement import thesis_appendix_g_layout
    >>> pts, nrm, j = thesis_appendix_g_layout()
    >>> r = analyse_placement(pts, nrm, j, samples=20_000, search=False)
    >>> bool(r.meets_target), [round(float(d) * 1e6, 1) for d in r.nominal_clearance_m[:3]]
    (True, [38.0, 42.2, 41.3])
    """
    lay = _validate(side_points_m, side_normals, nesting_index, bottom_points_m)
    opts = dataclasses.replace(options or PlacementOptions(), **settings).checked()
    errors = _sample_errors(opts.samples, opts.sigma_xy_m, opts.sigma_theta_rad, opts.seed)
    need = math.ceil(opts.target_probability * opts.samples)
    known = _remembered_best(lay, opts)
    # a run that adopted the best offsets asks for the smallest δ_m at θ_m again: known
    adopted = known is not None and known.offset_rad == opts.offset_rad
    stats, intervals = _release_statistics(lay, errors, opts, intervals=not adopted)
    if adopted:
        assert known is not None
        min_offset = known.min_offset_m
    else:
        min_offset = _smallest_offsets(
            lay, errors, opts.offset_rad, need, margin=False, intervals=intervals
        )[0]
    del intervals  # (N,) arrays: not held while the search runs
    best = _best_offsets(lay, errors, opts, need)
    return PlacementResult(
        side_points_m=np.asarray(side_points_m, dtype=float),
        side_normals=np.asarray(side_normals, dtype=float),
        nesting_index=lay.nest,
        bottom_points_m=None if bottom_points_m is None else np.asarray(bottom_points_m, float),
        sigma_xy_m=opts.sigma_xy_m,
        sigma_theta_rad=opts.sigma_theta_rad,
        offset_m=opts.offset_m,
        offset_rad=opts.offset_rad,
        target_probability=opts.target_probability,
        samples=opts.samples,
        seed=opts.seed,
        min_offset_m=min_offset,
        best_offset_m=best.offset_m,
        best_offset_rad=best.offset_rad,
        best_stroke_m=best.stroke_m,
        **stats,
    )

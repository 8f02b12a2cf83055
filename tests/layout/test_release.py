"""The first-order release test of a side layout (issue 11: the run must accept what it chose).

Model (:mod:`kcdesign.placement.clearance`): released shifted by δ ≥ 0 along the nesting normal
n_j and turned by θ about the centre of mass, rigid contact k opens by
d_k ≈ f_k · (δ n_j) + θ (p_k × f_k)_z, f_k = −n_k.
"""

from __future__ import annotations

import importlib.util
import math
import sys
from dataclasses import replace
from pathlib import Path

import numpy as np
import pytest

from kcdesign.errors import InputError
from kcdesign.layout import LayoutOptions, find_layout
from kcdesign.layout.release import (
    MIN_RELEASE_MARGIN,
    all_nesting_margins,
    check_release,
    release_margins,
    release_rows,
)
from kcdesign.placement.clearance import signed_clearances
from kcdesign.planar import lines_of_action

ROOT = Path(__file__).resolve().parents[2]

#: The plate's chosen layout before the rule (40 × 25 mm, contacts 3 mm from the ends of the
#: long faces), mm: two rigid contacts below, one rigid and the nesting one above.
PLATE_P = np.array([[17.0, -12.5], [-17.0, -12.5], [-17.0, 12.5], [17.0, 12.5]]) * 1e-3
PLATE_N = np.array([[0.0, -1.0], [0.0, -1.0], [0.0, 1.0], [0.0, 1.0]])
#: The case study's chosen layout (tests/pipeline/data/wafer-die.json; C2 nests), mm.
DIE_P = np.array([[-8.5, -9.0], [9.0, 8.5], [5.6483534557549655, 9.0], [-9.0, -5.648353455754981]])
DIE_P = DIE_P * 1e-3
DIE_N = np.array([[0.0, -1.0], [1.0, 0.0], [0.0, 1.0], [-1.0, 0.0]])


def test_the_plate_layout_cannot_be_released_into_whichever_contact_nests():
    """With C4 nesting (n_j = +y), L = 17 mm: d1 = δ + 17θ, d2 = δ − 17θ, d3 = −δ + 17θ (mm);
    d2 + d3 = 0, so they are never both positive: no (δ, θ) releases the part. The same holds
    with any of the four nesting (the set is symmetric)."""
    r = check_release(PLATE_P, PLATE_N, 3, length_m=17e-3)
    np.testing.assert_allclose(r.rows, [[1.0, 1.0], [1.0, -1.0], [-1.0, 1.0]], atol=1e-12)
    assert not r.releasable
    assert abs(r.margin) < 1e-12  # at best d2 = d3 = 0 (rows 2 and 3 are opposite)
    for j in range(4):
        assert not check_release(PLATE_P, PLATE_N, j).releasable
    # the exact clearances agree: over a grid of small releases some rigid contact is closed
    delta = np.linspace(0.0, 50e-6, 41)
    theta = np.linspace(-3e-3, 3e-3, 41)
    dd, tt = np.meshgrid(delta, theta)
    t = dd.ravel()[:, None] * PLATE_N[3]
    d = signed_clearances(PLATE_P[:3], PLATE_N[:3], t, tt.ravel())
    assert np.all(np.min(d, axis=-1) <= 1e-15)


def test_the_case_study_layout_is_releasable_with_its_analytic_margin():
    """C2 nests (n_j = +x). Rows (L = |p1| = √(8.5² + 9²) mm): C1 [0, −8.5/L], C3 [0, −5.648/L],
    C4 [1, 5.648/L]. Unit rows at −90°, −90° and atan(5.648/L); the margin is the cosine of
    half the arc they span."""
    r = check_release(DIE_P, DIE_N, 1)
    length = math.hypot(8.5, 9.0)
    phi3 = math.atan2(5.648353455754981 / length, 1.0)
    assert r.releasable
    assert r.margin == pytest.approx(math.cos(0.5 * (phi3 + math.pi / 2)), rel=1e-12)
    assert r.margin > MIN_RELEASE_MARGIN
    # the best direction opens every rigid contact in the exact (non-linear) clearance
    step = 20e-6 * r.offset_direction  # (δ, L θ), 20 µm
    t = step[0] * DIE_N[1]
    d = signed_clearances(DIE_P[[0, 2, 3]], DIE_N[[0, 2, 3]], t, step[1] / (length * 1e-3))
    assert np.all(d > 0)
    assert r.offset_direction[0] > 0  # δ > 0: away from the rigid contacts


def test_the_margin_is_the_best_over_every_release_direction():
    """Against a brute-force maximum over 50,001 directions with δ ≥ 0."""
    rng = np.random.default_rng(11)
    rows = rng.normal(size=(60, 3, 2))
    margin, direction = release_margins(rows)
    psi = np.linspace(-np.pi / 2, np.pi / 2, 50_001)
    x = np.stack([np.cos(psi), np.sin(psi)], axis=-1)
    unit = rows / np.linalg.norm(rows, axis=-1, keepdims=True)
    brute = np.max(np.min(unit @ x.T, axis=1), axis=-1)
    # the grid's maximum is below the exact one by at most its half-spacing (slope ≤ 1)
    assert np.all(brute <= margin + 1e-12)
    assert np.all(margin - brute <= 0.5 * (psi[1] - psi[0]))
    np.testing.assert_array_less(-1e-12, direction[:, 0])
    got = np.min(np.einsum("skc,sc->sk", unit, direction), axis=1)
    np.testing.assert_allclose(got, margin, atol=1e-12)


def test_a_rigid_motion_of_the_part_changes_no_verdict():
    """Turn and shift the points, normals and centre of mass together; reorder the contacts."""
    rng = np.random.default_rng(3)
    for _ in range(40):
        ang = rng.uniform(0, 2 * np.pi, 4)
        p = rng.uniform(-10e-3, 10e-3, (4, 2))
        n = np.column_stack([np.cos(ang), np.sin(ang)])
        phi = rng.uniform(0, 2 * np.pi)
        rot = np.array([[np.cos(phi), -np.sin(phi)], [np.sin(phi), np.cos(phi)]])
        shift = rng.uniform(-0.05, 0.05, 2)
        order = rng.permutation(4)
        for j in range(4):
            a = check_release(p, n, j)
            b = check_release(
                (p @ rot.T + shift)[order], (n @ rot.T)[order], int(np.argmax(order == j)),
                centre_m=shift,
            )  # fmt: skip
            assert a.releasable == b.releasable
            assert b.margin == pytest.approx(a.margin, abs=1e-9)


def test_a_contact_whose_line_runs_through_the_centre_across_the_nesting_normal_blocks():
    """A rigid contact with p × f = 0 and f ⟂ n_j is opened by no δ or θ (first order)."""
    p = np.array([[0.0, -9e-3], [9e-3, 5e-3], [-9e-3, 5e-3], [0.0, 9e-3]])
    n = np.array([[0.0, -1.0], [0.8, 0.6], [-0.8, 0.6], [1.0, 0.0]])
    r = check_release(p, n, 3)
    assert not r.releasable
    assert r.margin == -1.0


def _plate_candidates():
    """Eight candidates of the 40 × 25 mm plate: four on the long faces near the ends, whose
    normals a fillet tilts by 0.05 (they force close, barely releasable), and four of a
    pinwheel (one on each face, the nesting one pushing across the others)."""
    a, b, t = 17.025e-3, 12.4975e-3, 0.05
    long = [[a, -b, 0], [-a, -b, 0], [-a, b, 0], [a, b, 0]]
    long_n = [[t, -1, 0], [-t, -1, 0], [-t, 1, 0], [t, 1, 0]]
    pin = [[20e-3, 9.5e-3, 0], [17e-3, 12.5e-3, 0], [-20e-3, -9.5e-3, 0], [-17e-3, -12.5e-3, 0]]
    pin_n = [[1, 0, 0], [0, 1, 0], [-1, 0, 0], [0, -1, 0]]
    n = np.array(long_n + pin_n, dtype=float)
    return np.array(long + pin), n / np.linalg.norm(n, axis=1, keepdims=True)


def test_the_search_rejects_the_unreleasable_optimum_and_counts_it():
    pts, nrm = _plate_candidates()
    opts = LayoutOptions(torque_length_m=10e-3)
    bare = find_layout(pts, nrm, replace(opts, min_release_margin=None))
    ruled = find_layout(pts, nrm, opts)
    assert bare.best.indices == (0, 2, 5, 7)  # Q 66.8 N·mm/N, release margin 0.009
    assert ruled.best.indices == (4, 5, 6, 7)  # the pinwheel: Q 53 N·mm/N, margin 0.55
    p, f = lines_of_action(bare.best.points_m, bare.best.normals)
    assert np.max(all_nesting_margins(p[None], f[None])) <= MIN_RELEASE_MARGIN
    assert ruled.rejections["not_releasable"] == 2
    assert "rejected: no release opens" in ruled.message
    assert ruled.best.min_restoring_moment_m <= bare.best.min_restoring_moment_m
    j = list(ruled.best.indices).index(ruled.best.nesting_index)
    verdict = check_release(ruled.best.points_m, ruled.best.normals, j)
    assert verdict.releasable
    assert verdict.margin == pytest.approx(ruled.best.release_margin)
    assert bare.rejections["not_releasable"] == 0


_spec = importlib.util.spec_from_file_location("_parts", ROOT / "tests" / "_parts.py")
_parts = importlib.util.module_from_spec(_spec)
_spec.loader.exec_module(_parts)


@pytest.mark.parametrize("name", ["plate-two-holes", "disc-two-flats"])
def test_the_design_run_releases_into_the_layout_it_chose(name, tmp_path):
    """The coarse parts of issue 11 through the design run's layout stage, then the placement
    analysis with the offsets it adopts (as ``adopt_release_offsets`` does): the release check
    passes (before the rule it failed at 0.010 % and 7.1 %). The disc's cause was the nesting
    choice: with S14's (a flank of the arc) the mirror flank's line runs through the centre,
    so no turn opens it and the shift closes it; a contact on a flat nests instead."""
    sys.path.insert(0, str(ROOT / "benchmarks"))
    try:
        from bench_parts import SPEC
    finally:
        sys.path.remove(str(ROOT / "benchmarks"))
    from kcdesign.pipeline.options import DesignOptions
    from kcdesign.pipeline.stages import candidates_from_spec, design_layout, part_from_spec
    from kcdesign.placement import analyse_placement
    from kcdesign.spec import load_spec

    mesh = _parts.PARTS[name](_parts.COARSE)
    mesh.export(tmp_path / "part.stl")
    text = SPEC.format(name=name, level="coarse", faces=len(mesh.faces), file="part.stl", extra="")
    (tmp_path / "spec.toml").write_text(text)
    spec = load_spec(tmp_path / "spec.toml")
    part = part_from_spec(spec.part, spec)
    cand = candidates_from_spec(part, spec.candidates)
    material = DesignOptions.from_spec(spec).part_material
    contacts = design_layout(spec, part, cand, material, float(part.mass_kg))
    best = contacts.side.best
    j = list(best.indices).index(best.nesting_index)
    assert check_release(best.points_m, best.normals, j).margin > MIN_RELEASE_MARGIN
    if name == "plate-two-holes":
        # the unconstrained refinement moved onto the unreleasable long faces; with release
        # among its constraints it still gains on the grid (56.76 -> 61.21 N·mm/N)
        assert (
            best.min_restoring_moment_m
            > 1.05 * contacts.side.refinement.grid.min_restoring_moment_m
        )
    kw = {"bottom_points_m": contacts.supports.points_m, "samples": 5000}
    found = analyse_placement(best.points_m, best.normals, j, **kw)
    assert found.best_offset_m is not None
    assert found.best_offset_m >= 0.0
    adopted = analyse_placement(
        best.points_m, best.normals, j, offset_m=found.best_offset_m,
        offset_rad=found.best_offset_rad, search=False, **kw,
    )  # fmt: skip
    assert adopted.success_probability >= 0.997


def test_the_chunked_search_chooses_by_the_same_rule():
    """The Dask search's merge (search_layout_chunk) assembles its result with the rule too."""
    from kcdesign.layout.search import search_layout_chunk

    pts, nrm = _plate_candidates()
    opts = LayoutOptions(torque_length_m=10e-3)
    parts = [search_layout_chunk(pts, nrm, opts, chunk=k, n_chunks=3) for k in range(3)]
    whole = search_layout_chunk(pts, nrm, opts, chunk=None, n_chunks=3, merge=parts)
    local = find_layout(pts, nrm, opts)
    assert whole.complete
    assert whole.result.best.indices == local.best.indices == (4, 5, 6, 7)
    assert whole.result.best.nesting_index == local.best.nesting_index
    assert whole.result.rejections["not_releasable"] == local.rejections["not_releasable"] == 2


def test_a_zero_row_blocks_a_final_set_but_is_left_to_the_refinement_in_the_search():
    """The grid's mid-face point (line through the centre, across n_j) has a zero row: the
    verdict on a final set blocks it; the search leaves it out (the refinement moves it off and
    checks the moved set strictly), the margin then being that of the other rows."""
    rows = np.array([[[0.0, -1.0], [0.0, 0.0], [1.0, 0.5]]])
    others = rows[:, [0, 2]]
    assert release_margins(rows)[0][0] == -1.0
    ignored = release_margins(rows, zero_rows="ignore")[0][0]
    assert ignored == pytest.approx(release_margins(others)[0][0], abs=1e-15)
    assert ignored == pytest.approx(math.cos(0.5 * (math.pi / 2 + math.atan(0.5))), rel=1e-12)


@pytest.mark.parametrize("bad", [-0.1, math.nan])
def test_a_negative_or_nan_release_margin_is_refused(bad):
    with pytest.raises(InputError, match="release margin"):
        LayoutOptions(min_release_margin=bad).checked()


def test_all_nesting_margins_in_one_batch_are_each_choice_alone_to_the_last_bit():
    """The four nesting choices of a set as one batch axis give the numbers of each choice's
    own rows and margins (the same products, angles and minima), for "block" and "ignore"."""
    rng = np.random.default_rng(11)
    p = rng.normal(size=(200, 4, 2)) * 0.01
    ang = rng.uniform(0, 2 * np.pi, size=(200, 4))
    f = np.stack([np.cos(ang), np.sin(ang)], axis=-1)
    p[:20, 1] = 0.0  # contact 1 at the centre of mass, its force
    f[:20, 1] = f[:20, 0, ::-1] * [-1.0, 1.0]  # across n_0: choice 0 has a zero row
    for zero_rows in ("block", "ignore"):
        got = all_nesting_margins(p, f, zero_rows=zero_rows)
        for j in range(4):
            alone = release_margins(release_rows(p, f, np.full(200, j)), zero_rows=zero_rows)[0]
            assert np.array_equal(got[:, j], alone)
        one = all_nesting_margins(p[:1], f[:1], zero_rows=zero_rows)
        assert np.array_equal(one, got[:1])
    assert np.any(all_nesting_margins(p[:20], f[:20]) == -1.0)  # the zero rows block

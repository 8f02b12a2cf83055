"""CAD reality (issue 11): STEP units, files of several bodies, mesh repair."""

from __future__ import annotations

import importlib.util
import sys
from pathlib import Path

import numpy as np
import pytest
import trimesh

from kcdesign.errors import InputError
from kcdesign.geometry import read_part
from kcdesign.geometry.cad import load_step, split_bodies, step_length_unit
from kcdesign.geometry.repair import boundary_loops, repair_mesh
from kcdesign.pipeline.stages import part_from_spec
from kcdesign.spec import parse_spec

DATA = Path(__file__).parent / "data"
sys.path.insert(0, str(DATA))
from make_step import cylinder_step, prisms_step  # noqa: E402  (the fixture writer)

needs_cascadio = pytest.mark.skipif(
    importlib.util.find_spec("cascadio") is None, reason="needs kcdesign[step] (cascadio)"
)
SQUARE = [(0.0, 0.0), (1.0, 0.0), (1.0, 1.0), (0.0, 1.0)]


def _rect(w, h):
    return [(0.0, 0.0), (w, 0.0), (w, h), (0.0, h)]


def _write_step(path, bodies, unit="mm"):
    path.write_text(prisms_step(path.stem, bodies, unit=unit), encoding="ascii")
    return path


@needs_cascadio
@pytest.mark.parametrize("name", ["box.step", "l-bracket.step", "two.step", "cylinder.step"])
def test_kcdesigns_step_loader_is_trimeshs_to_the_bit(tmp_path, name):
    """load_step imports cascadio itself (the CLI keeps trimesh from importing it at start-up,
    kcdesign.deferred) and tessellates as trimesh's own STEP loader does: the same meshes, bit
    for bit, the same names, metadata and placements, so every result on a STEP part is the
    same (this process's trimesh imported cascadio and registered its loader)."""
    path = DATA / name
    if name == "two.step":  # two solids of one product: one mesh of two pieces
        path = _write_step(
            tmp_path / name,
            [("small", _rect(5, 5), 2.0, (0, 0)), ("big", _rect(20, 10), 3.0, (10, 0))],
        )
    if name == "cylinder.step":  # a curved face: its facets follow the tessellation tolerances
        path = tmp_path / name
        path.write_text(cylinder_step("cylinder", 5.0, 3.0), encoding="ascii")
    ours, theirs = load_step(path), trimesh.load(str(path), process=False)
    assert isinstance(ours, trimesh.Scene)
    assert isinstance(theirs, trimesh.Scene)
    assert list(ours.geometry) == list(theirs.geometry)
    assert repr(ours.metadata) == repr(theirs.metadata)
    for key, mine in ours.geometry.items():
        other = theirs.geometry[key]
        assert len(mine.faces) > 0
        assert mine.vertices.tobytes() == other.vertices.tobytes()
        assert mine.faces.tobytes() == other.faces.tobytes()
        assert repr(mine.metadata) == repr(other.metadata)
    for node in theirs.graph.nodes_geometry:
        np.testing.assert_array_equal(ours.graph[node][0], theirs.graph[node][0])
    bodies = [(b.name, b.mesh.vertices.tobytes(), b.volume()) for b in split_bodies(ours, "x")]
    assert bodies == [
        (b.name, b.mesh.vertices.tobytes(), b.volume()) for b in split_bodies(theirs, "x")
    ]
    assert len(bodies) == (2 if name == "two.step" else 1)
    if name == "cylinder.step":  # 280 facets (2,808 with tol_linear = 1e-4, not the default)
        assert len(next(iter(ours.geometry.values())).faces) == 280
        assert bodies[0][2] * 1e9 == pytest.approx(np.pi * 5.0**2 * 3.0, rel=2e-3)  # closed, mm³


@needs_cascadio
def test_a_step_part_in_inches_comes_out_in_mm(tmp_path):
    """A 1 × 0.5 × 0.25 in block written with STEP's INCH unit is 25.4 × 12.7 × 6.35 mm."""
    step = _write_step(tmp_path / "inch.step", [("blk", _rect(1.0, 0.5), 0.25, (0, 0))], "inch")
    assert step_length_unit(step).name == "in"
    assert step_length_unit(step).metres == 0.0254
    part = read_part(step, density_kg_m3=1000.0)
    assert part.input_units == "in"
    np.testing.assert_allclose(part.size_m, [25.4e-3, 12.7e-3, 6.35e-3], rtol=1e-6)
    assert part.volume_m3 == pytest.approx(25.4e-3 * 12.7e-3 * 6.35e-3, rel=1e-6)
    # units overrides the file's: its numbers taken as mm
    as_mm = read_part(step, units="mm")
    np.testing.assert_allclose(as_mm.size_m, [1e-3, 0.5e-3, 0.25e-3], rtol=1e-6)
    assert any("states its lengths in in; read in mm" in w for w in as_mm.warnings)


def test_step_length_unit_of_the_mm_fixture_and_of_none(tmp_path):
    assert step_length_unit(DATA / "box.step").name == "mm"
    bare = tmp_path / "bare.step"
    bare.write_text("ISO-10303-21;\nDATA;\n#1=CARTESIAN_POINT('',(0.,0.,0.));\nENDSEC;\n")
    assert step_length_unit(bare) is None


@needs_cascadio
def test_a_step_file_of_several_bodies_is_refused_listing_them_then_chosen(tmp_path):
    """Two solids of one product: a 5 × 5 × 2 mm cube (50 mm³) and a 20 × 10 × 3 block (600)."""
    step = _write_step(
        tmp_path / "two.step",
        [("small", _rect(5, 5), 2.0, (0, 0)), ("big", _rect(20, 10), 3.0, (10, 0))],
    )
    with pytest.raises(
        InputError,
        match=r"two\.step holds 2 bodies: 1 .*50 mm³, 5 × 5 × 2 mm; "
        r"2 .*600 mm³, 20 × 10 × 3 mm; choose one with \[part\] body = N",
    ) as info:
        read_part(step)
    assert info.value.parameter == "[part] body"
    for choice, volume_mm3 in ((1, 50.0), (2, 600.0), ("largest", 600.0), ("two#1", 50.0)):
        part = read_part(step, body=choice, density_kg_m3=1000.0)
        assert part.volume_m3 * 1e9 == pytest.approx(volume_mm3, rel=1e-6)
        assert part.watertight
        assert any("holds 2 bodies; read body" in w for w in part.warnings)
    with pytest.raises(InputError, match=r"body = 3: .*holds 2 bodies"):
        read_part(step, body=3)
    with pytest.raises(InputError, match=r"body = 'lid': no body is named so"):
        read_part(step, body="lid")
    # the spec's key, as a number or a name
    spec = parse_spec(
        {"part": {"file": "two.step", "material": "aluminium", "body": 2}},
        source=str(tmp_path / "d.toml"),
    )
    assert part_from_spec(spec.part, spec).volume_m3 * 1e9 == pytest.approx(600.0, rel=1e-6)
    with pytest.raises(InputError, match=r"\[part\] body must be an integer or a string"):
        parse_spec({"part": {"file": "two.step", "material": "aluminium", "body": 1.5}})


def test_an_stl_of_two_shells_needs_a_body(tmp_path):
    a = trimesh.creation.box(extents=(10, 10, 2))
    b = trimesh.creation.box(extents=(4, 4, 4))
    b.apply_translation((20, 0, 0))
    trimesh.util.concatenate([a, b]).export(tmp_path / "pair.stl")
    with pytest.raises(InputError, match=r"holds 2 bodies: 1 'pair#1': 200 mm³.*2 'pair#2': 64"):
        read_part(tmp_path / "pair.stl")
    assert read_part(tmp_path / "pair.stl", body="largest").volume_m3 == pytest.approx(200e-9)


def _box_without(drop):
    mesh = trimesh.creation.box(extents=(18, 18, 5))
    mesh.update_faces(np.setdiff1d(np.arange(len(mesh.faces)), drop))
    return mesh


def test_repair_fills_a_missing_triangle_and_a_missing_quad():
    for drop, holes in (([0], [3]), ([10, 11], [4])):  # faces 10, 11: the +x side
        mesh = _box_without(drop)
        assert boundary_loops(mesh) == holes
        report = repair_mesh(mesh)
        assert report.watertight
        assert report.filled_holes == 1
        assert mesh.volume == pytest.approx(18 * 18 * 5, rel=1e-12)
        assert "filled 1 small holes" in report.describe()


def test_repair_rewinds_flipped_faces_and_leaves_a_large_hole_open():
    mesh = trimesh.creation.box(extents=(18, 18, 5))
    faces = mesh.faces.copy()
    faces[[2, 7]] = faces[[2, 7]][:, ::-1]  # two faces wound the wrong way
    mesh = trimesh.Trimesh(mesh.vertices, faces, process=False)
    report = repair_mesh(mesh)
    assert report.flipped_faces == 2
    assert report.watertight
    assert mesh.volume == pytest.approx(18 * 18 * 5, rel=1e-12)
    inside_out = trimesh.creation.box(extents=(1, 2, 3))
    inside_out.invert()
    assert repair_mesh(inside_out).flipped_faces == 12
    assert inside_out.volume == pytest.approx(6.0)
    # +x and +y sides gone: one hole of six edges is not guessed at
    n = trimesh.creation.box(extents=(18, 18, 5)).face_normals
    open_box = _box_without(np.flatnonzero((n[:, 0] > 0.5) | (n[:, 1] > 0.5)))
    report = repair_mesh(open_box)
    assert not report.watertight
    assert report.open_holes == (6,)
    assert report.filled_holes == 0


def test_read_part_says_what_it_repaired(tmp_path):
    _box_without([0]).export(tmp_path / "holed.stl")
    part = read_part(tmp_path / "holed.stl", density_kg_m3=1000.0, closed=True)
    assert part.watertight
    assert part.volume_m3 == pytest.approx(18 * 18 * 5 * 1e-9, rel=1e-12)
    assert any("holed.stl was repaired: filled 1 small holes" in w for w in part.warnings)
    trimesh.creation.box(extents=(18, 18, 5)).export(tmp_path / "clean.stl")
    assert not any("repaired" in w for w in read_part(tmp_path / "clean.stl").warnings)


def test_a_sliver_thinner_than_trimesh_merge_tolerance_is_kept():
    """A closed 1 mm box (metres) with one face split around a point 5 nm off an edge: the sliver
    (a, b, v) has area but a height under trimesh's 10 nm merge tolerance. Dropping it, as the
    reader once did through nondegenerate_faces, opened a hole in every fine export (the
    500k-face benchmark plate had four)."""
    box = trimesh.creation.box(extents=(1e-3, 1e-3, 1e-3))
    faces = [list(f) for f in box.faces]
    a, b, c = faces[0]
    mid = (box.vertices[a] + box.vertices[b]) / 2
    towards_c = box.vertices[c] - mid
    v = mid + 5e-9 * towards_c / np.linalg.norm(towards_c)
    vertices = np.vstack([box.vertices, v])
    k = len(box.vertices)
    faces[0:1] = [[a, k, c], [k, b, c], [a, b, k]]
    mesh = trimesh.Trimesh(vertices, faces, process=False)
    assert mesh.is_watertight
    report = repair_mesh(mesh)
    assert report.watertight
    assert report.removed_faces == 0
    assert len(mesh.faces) == 14
    assert mesh.volume == pytest.approx(1e-9, rel=1e-9)


@needs_cascadio
def test_design_and_candidates_exit_2_with_one_line_for_the_issues_bad_input(run_cli, tmp_path):
    """Issue 11's bad input, through the commands: a STEP of several bodies and no choice, a mesh
    repair cannot close (tests/cli/test_candidates_cli.py), a 10⁷-face mesh; exit 2, one line
    naming the file and what to do, nothing written."""
    _write_step(
        tmp_path / "two.step",
        [("small", _rect(5, 5), 2.0, (0, 0)), ("big", _rect(20, 10), 3.0, (10, 0))],
    )
    (tmp_path / "huge.off").write_text("OFF\n3 10000000 0\n0 0 0\n1 0 0\n0 1 0\n3 0 1 2\n")
    for name, what in (("two.step", "holds 2 bodies"), ("huge.off", "10,000,000 faces")):
        spec = tmp_path / f"{name}.toml"
        spec.write_text(f'[part]\nfile = "{name}"\nmaterial = "aluminium"\n')
        code, _, err = run_cli("design", spec, "-o", tmp_path / f"out-{name}", "--quiet")
        assert code == 2, err
        assert len(err.strip().splitlines()) == 1
        assert name in err
        assert what in err
        assert not (tmp_path / f"out-{name}").exists()
    code, out, err = run_cli("candidates", tmp_path / "two.step", "-o", tmp_path / "c.csv",
                             "--body", "2", "--json")  # fmt: skip
    assert code == 0, err
    assert "holds 2 bodies; read body 2" in out

"""Readers: mesh round trips, STEP against STL, point-cloud formats, and bad input."""

from __future__ import annotations

import importlib.util
import sys
from pathlib import Path

import numpy as np
import pytest
import trimesh

from kcdesign.errors import InputError, MissingDependency
from kcdesign.geometry import PartPose, extrude_polygon, find_candidates, mesh_part, read_part
from kcdesign.geometry import readers as readers_module

DATA = Path(__file__).parent / "data"
L_OUTLINE_MM = np.array([(0, 0), (30, 0), (30, 8), (8, 8), (8, 20), (0, 20)], dtype=float)
needs_cascadio = pytest.mark.skipif(
    importlib.util.find_spec("cascadio") is None, reason="needs kcdesign[step] (cascadio)"
)


def _same_candidates(a, b, atol_m):
    """Same counts; every (point, normal) of one has a match in the other (points in m)."""
    assert a.n_side == b.n_side
    assert a.n_bottom == b.n_bottom
    for (pa, na), (pb, nb) in [
        ((a.side_points_m, a.side_normals), (b.side_points_m, b.side_normals)),
        ((a.bottom_points_m, a.bottom_normals), (b.bottom_points_m, b.bottom_normals)),
    ]:
        ra, rb = np.c_[pa / atol_m, na / 1e-6], np.c_[pb / atol_m, nb / 1e-6]
        d = np.linalg.norm(ra[:, None] - rb[None], axis=2)
        assert d.min(axis=1).max() < 1.5
        assert d.min(axis=0).max() < 1.5


@pytest.mark.parametrize("fmt", ["stl", "obj", "ply", "off", "glb"])
def test_mesh_round_trip_keeps_geometry_and_candidates(tmp_path, fmt):
    mesh = extrude_polygon(L_OUTLINE_MM, 5.0)
    path = tmp_path / f"l.{fmt}"
    mesh.export(path)
    units = "mm"  # explicit: glTF would default to metres
    part = read_part(path, units=units, density_kg_m3=2700.0)
    assert part.watertight
    assert part.volume_m3 == pytest.approx(1680e-9, rel=1e-6)
    np.testing.assert_allclose(part.com_input_m * 1e3, mesh.center_mass, atol=1e-5)
    direct = find_candidates(read_part(path, units=units))
    _same_candidates(direct, find_candidates(mesh_part(mesh)), atol_m=1e-8)


@needs_cascadio
@pytest.mark.parametrize(
    ("name", "outline", "height"),
    [
        ("box", [(0, 0), (18, 0), (18, 18), (0, 18)], 0.7),
        ("l-bracket", L_OUTLINE_MM, 5.0),
    ],
)
def test_step_gives_the_same_candidates_as_stl(tmp_path, name, outline, height):
    step = read_part(DATA / f"{name}.step", density_kg_m3=2700.0)
    stl_path = tmp_path / f"{name}.stl"
    extrude_polygon(np.asarray(outline, float), height).export(stl_path)
    stl = read_part(stl_path, density_kg_m3=2700.0)
    assert step.watertight
    assert step.input_units == "mm"  # the unit the file states
    # cascadio passes the tessellation through glTF, float32: ~1e-7 relative
    assert step.volume_m3 == pytest.approx(stl.volume_m3, rel=1e-6)
    np.testing.assert_allclose(step.com_input_m, stl.com_input_m, atol=1e-9)
    np.testing.assert_allclose(step.inertia_kg_m2, stl.inertia_kg_m2, rtol=1e-5, atol=1e-15)
    for kw in [{}, {"edge_clearance_m": 0.0, "max_candidates": 16}]:
        _same_candidates(find_candidates(step, **kw), find_candidates(stl, **kw), atol_m=1e-8)


@needs_cascadio
def test_step_units_override_the_files_with_a_warning():
    """Issue 11: ``units`` overrides the unit a STEP file states (its numbers taken in inches)."""
    part = read_part(DATA / "box.step", units="in")
    assert part.size_m[0] == pytest.approx(18 * 0.0254, rel=1e-6)
    assert part.input_units == "in"
    assert any("states its lengths in mm; read in in" in w for w in part.warnings)
    same = read_part(DATA / "box.step", units="mm")
    assert same.size_m[0] == pytest.approx(18e-3, rel=1e-6)
    assert not any("states its lengths" in w for w in same.warnings)


@pytest.mark.parametrize("how", ["not installed", "blocked by the program"])
def test_step_without_cascadio_names_the_extra(monkeypatch, how):
    """cascadio is imported by the STEP reader itself (kcdesign.deferred.load): not installed
    (no spec, not imported), or blocked by the program (``sys.modules["cascadio"] = None``, which
    kcdesign leaves alone), both name the extra."""
    if how == "not installed":
        real = importlib.util.find_spec
        monkeypatch.delitem(sys.modules, "cascadio", raising=False)
        monkeypatch.setattr(
            importlib.util,
            "find_spec",
            lambda name, *a: None if name == "cascadio" else real(name, *a),
        )
    else:
        monkeypatch.setitem(sys.modules, "cascadio", None)
    with pytest.raises(
        MissingDependency, match=r"box\.step\) needs cascadio: pip install kcdesign\[step\]"
    ):
        read_part(DATA / "box.step")


def _box_cloud(n=6000, seed=3):
    mesh = trimesh.creation.box(extents=(18, 18, 5))
    pts, fidx = trimesh.sample.sample_surface(mesh, n, seed=seed)
    return np.add(pts, (4.0, 5.0, 6.0)), mesh.face_normals[fidx]


@pytest.mark.parametrize("layout", ["header", "plain", "normals", "semicolon"])
def test_point_cloud_csv_variants(tmp_path, layout):
    pts, nrm = _box_cloud()
    path = tmp_path / "cloud.csv"
    if layout == "header":
        np.savetxt(path, pts, delimiter=",", header="x,y,z", comments="")
    elif layout == "plain":
        np.savetxt(path, pts)
    elif layout == "semicolon":
        np.savetxt(path, pts, delimiter=";")
    else:
        np.savetxt(path, np.c_[pts, nrm], delimiter=",", header="x,y,z,nx,ny,nz", comments="")
    part = read_part(path, pose=PartPose(com_mm=[4, 5, 6]))
    assert part.is_point_cloud
    assert part.com_source == "given"
    np.testing.assert_allclose(part.points_m, (pts - [4, 5, 6]) * 1e-3, atol=1e-12)
    assert part.normals_source == ("file" if layout == "normals" else "pca")
    if layout == "normals":
        np.testing.assert_allclose(part.normals, nrm, atol=1e-12)
        assert part.n_unreliable_normals == 0


def test_point_cloud_npy_xlsx_and_ply(tmp_path):
    pts, _ = _box_cloud(3000)
    np.save(tmp_path / "c.npy", pts)
    import openpyxl

    book = openpyxl.Workbook()
    sheet = book.active
    sheet.append(["X", "Y", "Z"])
    for row in pts:
        sheet.append([float(v) for v in row])
    book.save(tmp_path / "c.xlsx")
    trimesh.PointCloud(pts).export(tmp_path / "c.ply")
    parts = [read_part(tmp_path / f"c.{ext}") for ext in ("npy", "xlsx", "ply")]
    for part in parts:
        assert part.is_point_cloud
        assert part.com_source == "point centroid"
        assert any("centroid" in w for w in part.warnings)
        np.testing.assert_allclose(part.com_input_m, pts.mean(axis=0) * 1e-3, atol=1e-9)


def test_point_cloud_density_needs_a_volume(tmp_path):
    pts, _ = _box_cloud(500)
    np.savetxt(tmp_path / "c.csv", pts, delimiter=",")
    with pytest.raises(InputError, match="no enclosed volume"):
        read_part(tmp_path / "c.csv", density_kg_m3=2700)


def _write(path: Path, content: str | bytes) -> Path:
    if isinstance(content, bytes):
        path.write_bytes(content)
    else:
        path.write_text(content)
    return path


@pytest.mark.parametrize(
    ("name", "content", "match"),
    [
        ("empty.stl", "", r"empty\.stl is empty"),
        ("words.stl", "this is not a mesh\n", r"words\.stl (contains no mesh|is not a readable)"),
        ("words.obj", "hello\nworld\n", r"words\.obj contains no"),
        ("nan.obj", "v 0 0 0\nv 1 0 nan\nv 0 1 0\nf 1 2 3\n", r"nan\.obj: vertex 2 has a NaN"),
        (
            "flat.obj",
            "v 0 0 0\nv 1 0 0\nv 2 0 0\nf 1 2 3\n",
            r"flat\.obj: every face has zero area",
        ),
        ("nan.csv", "1,2,3\n4,nan,6\n", r"nan\.csv: line 2 has a NaN"),
        ("cols.csv", "1,2,3\n4,5\n", r"cols\.csv: line 2 has 2 columns"),
        ("part.dwg", "x", r"unknown part format '\.dwg'"),
        ("noise.stl", bytes(range(256)) * 3, r"noise\.stl (contains no mesh|is not a readable)"),
        ("noise.glb", b"glTF" + bytes(200), r"noise\.glb (contains no mesh|is not a readable)"),
        ("noise.xlsx", b"PK\x03\x04 not a zip", r"noise\.xlsx is not a readable XLSX"),
        ("noise.npy", b"\x93NUMPY garbage", r"noise\.npy is not a readable NPY"),
        ("words.csv", "hello\nworld\n", r"words\.csv: line 2 is not a row of numbers"),
    ],
)
def test_bad_files_are_refused_with_a_reason(tmp_path, name, content, match):
    with pytest.raises(InputError, match=match) as info:
        read_part(_write(tmp_path / name, content))
    assert "\n" not in str(info.value)


def test_implausible_size_for_the_unit(tmp_path):
    path = tmp_path / "die.stl"
    trimesh.creation.box(extents=(18, 18, 0.7)).export(path)
    with pytest.raises(InputError, match=r"18 m wide, which is implausible.*--units"):
        read_part(path, units="m")
    tiny = tmp_path / "tiny.stl"
    trimesh.creation.box(extents=(5, 5, 1)).export(tiny)
    with pytest.raises(InputError, match=r"5e-06 m wide, which is implausible"):
        read_part(tiny, units="um")
    with pytest.raises(InputError, match="--units must be one of"):
        read_part(path, units="furlong")


def test_missing_file(tmp_path):
    with pytest.raises(InputError, match="does not exist"):
        read_part(tmp_path / "none.stl")


def test_open_mesh_gets_an_estimated_com_with_a_warning(tmp_path):
    mesh = trimesh.creation.box(extents=(18, 18, 5))
    mesh.update_faces(_beyond_repair(mesh))  # two sides removed: a hole of 6 edges
    mesh.export(tmp_path / "open.stl")
    part = read_part(tmp_path / "open.stl")
    assert not part.watertight
    assert part.volume_m3 is None
    assert part.inertia_kg_m2 is None
    assert any("not watertight" in w and "--com" in w for w in part.warnings)
    with pytest.raises(InputError, match=r"give the mass \(--mass-kg"):
        read_part(tmp_path / "open.stl", density_kg_m3=2700)
    given = read_part(tmp_path / "open.stl", pose=PartPose(com_mm=[0, 0, 0]), mass_kg=0.01)
    assert given.com_source == "given"
    assert given.mass_kg == 0.01


def test_gltf_defaults_to_metres(tmp_path):
    extrude_polygon(L_OUTLINE_MM * 1e-3, 5e-3).export(tmp_path / "l.glb")
    part = read_part(tmp_path / "l.glb")
    assert part.input_units == "m"
    np.testing.assert_allclose(part.size_m, [30e-3, 20e-3, 5e-3], rtol=1e-6)


def test_more_reader_refusals_name_the_file(tmp_path, monkeypatch):
    """The readers' remaining documented refusals, each by its message."""
    with pytest.raises(InputError, match=r"is not a file"):
        read_part(tmp_path)
    np.save(tmp_path / "flat.npy", np.zeros((5, 4)))
    with pytest.raises(InputError, match=r"flat\.npy: expected an \(n, 3\) or \(n, 6\) array"):
        read_part(tmp_path / "flat.npy")
    nan = np.ones((5, 3))
    nan[3, 1] = np.nan
    np.save(tmp_path / "nan.npy", nan)
    with pytest.raises(InputError, match=r"nan\.npy: row 4 has a NaN"):
        read_part(tmp_path / "nan.npy")
    ply = tmp_path / "nan.ply"
    ply.write_text(
        "ply\nformat ascii 1.0\nelement vertex 3\nproperty float x\nproperty float y\n"
        "property float z\nend_header\n0 0 0\n1 nan 0\n0 1 0\n"
    )
    with pytest.raises(InputError, match=r"nan\.ply: point 2 has a NaN or infinite coordinate"):
        read_part(ply)
    import openpyxl

    book = openpyxl.Workbook()
    book.active.append([1.0, 2.0, 3.0, 4.0])
    book.save(tmp_path / "four.xlsx")
    with pytest.raises(InputError, match=r"four\.xlsx: row 1 has 4 numbers; expected 3 or 6"):
        read_part(tmp_path / "four.xlsx")
    monkeypatch.setattr(
        readers_module.importlib.util,
        "find_spec",
        lambda name: None if name == "openpyxl" else importlib.util.find_spec(name),
    )
    with pytest.raises(MissingDependency, match=r"needs openpyxl: pip install kcdesign\[xlsx\]"):
        read_part(tmp_path / "four.xlsx")


@pytest.mark.skipif(importlib.util.find_spec("cascadio") is None, reason="needs cascadio")
def test_a_broken_step_file_gives_one_reason_and_no_native_output(tmp_path, capfd):
    bad = _write(tmp_path / "bad.step", "ISO-10303-21;\nnot a step file\n")
    with pytest.raises(InputError, match=r"bad\.step is not a readable STEP file: Error: Failed"):
        read_part(bad)
    out, err = capfd.readouterr()  # OpenCASCADE wrote '**** ERR StepFile' to fd 1 and 2
    assert out == ""
    assert err == ""


def _beyond_repair(mesh):
    """The faces of a box but its +x and +y sides: one hole of six edges, too large to fill."""
    n = mesh.face_normals
    return np.flatnonzero((n[:, 0] < 0.5) & (n[:, 1] < 0.5))

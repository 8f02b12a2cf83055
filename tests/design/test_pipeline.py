"""The design run end to end (issue 8): outputs, schema, the case study's statements, examples."""

from __future__ import annotations

import csv
import json
import math

import jsonschema
import numpy as np
import pytest
import trimesh

from kcdesign.layout.room import IndenterBody, check_room
from kcdesign.pipeline import result_schema, run_design, write_design
from kcdesign.spec import list_examples, load_example
from kcdesign.suspension.slip import SuspensionLoads, size_suspension

G = 9.81


def test_result_json_validates_and_holds_every_stage(wafer_die_outdir):
    result = json.loads((wafer_die_outdir / "result.json").read_text())
    jsonschema.validate(result, result_schema())
    assert result["part"]["mass_kg"] == pytest.approx(0.00052)
    assert len(result["layout"]["side_contacts"]) == 4
    assert len(result["layout"]["bottom_supports"]) == 3
    roles = [c["role"] for c in result["layout"]["side_contacts"]]
    assert roles.count("nesting") == 1
    assert result["indenter"]["radius_mm"] == 5
    assert set(result["wear"]) >= {"vgroove", "bottom_rigid", "sides_rigid", "all_suspended"}
    assert {c["name"] for c in result["checks"]} >= {"indenter room (S15)"}


def test_outdir_holds_every_output(wafer_die_outdir):
    names = {p.name for p in wafer_die_outdir.iterdir()}
    assert names == {
        "result.json",
        "report.html",
        "figures",
        "contacts.csv",
        "fixture.glb",
        "spec.toml",
    }
    # figures are drawn in the page; PNGs only with --figures png (test_design_cli)
    assert list((wafer_die_outdir / "figures").glob("*.png")) == []
    html = (wafer_die_outdir / "report.html").read_text()
    assert html.count("Plotly.newPlot(") >= 10


def test_reactions_balance_the_nesting_force(wafer_die_result):
    """S14: the four side forces and the nesting push are in planar equilibrium."""
    lay = wafer_die_result.layout
    f = -lay.normals[:, :2] / np.linalg.norm(lay.normals[:, :2], axis=1, keepdims=True)
    force = (lay.forces_n[:, None] * f).sum(axis=0)
    p = lay.points_m[:, :2]
    moment = np.sum(lay.forces_n * (p[:, 0] * f[:, 1] - p[:, 1] * f[:, 0]))
    assert np.allclose(force, 0, atol=1e-12)
    assert moment == pytest.approx(0, abs=1e-12)
    nest = list(lay.indices).index(lay.nesting_index)
    assert lay.forces_n[nest] == pytest.approx(0.1)
    assert np.all(lay.forces_n > 0)


def test_support_loads_carry_the_weight(wafer_die_result):
    loads = wafer_die_result.contacts.supports.loads_n
    assert loads.sum() == pytest.approx(wafer_die_result.total_mass_kg * G, rel=1e-9)


def test_case_study_report_states_what_the_thesis_found(wafer_die_outdir, wafer_die_result):
    html = (wafer_die_outdir / "report.html").read_text()
    assert "near two opposite corners" in html
    lay = wafer_die_result.layout
    nest = next(c.name for c in wafer_die_result.contact_list if c.role == "nesting")
    assert f"{nest} pushing with 0.1 N" in html  # one name (C1…C7) everywhere
    assert lay.nesting_index in lay.indices
    assert "R = 5 mm" in html
    assert "at 4 mm the peak pressure is 143.3 MPa &gt; 136.0 MPa allowable" in html
    assert "slip limit, part alone" in html
    assert "suspension, with 15 g carrier" in html
    assert "wear: guideline against a V-groove" in html


def test_carrier_studies_match_statics(wafer_die_result):
    """The slip limit scales with the mass on the least-loaded support (SPEC S8)."""
    studies = {round(c.added_mass_kg, 6): c.suspension for c in wafer_die_result.carrier_studies}
    assert set(studies) == {0.0, 0.015}
    loads = wafer_die_result.contacts.supports.loads_n
    share = loads.min() / loads.sum()
    mu = 2.2
    assert studies[0.0].tangential_force_limit_n == pytest.approx(mu * 0.00052 * G * share)
    assert studies[0.015].tangential_force_limit_n == pytest.approx(mu * 0.01552 * G * share)
    # with three equal loads the thesis's numbers: 0.00374 N and 0.112 N
    equal = size_suspension(SuspensionLoads(0.00052, 0.1, mu), 122e-6)
    assert equal.tangential_force_limit_n == pytest.approx(0.00374, abs=5e-6)


def test_contacts_csv_is_in_the_cad_frame(tmp_path, example_result):
    """The L-bracket's CAD origin is a corner: contacts.csv must lie on the STEP surface there."""
    result = example_result("l-bracket")
    spec = result.spec
    out = write_design(result, tmp_path / "lb")
    with open(out / "contacts.csv", newline="") as fh:
        rows = list(csv.DictReader(line for line in fh if not line.startswith("#")))
    assert list(rows[0]) == [
        "name",
        "role",
        "x_mm",
        "y_mm",
        "z_mm",
        "nx",
        "ny",
        "nz",
        "indenter_radius_mm",
        "force_n",
    ]
    assert [r["role"] for r in rows].count("bottom") == 3
    assert len(rows) == 7
    from kcdesign.geometry import read_contact_table

    table = read_contact_table(out / "contacts.csv")  # the one contacts format reads it back
    assert table.names == tuple(f"C{i}" for i in range(1, 8))
    assert table.roles == tuple(r["role"] for r in rows)
    cad = trimesh.load(spec.resolve_path(spec.part.file), force="mesh")
    cad.merge_vertices()
    cad.apply_scale(1000.0)  # cascadio gives metres
    pts = np.array([[float(r["x_mm"]), float(r["y_mm"]), float(r["z_mm"])] for r in rows])
    _, dist, _ = trimesh.proximity.closest_point(cad, pts)
    assert np.max(dist) < 1e-3  # on the CAD surface, mm
    assert np.all(pts[:, 0] > -1e-6)  # the CAD part spans x, y >= 0 from its corner
    scene = trimesh.load(out / "fixture.glb")
    assert len(scene.geometry) == 1 + 7


@pytest.mark.parametrize("name", list_examples())
def test_every_example_has_room_for_its_indenters(name, example_result):
    """No two indenter bodies intersect and none cuts the part, as configured in the spec."""
    result = example_result(name)
    spec = result.spec
    ind = spec.indenter
    body = IndenterBody.make(
        result.indenter.radius_m,
        pin_diameter_m=ind.pin_diameter_mm * 1e-3 or None,
        pin_length_m=None if ind.pin_length_mm is None else ind.pin_length_mm * 1e-3,
    )
    room = check_room(
        result.candidates.side_points_m,
        result.candidates.side_normals,
        result.layout.indices,
        body,
        mesh=result.part.mesh,
    )
    assert room.ok, room.to_dict()
    assert room.smallest_gap_m > 0
    assert result.indenter.ok
    # Every check passes on the ductile examples: guideline one holds the springs' forces
    # within the stresses with friction (issue 15). The hex-holder's fused silica allows its
    # side spring 4 µN, softer than any leaf in the bounds: the side spring's rows and the
    # friction-stress row fail, and nothing else (tests/pipeline/test_friction_stress_bound.py).
    failed = [c.name for c in result.checks if not c.passed]
    if name == "hex-holder":
        assert failed == [
            "indenter stresses with friction (Hamilton 1983)",
            "suspension exists within the bounds",
            "side contacts do not slip (friction limit / spring force)",
            "side leaf spring root stress",
        ]
    else:
        assert failed == [], failed


def test_infeasible_part_exits_3_and_leaves_no_outdir(run_cli, tmp_path):
    spec = tmp_path / "spec.toml"
    spec.write_text(
        "[part]\nbox_mm = [18, 18, 0.7]\nmaterial = 'silicon'\nmass_kg = 0.00052\n"
        "[environment]\nfriction = 2.2\n[layout]\nmargin = 50.0\n"
    )
    code, _, err = run_cli("design", spec, "-o", tmp_path / "out", "--quiet")
    assert code == 3
    assert "layout stage" in err
    assert "lower [layout] margin" in err
    assert not (tmp_path / "out").exists()
    assert list(tmp_path.iterdir()) == [spec]


def test_failure_while_writing_leaves_no_partial_outdir(tmp_path, wafer_die_result, monkeypatch):
    import kcdesign.report.design as report

    def broken(_result, path):  # the page half written when the disk fills
        path.write_text("<!DOCTYPE html><html>", encoding="utf-8")
        raise RuntimeError("disk full")

    monkeypatch.setattr(report, "write_design_report", broken)
    with pytest.raises(RuntimeError, match="disk full"):
        write_design(wafer_die_result, tmp_path / "o")
    assert list(tmp_path.iterdir()) == []


def test_json_summary_and_quiet(run_cli, tmp_path):
    code, out, err = run_cli("design", "--example", "hex-holder", "-o", tmp_path / "h", "--json")
    assert code == 0
    assert err == ""
    d = json.loads(out)
    assert d["indenter"]["radius_mm"] > 0
    assert math.isfinite(d["layout"]["epsilon"])
    assert d["outdir"].endswith("h")


def test_point_cloud_example_needs_its_mass(run_cli, tmp_path):
    """A point cloud has no volume: without mass_kg the run stops with exit 2 naming the key."""
    import shutil

    from kcdesign.spec import load_example as le

    src = le("hex-holder")
    shutil.copy(src.resolve_path(src.part.file), tmp_path / "hex.csv")
    spec = tmp_path / "spec.toml"
    spec.write_text(
        "[part]\nfile = 'hex.csv'\nmaterial = 'fused-silica'\ncom_mm = [0, 0, 3]\n"
        "[environment]\nfriction = 0.9\n"
    )
    code, _, err = run_cli("design", spec, "-o", tmp_path / "out", "--quiet")
    assert code == 2
    assert "mass_kg" in err


def test_thesis_like_bounds_make_the_run_add_the_smallest_carrier(tmp_path):
    """With leaves of 10 mm width and at most 18 mm length the bare die cannot be suspended
    without slipping (the thesis's verdict): the run adds the smallest carrier, says so, and
    re-sizes with the heavier supports."""
    import dataclasses

    spec = load_example("wafer-die")
    spec = dataclasses.replace(
        spec,
        suspension=dataclasses.replace(
            spec.suspension, min_width_mm=10.0, max_width_factor=10.0 / 18.0, max_length_factor=1.0
        ),
    )
    result = run_design(spec)
    bare = next(c for c in result.carrier_studies if c.added_mass_kg == 0.0)
    assert not bare.suspension.feasible
    assert result.added_mass_kg > 0
    assert result.guideline_one.suspension.feasible
    assert result.added_mass_kg == pytest.approx(bare.suspension.smallest_added_mass_kg)
    assert any("adds the smallest carrier" in w for w in result.warnings)
    loads = result.contacts.supports.loads_n
    assert loads.sum() == pytest.approx(result.total_mass_kg * G, rel=1e-9)
    with_thesis_carrier = next(c for c in result.carrier_studies if c.added_mass_kg == 0.015)
    assert with_thesis_carrier.suspension.feasible

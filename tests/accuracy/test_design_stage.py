"""Accuracy as stage 7 of the design run: result.json's ``accuracy`` and the report section.

Uses the session's wafer-die design (tests/conftest.py), shared with the design tests.
"""

from __future__ import annotations

import json

import jsonschema
import pytest

from kcdesign.pipeline import result_schema


def test_result_json_holds_the_accuracy_object(wafer_die_outdir):
    result = json.loads((wafer_die_outdir / "result.json").read_text())
    jsonschema.validate(result, result_schema())
    acc = result["accuracy"]
    assert acc["rank"] == 6
    assert acc["free_motions"] == []
    # Two rigid contacts on opposite faces, offset by s along them: a part d oversize pushes each
    # d/2 out along its normal and turns the part by d / s (the 73.5 urad/um for the grid
    # layout's 13.6 mm; the refined layout's contacts sit 14.15 mm apart).
    rigid = [c for c in result["layout"]["side_contacts"] if c["role"] == "side"]
    pair = [c for c in rigid if abs(c["normal"][1]) > 0.5]  # the two on the y faces
    assert len(pair) == 2
    assert pair[0]["normal"][1] == -pair[1]["normal"][1]
    s_mm = abs(pair[0]["position_mm"][0] - pair[1]["position_mm"][0])
    assert s_mm == pytest.approx(14.148, abs=1e-3)
    rz = acc["tolerances"]["size_error"]["rz_urad_per_um"]
    assert abs(rz) == pytest.approx(1e3 / s_mm, rel=1e-9)
    # the refined layout's thermal rotation (Al carrier under Si; was -27.8 on the grid layout)
    assert acc["thermal"]["rz_urad_per_k"] == pytest.approx(26.717, rel=1e-3)
    assert acc["repeatability"] is not None  # the suspension's springs carry residual forces
    assert len(acc["modes_hz"]) == 6
    best = acc["layouts"]["least_sensitive"]["best"]
    assert best["rotation_urad_per_um"] == pytest.approx(1 / 17e-3, rel=1e-6)
    assert "accuracy" in result["stage_seconds"]


def test_report_has_the_accuracy_section(wafer_die_outdir):
    page = (wafer_die_outdir / "report.html").read_text()
    assert 'id="accuracy"' in page
    assert "least sensitive" in page
    for name in ("accuracy-thermal-centre", "accuracy-sensitivity-ellipse", "accuracy-modes"):
        assert f'id="fig-{name}"' in page  # embedded in the page; PNG files only with --figures png


def test_least_sensitive_found_beside_guideline_one_is_the_stages_own(wafer_die_result):
    """The design run finds the least sensitive layout before guideline one (pipeline
    ``_beside``, where a child may run it) and hands it to the accuracy stage; the stage finding
    it itself, after guideline one, gives the same study to the bit."""
    from kcdesign.pipeline.run import _in_spec_words
    from kcdesign.pipeline.stages import accuracy_stage

    r = wafer_die_result
    own = _in_spec_words(
        accuracy_stage(
            r.spec,
            r.part,
            r.candidates,
            r.contacts,
            r.contact_list,
            r.guideline_one,
            r.total_mass_kg,
        )
    )
    assert own.to_dict() == r.accuracy.to_dict()  # the least sensitive layout included
    best, given = own.least_sensitive.best, r.accuracy.least_sensitive.best
    assert best is not None
    assert best.indices == given.indices
    assert best.rotation_per_size_error == given.rotation_per_size_error

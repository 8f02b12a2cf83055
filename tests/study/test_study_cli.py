"""``kcdesign study`` refusals: exit 2 with the reason and nothing written (issue 16)."""

from __future__ import annotations

import socket
import sys
import time
from pathlib import Path

import pytest

SMALL_BOX = Path(__file__).parent / "data" / "small-box.toml"


@pytest.mark.parametrize(
    ("vary", "message"),
    [
        ("part.mas_kg=0.001", "did you mean 'mass_kg'"),
        ("layout.margin=0:1:0", "count must be at least 1"),
        ("layout.top=a,b", "top must be an integer"),
        ("environment.friction=x:1:3", "start must be a number"),
    ],
)
def test_bad_vary_exits_2_and_writes_nothing(run_cli, tmp_path, vary, message):
    out = tmp_path / "out"
    code, _, err = run_cli("study", SMALL_BOX, "--vary", vary, "-o", out)
    assert code == 2
    assert message in err
    assert len(err.strip().splitlines()) == 1
    assert not out.exists()


def _free_port() -> int:
    with socket.socket() as s:
        s.bind(("127.0.0.1", 0))
        return s.getsockname()[1]


def test_unreachable_scheduler_exits_2_naming_it_within_the_timeout(run_cli, tmp_path):
    address = f"tcp://127.0.0.1:{_free_port()}"
    out = tmp_path / "out"
    t0 = time.monotonic()
    code, _, err = run_cli(
        "study",
        SMALL_BOX,
        "--vary",
        "layout.margin=0.1",
        "--scheduler",
        address,
        "--timeout",
        "1",
        "-o",
        out,
    )
    assert code == 2
    assert address in err
    assert "no Dask scheduler answered within 1 s" in err
    assert time.monotonic() - t0 < 30
    assert not out.exists()


def test_missing_extra_names_it(run_cli, tmp_path, monkeypatch):
    monkeypatch.setitem(sys.modules, "distributed", None)  # import distributed fails
    code, _, err = run_cli("study", SMALL_BOX, "--vary", "layout.margin=0.1", "-o", tmp_path / "o")
    assert code == 2
    assert "pip install 'kcdesign[study]'" in err
    assert not (tmp_path / "o").exists()


def test_nothing_to_vary_and_a_full_outdir_are_refused(run_cli, tmp_path):
    code, _, err = run_cli("study", SMALL_BOX, "-o", tmp_path / "o")
    assert code == 2
    assert "nothing varies" in err
    full = tmp_path / "full"
    full.mkdir()
    (full / "x").write_text("keep")
    code, _, err = run_cli("study", SMALL_BOX, "--vary", "layout.margin=0.1", "-o", full)
    assert code == 2
    assert "--resume" in err
    assert "--force" in err
    code, _, err = run_cli(
        "study", SMALL_BOX, "--vary", "layout.margin=0.1", "-o", full, "--resume"
    )
    assert code == 2
    assert "holds no study" in err
    assert (full / "x").read_text() == "keep"


def test_built_in_studies_are_listed_and_each_plans(run_cli):
    from kcdesign.study import plan_study
    from kcdesign.study._pipeline import SPEC_SCHEMA
    from kcdesign.study.examples import list_study_examples, load_study_example
    from kcdesign.study.grid import parse_study_table

    code, out, _ = run_cli("study", "--list-examples")
    assert code == 0
    lines = out.splitlines()
    names = [line.split()[0] for line in lines]  # a line per study: name, title, what varies
    assert names == list_study_examples()
    assert lines[names.index("mass-sweep")].endswith(
        "Mass sweep of the case-study die (thesis fig. 18); 10 variants of part.mass_kg"
    )
    assert {"mass-sweep", "margin-tradeoff", "friction-vacuum", "placement-error"} <= set(names)
    sizes = {}
    for name in names:
        base = load_study_example(name)
        varies, zip_ = parse_study_table(base.study, SPEC_SCHEMA, origin=name)
        sizes[name] = len(plan_study(base, varies, zip_=zip_).variants)
    assert sizes["mass-sweep"] == 10
    assert sizes["friction-vacuum"] == 6
    mass = load_study_example("mass-sweep")
    varies, _ = parse_study_table(mass.study, SPEC_SCHEMA, origin="mass-sweep")
    assert varies[0].values[0] == 0.00052
    assert varies[0].values[-1] == 0.4


def test_a_study_spec_is_also_a_design_spec():
    """``kcdesign design`` runs the base spec of a study file; [study] is the study's alone."""
    from kcdesign.spec import load_spec
    from kcdesign.study.examples import load_study_example

    base = load_study_example("mass-sweep")
    spec = load_spec(base.origin)
    assert spec.part.mass_kg == 0.00052
    assert spec.suspension.max_length_factor == 1.0

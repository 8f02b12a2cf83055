"""Studies on a real Dask scheduler with two worker processes (issue 16, "Must show").

The spec is the cheapest that runs every stage (tests/study/data/small-box.toml); each run
takes a second or two.
"""

from __future__ import annotations

import json
import os
import signal
from pathlib import Path

import pytest

from kcdesign.study import StudyHooks, parse_vary, plan_study, run_study
from kcdesign.study import _pipeline as pipe
from kcdesign.study.table import make_row, read_csv_rows

SMALL_BOX = Path(__file__).parent / "data" / "small-box.toml"
GRID = ("layout.margin=0.01,0.3", "environment.friction=0.5,1,2")


def _plan(*vary: str, zip_: bool = False):
    base = pipe.read_base_spec(SMALL_BOX)
    return plan_study(base, [parse_vary(v, pipe.SPEC_SCHEMA) for v in vary], zip_=zip_)


def _figures(row: dict) -> dict:
    """A row without what differs between two runs of the same spec: timings, the link."""
    return {k: v for k, v in row.items() if "seconds" not in k and k != "report"}


#: Sub-plans of GRID (zipped): their rows are GRID's rows of the same values.
THREE_OF_GRID = ("layout.margin=0.01,0.3,0.3", "environment.friction=0.5,1,2")
FOUR_OF_GRID = ("layout.margin=0.01,0.01,0.3,0.3", "environment.friction=0.5,2,1,2")


def _as_in_grid(row: dict, separate_rows: dict) -> tuple[dict, dict]:
    """A row of a sub-plan and GRID's separate run of the same values, without the variant id."""
    keys = ("layout.margin", "environment.friction")
    (alone,) = [r for r in separate_rows.values() if all(r[k] == row[k] for k in keys)]
    a, b = _figures(row), _figures(alone)
    a.pop("variant")
    b.pop("variant")
    return a, b


@pytest.fixture(scope="module")
def separate_rows():
    """The six variants of GRID, each as its own design run in this process."""
    plan = _plan(*GRID)
    rows = {}
    for v in plan.variants:
        o = pipe.run_one(v.spec, None, reports=False)
        rows[v.id] = make_row(
            v.id,
            v.values,
            status=o.status,
            exit_status=o.exit_status,
            reason=o.reason,
            seconds=o.seconds,
            report="",
            result=o.result,
        )
    return rows


def test_a_2x3_study_gives_the_rows_of_six_separate_runs(dask_connection, separate_rows, tmp_path):
    out = tmp_path / "study"
    res = run_study(_plan(*GRID), out, connection=dask_connection, reports=False)
    assert res.ran == 6
    assert res.skipped == 0
    assert [r["variant"] for r in res.rows] == sorted(separate_rows)
    for r in res.rows:
        assert r["exit_status"] == 0
        assert _figures(r) == _figures(separate_rows[r["variant"]])
    # every variant's folder holds its result.json, the same figures as its row
    result = json.loads((out / "variants" / "0004" / "result.json").read_text())
    assert result["layout"]["min_restoring_moment"] == res.rows[4]["layout.min_restoring_moment"]
    # the tables: one row per variant, columns named by spec key and result.json path
    csv_rows = read_csv_rows(out / "study.csv")
    assert len(csv_rows) == 6
    assert {
        "layout.margin",
        "environment.friction",
        "passed",
        "layout.min_restoring_moment",
    } <= set(csv_rows[0])
    import pyarrow.parquet as pq

    table = pq.read_table(out / "study.parquet")
    assert table.num_rows == 6
    assert table.column("environment.friction").to_pylist() == [0.5, 1.0, 2.0] * 2
    assert table.column("layout.min_restoring_moment").to_pylist() == [
        r["layout.min_restoring_moment"] for r in res.rows
    ]
    html = (out / "study.html").read_text()
    assert html.count("<script") == 1 + html.count("Plotly.newPlot")  # plotly.js inlined once
    assert 'href="variants/0003/result.json"' in html


def test_killing_a_worker_mid_study_loses_no_variant(dask_connection, separate_rows, tmp_path):
    client = dask_connection.client
    killed = []

    def kill_a_busy_worker(row, done, total):
        if killed:
            return
        busy = [w for w, keys in client.processing().items() if keys]
        pids = client.run(os.getpid)
        if busy:
            os.kill(pids[busy[0]], signal.SIGKILL)
            killed.append(pids[busy[0]])

    res = run_study(
        _plan(*THREE_OF_GRID, zip_=True),
        tmp_path / "s",
        connection=dask_connection,
        reports=False,
        hooks=StudyHooks(on_variant=kill_a_busy_worker),
    )
    assert killed, "no worker was busy after the first variant"
    assert len(res.rows) == 3
    for r in res.rows:
        assert r["exit_status"] == 0, r["reason"]
        got, alone = _as_in_grid(r, separate_rows)
        assert got == alone
    # the nanny restarts the killed worker; the next tests need only one of them


def test_resume_after_an_interrupt_runs_only_the_unfinished(
    dask_connection, separate_rows, tmp_path
):
    out = tmp_path / "s"

    def interrupt_after_two(row, done, total):
        if done == 2:
            raise KeyboardInterrupt

    with pytest.raises(KeyboardInterrupt):
        run_study(
            _plan(*FOUR_OF_GRID, zip_=True),
            out,
            connection=dask_connection,
            reports=False,
            hooks=StudyHooks(on_variant=interrupt_after_two),
        )
    first = {p.name: p.stat().st_mtime_ns for p in (out / "variants").iterdir()}
    assert len(first) == 2
    assert len(read_csv_rows(out / "study.csv")) == 2  # the table of what finished
    assert not (out / ".lock").exists()
    res = run_study(
        _plan(*FOUR_OF_GRID, zip_=True), out, connection=dask_connection, reports=False, resume=True
    )
    assert (res.ran, res.skipped) == (2, 2)
    assert {
        p.name: p.stat().st_mtime_ns for p in (out / "variants").iterdir() if p.name in first
    } == first
    assert len(res.rows) == 4
    for r in res.rows:
        got, alone = _as_in_grid(r, separate_rows)
        assert got == alone
    again = run_study(
        _plan(*FOUR_OF_GRID, zip_=True), out, connection=dask_connection, reports=False, resume=True
    )
    assert again.ran == 0


def test_an_infeasible_or_bad_variant_is_a_row_with_its_reason(dask_connection, tmp_path):
    plan = _plan("layout.margin=50,0.01", "environment.friction=1,-1", zip_=True)
    res = run_study(plan, tmp_path / "s", connection=dask_connection, reports=False)
    infeasible, bad = res.rows
    assert (infeasible["status"], infeasible["exit_status"]) == ("infeasible", 3)
    assert "layout stage" in infeasible["reason"]
    assert (bad["status"], bad["exit_status"]) == ("input error", 2)
    assert "friction must be zero or positive" in bad["reason"]
    assert res.failed == 2
    rows = read_csv_rows(tmp_path / "s" / "study.csv")
    assert [r["exit_status"] for r in rows] == ["3", "2"]
    assert (tmp_path / "s" / "variants" / "0000" / "spec.toml").is_file()


def test_a_mass_sweep_poses_the_part_once_and_gives_each_run_its_mass(dask_connection, tmp_path):
    """The heavy inputs are shared: two masses, stages 1–2 computed once (the study's count of
    them), and each variant's row that of its own separate run, its part's mass, density,
    inertia and warnings included: the shared part is posed at 4 g (50,000 kg/m³ in the 80 mm³
    box, an implausible-density warning), which the 1 g run (12,500 kg/m³) must not inherit."""
    plan = _plan("part.mass_kg=0.004,0.001")
    assert len({pipe.geometry_key(v.spec) for v in plan.variants}) == 1
    res = run_study(plan, tmp_path / "s", connection=dask_connection, reports=False)
    assert res.geometries == 1
    for v, row in zip(plan.variants, res.rows, strict=True):
        alone = pipe.run_one(v.spec, None, reports=False)
        assert alone.prepared_geometry
        assert row["exit_status"] == alone.exit_status == 0, row["reason"]
        shared = json.loads((tmp_path / "s" / "variants" / v.id / "result.json").read_text())
        assert shared["part"] == alone.result["part"]
        assert shared["part"]["mass_kg"] == v.values["part.mass_kg"]
        implausible = [w for w in shared["part"]["warnings"] if "density" in w]
        assert len(implausible) == (v.values["part.mass_kg"] > 0.002)
        alone_row = make_row(
            v.id, v.values, status=alone.status, exit_status=alone.exit_status,
            reason=alone.reason, seconds=alone.seconds, report="", result=alone.result,
        )  # fmt: skip
        assert _figures(row) == _figures(alone_row)


def test_starting_a_local_cluster_leaves_this_process_environment_as_it_was(monkeypatch):
    """distributed's nanny wrote OMP_NUM_THREADS=1 (and OPENBLAS_, MKL_) into the starting
    process's environment and left it there; a study run from Python changed what the caller's
    later subprocesses inherit. The workers still get theirs."""
    from kcdesign.study.run import connect

    monkeypatch.delenv("OPENBLAS_NUM_THREADS", raising=False)
    monkeypatch.setenv("OMP_NUM_THREADS", "2")
    conn = connect(workers=1)
    try:
        assert "OPENBLAS_NUM_THREADS" not in os.environ
        assert os.environ["OMP_NUM_THREADS"] == "2"
        seen = conn.client.run(lambda: os.environ.get("OPENBLAS_NUM_THREADS"))
        assert list(seen.values()) == ["1"]
    finally:
        conn.close()

"""Start-up imports no stage (issue 13, "imports lazy").

Before: ``kcdesign.cli.build_parser`` imported every sub-command module and each of those
imported numpy, scipy, trimesh, numba and the pipeline at its top, so ``kcdesign materials``,
``kcdesign --help`` and a usage error (exit 2) each took ~2.5 CPU-s and ~240 MB before any work
(docs/benchmarks.md, "CLI start-up"). Now a module's top imports argparse, the standard library
and what ``register()`` needs; the stages are imported in the run functions.
"""

from __future__ import annotations

import importlib.util
import json
import os
import subprocess
import sys
from pathlib import Path

import pytest

SRC = Path(__file__).resolve().parents[2] / "src"

#: Packages no command needs before it runs (the stages' dependencies).
HEAVY = ("numpy", "scipy", "numba", "trimesh", "matplotlib", "plotly", "pandas", "dask")

#: ``python -m kcdesign ARGS`` in this process, then the heavy packages it loaded (on stderr,
#: the last line, as JSON). The report is an exit handler: the program's process ends in
#: ``main`` (``os._exit`` after the exit handlers, kcdesign.cli), so nothing after the run would
#: execute; its status is the process's.
_PROBE = f"""
import atexit, json, runpy, sys
def _report():
    loaded = sorted({{m.split(".")[0] for m in sys.modules}} & set({HEAVY!r}))
    print(json.dumps({{"loaded": loaded}}), file=sys.stderr)
atexit.register(_report)
sys.argv = ["kcdesign", *sys.argv[1:]]
runpy.run_module("kcdesign", run_name="__main__", alter_sys=True)
"""


@pytest.mark.parametrize(
    ("argv", "status"),
    [
        (["materials"], 0),
        (["materials", "--json"], 0),
        (["--help"], 0),
        (["design", "--help"], 0),
        (["layout", "--help"], 0),
        (["materials", "--no-such-flag"], 2),
    ],
)
def test_command_start_up_imports_no_stage(argv, status):
    done = subprocess.run(
        [sys.executable, "-c", _PROBE, *argv],
        capture_output=True,
        text=True,
        env={**os.environ, "PYTHONPATH": str(SRC)},
        timeout=120,
        check=False,
    )
    probe = json.loads(done.stderr.strip().splitlines()[-1])
    assert done.returncode == status, done.stderr
    assert probe["loaded"] == [], f"kcdesign {' '.join(argv)} imported {probe['loaded']}"
    if argv == ["materials"]:  # the command still does its work without them
        assert "aluminium" in done.stdout
        assert "static friction (air -> vacuum):" in done.stdout


def test_seating_method_choices_are_the_sliding_roles():
    """``seating --method`` names its choices without importing the stage: the same keys."""
    from kcdesign.cli import build_parser
    from kcdesign.seating.coupling import SLIDING_ROLES

    sub = next(a for a in build_parser()._actions if a.dest == "command")
    method = next(a for a in sub.choices["seating"]._actions if a.dest == "method")
    assert tuple(method.choices) == tuple(SLIDING_ROLES)
    assert method.default in SLIDING_ROLES


#: ``python -m kcdesign ARGS`` as the program, after an optional prelude (``argv[1]``); then
#: what became of cascadio (on stderr, the last line, as JSON): the module trimesh would import
#: at start-up, its compiled core, its shared library mapped into the process.
_CASCADIO_PROBE = """
import atexit, json, runpy, sys
exec(sys.argv[1])
def _report():
    with open("/proc/self/maps") as maps:
        mapped = "cascadio" in maps.read()
    state = {"trimesh": "trimesh" in sys.modules, "mapped": mapped,
             "module": repr(sys.modules.get("cascadio", "absent")).split(" from ")[0],
             "core": "cascadio._core" in sys.modules}
    print(json.dumps(state), file=sys.stderr)
atexit.register(_report)
sys.argv = ["kcdesign", *sys.argv[2:]]
runpy.run_module("kcdesign", run_name="__main__", alter_sys=True)
"""
_HAS_CASCADIO = importlib.util.find_spec("cascadio") is not None


def _probe_cascadio(tmp_path: Path, *argv: str, prelude: str = "") -> tuple[dict, str]:
    done = subprocess.run(
        [sys.executable, "-c", _CASCADIO_PROBE, prelude, *argv],
        capture_output=True,
        text=True,
        cwd=tmp_path,
        env={**os.environ, "PYTHONPATH": str(SRC)},
        timeout=120,
        check=False,
    )
    *lines, last = done.stderr.strip().splitlines()
    return {"status": done.returncode, **json.loads(last)}, "\n".join(lines)


def test_a_run_that_reads_no_step_file_never_imports_cascadio(tmp_path):
    """Before: ``import trimesh`` imported cascadio (OpenCASCADE) on every run, +34 MB and
    0.1-0.3 s, a box part or an STL too. The program marks it deferred (kcdesign.deferred):
    trimesh is imported, cascadio is not, its library is not even mapped."""
    import trimesh

    trimesh.creation.box((20, 16, 5)).export(tmp_path / "plate.stl")
    state, err = _probe_cascadio(tmp_path, "candidates", "plate.stl", "--mass-kg", "0.01",
                                 "-o", "c.csv")  # fmt: skip
    assert state["status"] == 0, err
    assert state == {"status": 0, "trimesh": True, "mapped": False, "module": "None",
                     "core": False}  # fmt: skip
    assert (tmp_path / "c.csv").read_text().startswith("x,y,z,nx,ny,nz\n")


@pytest.mark.skipif(not _HAS_CASCADIO, reason="needs kcdesign[step] (cascadio)")
def test_a_step_file_read_by_the_program_imports_cascadio_then_and_reads_the_same(
    tmp_path, run_cli
):
    """The program imports cascadio when it reads the STEP file, and finds the same candidates
    as a run in this process, whose trimesh imported cascadio at start-up (the same mesh:
    tests/geometry/test_cad_input.py compares it with trimesh's own loader, bit for bit)."""
    box = Path(__file__).parents[1] / "geometry" / "data" / "box.step"
    state, err = _probe_cascadio(tmp_path, "candidates", str(box), "-o", "lazy.csv")
    assert state["status"] == 0, err
    assert state["core"]
    assert state["mapped"]
    assert state["module"] == "<module 'cascadio'"
    code, _, err = run_cli("candidates", box, "-o", tmp_path / "eager.csv")
    assert code == 0, err
    for suffix in ("", "-bottom"):
        lazy = (tmp_path / f"lazy{suffix}.csv").read_text()
        assert lazy == (tmp_path / f"eager{suffix}.csv").read_text()
        assert len(lazy.splitlines()) > 10


def test_a_step_file_without_cascadio_still_names_the_extra(tmp_path):
    """cascadio not importable (blocked before the program starts, as an absent package is):
    exit 2, one line naming the extra; the deferral does not turn it into another error."""
    box = Path(__file__).parents[1] / "geometry" / "data" / "box.step"
    state, err = _probe_cascadio(
        tmp_path, "candidates", str(box), "-o", "c.csv",
        prelude="sys.modules['cascadio'] = None",
    )  # fmt: skip
    assert state["status"] == 2
    assert err == (
        "kcdesign candidates: error: reading STEP (box.step) needs cascadio: "
        "pip install kcdesign[step], or export the part as STL"
    )
    assert not state["mapped"]
    assert not (tmp_path / "c.csv").exists()


def test_deferred_marks_a_module_until_load_imports_it(tmp_path, monkeypatch):
    """kcdesign.deferred on a module of this test: blocked for everyone else after defer(),
    imported by load(); a module already imported, or blocked by the program, is left alone."""
    from kcdesign import deferred

    (tmp_path / "kcd_heavy_probe.py").write_text("LOADED = True\n")
    monkeypatch.syspath_prepend(str(tmp_path))
    monkeypatch.delitem(sys.modules, "kcd_heavy_probe", raising=False)
    assert deferred.defer("kcd_heavy_probe")
    try:
        assert deferred.deferred("kcd_heavy_probe")
        with pytest.raises(ImportError):
            import kcd_heavy_probe  # noqa: F401  (what trimesh's "try: import cascadio" sees)
        module = deferred.load("kcd_heavy_probe")
        assert module is not None
        assert module.LOADED
        assert sys.modules["kcd_heavy_probe"] is module
        assert not deferred.deferred("kcd_heavy_probe")
        assert not deferred.defer("kcd_heavy_probe")  # imported: nothing to defer
        assert deferred.load("kcd_heavy_probe") is module
    finally:
        sys.modules.pop("kcd_heavy_probe", None)
    monkeypatch.setitem(sys.modules, "kcd_blocked_probe", None)  # the program's own block
    assert not deferred.defer("kcd_blocked_probe")
    assert deferred.load("kcd_blocked_probe") is None
    assert sys.modules["kcd_blocked_probe"] is None
    assert deferred.load("kcd_no_such_module_anywhere") is None

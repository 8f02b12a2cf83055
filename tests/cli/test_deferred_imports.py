"""A design run by the program executes no module it does not use (issue 13), and each deferred
module works when something needs it later (kcdesign.deferred: ``lazy``, ``defer_while``).

Before: ``kcdesign design --example wafer-die`` executed numpy.f2py (+ charset_normalizer) and
numpy.testing (+ unittest, importlib.metadata, email) through scipy's array-API wrapper of numpy,
cffi (+ pycparser) at numba's first kernel call, networkx through trimesh, Cython's shadow module
through scipy's test helpers, and scipy.ndimage, PIL.Image, fcl and yaml through trimesh and numba:
≈ 0.3 CPU-s of a 3.3–3.4 CPU-s run (docs/benchmarks.md, "Imports a run does not use").
"""

from __future__ import annotations

import json
import os
import subprocess
import sys
import threading
from pathlib import Path

import pytest

from kcdesign import deferred

SRC = Path(__file__).resolve().parents[2] / "src"

#: Modules the run must not execute: the deferred ones and what they alone would import.
NOT_EXECUTED = (
    *deferred.UNUSED,
    *(name for name, _, _ in deferred.UNUSED_WHILE),
    "charset_normalizer",  # numpy.f2py's
    "unittest",  # numpy.testing's
    "pycparser",  # cffi's
    "Cython",  # cython's (the shadow module) and scipy._lib._testutils' version check
)

#: The program (``python -m kcdesign ARGS``), then, as an exit handler: which of NOT_EXECUTED
#: ran, and each deferred module put to use after the run (on stderr, the last line, as JSON).
_PROBE = r"""
import atexit, json, runpy, sys
NOT_EXECUTED = sys.argv[1].split(",")
def _use(state):
    import numpy as np
    state["numpy.testing"] = np.testing.assert_allclose(np.ones(2), [1.0, 1.0]) is None
    state["numpy.f2py"] = np.f2py.get_include().endswith("src")
    state["numpy.char"] = np.char.upper("ab").item() == "AB"
    import networkx as nx, trimesh
    state["trimesh.nx"] = all(
        m.nx is sys.modules["networkx"] for k, m in list(sys.modules.items())
        if k.startswith("trimesh") and m is not None and "nx" in vars(m))
    state["networkx"] = len(nx.cycle_basis(nx.cycle_graph(5))) == 1
    from kcdesign.geometry.repair import repair_mesh
    box = trimesh.creation.box((20, 16, 5))
    faces = box.faces.copy()
    faces[0] = faces[0, ::-1]  # one face wound the other way: trimesh's fix_winding (networkx)
    # and the last face missing, a hole of 3 edges: kcdesign's boundary_loops, trimesh's fill_holes
    repair = repair_mesh(trimesh.Trimesh(box.vertices, faces[:-1], process=False))
    state["repair"] = [repair.filled_holes, repair.flipped_faces, repair.watertight]
    from numba.core.typing import cffi_utils
    import cffi
    state["cffi"] = [cffi.FFI().typeof("int").kind, cffi_utils.SUPPORTED]
    import cython
    from scipy._lib import _testutils
    state["cython"] = [cython.compiled, _testutils.cython is None]
    import scipy.ndimage
    state["scipy.ndimage"] = int(scipy.ndimage.label(np.array([1, 0, 1]))[1])
    import PIL.Image, PIL.ImageDraw
    image = PIL.Image.new("L", (4, 3))
    PIL.ImageDraw.Draw(image).point((1, 1), fill=255)
    state["PIL"] = [image.size, image.getpixel((1, 1))]
    import yaml
    state["yaml"] = yaml.safe_load("a: 1")
    try:
        import fcl
    except ImportError:
        state["fcl"] = "not installed"
    else:
        state["fcl"] = type(fcl.Box(1.0, 2.0, 3.0)).__name__
def _report():
    from kcdesign import deferred
    state = {"executed": [n for n in NOT_EXECUTED if deferred.loaded(n)]}
    try:
        _use(state)
    except Exception as exc:
        state["error"] = repr(exc)
    print(json.dumps(state), file=sys.stderr)
atexit.register(_report)
sys.argv = ["kcdesign", *sys.argv[2:]]
runpy.run_module("kcdesign", run_name="__main__", alter_sys=True)
"""


def _without_timings(d):
    if isinstance(d, dict):
        return {
            k: _without_timings(v) for k, v in d.items() if k not in ("stage_seconds", "seconds")
        }
    if isinstance(d, list):
        return [_without_timings(v) for v in d]
    return d


@pytest.mark.slow
def test_a_design_run_executes_no_unused_module_and_each_works_after(tmp_path, wafer_die_outdir):
    """The program's design run executes none of NOT_EXECUTED and writes the same result.json as
    the library (this process, nothing deferred); afterwards each deferred module does its job:
    trimesh's winding repair and kcdesign's hole count use networkx, cffi builds an FFI, ..."""
    done = subprocess.run(
        [sys.executable, "-c", _PROBE, ",".join(NOT_EXECUTED),
         "design", "--example", "wafer-die", "-o", str(tmp_path / "out"), "--quiet"],
        capture_output=True, text=True, env={**os.environ, "PYTHONPATH": str(SRC)},
        timeout=600, check=False,
    )  # fmt: skip
    assert done.returncode == 0, done.stderr
    state = json.loads(done.stderr.strip().splitlines()[-1])
    assert state.pop("executed") == []
    assert state.pop("fcl") in ("Box", "not installed")
    assert state == {
        "numpy.testing": True, "numpy.f2py": True, "numpy.char": True,
        "trimesh.nx": True, "networkx": True,
        "repair": [1, 1, True],  # the hole closed, the one re-wound face found
        "cffi": ["primitive", False],  # numba was told there is no cffi; cffi works
        "cython": [False, True],  # Cython's shadow module; scipy's test helpers saw none
        "scipy.ndimage": 2, "PIL": [[4, 3], 255], "yaml": {"a": 1},
    }  # fmt: skip
    got = json.loads((tmp_path / "out" / "result.json").read_text())
    want = json.loads((wafer_die_outdir / "result.json").read_text())
    assert _without_timings(got) == _without_timings(want)


def test_a_program_importing_kcdesign_defers_nothing():
    """``main(argv)`` (a caller's process, not the program's) and the library leave imports as
    they are: no finder of kcdesign.deferred, networkx and numpy's lazy submodules as usual."""
    code = (
        "import json, sys; from kcdesign.cli import main; status = main(['materials', '--json']);"
        "from kcdesign import deferred; import networkx, numpy; numpy.f2py;"
        "print(json.dumps([status, [type(f).__name__ for f in sys.meta_path if"
        " type(f).__module__ == 'kcdesign.deferred'], type(networkx).__name__,"
        " deferred.loaded('numpy.f2py')]), file=sys.stderr)"
    )
    done = subprocess.run(
        [sys.executable, "-c", code], capture_output=True, text=True,
        env={**os.environ, "PYTHONPATH": str(SRC)}, timeout=120, check=False,
    )  # fmt: skip
    assert json.loads(done.stderr.strip().splitlines()[-1]) == [0, [], "module", True]


# --- the mechanism, on modules of the test's own (tmp_path) -------------------------------------


@pytest.fixture
def modules(tmp_path, monkeypatch):
    """``modules(name=source, ...)`` writes modules into an import folder; the deferrals of the
    test are undone afterwards (its finder, its modules)."""
    monkeypatch.syspath_prepend(str(tmp_path))
    monkeypatch.setattr(sys, "meta_path", list(sys.meta_path))
    monkeypatch.setattr(deferred, "_FINDER", [])
    written: list[str] = []

    def write(**sources: str) -> None:
        for name, source in sources.items():
            path = tmp_path.joinpath(*name.split("."))
            if name in ("kcd_pkg",):  # a package
                path.mkdir()
                path = path / "__init__.py"
            else:
                path = path.with_suffix(".py")
            path.write_text(source)
            written.append(name)

    yield write
    for name in list(sys.modules):
        if name.split(".")[0] in {w.split(".")[0] for w in written}:
            del sys.modules[name]


RUNS = "import builtins; builtins.kcd_runs = getattr(builtins, 'kcd_runs', []) + [__name__]\n"


@pytest.fixture
def runs(monkeypatch):
    """The modules whose code ran, in order (the probe modules append their name)."""
    import builtins

    monkeypatch.setattr(builtins, "kcd_runs", [], raising=False)
    return lambda: list(builtins.kcd_runs)


def test_lazy_module_runs_at_first_use_once_and_survives_later_imports(modules, runs):
    modules(kcd_lazy=RUNS + "VALUE = 42\n")
    assert deferred.lazy("kcd_lazy")
    import kcd_lazy
    import kcd_lazy as again  # what a second ``import`` statement sees (reads __spec__)

    assert again is kcd_lazy
    assert kcd_lazy.__name__ == "kcd_lazy"
    assert runs() == []
    assert not deferred.loaded("kcd_lazy")
    assert kcd_lazy.VALUE == 42
    assert runs() == ["kcd_lazy"]
    assert deferred.loaded("kcd_lazy")
    assert kcd_lazy.__spec__.loader is kcd_lazy.__loader__  # the real loader, not ours
    assert type(kcd_lazy.__loader__).__name__ == "SourceFileLoader"
    assert kcd_lazy.VALUE == 42
    assert runs() == ["kcd_lazy"]
    assert not deferred.lazy("kcd_lazy")  # imported: nothing to do


def test_lazy_package_runs_before_its_submodule(modules, runs):
    modules(kcd_pkg=RUNS + "from kcd_pkg import sub\nSEEN = sub.PARENT\n")
    modules(**{"kcd_pkg.sub": RUNS + "import kcd_pkg\nPARENT = kcd_pkg.__name__\n"})
    deferred.lazy("kcd_pkg")
    import kcd_pkg

    assert runs() == []
    import kcd_pkg.sub  # needs the package's __path__: the package runs first

    assert runs() == ["kcd_pkg", "kcd_pkg.sub"]
    assert kcd_pkg.SEEN == "kcd_pkg"


def test_lazy_module_that_fails_raises_at_first_use_and_is_not_kept(modules, runs):
    modules(kcd_broken=RUNS + "raise RuntimeError('broken on purpose')\n")
    deferred.lazy("kcd_broken")
    import kcd_broken

    with pytest.raises(RuntimeError, match="broken on purpose"):
        kcd_broken.anything  # noqa: B018
    assert "kcd_broken" not in sys.modules  # as after a failed import: the next one retries
    with pytest.raises(RuntimeError, match="broken on purpose"):
        import kcd_broken
    assert runs() == ["kcd_broken", "kcd_broken"]


def test_lazy_module_used_by_two_threads_at_once_runs_once(modules, runs):
    """The second thread waits for the first one's run of the module instead of seeing it half
    done (the module's code waits for the second thread to be at the door)."""
    modules(kcd_slow=RUNS + "import builtins\nbuiltins.kcd_at_door.wait(60)\nVALUE = 7\n")
    import builtins

    door = threading.Event()
    builtins.kcd_at_door = door
    deferred.lazy("kcd_slow")
    import kcd_slow

    seen: list[int] = []
    first = threading.Thread(target=lambda: seen.append(kcd_slow.VALUE))
    first.start()
    while runs() == []:  # the first thread is inside the module's code
        threading.Event().wait(0.001)
    second = threading.Thread(target=lambda: seen.append(kcd_slow.VALUE))
    second.start()
    door.set()
    first.join(60)
    second.join(60)
    del builtins.kcd_at_door
    assert seen == [7, 7]
    assert runs() == ["kcd_slow"]


def test_a_module_deferred_while_another_imports_is_missing_for_it_only(modules, runs):
    """defer_while: the importer's ``try: import`` finds nothing, its stand-in named in ``rebind``
    becomes the module made lazy, and the module imports as usual afterwards."""
    modules(
        kcd_dep=RUNS + "VALUE = 'dep'\n",
        kcd_user=RUNS + (
            "try:\n    import kcd_dep as dep\nexcept ImportError:\n    dep = 'stand-in'\n"
            "try:\n    import kcd_dep\n    FOUND = True\nexcept ImportError:\n    FOUND = False\n"
        ),
    )  # fmt: skip
    assert deferred.defer_while("kcd_dep", "kcd_user", rebind=["dep"])
    import kcd_user

    assert kcd_user.FOUND is False  # during its import the module was missing
    assert runs() == ["kcd_user"]
    assert kcd_user.dep is sys.modules["kcd_dep"]  # the stand-in rebound, lazily
    assert not deferred.loaded("kcd_dep")
    assert kcd_user.dep.VALUE == "dep"
    import kcd_dep

    assert kcd_dep is kcd_user.dep
    assert runs() == ["kcd_user", "kcd_dep"]
    assert not deferred.defer_while("kcd_dep", "kcd_other")  # imported: nothing to do


def test_defer_while_without_rebind_leaves_the_importer_without_it(modules, runs):
    modules(
        kcd_dep=RUNS,
        kcd_user=RUNS + "try:\n    import kcd_dep\nexcept ImportError:\n    kcd_dep = None\n",
    )
    deferred.defer_while("kcd_dep", "kcd_user")
    import kcd_user

    assert kcd_user.kcd_dep is None
    assert "kcd_dep" not in sys.modules
    import kcd_dep

    assert kcd_dep is sys.modules["kcd_dep"]
    assert runs() == ["kcd_user", "kcd_dep"]
    assert deferred.loaded("kcd_dep")

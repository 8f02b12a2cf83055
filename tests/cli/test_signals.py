"""Real signals to real ``python -m kcdesign`` processes (issue 17, "Signals" and "Shared folder").

Before: SIGINT 2–6 s into a layout of 1,500 candidates segfaulted (a worker inside the compiled
kernel while the main thread took KeyboardInterrupt), SIGINT during start-up printed a 40-line
traceback, SIGINT into ``design`` was swallowed (exit 0), SIGTERM and SIGKILL left
``.OUT.partial-*`` folders, and two runs into one folder both claimed success.

Each process is signalled at a *marker* (a line on stderr, a lock file, the worker threads
appearing) rather than after a fixed sleep, and the processes of one test run side by side.
"""

from __future__ import annotations

import json
import os
import signal
import subprocess
import sys
import time
from pathlib import Path

import numpy as np
import pytest

SRC = Path(__file__).resolve().parents[2] / "src"
#: Generous: the CI machine may be busy (the 1,500-candidate pair tables alone take seconds);
#: the tests poll, so a quick machine is not slowed.
WAIT_S = 600.0


_STARTED: list[subprocess.Popen] = []


@pytest.fixture(autouse=True)
def _no_process_outlives_its_test():
    yield
    while _STARTED:
        proc = _STARTED.pop()
        if proc.poll() is None:
            proc.kill()
            proc.wait()


class Run:
    """A ``python -m kcdesign`` process with its stdout and stderr in files (pollable)."""

    def __init__(self, tmp: Path, name: str, *args: str) -> None:
        self.out = tmp / f"{name}.out"
        self.err = tmp / f"{name}.err"
        env = {**os.environ, "PYTHONPATH": str(SRC)}
        with open(self.out, "w") as out, open(self.err, "w") as err:
            self.proc = subprocess.Popen(
                [sys.executable, "-m", "kcdesign", *args],
                stdout=out,
                stderr=err,
                cwd=tmp,
                env=env,
                # a test runner started in the background ignores SIGINT; the CLI respects that
                preexec_fn=lambda: signal.signal(signal.SIGINT, signal.SIG_DFL),
            )
        _STARTED.append(self.proc)

    def stderr(self) -> str:
        return self.err.read_bytes().decode(errors="replace")  # keep the progress lines' \r

    def stdout(self) -> str:
        return self.out.read_text(errors="replace")

    def wait_for(self, ready, what: str) -> None:
        deadline = time.monotonic() + WAIT_S
        while not ready():
            if self.proc.poll() is not None:
                pytest.fail(f"exited ({self.proc.returncode}) before {what}: {self.stderr()}")
            if time.monotonic() > deadline:
                self.proc.kill()
                pytest.fail(f"no {what} within {WAIT_S} s")
            time.sleep(0.05)

    def mapped(self, name: str) -> bool:
        """A shared library whose path contains ``name`` is loaded (read from /proc)."""
        try:
            return name in Path(f"/proc/{self.proc.pid}/maps").read_text()
        except OSError:
            return False

    def finish(self) -> int:
        try:
            return self.proc.wait(timeout=WAIT_S)
        except subprocess.TimeoutExpired:
            self.proc.kill()
            pytest.fail(f"still running {WAIT_S} s after the signal (a hang): {self.stderr()}")


def _one_line(err: str) -> str:
    """What a terminal shows: the lines of stderr, progress lines overwritten by ``\\r``."""
    lines = [ln.rsplit("\r", 1)[-1] for ln in err.split("\n")]
    lines = [ln for ln in lines if ln.strip()]
    assert len(lines) == 1, err
    assert "Traceback" not in err, err
    assert "Exception ignored" not in err, err
    return lines[0]


@pytest.fixture(scope="module")
def candidates_1500(tmp_path_factory) -> Path:
    """1,000 side candidates on a 40 × 30 mm rectangle: a search of minutes (4.1·10¹⁰ sets;
    the issue's 1,500 only make the O(n³) pair tables slower to reach)."""
    m = 250
    u = np.linspace(-0.95, 0.95, m)
    z, one = np.zeros(m), np.ones(m)
    pts = np.concatenate(
        [
            np.c_[20 * one, 15 * u, z],
            np.c_[-20 * one, 15 * u, z],
            np.c_[20 * u, 15 * one, z],
            np.c_[20 * u, -15 * one, z],
        ]
    )
    nrm = np.repeat([[1.0, 0, 0], [-1.0, 0, 0], [0, 1.0, 0], [0, -1.0, 0]], m, axis=0)
    path = tmp_path_factory.mktemp("cand") / "c1500.csv"
    np.savetxt(path, np.hstack([pts, nrm]), delimiter=",", header="x,y,z,nx,ny,nz", comments="")
    return path


def test_layout_stops_cleanly_at_every_moment(tmp_path, candidates_1500):
    args = ("layout", str(candidates_1500), "--no-pareto")
    startup = Run(tmp_path, "startup", *args)
    workers = Run(tmp_path, "workers", *args)
    searching = Run(tmp_path, "searching", *args, "--json")
    # 1. start-up: numpy is loaded, scipy, trimesh and numba are still being imported
    startup.wait_for(lambda: startup.mapped("_multiarray_umath"), "numpy loaded")
    startup.proc.send_signal(signal.SIGINT)
    # 2. at the first progress line: a chunk is merged while the other worker is inside the
    # compiled kernel and the next one is being submitted (the segfault of the issue)
    workers.wait_for(lambda: "% of the sets" in workers.stderr(), "progress")
    workers.proc.send_signal(signal.SIGINT)
    # 3. SIGTERM later into the search, after a few progress lines
    searching.wait_for(lambda: searching.stderr().count("% of the sets") >= 3, "progress")
    searching.proc.send_signal(signal.SIGTERM)

    assert startup.finish() == 130
    assert _one_line(startup.stderr()).endswith("interrupted by SIGINT")
    assert workers.finish() == 130
    assert _one_line(workers.stderr()) == "kcdesign layout: interrupted by SIGINT"
    # SIGINT mid-search (the issue: exit 3 "no set ... is force closed"): the best so far or
    # nothing, never a verdict
    assert workers.stdout() == "" or workers.stdout().startswith("partial search ("), (
        workers.stdout()
    )
    assert searching.finish() == 143
    assert _one_line(searching.stderr()) == "kcdesign layout: interrupted by SIGTERM"
    partial = json.loads(searching.stdout())  # the best so far, marked partial
    assert partial["partial"] is True
    assert 0 < partial["subsets_evaluated"] < partial["subsets_total"]
    assert partial["feasible"], partial["message"]  # the rectangle's sets close at once
    assert "infeasible" not in partial["message"]
    assert not [p for p in tmp_path.iterdir() if not p.name.endswith((".out", ".err"))]


def _last_line(err: str) -> str:
    """The last line (``design`` prints its stages before it); no traceback anywhere."""
    assert "Traceback" not in err, err
    assert "Exception ignored" not in err, err
    return [ln for ln in err.replace("\r", "\n").split("\n") if ln.strip()][-1]


def _leftovers(folder: Path) -> list[str]:
    return sorted(p.name for p in folder.iterdir() if p.name.startswith(".R"))


def test_design_interrupted_killed_and_shared(tmp_path):
    """SIGINT mid-run; two runs on one folder; SIGTERM; SIGKILL then the next run cleans up."""
    a = tmp_path / "a"
    b = tmp_path / "b"
    a.mkdir()
    b.mkdir()
    interrupted = Run(a, "int", "design", "--example", "wafer-die", "-o", "R")
    first = Run(b, "first", "design", "--example", "wafer-die", "-o", "R")
    lock = b / ".R.lock"
    first.wait_for(lock.exists, "the lock of the first run")
    second = Run(b, "second", "design", "--example", "wafer-die", "-o", "R")
    assert second.finish() == 2
    assert _one_line(second.stderr()) == (
        f"kcdesign design: error: -o {b / 'R'}: is being written by process "
        f"{first.proc.pid}; wait for it to finish or choose another output"
    )
    interrupted.wait_for(lambda: "done in" in interrupted.stderr(), "a finished stage")
    interrupted.proc.send_signal(signal.SIGINT)
    first.proc.send_signal(signal.SIGTERM)
    assert interrupted.finish() == 130
    assert _last_line(interrupted.stderr()) == "kcdesign design: interrupted by SIGINT"
    assert first.finish() == 143
    assert _leftovers(a) == []
    assert not (a / "R").exists()
    assert _leftovers(b) == []
    assert not (b / "R").exists()

    killed = Run(b, "killed", "design", "--example", "wafer-die", "-o", "R")
    killed.wait_for(lambda: any(b.glob(".R.partial-*")), "the staging folder")
    killed.proc.send_signal(signal.SIGKILL)
    assert killed.finish() == -signal.SIGKILL
    assert any(b.glob(".R.partial-*"))  # SIGKILL cannot be caught: the next run cleans up
    (b / "bad.toml").write_text("this is [not TOML\n")
    nxt = Run(b, "next", "design", "bad.toml", "-o", "R")
    assert nxt.finish() == 2
    assert _leftovers(b) == []


#: A start-up in which SIGINT lands inside a C extension's import, which turns the
#: KeyboardInterrupt into an ImportError (numpy does: "PyCapsule_Import could not import module
#: 'datetime'"). Reproduced deterministically: the real signal, the real handler, the conversion
#: done the way numpy's ``_core/__init__.py`` does it.
_CONVERTED = """
import os, signal, sys
import kcdesign.cli as cli

def build_parser():
    try:
        os.kill(os.getpid(), signal.SIGINT)
        for _ in range(10**7):  # the handler runs between two bytecodes
            pass
    except KeyboardInterrupt as exc:
        raise ImportError("Importing the numpy C-extensions failed.") from exc

cli.build_parser = build_parser
sys.exit(cli.main(["layout", "x.csv"]))
"""


def test_signal_turned_into_another_error_is_still_the_signal(tmp_path):
    env = {**os.environ, "PYTHONPATH": str(SRC)}
    done = subprocess.run(
        [sys.executable, "-c", _CONVERTED],
        capture_output=True,
        text=True,
        cwd=tmp_path,
        env=env,
        preexec_fn=lambda: signal.signal(signal.SIGINT, signal.SIG_DFL),
        timeout=120,
    )
    assert done.returncode == 130, done.stderr
    assert _one_line(done.stderr) == "kcdesign: interrupted by SIGINT"


def test_sigint_while_the_step_reader_imports_cascadio_is_not_a_segfault(tmp_path):
    """Before: SIGINT while trimesh imported cascadio (its STEP reader, a C++ extension)
    segfaulted, 5 of 5 runs, leaving the lock and a ``.c.csv.partial-*`` folder; a plain
    ``python -c "import trimesh"`` does the same. Signals are deferred while a module imports.

    The CLI now imports cascadio in the middle of the run, when the first STEP file is read
    (kcdesign.deferred): the signal lands there, inside the import, and is still deferred."""
    import importlib.util
    import shutil

    if importlib.util.find_spec("cascadio") is None:
        pytest.skip("cascadio is not installed (the STEP reader imports it when it is)")
    shutil.copy(Path(__file__).parents[1] / "geometry" / "data" / "box.step", tmp_path)
    run = Run(tmp_path, "cand", "candidates", "box.step", "--mass-kg", "0.01", "-o", "c.csv")
    run.wait_for(lambda: run.mapped("cascadio"), "cascadio loaded")
    run.proc.send_signal(signal.SIGINT)
    assert run.finish() == 130
    assert _one_line(run.stderr()) == "kcdesign candidates: interrupted by SIGINT"
    assert sorted(p.name for p in tmp_path.iterdir()) == ["box.step", "cand.err", "cand.out"]


#: A module whose import is interrupted by a real SIGINT, and a clean-up during which a second
#: one arrives: both must run to their end, and the run still ends as interrupted.
_DEFERRED = """
import os, signal, sys, time
sys.path.insert(0, sys.argv[1])
import kcdesign.cli as cli

def build_parser():
    import slow_module  # its body signals itself half-way and must still run to the end
    print("imported", slow_module.DONE, flush=True)
    try:
        while True:  # the deferred signal arrives here
            time.sleep(0.01)
    finally:
        os.kill(os.getpid(), signal.SIGINT)  # a second signal during the clean-up
        for _ in range(10**6):
            pass
        print("cleaned up", flush=True)

cli.build_parser = build_parser
sys.exit(cli.main(["layout", "x.csv"]))
"""
_SLOW_MODULE = """
import os, signal
os.kill(os.getpid(), signal.SIGINT)
for _ in range(10**6):  # the handler runs between two of these bytecodes
    pass
DONE = True
"""


def test_signals_wait_for_an_import_and_for_a_clean_up(tmp_path):
    (tmp_path / "slow_module.py").write_text(_SLOW_MODULE)
    env = {**os.environ, "PYTHONPATH": str(SRC)}
    done = subprocess.run(
        [sys.executable, "-c", _DEFERRED, str(tmp_path)],
        capture_output=True,
        text=True,
        cwd=tmp_path,
        env=env,
        preexec_fn=lambda: signal.signal(signal.SIGINT, signal.SIG_DFL),
        timeout=120,
    )
    assert done.stdout == "imported True\ncleaned up\n", done.stderr
    assert done.returncode == 130, done.stderr
    assert _one_line(done.stderr) == "kcdesign: interrupted by SIGINT"

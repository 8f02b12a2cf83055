"""The program's process ends without the interpreter's teardown (kcdesign.cli._end_process).

After a design run, Python's teardown of the loaded modules (numpy, scipy, trimesh, numba,
coal) took 0.3-0.5 s in which nothing is written (issue 13, docs/benchmarks.md). ``main``
ends the process itself with ``os._exit`` once the output is flushed and the exit handlers
have run. What must still hold: the exit status, every byte of the output, the exit handlers,
and a thread that is still working is waited for.
"""

from __future__ import annotations

import json
import os
import subprocess
import sys
from pathlib import Path

SRC = Path(__file__).resolve().parents[2] / "src"

#: ``python -m kcdesign ARGS`` as the program after a prelude (argv[1]).
_PROGRAM = """
import runpy, sys
exec(sys.argv[1])
sys.argv = ["kcdesign", *sys.argv[2:]]
runpy.run_module("kcdesign", run_name="__main__", alter_sys=True)
"""

#: An exit handler that leaves a file behind: proof that the handlers ran.
_HANDLER = """
import atexit, pathlib
atexit.register(lambda: pathlib.Path("handler-ran").write_text("yes"))
"""

#: A worker thread that is still busy when the command ends.
_THREAD = """
import pathlib, threading, time
def _work():
    time.sleep(1.0)
    pathlib.Path("thread-done").write_text("yes")
threading.Thread(target=_work).start()
"""


def _program(tmp_path: Path, prelude: str, *argv: str, stdout=subprocess.PIPE):
    return subprocess.run(
        [sys.executable, "-c", _PROGRAM, prelude, *argv],
        stdout=stdout,
        stderr=subprocess.PIPE,
        text=True,
        cwd=tmp_path,
        env={**os.environ, "PYTHONPATH": str(SRC)},
        timeout=120,
        check=False,
    )


def test_output_status_and_exit_handlers_survive_the_fast_exit(tmp_path):
    out = tmp_path / "materials.json"
    with open(out, "w", encoding="utf-8") as f:  # a file, fully buffered: flushed or lost
        done = _program(tmp_path, _HANDLER, "materials", "--json", stdout=f)
    assert done.returncode == 0, done.stderr
    data = json.loads(out.read_text(encoding="utf-8"))  # every byte of the output is there
    assert "aluminium" in json.dumps(data)
    assert (tmp_path / "handler-ran").read_text() == "yes"


def test_a_bad_input_keeps_its_status_and_its_one_line(tmp_path):
    done = _program(
        tmp_path,
        _HANDLER,
        "indenter",
        "--force-n",
        "-1",
        "--indenter",
        "aluminium",
        "--object",
        "silicon",
    )
    assert done.returncode == 2
    lines = done.stderr.strip().splitlines()
    assert len(lines) == 1, done.stderr
    assert "force" in lines[0]
    assert (tmp_path / "handler-ran").read_text() == "yes"


def test_a_thread_still_working_is_waited_for(tmp_path):
    """With another thread alive the ordinary exit is taken: the thread finishes its work."""
    done = _program(tmp_path, _THREAD, "materials")
    assert done.returncode == 0, done.stderr
    assert "aluminium" in done.stdout
    assert (tmp_path / "thread-done").read_text() == "yes"

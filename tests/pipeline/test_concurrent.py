"""kcdesign.pipeline.concurrent: a stage in a forked child gives what it gives inline.

The fork is allowed only in a process whose sole Python thread is the main one; the test
process may have threads of its own (a Dask cluster of an earlier test), so the fork cases run
in a fresh interpreter (``_run``), and the inline cases here.
"""

from __future__ import annotations

import json
import os
import subprocess
import sys
import textwrap
import threading
from pathlib import Path

import pytest

from kcdesign.errors import InputError
from kcdesign.pipeline import concurrent

SRC = Path(__file__).resolve().parents[2] / "src"

linux_only = pytest.mark.skipif(
    not sys.platform.startswith("linux") or len(os.sched_getaffinity(0)) < 2,
    reason="the stages fork only on Linux with two CPUs or more",
)


def _run(code: str, **env: str) -> dict:
    """Run ``code`` in a fresh interpreter; it prints one JSON line, returned here."""
    proc = subprocess.run(
        [sys.executable, "-c", textwrap.dedent(code)],
        env={**os.environ, "PYTHONPATH": str(SRC), **env},
        capture_output=True,
        text=True,
        timeout=300,
    )
    assert proc.returncode == 0, proc.stderr
    return json.loads(proc.stdout.strip().splitlines()[-1])


@linux_only
def test_fork_cases_in_a_fresh_process():
    """Value from a child; a large value through the pipe; an exception with its message; a
    child that dies or cannot pickle its value gives the inline answer; cancel reaps it; numpy's
    and scipy's OpenBLAS run one thread in both processes while the child runs."""
    out = _run(
        """
        import json, os, signal, threading
        from kcdesign.errors import InputError
        from kcdesign.pipeline import concurrent

        parent = os.getpid()
        out = {"allowed": concurrent.fork_allowed()}
        p = concurrent.start(os.getpid)
        out["forked"] = p.forked
        out["child_pid_differs"] = p.result() != parent and p.result() == p.pid

        big = concurrent.start(lambda: bytes(range(256)) * 40_000)  # 10 MB: > a pipe's buffer
        out["big"] = big.result() == bytes(range(256)) * 40_000

        def bad():
            raise InputError("[layout] margin must be positive", parameter="margin")
        e = concurrent.start(bad)
        for _ in range(2):  # raised again by every call
            try:
                e.result()
            except InputError as exc:
                out.setdefault("error", []).append(str(exc))

        def dies_in_the_child():
            if os.getpid() != parent:
                os.kill(os.getpid(), signal.SIGKILL)
            return "inline"
        d = concurrent.start(dies_in_the_child)
        out["died"] = [d.forked, d.result()]

        def unpicklable():
            return (lambda: 1) if os.getpid() != parent else "inline"
        out["unpicklable"] = concurrent.start(unpicklable).result()

        def sleeps():
            import time
            time.sleep(60)
        s = concurrent.start(sleeps)
        s.cancel()
        try:
            os.waitpid(s.pid, os.WNOHANG)
            out["reaped"] = False
        except ChildProcessError:
            out["reaped"] = True
        import numpy, scipy.linalg  # both OpenBLAS builds loaded
        libs = concurrent._openblas_libraries()
        before = [get() for get, _ in libs]
        p = concurrent.start(lambda: [get() for get, _ in concurrent._openblas_libraries()])
        during = [get() for get, _ in libs]
        out["blas"] = [len(libs), during, p.result(), [get() for get, _ in libs] == before]
        out["threads"] = threading.active_count()
        print(json.dumps(out))
        """
    )
    assert out == {
        "allowed": True,
        "forked": True,
        "child_pid_differs": True,
        "big": True,
        "error": ["[layout] margin must be positive"] * 2,
        "died": [True, "inline"],
        "unpicklable": "inline",
        "reaped": True,
        "blas": [2, [1, 1], [1, 1], True],  # one thread each while the child runs, then as before
        "threads": 1,
    }


def test_env_var_and_threads_run_inline(monkeypatch):
    """KCDESIGN_FORK=0, or another thread running: the function runs at start, here."""
    monkeypatch.setenv(concurrent.ENV_VAR, "0")
    p = concurrent.start(os.getpid)
    assert (p.forked, p.pid, p.result()) == (False, None, os.getpid())
    monkeypatch.delenv(concurrent.ENV_VAR)
    stop = threading.Event()
    worker = threading.Thread(target=stop.wait)
    worker.start()
    try:
        assert not concurrent.fork_allowed()
        assert concurrent.start(os.getpid).result() == os.getpid()
    finally:
        stop.set()
        worker.join()


def test_inline_error_is_raised_at_start(monkeypatch):
    monkeypatch.setenv(concurrent.ENV_VAR, "0")

    def bad():
        raise InputError("bad", parameter="x")

    with pytest.raises(InputError, match="bad"):
        concurrent.start(bad)


@linux_only
def test_design_forked_equals_design_inline():
    """The wafer die's whole result, stages forked and all inline, is the same to the bit; the
    forked run did fork (stability and the least sensitive layout in a child)."""
    code = """
        import json, os
        from kcdesign.pipeline import concurrent, run_design
        from kcdesign.spec import load_example
        forks = []
        start = concurrent.start
        def recording(fn):
            p = start(fn)
            forks.append(p.forked)
            return p
        concurrent.start = recording
        out = {}
        for name in ("forked", "inline"):  # one process: the second run's memos are warm
            r = run_design(load_example("wafer-die"))
            d = r.to_dict()
            d.pop("stage_seconds", None)
            out[name] = {"result": d, "stages": sorted(r.stage_seconds)}
            os.environ[concurrent.ENV_VAR] = "0"
        out["forks"] = forks
        print(json.dumps(out))
        """

    def strip(x):  # the layout search's own seconds differ run to run
        if isinstance(x, dict):
            return {k: strip(v) for k, v in x.items() if k != "seconds"}
        if isinstance(x, list):
            return [strip(v) for v in x]
        return x

    out = _run(code)
    forked, inline = out["forked"], out["inline"]
    assert out["forks"] == [True, False]
    assert strip(forked["result"]) == strip(inline["result"])
    assert forked["stages"] == inline["stages"]
    assert {"stability", "accuracy", "guideline one", "seating"} <= set(forked["stages"])

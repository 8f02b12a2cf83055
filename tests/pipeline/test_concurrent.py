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
    child that dies or cannot pickle its value gives the inline answer (or its error, at every
    call); cancel reaps it; numpy's and scipy's OpenBLAS run one thread in both processes while
    the child runs; a fork that fails leaves no pipe open and the threads as they were."""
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
        def dies_then_raises():
            if os.getpid() != parent:
                os.kill(os.getpid(), signal.SIGKILL)
            raise InputError("inline too", parameter="x")
        dr = concurrent.start(dies_then_raises)
        for _ in range(2):  # the inline rerun's error, at every call
            try:
                dr.result()
            except InputError as exc:
                out.setdefault("dies_then_raises", []).append(str(exc))

        def fails_in_child():
            if os.getpid() != parent:
                raise ValueError("deep inside")
            return "inline"
        try:
            concurrent.start(fails_in_child).result()
        except ValueError as exc:
            out["note"] = "fails_in_child" in "".join(getattr(exc, "__notes__", []))

        def interrupt(signum, frame):
            raise KeyboardInterrupt
        signal.signal(signal.SIGALRM, interrupt)
        waiting = concurrent.start(sleeps)
        signal.alarm(1)  # Ctrl-C while the parent waits for the child
        try:
            waiting.result()
        except KeyboardInterrupt:
            pass
        try:
            os.waitpid(waiting.pid, os.WNOHANG)
            reaped = False
        except ChildProcessError:
            reaped = True
        try:
            waiting.result()
            again = "returned"
        except KeyboardInterrupt:
            again = "raised"
        out["interrupted"] = [reaped, [get() for get, _ in libs] == before, again]

        real_fork = os.fork
        def no_fork():
            raise OSError(11, "Resource temporarily unavailable")
        os.fork = no_fork
        fds = len(os.listdir("/proc/self/fd"))
        nf = concurrent.start(os.getpid)
        out["no_fork"] = [nf.forked, nf.result() == parent, len(os.listdir("/proc/self/fd")) == fds,
                          [get() for get, _ in libs] == before]
        os.fork = real_fork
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
        "dies_then_raises": ["inline too"] * 2,
        "note": True,  # the child's traceback, as a note of the exception
        "no_fork": [False, True, True, True],  # no process left: inline, no fd or BLAS change
        "interrupted": [True, True, "raised"],  # the child killed and reaped, BLAS given back
        "threads": 1,
    }


def test_env_var_and_threads_run_inline(monkeypatch):
    """KCDESIGN_FORK=0, or another thread running: the function runs here, when its result is
    asked for (the order of a serial run)."""
    monkeypatch.setenv(concurrent.ENV_VAR, "0")
    calls = []
    p = concurrent.start(lambda: calls.append(1) or os.getpid())
    assert (p.forked, p.pid, calls) == (False, None, [])
    assert (p.result(), p.result(), calls) == (os.getpid(), os.getpid(), [1])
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


def test_inline_error_at_every_result_and_cancel_runs_nothing(monkeypatch):
    monkeypatch.setenv(concurrent.ENV_VAR, "0")
    calls = []

    def bad():
        calls.append(1)
        raise InputError("bad", parameter="x")

    p = concurrent.start(bad)
    for _ in range(2):
        with pytest.raises(InputError, match="bad"):
            p.result()
    assert calls == [1]
    c = concurrent.start(bad)
    c.cancel()
    with pytest.raises(RuntimeError, match="cancelled"):
        c.result()
    assert calls == [1]  # the cancelled function never ran


@linux_only
def test_design_forked_equals_design_inline():
    """The wafer die's whole result, stages forked and all inline, is the same to the bit, also
    on the path that adds a carrier and lays out again (its first child cancelled); the forked
    runs did fork (stability and the least sensitive layout in a child), the stages listed in
    the method's order."""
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
        import dataclasses
        die = load_example("wafer-die")
        carrier = dataclasses.replace(  # no suspension without a carrier: layout run twice
            die,
            suspension=dataclasses.replace(
                die.suspension, min_width_mm=10.0, max_width_factor=10.0 / 18.0,
                max_length_factor=1.0,
            ),
        )
        out = {}
        for name in ("forked", "inline"):  # one process: the second run's memos are warm
            for key, spec in (("die", die), ("carrier", carrier)):
                r = run_design(spec)
                d = r.to_dict()
                d.pop("stage_seconds", None)
                out[name + key] = {"result": d, "stages": list(r.stage_seconds),
                                   "added": r.added_mass_kg}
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
    # the carrier run forks twice: its first child is cancelled with the carrier-less contacts
    assert out["forks"] == [True, True, True, False, False, False]
    for key in ("die", "carrier"):
        forked, inline = out["forked" + key], out["inline" + key]
        assert strip(forked["result"]) == strip(inline["result"])
        assert forked["stages"] == inline["stages"]
    assert out["forkeddie"]["added"] == 0.0
    assert out["forkedcarrier"]["added"] > 0.0
    assert out["forkeddie"]["stages"] == [
        "part", "candidates", "layout", "guideline one", "stability", "wear", "seating",
        "accuracy",
    ]  # fmt: skip
    assert "layout (with carrier)" in out["forkedcarrier"]["stages"]

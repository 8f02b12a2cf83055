"""Stages that run side by side: a pure stage function in a forked child process, or inline.

A design run's stages after the layout do not all depend on each other: the stability check
needs the contacts only, guideline one needs them too, and the least sensitive layout needs the
candidates and the supports. On a machine with two cores the run is faster when one of those
goes to a second process while the others run here (the stages hold the GIL, so threads would
not help). :func:`start` does that with ``os.fork``: the child inherits this process as it is
(modules imported, numba's kernels loaded, the inputs in memory, nothing pickled on the way in),
runs one function, sends back its pickled result through a pipe and ends with ``os._exit``;
:meth:`Pending.result` reads it. The result is bit for bit what the same call gives inline: the
child runs the same code on the same bytes (``tests/pipeline/test_concurrent.py`` compares whole
design results run both ways).

The child is forked only where that is safe; otherwise the function runs inline when
:meth:`Pending.result` asks for its value (the order of a serial run; a cancelled one never
runs):

- on Linux only (macOS forks badly once system frameworks run threads; Windows has no fork);
- from the main thread while it is the process's only Python thread: a lock that another thread
  holds at the fork stays locked forever in the child (a Dask worker, a GUI, a caller's thread
  pool all run inline);
- when this process may use more than one CPU (``os.sched_getaffinity``);
- unless ``KCDESIGN_FORK=0`` is set in the environment (a debugger, a profiler that follows one
  process).

A child that cannot be forked (no memory, no process left) or that ends without a result
(killed, out of memory, a value or exception that does not pickle) is not an error of the
design: its function runs inline instead, so the run still ends with the serial answer. An
exception raised by the function in the child is raised again by :meth:`Pending.result`, with
its message, its attributes and, as a note, the child's traceback. The child ignores Ctrl-C (the
parent's handlers decide: :mod:`kcdesign.interrupt`) and is killed by :meth:`Pending.cancel`
when the parent stops early. Warnings the function issues in the child are printed by the
child (to the same stderr); a ``warnings.catch_warnings`` of the parent does not see them.
"""

from __future__ import annotations

import contextlib
import ctypes
import os
import pickle
import signal
import sys
import threading
import traceback
import warnings
from collections.abc import Callable
from typing import Generic, TypeVar

T = TypeVar("T")

#: Set to ``0`` to run every stage in this process (read at each :func:`start`).
ENV_VAR = "KCDESIGN_FORK"


def fork_allowed() -> bool:
    """A child may be forked here now (see the module's list)."""
    if os.environ.get(ENV_VAR, "").strip() == "0":
        return False
    if not sys.platform.startswith("linux") or not hasattr(os, "fork"):
        return False
    if threading.current_thread() is not threading.main_thread():
        return False
    if threading.active_count() > 1:
        return False
    try:
        return len(os.sched_getaffinity(0)) > 1
    except (AttributeError, OSError):  # pragma: no cover - Linux always has it
        return (os.cpu_count() or 1) > 1


class Pending(Generic[T]):
    """The result of :func:`start`: computed here when asked for (inline), or sent by the child."""

    def __init__(
        self,
        fn: Callable[[], T],
        *,
        pid: int | None = None,
        fd: int | None = None,
        restore: Callable[[], None] | None = None,
    ):
        self._fn = fn
        self._restore = restore  # the parent's BLAS threads, given back when the child is done
        self.pid = pid  # the child's process id; None when the function runs inline
        self._fd = fd
        self._value: T | None = None
        self._error: BaseException | None = None
        self._done = False
        self._reaped = False

    @property
    def forked(self) -> bool:
        """The function runs (or ran) in a child process."""
        return self.pid is not None

    def result(self) -> T:
        """The function's value (waits for the child); raises what the function raised, at
        every call."""
        if not self._done:
            self._done = True
            try:
                kind, payload = self._collect()
            except BaseException as exc:  # the inline run raised, or Ctrl-C while waiting
                self._stop_child()
                self._error = exc
                raise
            if kind == "error":
                self._error = payload
            else:
                self._value = payload
        if self._error is not None:
            raise self._error
        return self._value  # type: ignore[return-value]

    def _collect(self) -> tuple[str, object]:
        """``("ok", value)`` or ``("error", exception)``: the child's message, else inline."""
        if self.pid is not None:
            data = self._read_all()
            self._reap()
            self._give_back()
            try:
                return pickle.loads(data)
            except Exception:  # no complete message (the child died: a signal, out of memory)
                pass
        return "ok", self._fn()

    def cancel(self) -> None:
        """Stop a child still running, or an inline function not yet run (no result is
        wanted); nothing when done."""
        if self._done:
            return
        self._done = True
        self._error = RuntimeError("the stage was cancelled")
        self._stop_child()

    def _stop_child(self) -> None:
        """Kill and reap the child if it is not reaped yet; BLAS threads given back."""
        if self.pid is not None and not self._reaped:
            with contextlib.suppress(ProcessLookupError):  # it ended by itself just now
                os.kill(self.pid, signal.SIGKILL)
            self._close()
            self._reap()
        self._give_back()

    def _give_back(self) -> None:
        if self._restore is not None:
            self._restore()
            self._restore = None

    def _read_all(self) -> bytes:
        assert self._fd is not None
        chunks = []
        try:
            while chunk := os.read(self._fd, 1 << 20):
                chunks.append(chunk)
        finally:
            self._close()
        return b"".join(chunks)

    def _close(self) -> None:
        if self._fd is not None:
            os.close(self._fd)
            self._fd = None

    def _reap(self) -> None:
        assert self.pid is not None
        while not self._reaped:
            try:
                os.waitpid(self.pid, 0)
            except ChildProcessError:  # reaped elsewhere (a SIGCHLD handler)
                pass
            except InterruptedError:  # pragma: no cover - PEP 475 retries already
                continue
            self._reaped = True


#: The thread-count functions of the OpenBLAS builds numpy and scipy ship (their symbols carry
#: the build's prefix and, for numpy's 64-bit-integer build, a suffix).
_BLAS_PREFIXES = ("scipy_openblas", "openblas")
_BLAS_SUFFIXES = ("64_", "")


def _openblas_libraries() -> list[tuple[Callable[[], int], Callable[[int], None]]]:
    """(get, set) of the thread count of every OpenBLAS loaded in this process (Linux)."""
    paths = set()
    try:
        with open("/proc/self/maps", encoding="utf-8", errors="replace") as maps:
            for line in maps:
                fields = line.split()
                if len(fields) >= 6 and "openblas" in fields[5].rsplit("/", 1)[-1].lower():
                    paths.add(fields[5])
    except OSError:
        return []
    found = []
    for path in sorted(paths):
        try:
            lib = ctypes.CDLL(path)
        except OSError:
            continue
        for prefix in _BLAS_PREFIXES:
            for suffix in _BLAS_SUFFIXES:
                get = getattr(lib, f"{prefix}_get_num_threads{suffix}", None)
                put = getattr(lib, f"{prefix}_set_num_threads{suffix}", None)
                if get is not None and put is not None:
                    put.argtypes = [ctypes.c_int]
                    found.append((get, put))
                    break
            else:
                continue
            break
    return found


def single_blas_thread() -> Callable[[], None]:
    """Put every OpenBLAS of this process on one thread; returns the function that puts them
    back as they were.

    While two processes run stages side by side on two cores, each OpenBLAS's helper threads
    spin between calls and take the other process's core: guideline one took 0.58 s instead of
    0.35 s beside the forked stability stage on this machine's two cores. The stages' matrices
    are small (six columns), so one BLAS thread costs them nothing.
    """
    libraries = _openblas_libraries()
    before = [get() for get, _ in libraries]
    for _, put in libraries:
        put(1)

    def restore() -> None:
        for (_, put), n in zip(libraries, before, strict=True):
            put(n)

    return restore


def start(fn: Callable[[], T]) -> Pending[T]:
    """``fn()`` in a forked child where :func:`fork_allowed`, else inline at
    :meth:`Pending.result`.

    ``fn`` must be a pure function of data this process already holds: what it changes in the
    child's memory is lost, and only its return value (pickled) comes back. It must not print.
    """
    if not fork_allowed():
        return Pending(fn)
    for stream in (sys.stdout, sys.stderr):  # the child must not write the parent's buffer again
        with contextlib.suppress(AttributeError, OSError, ValueError):
            stream.flush()
    restore = single_blas_thread()  # in both processes while they share the cores
    fds: tuple[int, ...] = ()
    try:
        fds = os.pipe()
        with warnings.catch_warnings():
            # Python >= 3.12 warns at every fork of a process with OS threads; OpenBLAS's
            # (idle, and reset in the child by its own fork handler) are the only ones here,
            # since fork_allowed() saw no other Python thread
            warnings.simplefilter("ignore", DeprecationWarning)
            pid = os.fork()
    except OSError:  # no pipe or no process left: the stage runs here instead
        for fd in fds:
            os.close(fd)
        restore()
        return Pending(fn)
    read_fd, write_fd = fds
    if pid == 0:  # the child: run, send, end; never return into the caller's code
        try:
            os.close(read_fd)
            signal.signal(signal.SIGINT, signal.SIG_IGN)
            signal.signal(signal.SIGTERM, signal.SIG_DFL)
            _child(fn, write_fd)
        finally:
            os._exit(0)
    os.close(write_fd)
    return Pending(fn, pid=pid, fd=read_fd, restore=restore)


def _child(fn: Callable[[], object], write_fd: int) -> None:
    """In the child: ``fn()``'s value or exception, pickled, into ``write_fd``."""
    try:
        message = ("ok", fn())
    except BaseException as exc:  # every error goes back to the parent, with where it arose
        exc.add_note("in the forked stage:\n" + "".join(traceback.format_exception(exc)))
        message = ("error", exc)
    try:
        data = pickle.dumps(message, protocol=pickle.HIGHEST_PROTOCOL)
    except Exception:  # an unpicklable value or exception: send nothing, the parent reruns
        data = b""
    view = memoryview(data)
    try:
        while view:
            view = view[os.write(write_fd, view) :]
    except OSError:  # the parent is gone or cancelled this child
        pass
    finally:
        os.close(write_fd)

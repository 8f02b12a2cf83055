"""Ctrl-C and SIGTERM, correct by construction: one exception in the main thread, never a signal
in a worker.

Python runs signal handlers in the main thread only, between two bytecodes. Raising
``KeyboardInterrupt`` there at an arbitrary moment is what went wrong before: raised while numba
compiled (inside a ctypes callback) or while a weak-reference callback ran, it was printed as
"Exception ignored" and lost, and the run went on; raised while worker threads were inside
compiled code, the interpreter tore down state they were using (a segfault). This module makes
three promises instead:

* :func:`handlers` installs the handlers of SIGINT and SIGTERM for the CLI's whole run, first of
  all (before the heavy imports). A signal raises :class:`Interrupted` in the main thread, which
  the CLI turns into one line and exit status 128 + the signal number (130, 143).
* Inside :func:`cooperative` (the layout search) a signal raises nothing: it sets a stop flag
  that the compiled kernel polls between pairs; the driver collects the finished work and
  returns the best so far marked ``partial``; :func:`kcdesign.layout.find_layout` then raises
  :class:`Interrupted` carrying that partial result.
* An :class:`Interrupted` that some callback swallowed is delivered again (every
  ``REDELIVER_S``) until the CLI acknowledges it, and is never printed as "Exception ignored".
* Nothing is raised while a module is being imported (an exception inside a C extension's
  initialiser can crash the interpreter: cascadio's does) or while an :class:`Interrupted` is
  already unwinding (its clean-up runs to its end); the signal is delivered as soon as the import
  or the clean-up is over. This holds in the middle of a run too: the CLI imports cascadio when
  the first STEP file is read, not at start-up (:mod:`kcdesign.deferred`).
"""

from __future__ import annotations

import _thread
import contextlib
import signal
import sys
import threading
from collections.abc import Iterator
from typing import Any

#: Seconds between two deliveries of a signal whose exception a callback swallowed.
REDELIVER_S = 0.25


class Interrupted(KeyboardInterrupt):
    """The run was stopped by SIGINT or SIGTERM (a ``KeyboardInterrupt``, so ``except Exception``
    never swallows it).

    Attributes
    ----------
    signum : int
        The signal (``signal.SIGINT`` or ``signal.SIGTERM``).
    partial : object or None
        The best-so-far result of the interrupted computation (a ``LayoutResult`` with
        ``partial=True``), when there is one.
    """

    def __init__(self, signum: int, partial: Any = None) -> None:
        super().__init__(signal.Signals(signum).name)
        self.signum = int(signum)
        self.partial = partial

    @property
    def exit_status(self) -> int:
        """128 + the signal number, the shell's convention (130 for SIGINT, 143 for SIGTERM)."""
        return 128 + self.signum

    @property
    def signal_name(self) -> str:
        return signal.Signals(self.signum).name


class _State:
    def __init__(self) -> None:
        self.lock = threading.Lock()
        self.signum: int | None = None  # the first signal received since install
        self.cooperative = 0  # depth of cooperative sections in the main thread
        self.stops: list[Any] = []  # stop flags (int64 arrays) of the open sections
        self.installed = False
        self.acknowledged = False
        self.watchdog: threading.Thread | None = None


_state = _State()


def requested() -> int | None:
    """The signal received during this run (None if none): work that can stop should stop."""
    return _state.signum


#: ``__name__`` of the import system's own modules (frozen or not): a frame of one of them on
#: the stack means a module is being imported.
_IMPORT_MODULES = frozenset(
    {"importlib._bootstrap", "importlib._bootstrap_external", "_frozen_importlib",
     "_frozen_importlib_external"}
)  # fmt: skip


def _importing(frame: Any) -> bool:
    """A module is being imported somewhere up the stack of ``frame``."""
    while frame is not None:
        if frame.f_globals.get("__name__") in _IMPORT_MODULES:
            return True
        frame = frame.f_back
    return False


def _unwinding() -> bool:
    """An :class:`Interrupted` is already on its way out (an ``except``/``finally`` of it, a
    context manager's ``__exit__``): the clean-up it runs must not be cut short by another."""
    return isinstance(sys.exc_info()[1], Interrupted)


def _handler(signum: int, frame: Any) -> None:
    if _state.signum is None:
        _state.signum = signum
    for stop in _state.stops:
        stop[0] = 1
    if _state.cooperative or _state.acknowledged:
        return  # the cooperative section stops on its flag; the CLI is already leaving
    _start_redelivery()
    if _importing(frame) or _unwinding():
        # Deferred, redelivered every REDELIVER_S: an exception raised into a module's import
        # kills C-extension initialisers (SIGINT while trimesh imports cascadio segfaulted
        # 5 of 5 times, plain ``python -c "import trimesh"`` too) and libraries that catch
        # BaseException around an import swallow it; one raised into the clean-up of the
        # first left ``.OUT.partial-*`` behind.
        return
    raise Interrupted(_state.signum)


def _redeliver() -> None:
    while True:
        threading.Event().wait(REDELIVER_S)
        if _state.acknowledged or not _state.installed or not main_thread_alive():
            return
        if not _state.cooperative and _state.signum is not None:
            _thread.interrupt_main(_state.signum)


def main_thread_alive() -> bool:
    return threading.main_thread().is_alive()


def _start_redelivery() -> None:
    if _state.watchdog is None:
        _state.watchdog = threading.Thread(
            target=_redeliver, name="kcdesign-interrupt", daemon=True
        )
        _state.watchdog.start()


def _unraisable(hook: Any) -> Any:
    def quiet(args: Any) -> None:
        if isinstance(args.exc_value, Interrupted):
            return  # swallowed in a callback: redelivered, never printed
        hook(args)

    return quiet


def raise_pending() -> None:
    """Raise the :class:`Interrupted` of a signal received but not yet delivered (deferred by an
    import and the run ended within ``REDELIVER_S``): a run that was asked to stop must not end
    as a success. Called by the CLI after the command and before an output is moved in place."""
    if _state.installed and not _state.acknowledged and _state.signum is not None:
        raise Interrupted(_state.signum)


def acknowledge() -> None:
    """The CLI has caught :class:`Interrupted` and is leaving: later signals only record."""
    _state.acknowledged = True


@contextlib.contextmanager
def handlers() -> Iterator[None]:
    """Install the SIGINT and SIGTERM handlers for the duration (main thread only).

    SIGINT is left alone where it is ignored (``nohup``, a background job). On exit the previous
    handlers come back, so an in-process caller (the tests) is unaffected.
    """
    if threading.current_thread() is not threading.main_thread() or _state.installed:
        yield
        return
    previous = {}
    for sig in (signal.SIGINT, signal.SIGTERM):
        old = signal.getsignal(sig)
        if sig == signal.SIGINT and old == signal.SIG_IGN:
            continue
        previous[sig] = old
        signal.signal(sig, _handler)
    old_hook = sys.unraisablehook
    sys.unraisablehook = _unraisable(old_hook)
    _state.__init__()
    _state.installed = True
    try:
        yield
    finally:
        _state.acknowledged = True
        _state.installed = False
        sys.unraisablehook = old_hook
        for sig, old in previous.items():
            signal.signal(sig, old)


@contextlib.contextmanager
def cooperative(stop: Any = None) -> Iterator[Any]:
    """A section in which a signal sets ``stop[0] = 1`` instead of raising.

    Parameters
    ----------
    stop : (1,) int64 array, optional
        The flag to set (a fresh one when None). It is set at once when a signal came earlier.

    Yields
    ------
    (1,) int64 array
        The flag; the code in the section polls it and stops soon after it turns non-zero.
    """
    import numpy as np

    flag = np.zeros(1, dtype=np.int64) if stop is None else stop
    main = threading.current_thread() is threading.main_thread()
    with _state.lock:  # a section in any thread stops on a signal; only the main one defers it
        _state.stops.append(flag)
        _state.cooperative += int(main)
    if _state.signum is not None:
        flag[0] = 1
    try:
        yield flag
    finally:
        with _state.lock:
            _state.cooperative -= int(main)
            _state.stops = [s for s in _state.stops if s is not flag]
        if main and not _state.cooperative and _state.signum is not None and _state.installed:
            _start_redelivery()  # a signal deferred here is raised soon after the section

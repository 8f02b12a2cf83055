"""The ``kcdesign`` command line: a thin layer over the Python API.

Each sub-command lives in its own module with ``register(subparsers)``; this module wires them
and turns the library's errors into exit statuses: 2 for bad input (``InputError``, a missing
optional dependency, argparse usage errors), 3 for a valid but infeasible design
(``InfeasibleDesign``), 128 + the signal for SIGINT and SIGTERM (130, 143). ``--debug`` shows
the traceback.

The signal handlers are installed before anything heavy is imported (the sub-commands' run
functions import numpy, scipy, trimesh and numba), so Ctrl-C during start-up is the same one line
as Ctrl-C during a search (:mod:`kcdesign.interrupt`). Registering a sub-command imports only
argparse, the standard library and light constants, so ``--help``, ``kcdesign materials`` and a
usage error start in a fraction of a second (tests/cli/test_lazy_start.py, issue 13).

When :func:`main` is the program (called without ``argv``: the ``kcdesign`` console script,
``python -m kcdesign``), the process is the CLI's, and it keeps trimesh from importing cascadio
(OpenCASCADE, +34 MB and 0.1–0.3 s) at start-up: :func:`kcdesign.deferred.defer` marks it not
importable, so trimesh registers no STEP loader of its own in this process, and kcdesign's STEP
reader (:func:`kcdesign.geometry.cad.load_step`, the same tessellation) imports it when a STEP
file is read. Likewise it keeps modules a run never uses from executing although numpy, scipy,
trimesh and numba import them (numpy.f2py, numpy.testing, networkx, cffi, ...:
:func:`kcdesign.deferred.defer_unused`, ≈ 0.3 CPU-s); each runs when something uses it. A
caller that passes ``argv`` (a test, a script, a notebook) runs in its own process and its
imports are left as they are.

The program's process also ends without the interpreter's teardown: once the command has
finished, its output is flushed and the exit handlers (:mod:`atexit`, the finalizers of
temporary folders) have run, :func:`main` calls :func:`os._exit` instead of letting Python
clear the thousands of modules numpy, scipy, trimesh, numba and coal load one by one. That
teardown writes nothing and frees nothing the system does not reclaim anyway, and takes
0.3–0.5 s after a design run (issue 13; ``benchmarks/bench_design.py``). It is skipped, and
the ordinary exit taken, while any other thread still runs, and for callers that pass ``argv``.

Output to a closed pipe (``kcdesign materials | head``) ends quietly with status 0; a full disk
(``> /dev/full``) is exit 2, one line.
"""

from __future__ import annotations

import argparse
import atexit
import contextlib
import errno
import importlib
import os
import sys
import warnings
from collections.abc import Sequence

from kcdesign import __version__, deferred, interrupt
from kcdesign.errors import InfeasibleDesign, InputError, KCDesignError, MissingDependency

#: Sub-command modules, in the order of the method.
COMMANDS = (
    "design",
    "candidates",
    "layout",
    "indenter",
    "stability",
    "suspension",
    "wear",
    "accuracy",
    "seating",
    "materials",
    "study",
)

EXIT_OK, EXIT_INTERNAL, EXIT_INPUT, EXIT_INFEASIBLE, EXIT_INTERRUPT = 0, 1, 2, 3, 130


class _Parser(argparse.ArgumentParser):
    """argparse with its usage errors in one line (exit 2), like every other bad input.

    argparse prints the usage block and then the error (two lines or more); the usage is one
    ``--help`` away. The sub-commands' parsers are of this class too (``add_subparsers`` uses
    the parent's class).
    """

    def error(self, message: str):  # type: ignore[override]
        text = " ".join(message.split())
        self.exit(EXIT_INPUT, f"{self.prog}: error: {text} (see {self.prog} --help)\n")


def build_parser() -> argparse.ArgumentParser:
    """The argument parser with every available sub-command registered."""
    parser = _Parser(
        prog="kcdesign",
        description="Design kinematic couplings for small parts in vacuum "
        "(contact layout, indenter size, suspension, wear).",
    )
    parser.add_argument("--version", action="version", version=f"kcdesign {__version__}")
    parser.add_argument(
        "--debug", action="store_true", help="show the full traceback when something fails"
    )
    sub = parser.add_subparsers(dest="command", metavar="COMMAND", required=True)
    for name in COMMANDS:
        try:
            module = importlib.import_module(f"kcdesign.cli.{name}")
        except ModuleNotFoundError as exc:
            if exc.name != f"kcdesign.cli.{name}":
                raise
            continue
        module.register(sub)
    for command in sub.choices.values():  # each command's flags, for naming an input's flag
        flags = frozenset(o for a in command._actions for o in a.option_strings)
        command.set_defaults(_flags=flags)
    return parser


def main(argv: Sequence[str] | None = None) -> int:
    """Run the CLI with ``argv`` (default ``sys.argv[1:]``); returns the exit status.

    Without ``argv`` the call is the program's, in a process of its own: cascadio is then
    imported only if a STEP file is read (the module docstring, :mod:`kcdesign.deferred`), and
    the process ends here, without the interpreter's teardown (:func:`_end_process`).
    """
    if argv is None:
        deferred.defer("cascadio")  # before anything imports trimesh
        deferred.defer_unused()  # and what a run never uses (numpy.f2py, networkx, cffi, ...)
    status = _main(argv)
    if argv is None:
        _end_process(status)
    return status


def _end_process(status: int) -> None:
    """End the program's process with ``status`` now, if nothing else is left to finish.

    Flushes stdout and stderr and runs the exit handlers, as the interpreter would, then
    :func:`os._exit`: what is skipped is only the teardown of the loaded modules (module
    docstring). Returns (and the caller exits the ordinary way) while another thread runs or
    when a stream cannot be flushed.
    """
    import threading

    if threading.active_count() > 1:
        return
    try:
        sys.stdout.flush()
        sys.stderr.flush()
    except (OSError, ValueError):  # a stream gone since: let the ordinary exit report it
        return
    try:
        atexit._run_exitfuncs()
        sys.stdout.flush()
        sys.stderr.flush()
    except KeyboardInterrupt:
        os._exit(EXIT_INTERRUPT)
    except (OSError, ValueError):
        pass
    os._exit(status)


def _main(argv: Sequence[str] | None) -> int:
    with interrupt.handlers(), warnings.catch_warnings():
        warnings.showwarning = _show_warning
        command = "kcdesign"
        debug = False
        try:
            parser = build_parser()
            args = parser.parse_args(argv)
            command, debug = f"kcdesign {args.command}", args.debug
            status = _run(args)
            interrupt.raise_pending()  # a deferred signal the run outpaced is still the answer
            _flush_stdout()
            return status
        except interrupt.Interrupted as exc:
            interrupt.acknowledge()
            # \r and blanks first: a progress line ("layout search 40 %") is overwritten
            _quiet_print(f"\r{' ' * 79}\r{command}: interrupted by {exc.signal_name}")
            return exc.exit_status
        except KeyboardInterrupt:  # SIGINT arrived where the handlers were not installed
            interrupt.acknowledge()
            _quiet_print(f"{command}: interrupted")
            return EXIT_INTERRUPT
        except BrokenPipeError:  # the reader went away (``| head``): stop quietly, as cat does
            _detach_stdout()
            return EXIT_OK
        except OSError as exc:  # only ENOSPC reaches here (see _run)
            _detach_stdout()
            if debug:
                raise
            _quiet_print(f"{command}: error: cannot write the output: {os.strerror(exc.errno)}")
            return EXIT_INPUT
        except Exception:
            signum = interrupt.requested()
            if signum is None:
                raise
            # A signal arrived first and some code turned its KeyboardInterrupt into another
            # error (numpy's C-extension import makes it an ImportError): it is the signal's.
            interrupt.acknowledge()
            if debug:
                raise
            stopped = interrupt.Interrupted(signum)
            _quiet_print(f"\r{' ' * 79}\r{command}: interrupted by {stopped.signal_name}")
            return stopped.exit_status


def _run(args: argparse.Namespace) -> int:
    try:
        from kcdesign.bounds import check_cli

        check_cli(args)  # magnitudes that would overflow or exhaust memory, before any work
        return int(args.func(args) or 0)
    except (InputError, MissingDependency) as exc:
        if args.debug:
            raise
        from kcdesign.cli._common import flag_message  # the parameter spelled as its flag

        message = flag_message(exc, getattr(args, "_flags", ()))
        print(f"kcdesign {args.command}: error: {message}", file=sys.stderr)
        return EXIT_INPUT
    except InfeasibleDesign as exc:
        if args.debug:
            raise
        print(f"kcdesign {args.command}: no feasible design: {exc}", file=sys.stderr)
        return EXIT_INFEASIBLE
    except KCDesignError as exc:
        if args.debug:
            raise
        print(f"kcdesign {args.command}: error: {exc}", file=sys.stderr)
        return EXIT_INTERNAL
    except BrokenPipeError:
        raise
    except Exception as exc:
        if interrupt.requested() is not None:
            raise  # a consequence of the signal: main reports the signal, not an internal error
        if isinstance(exc, OSError) and exc.errno in (errno.ENOSPC, errno.EDQUOT):
            raise  # a full disk or quota: the user's to fix, exit 2 (main)
        if args.debug:
            raise
        print(
            f"kcdesign {args.command}: internal error: {type(exc).__name__}: {exc} "
            "(please report it; --debug shows the traceback)",
            file=sys.stderr,
        )
        return EXIT_INTERNAL


def _show_warning(message, category, filename, lineno, file=None, line=None) -> None:
    """A warning as one line on stderr (not Python's two lines with a source excerpt)."""
    del category, filename, lineno, file, line
    _quiet_print(f"kcdesign: warning: {message}")


def _flush_stdout() -> None:
    """Flush stdout inside the protection, so a closed pipe or a full disk is seen here."""
    sys.stdout.flush()


def _detach_stdout() -> None:
    """Point stdout at /dev/null, so Python's own flush at exit does not fail a second time."""
    with contextlib.suppress(OSError, ValueError, AttributeError):  # not a real file (tests)
        devnull = os.open(os.devnull, os.O_WRONLY)
        os.dup2(devnull, sys.stdout.fileno())
        os.close(devnull)


def _quiet_print(line: str) -> None:
    """One line on stderr that never raises (stderr may be a closed pipe too)."""
    with contextlib.suppress(OSError, ValueError):
        print(line, file=sys.stderr, flush=True)

"""Optional heavy imports that a kcdesign command-line process defers until a run needs them.

``import trimesh`` imports cascadio (OpenCASCADE's wheel) at once, to register trimesh's STEP
loader: +34 MB of resident memory and 0.1–0.3 s on every run, also on the many that read no STEP
file (a box part, an STL). In its own process only (:func:`kcdesign.cli.main` called as the
program, see its docstring) the CLI calls :func:`defer` before anything imports trimesh: the
module is marked "not importable" (``sys.modules[name] = None``, Python's own way of blocking an
import), so trimesh registers no STEP loader and moves on. kcdesign's STEP reader
(:func:`kcdesign.geometry.cad.load_step`) asks :func:`load` for the module when, and only when, a
STEP file is read; :func:`load` lifts the mark and imports it then. That import is protected from
Ctrl-C like every import of the run (:mod:`kcdesign.interrupt`: the signal is delivered once the
import is over; a SIGINT inside cascadio's initialiser segfaulted).

A Python program that imports kcdesign is not affected: nothing is deferred unless the CLI owns
the process, and :func:`load` lifts only a mark that :func:`defer` set (a program's own
``sys.modules["cascadio"] = None`` still blocks it).

Standard library only: the CLI imports this module before numpy.
"""

from __future__ import annotations

import importlib
import importlib.util
import sys
from types import ModuleType

#: The modules this process marked as not importable (set by :func:`defer`).
_deferred: set[str] = set()


def defer(name: str) -> bool:
    """Keep ``name`` from being imported by other packages until :func:`load` asks for it.

    Returns True if the mark was set; False if the module was already imported (or blocked by
    someone else), which is left as it is.
    """
    if name in sys.modules:
        return False
    sys.modules[name] = None  # type: ignore[assignment]  # "import name" raises ImportError
    _deferred.add(name)
    return True


def deferred(name: str) -> bool:
    """``name`` is marked by :func:`defer` and not imported since."""
    return name in _deferred and name in sys.modules and sys.modules[name] is None


def load(name: str) -> ModuleType | None:
    """The module ``name``, imported now if needed; None when it is not installed (or a
    program blocked it itself).

    A mark set by :func:`defer` is lifted first. The import runs under the CLI's signal handlers,
    which defer SIGINT and SIGTERM while any module imports (:mod:`kcdesign.interrupt`).
    """
    if deferred(name):
        sys.modules.pop(name, None)  # another thread may have lifted it first
    _deferred.discard(name)
    if name in sys.modules:
        return sys.modules[name]  # imported, or None: blocked by the program, not by us
    if importlib.util.find_spec(name) is None:
        return None
    return importlib.import_module(name)

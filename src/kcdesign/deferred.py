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

Two more kinds of deferral keep a design run from executing modules it never uses (issue 13;
the list is :data:`UNUSED` and :data:`UNUSED_WHILE`, set by :func:`defer_unused`):

* :func:`lazy`: the first import of the module gives a module object whose code runs at the
  first use of one of its attributes, by whoever uses it (once, under a lock, inside the import
  system's own frames, so Ctrl-C waits for it as for any import). Later ``import name``
  statements return the same object, still not executed (they read only its ``__spec__``);
  ``import name.sub`` runs it first. For modules other packages import but a run never touches:
  scipy's array-API wrapper of numpy (``scipy._lib.array_api_compat``'s ``clone_module``) reads
  every name of numpy, which imports numpy's lazy submodules ``numpy.f2py`` (+
  charset_normalizer), ``numpy.testing`` (+ unittest, importlib.metadata, email) and two small
  ones; trimesh imports ``scipy.ndimage`` (voxels), ``PIL.Image`` (textures, rasters) and
  ``fcl`` (its collision manager); numba imports ``yaml`` for a ``.numba_config.yaml`` file. A
  module reached by ``from name import x`` (an attribute) gains nothing: it executes then.
* :func:`defer_while`: the module is not importable while another one is being imported, and
  importable again afterwards. numba's ``numba.core.typing.cffi_utils`` (imported at the first
  call of a compiled function) imports cffi (+ pycparser) and builds an ``FFI()`` only to type
  cffi function pointers, which kcdesign never passes; without cffi numba types everything else
  the same. ``scipy._lib._testutils`` imports Cython's shadow module and version for scipy's
  own tests. trimesh imports networkx in seven modules at its import (one of them as ``from
  networkx import Graph``, which would execute a :func:`lazy` module), for graph algorithms a run
  uses only on a mesh whose winding or holes need repair; once trimesh is imported, its modules'
  ``nx`` names are bound to a :func:`lazy` networkx (``rebind``), so such a repair imports
  networkx then and works as before. ``trimesh.base.Graph`` (a return annotation, not used at
  run time) stays trimesh's stand-in.

Together ≈ 0.3 CPU-s of a 3.3 CPU-s wafer-die run (docs/benchmarks.md).

One consequence: a package's ``try: import name`` no longer catches a *broken* install of a
:func:`lazy` module at its import (trimesh's guards of fcl and PIL do that); the error is raised
where the module is first used instead, naming the module.

A Python program that imports kcdesign is not affected: nothing is deferred unless the CLI owns
the process, and :func:`load` lifts only a mark that :func:`defer` set (a program's own
``sys.modules["cascadio"] = None`` still blocks it).

Standard library only: the CLI imports this module before numpy.
"""

from __future__ import annotations

import importlib
import importlib.abc
import importlib.machinery
import importlib.util
import sys
import threading
from collections.abc import Sequence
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


def lazy(name: str) -> bool:
    """Make the first import of the module ``name`` give an object that runs its code on first use.

    Only a pure-Python module (a ``.py`` file or its cache) is made lazy; an extension module, a
    namespace package or one not installed is imported as usual. Returns False, and changes
    nothing, if the module is imported already.
    """
    if name in sys.modules:
        return False
    _finder().lazy.add(name)
    return True


def defer_while(name: str, importer: str, *, rebind: Sequence[str] = ()) -> bool:
    """Keep ``name`` from being imported while the module ``importer`` is being imported.

    Other modules see ``name`` as not installed during that import (their ``try: import name``
    takes its ``except ImportError``) and as installed afterwards. With ``rebind``, the module
    globals of these names in ``importer`` and its submodules that are not modules (the
    importer's stand-ins for the missing module) are then bound to ``name`` made :func:`lazy`.

    Returns False, and changes nothing, if either module is imported already.
    """
    if name in sys.modules or importer in sys.modules:
        return False
    _finder().watch[importer] = (name, tuple(rebind))
    return True


#: Loaders of modules written in Python (whose code can wait): source and compiled-only files.
_PYTHON_LOADERS = (importlib.machinery.SourceFileLoader, importlib.machinery.SourcelessFileLoader)


class _Finder(importlib.abc.MetaPathFinder):
    """The first entry of ``sys.meta_path`` while something is :func:`lazy` or deferred while an
    importer imports: finds the module as the rest of ``sys.meta_path`` would, and gives its
    spec a loader of this module that delegates to the real one."""

    def __init__(self) -> None:
        self.lazy: set[str] = set()
        self.watch: dict[str, tuple[str, tuple[str, ...]]] = {}
        self.made_lazy: set[str] = set()

    def find_spec(self, fullname, path=None, target=None):
        done = sys.modules.get(fullname)
        if done is not None and target is None and fullname.rpartition(".")[0] in self.made_lazy:
            # ``import pkg.sub`` of a lazy pkg: the import system read pkg.__path__, so pkg's
            # code ran, and it imported pkg.sub itself; the import system, which looked for
            # pkg.sub in sys.modules before, would now run it a second time
            return importlib.machinery.ModuleSpec(fullname, _Imported(done))
        if fullname not in self.lazy and fullname not in self.watch:
            return None
        spec = _find_real_spec(self, fullname, path, target)
        if spec is None or not isinstance(spec.loader, _PYTHON_LOADERS):
            return spec  # an extension module, a namespace package, not installed: as usual
        if fullname in self.watch:
            spec.loader = _WatchLoader(spec.loader, *self.watch[fullname])
        else:
            spec.loader = _LazyLoader(spec.loader)
        return spec


def _find_real_spec(finder, fullname, path, target):
    for other in sys.meta_path:
        if other is finder or not hasattr(other, "find_spec"):
            continue
        spec = other.find_spec(fullname, path, target)
        if spec is not None:
            return spec
    return None


_FINDER: list[_Finder] = []


def _finder() -> _Finder:
    if not _FINDER:
        _FINDER.append(_Finder())
        sys.meta_path.insert(0, _FINDER[0])
    return _FINDER[0]


def _hand_back(module: ModuleType, loader: importlib.abc.Loader) -> None:
    """The module and its spec name the real loader again (importlib.resources, inspect and
    linecache ask it for the module's files and source)."""
    module.__spec__.loader = loader
    module.__loader__ = loader


class _WatchLoader(importlib.abc.Loader):
    """Runs the real loader with ``name`` marked not importable (:func:`defer_while`)."""

    def __init__(self, loader, name: str, rebind: tuple[str, ...]) -> None:
        self.loader, self.name, self.rebind = loader, name, rebind

    def create_module(self, spec):
        return self.loader.create_module(spec)

    def exec_module(self, module: ModuleType) -> None:
        _hand_back(module, self.loader)
        _finder().watch.pop(module.__name__, None)
        marked = self.name not in sys.modules
        if marked:
            sys.modules[self.name] = None  # type: ignore[assignment]
        try:
            self.loader.exec_module(module)
        finally:
            if marked and self.name in sys.modules and sys.modules[self.name] is None:
                del sys.modules[self.name]
        if self.rebind and marked:
            _rebind(module.__name__, self.name, self.rebind)


def _rebind(importer: str, name: str, names: tuple[str, ...]) -> None:
    stand_ins = [
        (module, attr)
        for key, module in list(sys.modules.items())
        if (key == importer or key.startswith(importer + ".")) and module is not None
        for attr in names
        if attr in vars(module) and not isinstance(vars(module)[attr], ModuleType)
    ]
    if not stand_ins:
        return
    lazy(name)
    try:
        target = importlib.import_module(name)  # not executed (unless it cannot be lazy)
    except ImportError:  # not installed after all: the stand-ins say so, as they did
        return
    for module, attr in stand_ins:
        setattr(module, attr, target)


class _Imported(importlib.abc.Loader):
    """Gives the import system the module that is already imported (:meth:`_Finder.find_spec`)."""

    def __init__(self, module: ModuleType) -> None:
        self.module, self.spec = module, module.__spec__

    def create_module(self, spec):
        return self.module

    def exec_module(self, module: ModuleType) -> None:
        module.__spec__ = self.spec  # the import system set its own: the module's again


class _LazyLoader(importlib.abc.Loader):
    """Turns the new module into a :class:`_LazyModule` instead of running it (:func:`lazy`)."""

    def __init__(self, loader) -> None:
        self.loader = loader

    def create_module(self, spec):
        return self.loader.create_module(spec)

    def exec_module(self, module: ModuleType) -> None:
        _hand_back(module, self.loader)
        _finder().lazy.discard(module.__name__)
        _finder().made_lazy.add(module.__name__)
        module.__spec__.loader_state = {"lock": threading.RLock(), "loading": False}
        module.__class__ = _LazyModule


#: Attributes a lazy module gives without running its code: what the import system reads of a
#: module found in ``sys.modules`` at a later ``import name`` (the spec, whether it is still
#: initialising), and its name.
_WITHOUT_LOADING = frozenset({"__spec__", "__name__", "__class__"})


class _LazyModule(ModuleType):
    """A module whose code runs at the first use of an attribute (other than its spec).

    The code runs once, under a lock (as Python 3.12's ``importlib.util.LazyLoader`` does):
    another thread that uses the module meanwhile waits; the module's own code (and its
    submodules' imports) reads its attributes as usual. If the code raises, the module is removed
    from ``sys.modules`` (as a failed import is) and the error is the caller's. Not guarded
    against: two threads that first use the same lazy package while one of them imports a
    submodule of it (each would wait for the other's lock) — nothing in a run uses these modules.
    """

    def __getattribute__(self, attr: str):
        if attr in _WITHOUT_LOADING:
            return object.__getattribute__(self, attr)
        spec = object.__getattribute__(self, "__spec__")
        state = spec.loader_state
        with state["lock"]:
            if type(self) is _LazyModule and not state["loading"]:
                state["loading"] = True
                try:
                    spec.loader.exec_module(self)
                except BaseException:
                    if sys.modules.get(spec.name) is self:
                        del sys.modules[spec.name]
                    raise
                finally:
                    state["loading"] = False
                    self.__class__ = ModuleType
        return object.__getattribute__(self, attr)

    def __delattr__(self, attr: str) -> None:
        self.__getattribute__("__dict__")  # run the code first, as for any other use
        ModuleType.__delattr__(self, attr)


def loaded(name: str) -> bool:
    """The module ``name`` is imported and its code has run (not a :func:`lazy` one not yet used,
    not a mark set by :func:`defer`)."""
    module = sys.modules.get(name)
    return module is not None and type(module) is not _LazyModule


#: Modules a design run never executes although the packages it uses import them (module
#: docstring): made :func:`lazy` by :func:`defer_unused`.
UNUSED = (
    "numpy.f2py",  # scipy's clone_module of numpy (+ charset_normalizer)
    "numpy.testing",  # the same (+ unittest, importlib.metadata, email)
    "numpy.char",  # the same
    "numpy.ctypeslib",  # the same
    "scipy.ndimage",  # trimesh.voxel
    "PIL.Image",  # trimesh.visual (textures) and trimesh.path.raster
    "PIL.ImageDraw",  # trimesh.path.raster
    "fcl",  # trimesh.collision (kcdesign's room check uses coal)
    "yaml",  # numba.core.config, for a .numba_config.yaml in the working folder
)

#: ``(module, importer, rebind)``: not importable while the importer imports (:func:`defer_while`).
UNUSED_WHILE = (
    ("cffi", "numba.core.typing.cffi_utils", ()),  # typing of cffi functions (+ pycparser)
    ("networkx", "trimesh", ("nx",)),  # graph algorithms of a mesh repair
    ("cython", "scipy._lib._testutils", ()),  # scipy's own tests (+ Cython's version)
)


def defer_unused() -> None:
    """Defer what a run of the command line never uses (:data:`UNUSED`, :data:`UNUSED_WHILE`):
    in the program's own process only (:func:`kcdesign.cli.main`), before numpy is imported."""
    for name in UNUSED:
        lazy(name)
    for name, importer, rebind in UNUSED_WHILE:
        defer_while(name, importer, rebind=rebind)

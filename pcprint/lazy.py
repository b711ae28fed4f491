"""Imports written at a module's top, executed when first used.

Every module states all of its imports at its top, as ordinary import statements, where a
reader, ``ruff``, ``pydeps`` and the import contract test (``tests/test_import_contract.py``)
see them. The imports of a module that is costly to load and not needed on every path
(scipy's optimisers, matplotlib, trimesh, the design search, the studio's server) are
written in a block::

    from pcprint.lazy import lazy_imports

    with lazy_imports():
        import scipy.optimize
        from pcprint.calibrate import fit

and each module imported in the block is created at once but runs its body on the first
access to one of its attributes (``fit.fit_spec``), so that ``pcprint check`` does not pay
for what only ``pcprint design`` uses. A block imports modules, not names: ``from
pcprint.calibrate.fit import fit_spec`` reads ``fit_spec`` at once and so loads the module
(its parent packages, which are light, always load). Outside a block every import is an
ordinary one.

Why not ``importlib.util.LazyLoader`` as it is (or scientific-python's ``lazy_loader``, which
is built on it): its module loads on *any* attribute access, including the import system's
own look at ``__spec__``, so a second module importing scipy.optimize lazily loads it,
its ``from scipy import ndimage`` runs scipy's package body (and scipy's own lazy
``__getattr__`` then imports ndimage at once), and its load is not safe when two threads
touch a module for the first time at once (Python 3.11). Here, within a block, the import
metadata (``__spec__``, ``__path__``, ...) never loads a module, a block binds a package's module
without running the package, and a load holds a lock, so another thread waits for the
finished module. Outside a block, an import of a module some block imported lazily runs
its body (as any plain import guarantees: an import for its effects keeps them).
(A package that binds a name of one of its modules to something else,
as ``pcprint.continuum`` binds ``validate`` to a function, gives the module in a block:
``tests/test_import_contract.py`` checks that no block imports such a name.)

Only modules loaded from source or bytecode files are made lazy; an extension module, a
namespace package or a module from a zip loads at once. A module that is not installed
raises :class:`ModuleNotFoundError` at the block, as a plain import would; optional extras are
imported with :func:`pcprint.errors.require` where they are needed, so that the message can
say which ``pip install "pcprint[...]"`` brings them.
"""

from __future__ import annotations

import importlib
import importlib.machinery
import sys
import threading
from contextlib import contextmanager
from types import ModuleType

#: attributes the import system reads without wanting the module's body
_METADATA = frozenset({"__spec__", "__name__", "__path__", "__loader__", "__package__", "__file__", "__class__",
                       "__cached__"})
_LOCK = threading.RLock()
_loading: set[int] = set()
_state = threading.local()


def _depth() -> int:
    return getattr(_state, "depth", 0)


class _LazyModule(ModuleType):
    """A module whose body runs on the first access to an attribute that is not import metadata.

    Within a block, binding a package's module does not run the package's body (``from
    scipy import ndimage``, ``import scipy.optimize as optimize``): the import system's look
    for the name (``hasattr``) finds no attribute when the package has such a module, and
    then gets the lazy module it bound on the package."""

    def __getattribute__(self, attr):
        if attr not in _METADATA or (attr == "__spec__" and not _depth()):
            # (outside a block the import system reading __spec__ is a plain ``import m``: it
            # runs the body, as an import for its effects expects)
            if _depth():
                bound = ModuleType.__getattribute__(self, "__dict__")
                if attr in bound:
                    if isinstance(bound[attr], ModuleType):
                        return bound[attr]
                elif _has_module(self, attr):
                    raise AttributeError(attr)
            _load(self)
        return ModuleType.__getattribute__(self, attr)

    def __delattr__(self, attr):
        _load(self)
        ModuleType.__delattr__(self, attr)


def _has_module(package: ModuleType, name: str) -> bool:
    """Whether ``package`` (not loaded yet) has a module ``name`` in its folder."""
    path = ModuleType.__getattribute__(package, "__dict__").get("__path__")
    if path is None:
        return False
    full = f"{ModuleType.__getattribute__(package, '__name__')}.{name}"
    return importlib.machinery.PathFinder.find_spec(full, list(path)) is not None


def _load(module: ModuleType) -> None:
    with _LOCK:
        if type(module) is not _LazyModule or id(module) in _loading:  # loaded, or being loaded by this thread
            return
        spec = ModuleType.__getattribute__(module, "__spec__")
        parent = spec.name.rpartition(".")[0]  # (not spec.parent: a package's is its own name)
        if parent in sys.modules:
            _load(sys.modules[parent])  # a package's body runs before its modules', as in any import
            if type(module) is not _LazyModule:  # the package's body loaded this module
                return
        _loading.add(id(module))
        depth, _state.depth = _depth(), 0  # the body's own imports are as it writes them
        try:
            spec.loader.exec_module(module)
            module.__class__ = ModuleType
        finally:
            _state.depth = depth
            _loading.discard(id(module))


class _Loader:  # a loader by its methods (importlib.abc costs 35 ms of imports)
    def __init__(self, loader):
        self.loader = loader

    def create_module(self, spec):
        return None  # the default module object

    def exec_module(self, module):
        module.__spec__.loader = self.loader  # the real loader runs the body later
        module.__loader__ = self.loader
        module.__class__ = _LazyModule


class _Existing:
    """The loader of a module that a package's body imported while a finder looked for it.

    The import system, seeing the module in ``sys.modules`` after the finder ran, takes the
    module's ``__spec__`` and loads it again (Python 3.11, ``importlib._bootstrap._find_spec``):
    the finder puts this stand-in there, which hands back the module as it is and restores
    its real spec."""

    def __init__(self, module: ModuleType):
        self.module = module
        self.spec = ModuleType.__getattribute__(module, "__spec__")

    def create_module(self, spec):
        return self.module

    def exec_module(self, module):
        ModuleType.__setattr__(module, "__spec__", self.spec)
        ModuleType.__setattr__(module, "__loader__", self.spec.loader)


class _Finder:  # a meta path finder by its method
    """Keeps a plain import's order (a package's body before its modules') when the package
    was imported lazily and not used yet; inside a :func:`lazy_imports` block, gives the spec
    any other finder gives, with a lazy loader."""

    def find_spec(self, name, path, target=None):
        parent = name.rpartition(".")[0]
        package = sys.modules.get(parent) if parent else None
        if package is not None and type(package) is _LazyModule and not _depth():
            _load(package)  # (returns at once if the package's body is what imports this module)
        if target is None and name in sys.modules:  # a package's body imported it while the import system looked
            module = sys.modules[name]
            stand_in = importlib.machinery.ModuleSpec(name, _Existing(module))
            ModuleType.__setattr__(module, "__spec__", stand_in)
            return stand_in
        if not _depth():
            return None
        for finder in sys.meta_path:
            find = getattr(finder, "find_spec", None)
            if finder is self or find is None:
                continue
            spec = find(name, path, target)
            if spec is not None:
                break
        else:
            return None
        if isinstance(spec.loader, (importlib.machinery.SourceFileLoader, importlib.machinery.SourcelessFileLoader)):
            spec.loader = _Loader(spec.loader)
        return spec


_FINDER = _Finder()


def _install() -> None:
    if _FINDER not in sys.meta_path:
        sys.meta_path.insert(0, _FINDER)


@contextmanager
def lazy_imports():
    """Within the block, each module imported for the first time loads on first use."""
    _install()
    _state.depth = _depth() + 1
    try:
        yield
    finally:
        _state.depth -= 1


def lazy_module(name: str) -> ModuleType:
    """``import name`` in a :func:`lazy_imports` block, as a function: the module itself."""
    with lazy_imports():
        return importlib.import_module(name)


def is_loaded(module: ModuleType) -> bool:
    """Whether a module's body has run (always, for a module not imported lazily)."""
    return type(module) is not _LazyModule


def load_now(*modules: ModuleType) -> None:
    """Run each lazily imported module's body now (a long-running server does it before it serves)."""
    for module in modules:
        _load(module)

"""Imports written at a module's top, executed when first used.

Every module states all of its imports at its top, where a reader (and the import
contract test, ``tests/test_import_contract.py``) sees them. An import whose module is
costly to load and not needed on every path (scipy's optimisers, matplotlib, trimesh, the
design search, the studio's server) is written as::

    from pcprint.lazy import lazy_module

    optimize = lazy_module("scipy.optimize")

and the module is loaded on the first attribute access (``optimize.brentq``), so that
``pcprint check`` does not pay for what only ``pcprint design`` uses.

This is the recipe of the Python documentation (``importlib.util.LazyLoader``, "Implementing
lazy imports"). scientific-python's ``lazy_loader.load`` is the same recipe; it warns on every
dotted name (``scipy.optimize``) and would be a dependency for twenty lines.

A module that is not installed raises :class:`ModuleNotFoundError` here, at the top of the
importing module, as a plain import would; optional extras are imported with
:func:`pcprint.errors.require` where they are needed, so that the message can say which
``pip install "pcprint[...]"`` brings them.

Python 3.11's ``LazyLoader`` is not safe when two threads touch the same module for the first
time at once; a long-running, threaded command (the studio's server) calls :func:`load_now` on
what it uses before it serves.
"""

from __future__ import annotations

import importlib.util
import sys
from types import ModuleType


def lazy_module(name: str) -> ModuleType:
    """The module ``name``, loaded on its first attribute access (at once if already loaded)."""
    if name in sys.modules:
        return sys.modules[name]
    spec = importlib.util.find_spec(name)  # imports the parent packages, not the module
    if spec is None or spec.loader is None:
        raise ModuleNotFoundError(f"No module named {name!r}", name=name)
    loader = importlib.util.LazyLoader(spec.loader)
    spec.loader = loader
    module = importlib.util.module_from_spec(spec)
    sys.modules[name] = module
    loader.exec_module(module)
    parent, _, child = name.rpartition(".")
    if parent:  # ``import a.b`` binds b on a; the lazy form does the same
        setattr(sys.modules[parent], child, module)
    return module


def load_now(*modules: ModuleType) -> None:
    """Finish loading each lazily imported module now (before threads share them)."""
    for module in modules:
        module.__dict__  # noqa: B018 - any attribute access completes a lazy module

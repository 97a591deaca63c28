"""The solver registry: the registered solver classes by name, read by the schema (``solver.kind``'s
allowed values), the catalogue, the command line's ``--solver`` choices, the plan and the API.

It sits below the schema and imports nothing of the workbench: the built-in solvers
(``workbench/engine/solvers.py``: fe, modal, rigid) register themselves when that module is
imported, which the first read of the registry does (by name, ``BUILTINS``). A new solver is one
file that subclasses ``workbench.engine.solvers.Solver`` and decorates it with ``register``
(docs/EXTENDING.md, ``tests/extending/test_solver.py``).
"""
from __future__ import annotations

import importlib
from typing import Any

BUILTINS = "workbench.engine.solvers"   # the module that registers the built-in solvers

SOLVERS: dict[str, Any] = {}            # name -> solver instance, in registration order


def _loaded() -> dict[str, Any]:
    importlib.import_module(BUILTINS)   # registers the built-ins the first time (a no-op after)
    return SOLVERS


def register(cls: type) -> type:
    """Register a solver class (a class decorator); its ``name`` must be new (the same class
    imported again, e.g. a notebook cell run twice, replaces itself)."""
    if not getattr(cls, "name", "") or not getattr(cls, "kind", ""):
        raise ValueError(f"solver {cls.__name__}: set its name and kind")
    old = SOLVERS.get(cls.name)
    if old is not None and (type(old).__module__, type(old).__qualname__) != (cls.__module__, cls.__qualname__):
        raise ValueError(f"solver '{cls.name}' is registered already ({type(old).__module__}.{type(old).__qualname__})")
    SOLVERS[cls.name] = cls()
    return cls


def unregister(name: str) -> None:
    """Remove a registered solver (a test's clean-up)."""
    SOLVERS.pop(name, None)


def solvers() -> list[Any]:
    """The registered solver instances, built-ins first."""
    return list(_loaded().values())


def kinds() -> tuple[str, ...]:
    """The ``solver.kind`` values, in registration order (fe, modal first)."""
    return tuple(dict.fromkeys(s.kind for s in solvers()))

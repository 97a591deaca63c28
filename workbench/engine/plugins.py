"""Plugins: modules outside the package that register solvers (``workbench.engine.solvers``)
or outputs (``workbench.outputs``).

A plugin is one module (or ``.py`` file) that registers at import. ``WORKBENCH_PLUGINS`` (module
names or ``.py`` paths, separated by commas) names the plugins every process imports when it
loads the registry: the command line, the Python API, and the local worker processes, which
inherit the environment. A plugin imported in Python instead (``import my_solver`` in a notebook)
travels to the worker processes with the study's runner (``registered_modules``, imported again
there by ``ensure``), so ``--jobs`` > 1 and Dask workers that can import it see it too.
"""
from __future__ import annotations

import importlib
import importlib.util
import os
import sys
from pathlib import Path

ENV = "WORKBENCH_PLUGINS"
_loaded: set[str] = set()


def _import(name: str) -> None:
    if name in _loaded or name in sys.modules:
        return
    _loaded.add(name)
    if name.endswith(".py"):
        path = Path(name)
        spec = importlib.util.spec_from_file_location(f"workbench_plugin_{path.stem}", path)
        if spec is None or spec.loader is None:
            raise ImportError(f"{ENV}: cannot import '{name}'")
        module = importlib.util.module_from_spec(spec)
        sys.modules[spec.name] = module
        spec.loader.exec_module(module)
    else:
        importlib.import_module(name)


def load_env() -> None:
    """Import the plugins ``WORKBENCH_PLUGINS`` names (once per process)."""
    for name in filter(None, (n.strip() for n in os.environ.get(ENV, "").split(","))):
        _import(name)


def registered_modules() -> tuple[str, ...]:
    """The modules outside the package whose solvers, outputs or pantograph models are registered in
    this process."""
    from solvers.step import pantograph

    from .. import outputs, solver_kinds

    mods = [type(s).__module__ for s in solver_kinds.SOLVERS.values()]
    mods += [getattr(m.build, "__module__", None) for m in pantograph.MODELS.values()]
    mods += [getattr(o.compute, "__module__", None) for o in outputs.OUTPUTS.values() if o.compute is not None]
    return tuple(dict.fromkeys(m for m in mods if m and not m.startswith(("workbench.", "solvers.")) and m != "__main__"))


def ensure(modules) -> None:
    """Import ``modules`` where they are not imported yet (a worker process)."""
    for m in modules:
        if m not in sys.modules:
            importlib.import_module(m)

"""Plugins in the worker processes: the modules outside the package that registered solvers
(``workbench.engine.solvers``), outputs (``workbench.outputs``) or pantograph models.

A plugin is one module (or ``.py`` file) that registers at import. ``WORKBENCH_PLUGINS`` (module
names or ``.py`` paths, separated by commas) names the plugins every process imports when it
loads the registry: the command line, the Python API, and the local worker processes, which
inherit the environment. A plugin imported in Python instead (``import my_solver`` in a notebook)
travels to the worker processes with the study's runner (``registered_modules``, imported again
there by ``ensure``), so ``--jobs`` > 1 and Dask workers that can import it see it too.
"""
from __future__ import annotations

import importlib
import sys

from ..plugins import ENV, load_env  # noqa: F401 (the environment's plugins: workbench/plugins.py)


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

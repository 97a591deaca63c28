"""``WORKBENCH_PLUGINS``: modules outside the package (module names or ``.py`` paths, separated
by commas) that register solvers, study kinds, outputs or pantograph models when imported. Every
registry imports them when it is first read, in every process that inherits the environment (the
command line, the Python API, local and Dask workers started with it), so a plugin's kind, solver
or output is known in a fresh process too (``python -m workbench report`` of a plugin kind's
results). Below the registries: imports nothing of ours."""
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

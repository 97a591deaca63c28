"""Pantograph-catenary design-optimisation and sensitivity workbench.

The Python API (docs/API.md): one function per command (``simulate``, ``validate``, ``run_study``,
``report``, ``presets``, ``params``, ``store_info``, ``elasticity``, ``stitch_calibrate``),
``load_preset``, ``load_results``, ``register_pantograph_model``, the result objects (``SimulationResult``, ``OATResult``, ...),
the schema classes ``Case``, ``Catenary``, ``Pantograph`` and the study schema ``Study``,
``Parameter``; names are loaded on first use, so ``python -m workbench`` starts without importing
the solvers twice.  ``workbench.report`` is both the report package and the function: calling it
(``workbench.report("results/quickstart")``) writes the report (workbench/report/__init__.py).
"""
from __future__ import annotations

from importlib import import_module, metadata

try:
    __version__ = metadata.version("pantograph-workbench")
except metadata.PackageNotFoundError:   # a source tree that is not installed
    __version__ = "0.1.0"

_API = {
    "simulate": "api", "run_study": "api", "load_preset": "api", "simulation_case": "api",
    "run_simulation": "api", "SimulationResult": "api", "StudyResult": "api", "elasticity": "api",
    "stitch_calibrate": "api", "validate": "api", "presets": "api", "params": "api", "store_info": "api",
    "ValidationResult": "api", "load_results": "results", "register_pantograph_model": "api",
    "OATResult": "results", "LocalResult": "results", "MorrisResult": "results", "SobolResult": "results",
    "OptimiseResult": "results", "RecommendResult": "results", "ParetoResult": "results",
    "Case": "config.schema", "Catenary": "config.schema", "Pantograph": "config.schema",
    "Contact": "config.schema", "Operation": "config.schema", "Solver": "config.schema",
    "Study": "studies.spec", "Parameter": "studies.spec", "ModelSpec": "studies.spec",
    "Objective": "studies.spec", "Calibration": "studies.spec", "Execution": "studies.spec",
    "StudySolver": "studies.spec",
    "ConfigError": "config",
}
__all__ = ["__version__", "report", *_API]


def __getattr__(name: str):
    if name == "report":   # the package, callable (a name cannot be both a subpackage and a function)
        return import_module(".report", __name__)
    if name in _API:
        return getattr(import_module(f".{_API[name]}", __name__), name)
    raise AttributeError(f"module 'workbench' has no attribute '{name}'")

"""A run as the engine sees it: a frozen, hashable ``Job``.

A job is built once, on the client, from a case that was validated once (``Job.of``): it holds
the validated case (``case``: a ``workbench.config.Case`` for a simulation, the plain case dict
of an analytic test function), its canonical dict (``data``: what the store key hashes and the
store keeps, file inputs pinned by their sha256 ``digest``), the key (``workbench.engine.store
.run_key(data, version)``), the code version in the key, and the solver's registry name
(``workbench.engine.solvers``; None for a test function). The store, the executors (in this
process, joblib, Dask) and the solvers take the job as it is: nothing downstream validates or
serialises the case again. ``data`` is the dict the key was computed from: never mutate it.

Two jobs are equal when their keys are (same case, same version): the executor runs each
distinct job once.
"""
from __future__ import annotations

from dataclasses import dataclass, field
from typing import Any

from .store import run_key


@dataclass(frozen=True, eq=False)
class Job:
    key: str                 # run_key(data, version): the store key
    version: str             # the code version in the key (a runner's ``version``)
    data: dict = field(repr=False)     # the canonical case dict (store record's ``case``)
    case: Any = field(repr=False)      # the validated case the solver runs (``data`` itself for a function)
    solver: str | None = None          # registry name of the solver (``case.solver.kind``)

    @classmethod
    def of(cls, case: Any, version: str, data: dict | None = None) -> "Job":
        """The job of a validated ``case`` (a ``Case``: ``data`` its JSON dump, computed here
        unless given; a plain dict: the case is its own data)."""
        if data is None:
            data = case if isinstance(case, dict) else case.model_dump(mode="json")
        solver = getattr(getattr(case, "solver", None), "kind", None)
        return cls(run_key(data, version), version, data, case, solver)

    def __hash__(self) -> int:
        return hash(self.key)

    def __eq__(self, other) -> bool:
        return isinstance(other, Job) and other.key == self.key

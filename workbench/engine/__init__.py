"""The run engine: how one run travels from a validated case to a stored result.

- ``job``: the frozen, hashable ``Job`` (validated case, its canonical dict, store key, solver),
  built once on the client; what the store, the executors and the solvers see;
- ``solvers``: the solver registry (``Solver``, ``register``; FE, modal and rigid built in) and
  running jobs on it (``solve``, ``iter_jobs``, ``run_case``, ``summarise``);
- ``plan``: ``solver.kind: auto``, the cost model that picks one solver for a whole study;
- ``execute``: jobs through the store, in this process, on local processes (joblib) or Dask;
- ``store``: the ``RunStore`` protocol and its file implementation, ``FileStore``;
- ``plugins``: modules that register solvers, outputs or pantograph models (``WORKBENCH_PLUGINS``).

Nothing is imported here: ``import workbench.engine.store`` loads no solver.
"""

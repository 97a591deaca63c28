"""A study's one-off work before its progress bar starts (``run_study``): the kernels compiled,
the worker pool started, the nominal catenary's modes computed, each said first
(workbench/firstrun.py says how)."""
from __future__ import annotations

import time

from ..config import ConfigError
from ..engine import mode_cache, solvers
from ..firstrun import compile_kernels, load_kernels, say

STARTUP_SAID_S = 5.0   # a worker pool's start is said when it took this long (or followed a compile)


def warm_up_study(ctx) -> float:
    """Before a study's progress bar starts, the one-off work of a first run, each said first:
    compiling the kernels of the solvers its runs use where they are not compiled yet; with
    ``jobs`` > 1, starting the worker processes, which load them from the disk cache (every
    study: the pool's start is not a run either); and the modal analysis of its nominal
    catenary where a modal run would compute it (kept in the mode cache, which the workers
    read). So the bar's ETA extrapolates runs, not one-off work.
    Nothing for a test-function study, nor on a Dask cluster (whose workers compile on their
    own machines). Returns the compile seconds."""
    if ctx.scheduler:
        return 0.0
    roots, modal_cases = {}, []
    for model in [ctx.model, *ctx.scenario_models.values()]:
        if not model.is_simulation:
            continue
        try:
            case = model.build({}, ctx.speeds[0])
            s = solvers.for_case(case)
        except ConfigError:        # the runs say why (e.g. a speed above the wave speed)
            continue
        root = s.kernels()
        roots[id(root)] = root
        if s.batch_key(case) is not None and mode_cache.mode_cache_dir():
            modal_cases.append((s, case))
    roots = list(roots.values())
    took = compile_kernels(roots, lambda: load_kernels(roots), load=False) if roots else 0.0
    if roots and ctx.jobs > 1:     # joblib reuses this pool for the study's runs
        from joblib import Parallel, delayed

        t0 = time.perf_counter()
        Parallel(n_jobs=ctx.jobs)(delayed(load_kernels)(roots) for _ in range(ctx.jobs))
        if took or time.perf_counter() - t0 >= STARTUP_SAID_S:
            say(f"started {ctx.jobs} worker processes (kernels loaded) in {time.perf_counter() - t0:.0f} s")
    for s, case in modal_cases:
        if solvers.announce_modes(case):
            t0 = time.perf_counter()
            s.prepare(case)
            say(f"computed the modes in {time.perf_counter() - t0:.0f} s")
    return took

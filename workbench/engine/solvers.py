"""The solver registry, and running jobs on the registered solvers.

A solver is one class (a subclass of ``Solver``) registered with ``@register``:

- ``name``: its registry name; ``kind``: the ``solver.kind`` value that selects it (several
  classes may share a kind, one per catenary kind: the ``modal`` kind is ``ModalSolver`` on an
  overhead line and ``RigidSolver`` on a conductor rail); ``catenaries``: the catenary kinds it
  models; ``auto``: a candidate of ``solver.kind: auto`` (workbench/engine/plan.py);
- ``supports(case)`` (default: the catenary kind is one of ``catenaries``) and ``refusal(case)``,
  the one-line ConfigError a case it does not support gets;
- ``prepare(case)``: what runs on the same structure share (a modal basis and its step blocks);
  ``batch_key(case)``: a hashable equal for cases whose ``prepare`` is the same (None: each job
  prepared on its own); ``run(prepared, job)``: the solver's ``solvers.step.results.Result`` of a
  job (``job.case`` is the validated ``Case``); ``run_batch(prepared, jobs, workers)``: several
  jobs with one ``prepare`` (default: one after the other);
- ``estimate(case, runs)``: the cost [s] of ``runs`` runs (their step counts) on the case's
  catenary; ``kernels()``: the function (of ``solvers/``) that loads or compiles its kernels,
  which ``workbench.firstrun`` follows to tell whether they are compiled; ``modes_pending(case)``:
  whether a run will compute modes first.

``solvers/`` stays pure numerics (arrays and small dataclasses); the classes here convert the
case (``workbench.config.convert``) and call it. A new solver is one file that subclasses
``Solver`` and registers it (``tests/extending/test_solver.py``): the schema's ``solver.kind``
values, the command line's ``--solver`` choices, the plan and the API read this registry.
"""
from __future__ import annotations

import time
from typing import Any, Hashable, Iterable, Iterator

import numpy as np

from solvers.version import NUMERICS_VERSION

from .. import outputs, plausibility
from ..config import ConfigError, convert
from ..solver_kinds import SOLVERS, kinds, register, solvers as registered, unregister  # noqa: F401 (the registry's API)
from .job import Job
from .mode_cache import modal_args, mode_cache_dir, modes_cached  # noqa: F401 (solvers.modes_cached)

# the run store's solver version: explicit, bumped when outputs move (solvers/version.py)
SOLVER_VERSION = NUMERICS_VERSION


def solver_inputs(case) -> tuple:
    """([pantograph params], contact params, run params) of a case, as every solver takes them."""
    return ([convert.pantograph_params(case.pantograph, case.operation.speed_kmh)], convert.contact_params(case),
            convert.run_params(case))


class Solver:
    """One solver (see the module docstring); subclass, set the class attributes, register."""

    name: str = ""
    kind: str = ""
    catenaries: tuple[str, ...] = ("overhead",)
    auto: bool = False
    description: str = ""

    def supports(self, case) -> bool:
        return case.catenary.kind in self.catenaries

    def refusal(self, case) -> str:
        return (f"solver.kind {self.kind}: does not model a catenary of kind {case.catenary.kind} "
                f"(it models: {', '.join(self.catenaries)})")

    def prepare(self, case) -> Any:
        return None

    def batch_key(self, case) -> Hashable | None:
        return None

    def run(self, prepared, job: Job):
        raise NotImplementedError

    def run_batch(self, prepared, jobs: list[Job], workers: int | None = None) -> Iterable:
        return [self.run(prepared, j) for j in jobs]

    def estimate(self, case, runs: list[int]) -> float:
        raise NotImplementedError

    def kernels(self):
        """The function that loads (or compiles) this solver's kernels (none: a no-op)."""
        return lambda: None

    def modes_pending(self, case) -> bool:
        return False


def for_case(case) -> Solver:
    """The solver of a case, after the checks every run passes (speed below the wave speed, a
    solver that models this catenary)."""
    plausibility.check_speed(case)
    return lookup(case)


def lookup(case) -> Solver:
    """The registered solver of the case's ``solver.kind`` that models its catenary."""
    named = [s for s in registered() if s.kind == case.solver.kind]
    if not named:
        raise ConfigError(f"solver.kind: '{case.solver.kind}' is not a registered solver; allowed: "
                          f"{', '.join(kinds())}")
    for s in named:
        if s.supports(case):
            return s
    raise ConfigError(named[0].refusal(case))


# ------------------------------------------------------------------------ the built-in solvers
@register
class FESolver(Solver):
    """Finite elements, Newmark time stepping on the banded system (solvers/fe)."""

    name = kind = "fe"
    auto = True
    description = "finite elements (the reference)"

    def refusal(self, case) -> str:
        return ("the rigid catenary is solved by modal superposition: use solver.kind = modal "
                "(--solver modal)")

    def prepare(self, case):
        return convert.catenary_params(case.catenary), convert.stitch_params(case)

    def run(self, prepared, job: Job):
        from solvers import fe

        cat, stitch = prepared
        return fe.simulate(cat, *solver_inputs(job.case), stitch=stitch)

    def estimate(self, case, runs: list[int]) -> float:
        from .plan import estimate

        return estimate(case, runs).fe_s

    def kernels(self):
        from solvers import fe

        return fe.warm_up


@register
class ModalSolver(Solver):
    """Modal superposition on an overhead line: one modal basis per catenary, shared by a
    batch of runs stepped together (solvers/modal)."""

    name = kind = "modal"
    auto = True
    description = "modal superposition"

    def batch_key(self, case):
        return ("overhead", convert.catenary_params(case.catenary), convert.modal_params(case), modal_args(case))

    def prepare(self, case):
        from solvers import modal

        return modal.prepare(convert.catenary_params(case.catenary), convert.modal_params(case), *modal_args(case))

    def run(self, prepared, job: Job):
        from solvers import modal

        return modal.run_prepared(prepared, *solver_inputs(job.case))

    def run_batch(self, prepared, jobs: list[Job], workers: int | None = None):
        from solvers.modal import batch

        runs = [batch.Job(tuple(p), c, r) for p, c, r in (solver_inputs(j.case) for j in jobs)]
        return batch.run_batch(prepared, runs, workers)

    def estimate(self, case, runs: list[int]) -> float:
        import dataclasses

        from .plan import estimate

        e = estimate(case, runs)
        return (dataclasses.replace(e, modes_cached=True) if modes_cached(case) else e).modal_s

    def kernels(self):
        from solvers import modal

        return modal.warm_up

    def modes_pending(self, case) -> bool:
        return not modes_cached(case)


@register
class RigidSolver(ModalSolver):
    """Modal superposition of a conductor rail (solvers/rigid); each pantograph's statistics
    add the Hertz line contact's half-width and peak pressure (``rigid.add_hertz``)."""

    name = "rigid"
    kind = "modal"
    catenaries = ("rigid",)
    auto = False       # a rigid catenary has one solver: no choice to make
    description = "modal superposition of a conductor rail"

    def batch_key(self, case):
        (rp, _), m = convert.rigid_params(case.catenary), convert.modal_params(case)
        return ("rigid", rp, m, modal_args(case))

    def prepare(self, case):
        from solvers import rigid

        (rp, _), m = convert.rigid_params(case.catenary), convert.modal_params(case)
        return rigid.prepare(rp, m, *modal_args(case))

    def run(self, prepared, job: Job):
        from solvers import rigid

        return rigid.add_hertz(super().run(prepared, job), convert.rigid_params(job.case.catenary)[1])

    def run_batch(self, prepared, jobs: list[Job], workers: int | None = None):
        from solvers import rigid

        for j, res in zip(jobs, super().run_batch(prepared, jobs, workers)):
            yield rigid.add_hertz(res, convert.rigid_params(j.case.catenary)[1])

    def estimate(self, case, runs: list[int]) -> float:
        raise ConfigError("the rigid catenary's runs are not costed: it has one solver (modal)")


# ------------------------------------------------------------------------ running
def _job(case_or_job) -> Job:
    return case_or_job if isinstance(case_or_job, Job) else Job.of(case_or_job, f"simulate:{SOLVER_VERSION}")


def solve(run) -> Any:
    """The full solver result of a job (or a validated ``Case``): prepare, then run."""
    job = _job(run)
    s = for_case(job.case)
    try:
        t0 = time.perf_counter()
        prepared = s.prepare(job.case)
        setup = time.perf_counter() - t0
        res = s.run(prepared, job)
    except ConfigError:
        raise
    except ValueError as exc:   # a model the solver cannot set up (e.g. an unrealisable geometry)
        raise ConfigError(f"catenary '{job.case.catenary.name}' with these values: {exc}") from None
    res.wall_s += setup
    return res


def iter_jobs(jobs: list, histories: bool = False, workers: int | None = None) -> Iterator[tuple[int, dict]]:
    """(index, summary) of many jobs (or cases), each as soon as it is solved: the jobs a solver
    prepares one by one (FE, which keeps its factorisation cached) first, then the jobs sharing a
    ``batch_key`` (modal: one catenary and time step, one basis) together, in parallel threads
    (``solvers.modal.batch``: a batch finishes together)."""
    jobs = [_job(j) for j in jobs]
    # a case the solvers refuse fails the batch before any run (the executor then runs the
    # batch's jobs one by one, so only that one fails)
    chosen = [for_case(j.case) for j in jobs]
    groups: dict = {}
    for i, (job, s) in enumerate(zip(jobs, chosen)):
        key = s.batch_key(job.case)
        if key is None:
            yield i, summarise(solve(job), histories, job.case)
            continue
        groups.setdefault((s.name, key), (s, []))[1].append(i)
    for s, idx in groups.values():
        prepared = s.prepare(jobs[idx[0]].case)
        for i, res in zip(idx, s.run_batch(prepared, [jobs[i] for i in idx], workers)):
            yield i, summarise(res, histories, jobs[i].case)


def run_jobs(jobs: list, histories: bool = False, workers: int | None = None) -> list[dict]:
    """Summaries of many jobs (or cases), in order (``iter_jobs`` collected)."""
    out: list[dict | None] = [None] * len(jobs)
    for i, res in iter_jobs(jobs, histories, workers):
        out[i] = res
    return out


def run_case(case, histories: bool = False) -> dict:
    """Statistics per pantograph (0 = leading), wall and simulated time, optional histories."""
    job = _job(case)
    return summarise(solve(job), histories, job.case)


def histories_of(result) -> dict[str, np.ndarray]:
    """The time histories of a solver result, as the store keeps them (``histories/<key>.npz``)."""
    return {"t": result.t, "x": result.x, "force": result.force, "force_filtered": result.force_filtered,
            "uplift": result.uplift, "support_x": result.support_x, "window_x": np.array(result.window)}


def summarise(result, histories: bool = False, case=None) -> dict:
    """The run's record: statistics per pantograph (the solver's, then the registered outputs
    computed from the run: ``workbench.outputs``), times, the solver's health (``info``: steps,
    ``unconverged_steps``, ``max_active_set_iterations``, ...) and, given the case, the
    plausibility ``warnings`` (workbench/plausibility.py)."""
    h = histories_of(result)
    stats = outputs.complete(result.stats, h, case)
    out = {
        "pantographs": [{k: (float(v) if not isinstance(v, (int, np.integer)) else int(v))
                         for k, v in s.items()} for s in stats],
        "wall_s": result.wall_s,
        "simulated_s": result.simulated_s,
        "info": result.info,
    }
    if case is not None:
        out["warnings"] = plausibility.run_warnings(case, out)
    if histories:
        out["histories"] = h
    return out


def warm_up(case) -> float:
    """Load (or compile once) the kernels the case's solver uses, so timings exclude it; when
    they must be compiled, say so first (``workbench.firstrun``), and likewise when the run is
    about to compute its catenary's modes (``announce_modes``). Returns the compile seconds."""
    from ..firstrun import compile_kernels

    root = for_case(case).kernels()
    took = compile_kernels([root], root)
    announce_modes(case)
    return took


def modes_pending(case) -> bool:
    """Whether a run of ``case`` will compute its catenary's modes (not in the mode cache)."""
    try:
        return lookup(case).modes_pending(case)
    except ConfigError:   # no solver models it: the run says so, computing nothing
        return False


def announce_modes(case) -> bool:
    """Say (stderr) that the case's modes are about to be computed, with the solver plan's
    estimate, when they are not in the mode cache; True if it said so."""
    if not modes_pending(case):
        return False
    from ..firstrun import about, say
    from .plan import estimate

    est = "" if case.catenary.kind == "rigid" else f", {about(estimate(case).analysis_s)}"
    keep = f"kept in {mode_cache_dir()}" if mode_cache_dir() else "not kept: WORKBENCH_MODE_CACHE is empty"
    say(f"computing the modes of catenary '{case.catenary.name}' (once per catenary{est}; {keep})")
    return True


from . import plugins as _plugins   # noqa: E402 -- the registry above first: a plugin registers into it

_plugins.load_env()

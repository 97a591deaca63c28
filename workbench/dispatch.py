"""Run cases: the single entry point the API, the CLI, the store and the studies call.

Each (catenary kind, solver kind) has one ``Route`` in ``ROUTES``: a new solver is one entry.
"""
from __future__ import annotations

import os
from dataclasses import dataclass
from typing import Any, Callable

import numpy as np

from solvers.modal import batch
from solvers import fe, modal, rigid
from solvers.version import NUMERICS_VERSION

from . import plausibility
from .config import ConfigError, convert
from .config.schema import Case


# the run store's solver version: explicit, bumped when outputs move (solvers/version.py)
SOLVER_VERSION = NUMERICS_VERSION


def mode_cache_dir() -> str | None:
    """Where computed modes are kept: $WORKBENCH_MODE_CACHE, default .cache/modes under the
    working directory; an empty value turns the disk cache off."""
    d = os.environ.get("WORKBENCH_MODE_CACHE", os.path.join(".cache", "modes"))
    return d or None


@dataclass(frozen=True)
class Route:
    """How cases of one (catenary kind, solver kind) are solved: ``solve`` one case; ``prepared``
    (batched solvers) the group key and the factory of what cases with that key share (a modal
    basis), whose ``solvers.modal.batch`` runs step several designs together; ``finish`` adds
    solver-specific outputs to a batched result; ``warm_up`` loads the kernels."""

    solve: Callable[[Case], Any]
    warm_up: Callable[[], None]
    prepared: Callable[[Case], tuple[Any, Callable[[], Any]]] | None = None
    finish: Callable[[Case, Any], None] | None = None


def _modal_args(case: Case) -> tuple:
    s, run = case.solver, convert.run_params(case)
    return s.element_length, s.time_step, run.newmark_beta, run.newmark_gamma, mode_cache_dir()


def solver_inputs(case: Case):
    """([pantograph params], contact params, run params) of a case, as every solver takes them."""
    return ([convert.pantograph_params(case.pantograph, case.operation.speed_kmh)], convert.contact_params(case),
            convert.run_params(case))


def _fe(case: Case):
    return fe.simulate(convert.catenary_params(case.catenary), *solver_inputs(case), stitch=convert.stitch_params(case))


def _modal(case: Case):
    return modal.simulate(convert.catenary_params(case.catenary), *solver_inputs(case), convert.modal_params(case),
                          mode_cache_dir())


def _modal_prepared(case: Case):
    cat, m, args = convert.catenary_params(case.catenary), convert.modal_params(case), _modal_args(case)
    return ("overhead", cat, m, args), lambda: modal.prepare(cat, m, *args)


def _rigid(case: Case):
    rp, hz = convert.rigid_params(case.catenary)
    return rigid.simulate(rp, hz, *solver_inputs(case), convert.modal_params(case), mode_cache_dir())


def _rigid_prepared(case: Case):
    (rp, _), m, args = convert.rigid_params(case.catenary), convert.modal_params(case), _modal_args(case)
    return ("rigid", rp, m, args), lambda: rigid.prepare(rp, m, *args)


def _hertz(case: Case, res) -> None:
    rigid.add_hertz(res, convert.rigid_params(case.catenary)[1])


ROUTES: dict[tuple[str, str], Route] = {
    ("overhead", "fe"): Route(_fe, fe.warm_up),
    ("overhead", "modal"): Route(_modal, modal.warm_up, _modal_prepared),
    ("rigid", "modal"): Route(_rigid, modal.warm_up, _rigid_prepared, _hertz),
}


def route(case: Case) -> Route:
    """The case's route, after the checks every run passes (speed below the wave speed, a
    solver that models this catenary)."""
    plausibility.check_speed(case)
    key = (case.catenary.kind, case.solver.kind)
    if key == ("rigid", "fe"):
        raise ConfigError("the rigid catenary is solved by modal superposition: use solver.kind = modal "
                          "(--solver modal)")
    return ROUTES[key]


def solve(case: Case):
    """Run the case's solver and return the full solver result."""
    r = route(case)
    try:
        return r.solve(case)
    except ConfigError:
        raise
    except ValueError as exc:   # a model the solver cannot set up (e.g. an unrealisable geometry)
        raise ConfigError(f"catenary '{case.catenary.name}' with these values: {exc}") from None


def iter_cases(cases: list[Case], histories: bool = False, workers: int | None = None):
    """(index, summary) of many cases, each as soon as it is solved: FE cases one after the other
    (sharing the cached factorisation), then modal cases on the same catenary and time step
    together, sharing one modal basis, in parallel threads (``solvers.modal.batch``: a batch finishes
    together)."""
    # a case the solvers refuse fails the batch before any run (the executor then runs the
    # batch's cases one by one, so only that one fails)
    routes = [route(case) for case in cases]
    groups: dict = {}
    for i, (case, r) in enumerate(zip(cases, routes)):
        if r.prepared is None:
            yield i, summarise(solve(case), histories, case)
            continue
        key, make = r.prepared(case)
        groups.setdefault(key, (make, []))[1].append(i)
    for make, idx in groups.values():
        prep = make()
        jobs = [batch.Job(tuple(pans), contact, run) for pans, contact, run in (solver_inputs(cases[i]) for i in idx)]
        for i, res in zip(idx, batch.run_batch(prep, jobs, workers)):
            if routes[i].finish is not None:
                routes[i].finish(cases[i], res)
            yield i, summarise(res, histories, cases[i])


def run_cases(cases: list[Case], histories: bool = False, workers: int | None = None) -> list[dict]:
    """Summaries of many cases, in order (``iter_cases`` collected)."""
    out: list[dict | None] = [None] * len(cases)
    for i, res in iter_cases(cases, histories, workers):
        out[i] = res
    return out


def summarise(result, histories: bool = False, case: Case | None = None) -> dict:
    """The run's record: statistics per pantograph, times, the solver's health (``info``: steps,
    ``unconverged_steps``, ``max_active_set_iterations``, ...) and, given the case, the
    plausibility ``warnings`` (workbench/plausibility.py)."""
    out = {
        "pantographs": [{k: (float(v) if not isinstance(v, (int, np.integer)) else int(v))
                         for k, v in s.items()} for s in result.stats],
        "wall_s": result.wall_s,
        "simulated_s": result.simulated_s,
        "info": result.info,
    }
    if case is not None:
        out["warnings"] = plausibility.run_warnings(case, out)
    if histories:
        out["histories"] = {
            "t": result.t, "x": result.x, "force": result.force,
            "force_filtered": result.force_filtered, "uplift": result.uplift,
            "support_x": result.support_x, "window_x": np.array(result.window),
        }
    return out


def run_case(case: Case, histories: bool = False) -> dict:
    """Statistics per pantograph (0 = leading), wall and simulated time, optional histories."""
    return summarise(solve(case), histories, case)


def warm_up(case: Case) -> float:
    """Load (or compile once) the kernels the case's solver uses, so timings exclude it; when
    they must be compiled, say so first (``workbench.firstrun``), and likewise when the run is
    about to compute its catenary's modes (``announce_modes``). Returns the compile seconds."""
    from .firstrun import compile_kernels

    r = route(case)
    took = compile_kernels([r.warm_up], r.warm_up)
    announce_modes(case)
    return took


def modes_pending(case: Case) -> bool:
    """Whether a modal run of ``case`` will compute its catenary's modes (not in the mode cache)."""
    return case.solver.kind == "modal" and not modes_cached(case)


def modes_cached(case: Case) -> bool:
    """Whether a modal run of ``case`` finds its prepared run or its modal basis in the mode
    cache (then it computes no modes)."""
    from solvers.modal import basis as modal_basis, cache as modal_cache, structure as modal_structure

    d = mode_cache_dir()
    if d is None or not os.path.isdir(d):
        return False
    m, h = convert.modal_params(case), case.solver.element_length
    if case.catenary.kind == "rigid":
        s = rigid.structure(convert.rigid_params(case.catenary)[0], h)
    else:
        cat = convert.catenary_params(case.catenary)
        if modal_cache.exists(d, modal_cache.key(cat, m, *_modal_args(case)[:4])):
            return True
        s = modal_structure.overhead(cat, h, m.stitch)
    return modal_basis.cached(s, m.modes, m.cutoff_hz, d, m.dropper_modes)


def announce_modes(case: Case) -> bool:
    """Say (stderr) that the case's modes are about to be computed, with the solver plan's
    estimate, when they are not in the mode cache; True if it said so."""
    if not modes_pending(case):
        return False
    from .firstrun import about, say
    from .studies.solver_plan import estimate

    est = "" if case.catenary.kind == "rigid" else f", {about(estimate(case).analysis_s)}"
    keep = f"kept in {mode_cache_dir()}" if mode_cache_dir() else "not kept: WORKBENCH_MODE_CACHE is empty"
    say(f"computing the modes of catenary '{case.catenary.name}' (once per catenary{est}; {keep})")
    return True

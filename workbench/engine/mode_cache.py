"""The mode cache a modal run reads and fills (``$WORKBENCH_MODE_CACHE``) and whether a case's
modes are in it already: what the plan (a cached basis costs no analysis), the warm-up and the
modal solvers ask."""
from __future__ import annotations

import os

from ..config import convert


def mode_cache_dir() -> str | None:
    """Where computed modes are kept: $WORKBENCH_MODE_CACHE, default .cache/modes under the
    working directory; an empty value turns the disk cache off."""
    d = os.environ.get("WORKBENCH_MODE_CACHE", os.path.join(".cache", "modes"))
    return d or None


def modal_args(case) -> tuple:
    """(element length, time step, Newmark beta, gamma, mode cache folder) of a modal run."""
    s, run = case.solver, convert.run_params(case)
    return s.element_length, s.time_step, run.newmark_beta, run.newmark_gamma, mode_cache_dir()


def modes_cached(case) -> bool:
    """Whether a modal run of ``case`` finds its prepared run or its modal basis in the mode
    cache (then it computes no modes)."""
    from solvers import rigid
    from solvers.modal import basis as modal_basis, cache as modal_cache, structure as modal_structure

    d = mode_cache_dir()
    if d is None or not os.path.isdir(d):
        return False
    m, h = convert.modal_params(case), case.solver.element_length
    if case.catenary.kind == "rigid":
        s = rigid.structure(convert.rigid_params(case.catenary)[0], h)
    else:
        cat = convert.catenary_params(case.catenary)
        if modal_cache.exists(d, modal_cache.key(cat, m, *modal_args(case)[:4])):
            return True
        s = modal_structure.overhead(cat, h, m.stitch)
    return modal_basis.cached(s, m.modes, m.cutoff_hz, d, m.dropper_modes)

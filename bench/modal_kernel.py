"""``python -m bench.modal_kernel``: the modal kernel's CPU time per run and per mode-step on
EN 50318:2002 at 300 km/h and on the seed-004 study's case (the Datong-Xi'an-like line, 14 spans,
h 1 m, DSA380, 300 km/h), one variant alone and four stepped together (the studies' groups),
medians of 5 after a warm-up, with a digest of the forces and support uplift and the count of
exact dropper forces, to compare two trees bit for bit (run it from each tree's root; the mode
cache is ``$WORKBENCH_MODE_CACHE``, or a temporary folder). One JSON line."""
from __future__ import annotations

import hashlib
import json
import os
import tempfile
import time

import numpy as np


def _digest(results) -> str:
    h = hashlib.sha1()
    for r in results:
        h.update(np.ascontiguousarray(r.force).tobytes())
        h.update(np.ascontiguousarray(r.support_uplift).tobytes())
    return h.hexdigest()[:12]


def _time(prep, variants, contact, run, repeat=5):
    from solvers import modal

    modal.run_variants(prep, variants, contact, run)
    cpu = []
    for _ in range(repeat):
        t = time.process_time()
        res = modal.run_variants(prep, variants, contact, run)
        cpu.append(time.process_time() - t)
    per_run = float(np.median(cpu)) / len(variants)
    r = res[0]
    return {"cpu_s_per_run": round(per_run, 4),
            "ns_per_mode_step": round(1e9 * per_run / r.info["steps"] / prep.basis.n_modes, 2),
            "digest": _digest(res[:1]), "std": r.stats[0]["std"],
            "exact_dropper_forces": r.info["exact_dropper_forces"]}


def run() -> dict:
    from bench.modal import EN50318, MODAL, PANTO, RUN
    from solvers import modal
    from solvers.params import ContactParams
    from workbench.config import build_case
    from workbench.engine import solvers

    out = {}
    with tempfile.TemporaryDirectory() as tmp:
        cache = os.environ.get("WORKBENCH_MODE_CACHE") or tmp
        os.environ["WORKBENCH_MODE_CACHE"] = cache
        prep = modal.prepare(EN50318, MODAL, RUN.element_length, RUN.time_step, cache_dir=cache)
        for B in (1, 4):
            out[f"en50318, {B} variant(s)"] = _time(prep, [[PANTO]] * B, ContactParams(), RUN)
        over = {"catenary.spans.count": 14, "solver.kind": "modal", "solver.element_length": 1.0,
                "solver.stop_after_window": True, "analysis.spans": [5, 11]}
        case = build_case("datong-xian-like", "dsa380", 300, overrides=over)
        prep = solvers.for_case(case).prepare(case)
        pantos, contact, r = solvers.solver_inputs(case)
        for B in (1, 4):
            out[f"seed-004 case, {B} variant(s)"] = _time(prep, [list(pantos)] * B, contact, r)
    return out


if __name__ == "__main__":
    print(json.dumps(run()))

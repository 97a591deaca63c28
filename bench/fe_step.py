"""``python -m bench.fe_step [REPEAT]``: the FE solver's CPU time per run and per step on
EN 50318:2002 at 300 km/h (h 0.5 m, band 5), cold (its set-up rebuilt) and with the set-up
cached, and on the Datong-Xi'an-like line at h 1 m (DSA380, 300 km/h) with the set-up cached;
each run's time loop (``newmark.integrate``) timed apart; medians of REPEAT (default 5), and sigma
and the largest force, to compare two trees (run it from each tree's root). One JSON line."""
from __future__ import annotations

import json
import statistics
import sys
import time


def run(repeat: int = 5) -> dict:
    from solvers import fe
    from solvers.fe import newmark, statics
    from workbench.config import build_case, convert
    from workbench.engine import solvers

    loop_cpu = []
    integrate = newmark.integrate

    def timed(*a):
        t = time.process_time()
        out = integrate(*a)
        loop_cpu.append(time.process_time() - t)
        return out

    def inputs(cat, pan, over):
        case = build_case(cat, pan, 300, overrides=over)
        return (convert.catenary_params(case.catenary), *solvers.solver_inputs(case))

    en = inputs("en50318-2002", "en50318-2002", {})
    datong = inputs("datong-xian-like", "dsa380", {"solver.element_length": 1.0})
    fe.simulate(*en)
    fe.simulate(*datong)                     # kernels loaded (or compiled), set-ups cached
    out = {}
    newmark.integrate = timed
    try:
        for name, args, cold in (("en50318 cold", en, True), ("en50318 set-up cached", en, False),
                                 ("datong h 1 m set-up cached", datong, False)):
            run_cpu, loops = [], []
            for _ in range(repeat):
                if cold:
                    fe.prepare.cache_clear()
                    statics.built.cache_clear()
                loop_cpu.clear()
                t = time.process_time()
                r = fe.simulate(*args)
                run_cpu.append(time.process_time() - t)
                loops.append(loop_cpu[0])
            steps, dofs = r.info["steps"], r.info["dofs"]
            out[name] = {"run_s": round(statistics.median(run_cpu), 4),
                         "loop_us_per_step": round(1e6 * statistics.median(loops) / steps, 2),
                         "loop_ns_per_dof_step": round(1e9 * statistics.median(loops) / (steps * dofs), 3),
                         "band": r.info["band"], "dofs": dofs, "steps": steps, "std": r.stats[0]["std"],
                         "max_abs_force": float(abs(r.force).max())}
    finally:
        newmark.integrate = integrate
    return out


if __name__ == "__main__":
    print(json.dumps(run(int(sys.argv[1]) if len(sys.argv) > 1 else 5)))

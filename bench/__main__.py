"""``python -m bench``: wall time, simulated time and real-time factor of the reference runs.

Writes ``bench/results.json`` and ``bench/results.md``. Every run is timed after the numba
kernels are loaded (first-time compilation is cached on disk and excluded), model assembly
included, as the median of a few repetitions in one process so ratios are comparable.
"""
from __future__ import annotations

import importlib
import json
import platform
import statistics
import sys
import time
from pathlib import Path

from workbench.config import build_case
from workbench.engine import solvers

OUT = Path(__file__).parent


def fe_rows(repeat: int = 3) -> list[dict]:
    from solvers import fe
    from solvers.fe import statics

    fe.warm_up()
    rows = []
    for speed in (250, 300):
        case = build_case("en50318-2002", "en50318-2002", speed)
        walls = []
        for _ in range(repeat):
            fe.prepare.cache_clear()
            statics.built.cache_clear()
            t = time.perf_counter()
            res = solvers.run_case(case)
            walls.append(time.perf_counter() - t)
        wall = statistics.median(walls)
        rows.append({"name": f"fe en50318-2002 {speed} km/h (dt {case.solver.time_step:g} s, "
                             f"h {case.solver.element_length:g} m)",
                     "wall_s": wall, "simulated_s": res["simulated_s"],
                     "real_time_factor": res["simulated_s"] / wall, "dofs": res["info"]["dofs"]})
    return rows


PHASES = ("assembly", "statics", "factorisation", "time_loop", "post_processing", "other")


def fe_phase_rows(repeat: int = 5) -> list[dict]:
    """The FE run on EN 50318:2002 at 300 km/h phase by phase (``Result.phase_s``), all from
    the ONE cold run (model, statics and factorisation not cached) whose wall time is the
    median of ``repeat``; then the same run with the catenary's set-up reused (``prepare``'s
    cache, as every further run of one catenary in a process gets it) and the banded
    substitution (two chains, the time loop's) against the one-chain one, each as a ratio from
    interleaved repeats."""
    import numpy as np

    from solvers.fe import banded, statics, twisted
    from solvers import fe
    from workbench.engine import solvers
    from workbench.config import convert

    fe.warm_up()
    case = build_case("en50318-2002", "en50318-2002", 300)
    cat = convert.catenary_params(case.catenary)
    pantos, contact, run = solvers.solver_inputs(case)
    cold, warm = [], []
    for _ in range(repeat):          # interleaved: a busy spell of the shared box hits both
        fe.prepare.cache_clear()
        statics.built.cache_clear()
        cold.append(fe.simulate(cat, pantos, contact, run))
        warm.append(fe.simulate(cat, pantos, contact, run))
    one = sorted(cold, key=lambda r: r.wall_s)[len(cold) // 2]
    w_cold = statistics.median(r.wall_s for r in cold)
    w_warm = statistics.median(r.wall_s for r in warm)
    name = "fe phases en50318-2002 300 km/h, one cold run"
    rows = [{"name": f"{name}: total", "wall_s": one.wall_s, "share": 1.0}]
    rows += [{"name": f"{name}: {k}", "wall_s": one.phase_s[k], "share": one.phase_s[k] / one.wall_s,
              "per_step_us": 1e6 * one.phase_s[k] / one.info["steps"]} if k == "time_loop" else
             {"name": f"{name}: {k}", "wall_s": one.phase_s[k], "share": one.phase_s[k] / one.wall_s}
             for k in PHASES]
    rows.append({"name": "fe en50318-2002 300 km/h, catenary set-up reused (cached factorisation)",
                 "wall_s": w_warm, "ratio_vs_cold": w_warm / w_cold,
                 "same_forces": bool(all(np.array_equal(a.force, b.force) for a, b in zip(cold, warm)))})
    prep = fe.prepare(cat, run.element_length, run.time_step, run.newmark_beta, run.newmark_gamma)
    b = np.random.default_rng(0).normal(size=prep.df.size)
    x, y = np.zeros_like(b), np.zeros_like(b)
    Lp = banded.pad(prep.Lf)           # the one-chain substitution's storage
    twisted.twisted_solve(prep.Kf, b, x)
    banded.ldl_solve(Lp, prep.df, b, y)
    t_two, t_one = [], []
    for _ in range(7):
        for f, args, out in ((twisted.twisted_solve, (prep.Kf, b, x), t_two),
                             (banded.ldl_solve, (Lp, prep.df, b, y), t_one)):
            t = time.process_time()
            for _ in range(500):
                f(*args)
            out.append((time.process_time() - t) / 500)
    rows.append({"name": f"banded substitution, FE step (n {b.size}, band {prep.band}): "
                         "two chains (twisted) vs one chain (registers)", "per_call_us": 1e6 * min(t_two),
                 "ratio_vs_one_chain": min(t_two) / min(t_one),
                 "max_rel_difference": float(np.abs(x - y).max() / np.abs(y).max())})
    return rows


def band_rows(repeat: int = 3) -> list[dict]:
    """FE cost per DOF and step of a band-9 mesh (the Datong-Xi'an-like line at h 1 m; the
    time loop runs it in the reverse Cuthill-McKee order, band 8, ``fe.narrower_order``)
    against a band-5 one (EN 50318:2002 at h 0.5 m), both at 300 km/h with the catenary's
    set-up cached (the time loop and the result), CPU time, medians of interleaved repeats."""
    from solvers import fe
    from workbench.engine import solvers
    from workbench.config import convert

    fe.warm_up()
    models = {"band 5": ("en50318-2002", "en50318-2002", {}),
              "band 9": ("datong-xian-like", "dsa380", {"solver.element_length": 1.0})}
    inputs = {}
    for k, (c, p, over) in models.items():
        case = build_case(c, p, 300, overrides=over)
        inputs[k] = (convert.catenary_params(case.catenary), *solvers.solver_inputs(case))
        fe.simulate(*inputs[k])
    per = {k: [] for k in models}
    for _ in range(repeat):
        for k, args in inputs.items():
            t = time.process_time()
            r = fe.simulate(*args)
            per[k].append((time.process_time() - t) / (r.info["dofs"] * r.info["steps"]))
    ns = {k: 1e9 * statistics.median(per[k]) for k in models}
    return [{"name": "fe per DOF-step, band-9 mesh (Datong-Xian-like h 1 m) vs band-5 (EN 50318 h 0.5 m), "
                     "300 km/h, set-up cached", "band5_ns": ns["band 5"], "band9_ns": ns["band 9"],
             "ratio_band9_vs_band5": ns["band 9"] / ns["band 5"]}]


def main() -> int:
    rows = fe_rows() + fe_phase_rows() + band_rows()
    for extra in ("bench.modal", "bench.solver_plan", "bench.study_split"):
        try:
            mod = importlib.import_module(extra)
        except ModuleNotFoundError:
            continue
        rows += mod.run()
    meta = {"python": sys.version.split()[0], "machine": platform.machine(),
            "processor": platform.processor(), "created": time.strftime("%Y-%m-%dT%H:%M:%S")}
    (OUT / "results.json").write_text(json.dumps({"meta": meta, "rows": rows}, indent=2))
    keys = sorted({k for r in rows for k in r if k != "name"})
    lines = ["| benchmark | " + " | ".join(keys) + " |", "|---|" + "---|" * len(keys)]
    for r in rows:
        cells = [f"{r[k]:.3g}" if isinstance(r.get(k), float) else str(r.get(k, "")) for k in keys]
        lines.append(f"| {r['name']} | " + " | ".join(cells) + " |")
    (OUT / "results.md").write_text("\n".join(lines) + "\n")
    print("\n".join(lines))
    return 0


if __name__ == "__main__":
    sys.exit(main())

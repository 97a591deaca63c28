"""``python -m bench.solver_plan``: the cost constants behind ``solver: {kind: auto}``
(``workbench/engine/plan.py``), measured, and the break-even they predict against the
one measured, on three models of different size and band.

Per model: one cold FE run (assembly, statics, factorisation) and a warm one, one cold modal
run (mode cache off: the analysis is computed) and a batch of 4 on the prepared basis. The
constants are each run's time over its size (DOFs x sweep width x steps, DOFs x modes, modes x steps);
the measured break-even is analysis / (FE run - batched modal run), the predicted one
``Estimate.break_even`` from the constants in the module. Then whole studies, cold, with each
solver kind (``study_rows``). ``run()`` gives the rows of ``python -m bench``.
"""
from __future__ import annotations

import os
import sys
import time

MODELS = [   # (catenary, pantograph, speed [km/h], element length [m], pantographs, analysis spans)
    ("en50318-2002", "en50318-2002", 300.0, 0.5, 1, None),
    ("datong-xian-like", "dsa380", 300.0, 1.0, 1, None),
    ("datong-xian-like", "dsa380", 275.0, 0.5, 2, [9, 15]),
]


def measure(cat: str, pan: str, speed: float, h: float, count: int, spans) -> dict:
    import workbench as wb
    from solvers import fe, modal
    from solvers.fe import statics, twisted
    from workbench.engine import solvers
    from workbench.engine.plan import estimate

    over = {"solver.element_length": h, "solver.stop_after_window": True}
    if spans:
        over["analysis.spans"] = spans
    cf = wb.simulation_case(cat, pan, speed, pantographs=count, spacing=200, solver="fe", overrides=over)
    cm = wb.simulation_case(cat, pan, speed, pantographs=count, spacing=200, solver="modal", overrides=over)
    # every analysis computed, none loaded: a basis from the mode cache carries the time of the
    # analysis that once made it, not this machine's now
    os.environ["WORKBENCH_MODE_CACHE"] = ""
    fe.prepare.cache_clear()
    statics.built.cache_clear()
    t = time.perf_counter()
    r = solvers.run_case(cf)
    fe_cold = time.perf_counter() - t
    t = time.perf_counter()
    solvers.run_case(cf)
    fe_warm = time.perf_counter() - t
    modal.prepare.cache_clear()
    t = time.perf_counter()
    rm = solvers.run_case(cm)
    modal_cold = time.perf_counter() - t
    t = time.perf_counter()
    solvers.run_jobs([cm] * 4, workers=1)
    batched = (time.perf_counter() - t) / 4
    info, minfo = r["info"], rm["info"]
    steps, dofs, band, modes = info["steps"], info["dofs"], info["band"], minfo["modes"]
    analysis = minfo["modal_analysis_s"]
    est = estimate(cf, [steps])
    return {"name": f"solver plan {cat} {speed:g} km/h h {h:g} m, {count} pantograph{'s' * (count > 1)}",
            "dofs": dofs, "band": band, "modes": modes, "modes_estimated": est.modes, "steps": steps,
            "fe_cold_s": fe_cold, "fe_run_s": fe_warm, "modal_cold_s": modal_cold, "modal_analysis_s": analysis,
            "modal_batched_run_s": batched,
            "fe_ns_per_dof_band_step": 1e9 * fe_warm / (dofs * twisted.width(band) * steps),
            "analysis_ns_per_dof_mode": 1e9 * analysis / (dofs * modes),
            "modal_ns_per_mode_step": 1e9 * batched / (modes * steps),
            "break_even_measured": analysis / max(fe_warm - batched, 1e-9),
            "break_even_predicted": est.break_even}


STUDY = "studies/catenary_oat.yaml"   # the study row of ``python -m bench`` (about 40 s)


def study_rows(study: str = STUDY) -> list[dict]:
    """``study`` run cold (empty store and mode cache, a fresh process each) with solver.kind
    auto, fe and modal in turn: whole-command wall times and auto's ratio to each."""
    import re
    import subprocess
    import tempfile
    from pathlib import Path

    text = Path(study).read_text()
    walls = {}
    for kind in ("auto", "fe", "modal"):
        with tempfile.TemporaryDirectory() as d:
            spec = Path(d) / Path(study).name
            # the study's own solver section with its kind replaced (added when it names none)
            body, n = re.subn(r"^solver: \{(kind: \w+, )?", f"solver: {{kind: {kind}, ", text, flags=re.M)
            spec.write_text(body if n else text + f"\nsolver: {{kind: {kind}}}\n")
            env = {**os.environ, "WORKBENCH_MODE_CACHE": str(Path(d) / "modes")}
            t = time.perf_counter()
            subprocess.run([sys.executable, "-m", "workbench", "run", str(spec), "--results", str(Path(d) / "results"),
                            "--store", str(Path(d) / "store")], check=True, env=env, capture_output=True)
            walls[kind] = time.perf_counter() - t
    slower = max(walls["fe"], walls["modal"])
    return [{"name": f"study {Path(study).stem} cold, solver {kind}", "wall_s": w,
             **({"ratio_slower_of_fe_modal_vs_auto": slower / walls["auto"]} if kind == "auto" else
                {"ratio_vs_auto": w / walls["auto"]})} for kind, w in walls.items()]


def run() -> list[dict]:
    os.environ["WORKBENCH_MODE_CACHE"] = ""     # every analysis computed, none loaded
    from solvers import fe, modal

    fe.warm_up()
    modal.warm_up()
    return [measure(*m) for m in MODELS] + study_rows()


def main(argv: list[str]) -> int:
    """``python -m bench.solver_plan [STUDY.yaml ...]``: the constants' rows, then each study
    (default studies/catenary_oat.yaml) cold with auto, fe and modal."""
    os.environ["WORKBENCH_MODE_CACHE"] = ""
    from solvers import fe, modal

    fe.warm_up()
    modal.warm_up()
    rows = [measure(*m) for m in MODELS]
    for study in argv or [STUDY]:
        rows += study_rows(study)
    for row in rows:
        print(row["name"])
        for k, v in row.items():
            if k != "name":
                print(f"  {k:32s} {v:.4g}" if isinstance(v, float) else f"  {k:32s} {v}")
    return 0


if __name__ == "__main__":
    sys.exit(main(sys.argv[1:]))

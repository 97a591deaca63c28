"""Studies behind docs/VALIDATION_MODAL.md; each prints a markdown table.

    python -m bench.modal_studies convergence   # EN 50318:2002, modal vs FE vs cut-off
    python -m bench.modal_studies stitch        # datong-xian-like: d_S, K'_s, direct stitch
    python -m bench.modal_studies coupling      # residual flexibility left out between pantographs
    python -m bench.modal_studies groups        # batched throughput against the group size
    python -m bench.modal_studies seed004       # FE vs modal per run on the seed-004 optimisation model
    python -m bench.modal_studies rigid         # metro-rigid: span frequencies, 20-120 km/h
"""
from __future__ import annotations

import dataclasses
import sys
import time

import numpy as np
import scipy.sparse as sp
import scipy.sparse.linalg as spla

from solvers import fe, modal, rigid
from solvers.modal import basis as modal_basis, eigen as modal_eigen, structure as modal_structure
from solvers.fe import stitch_calibration
from solvers.params import ContactParams, ModalParams, RunParams, StitchSimplificationParams
from workbench.config import build_case, convert

KEYS = ("mean", "std", "max", "min", "uplift_max_mm", "contact_loss_pct")


def _fmt(name, st, wall=None, extra=""):
    cells = " | ".join(f"{st[k]:.2f}" for k in KEYS)
    return f"| {name} | {cells} | {'' if wall is None else f'{wall:.2f}'} |{extra}"


def _head(first="model"):
    return (f"| {first} | mean N | std N | max N | min N | uplift mm | loss % | wall s |\n"
            "|---|---|---|---|---|---|---|---|")


def convergence(cutoffs=(40, 60, 80, 100, 120)):
    """Modal vs FE on EN 50318:2002 (the preset, dt 1e-3 s, h 0.5 m) at 250 and 300 km/h:
    plain truncation, + static correction, + dropper residual modes (the default)."""
    fe.warm_up()
    modal.warm_up()
    case = build_case("en50318-2002", "en50318-2002", 300.0)
    cat = convert.catenary_params(case.catenary)
    pan = convert.pantograph_params(case.pantograph, 300.0)
    s = modal_structure.overhead(cat, case.solver.element_length)
    eig = modal_eigen.lowest_modes(s.K, s.M, cutoff_hz=max(cutoffs))
    variants = {"plain": (False, False), "static": (True, False), "static + dropper modes": (True, True)}
    for v in (300.0, 250.0):
        run = convert.run_params(build_case("en50318-2002", "en50318-2002", v))
        f = fe.simulate(cat, [pan], ContactParams(), run)
        print(f"\n{v:g} km/h\n" + _head("cut-off, variant"))
        print(_fmt("FE", f.stats[0], f.wall_s))
        for c in cutoffs:
            for name, (sc, dm) in variants.items():
                b = modal_basis.compute(s, None, c, eig=eig, dropper_modes=dm)
                prep = modal.prepare_structure(s, b, run.time_step, run.newmark_beta, run.newmark_gamma, sc)
                r = modal.run_prepared(prep, [pan], ContactParams(), run)
                print(_fmt(f"{c} Hz, {name} ({b.n_modes} modes)", r.stats[0], r.wall_s))


def stitch(spans=10, speed=300.0):
    """Seed 000's d_S / K'_s study on datong-xian-like (shortened to ``spans`` spans), DSA380,
    modal solver at its default; the stitch wire modelled directly by FE and by modal."""
    fe.warm_up()
    modal.warm_up()
    over = {"catenary.spans.count": spans, "solver.kind": "modal"}
    case = build_case("datong-xian-like", "dsa380", speed, overrides=over)
    cat = convert.catenary_params(case.catenary)
    pan = convert.pantograph_params(case.pantograph, speed)
    run, contact = convert.run_params(case), convert.contact_params(case)
    m = convert.modal_params(case)
    print(f"datong-xian-like, {spans} spans, dsa380, {speed:g} km/h, analysis {run.window} m\n" + _head())
    f = fe.simulate(cat, [pan], contact, run)
    print(_fmt("direct stitch wire, FE", f.stats[0], f.wall_s))
    r = modal.simulate(cat, [pan], contact, run, m, cache_dir=None)
    print(_fmt(f"direct stitch wire, modal ({r.info['modes']} modes)", r.stats[0], r.wall_s))
    for d in (15.0, 17.0, 18.5, 19.0, 20.0, 22.0):
        r = modal.simulate(cat, [pan], contact, run, dataclasses.replace(
            m, stitch=StitchSimplificationParams(d, 7e5)), cache_dir=None)
        print(_fmt(f"simplified, d_S {d:g} m, K'_s 7e5", r.stats[0], r.wall_s))
    for k in (7e4, 2e5, 7e5, 2e6, 7e6):
        r = modal.simulate(cat, [pan], contact, run, dataclasses.replace(
            m, stitch=StitchSimplificationParams(19.0, k)), cache_dir=None)
        print(_fmt(f"simplified, d_S 19 m, K'_s {k:.0e}", r.stats[0], r.wall_s))
    cal = stitch_calibration.calibrate(cat, run.element_length)
    p = cal.params
    r = modal.simulate(cat, [pan], contact, run, dataclasses.replace(m, stitch=p), cache_dir=None)
    print(_fmt(f"simplified, calibrated: d_S {p.spacing:.2f} m, K'_s {p.stiffness:.3g} "
               f"(elasticity rms {100 * cal.rms_error:.1f} %; {r.info['modes']} modes)", r.stats[0], r.wall_s))


def coupling(distances=(5, 10, 20, 50, 100, 200)):
    """What the modal solver leaves out between two pantographs: the residual flexibility of
    the truncated modes, R = K^-1 - Phi W^-2 Phi^T, between contact points d apart, against
    R at one point and against the static compliance K^-1 at one point (default basis)."""
    for name in ("en50318-2002", "datong-xian-like"):
        case = build_case(name, "dsa380", 300.0, overrides={"solver.kind": "modal"})
        cat, m = convert.catenary_params(case.catenary), convert.modal_params(case)
        s = modal_structure.overhead(cat, case.solver.element_length)
        b = modal_basis.compute(s, m.modes, m.cutoff_hz, dropper_modes=m.dropper_modes)
        x0 = cat.length / 2 + 0.3 * cat.span_length
        B = s.cw_vectors([x0] + [x0 - d for d in distances])
        U = spla.splu(sp.csc_matrix(s.K)).solve(B[:, [0]].toarray())[:, 0]
        psi = B[s.cw_dofs].T @ b.phi_cw                     # modal shape at each point
        static = B.T @ U
        R = static - (psi * (1.0 / b.omega2)) @ psi[0]
        print(f"{name}: R(x, x) = {R[0]:.3e} m/N = {R[0] / static[0]:.2%} of K^-1(x, x)")
        for d, r, k in zip(distances, R[1:], static[1:]):
            print(f"| {d} m | {r / R[0]:+.1e} | {r / static[0]:+.1e} | {k / static[0]:+.2e} |")


def group_sizes(sizes=(1, 2, 4, 8, 16, 32)):
    """Throughput of ``modal.run_variants`` in one thread against one run at a time, for
    groups of B variants (EN 50318, 300 km/h, the bench's 32 pantograph variants)."""
    from bench.modal import EN50318, MODAL, RUN, variants

    modal.warm_up()
    s = modal_structure.overhead(EN50318, RUN.element_length)
    basis = modal_basis.compute(s, MODAL.modes, MODAL.cutoff_hz, dropper_modes=MODAL.dropper_modes)
    prep = modal.prepare_structure(s, basis, RUN.time_step, RUN.newmark_beta, RUN.newmark_gamma, True)
    vs = [[v] for v in variants(max(sizes))]
    per_run = {}
    for B in sizes:
        modal.run_variants(prep, vs[:B], ContactParams(), RUN)       # compiled, caches warm
        t = time.perf_counter()
        for k in range(0, len(vs), B):
            modal.run_variants(prep, vs[k:k + B], ContactParams(), RUN)
        per_run[B] = (time.perf_counter() - t) / len(vs)
    print("| group size | s per run | throughput vs 1 |\n|---|---|---|")
    for B, w in per_run.items():
        print(f"| {B} | {w:.4f} | {per_run[sizes[0]] / w:.2f}x |")


def seed004(repeat=3):
    """FE vs modal wall time per run on the seed-004 optimisation model (14 spans, analysis
    spans 6-11, 1 m elements, run stopped after the section; DSA380 at 300 km/h), in one
    process after the set-up (factorisation, modes) is cached: medians of interleaved repeats;
    then the one-time modal analysis of that line, computed afresh."""
    from workbench.engine import solvers

    over = {"catenary.spans.count": 14, "analysis.spans": [5, 11], "solver.element_length": 1.0,
            "solver.stop_after_window": True}
    cases = {k: build_case("datong-xian-like", "dsa380", 300.0, overrides={**over, "solver.kind": k})
             for k in ("fe", "modal")}
    walls = {k: [] for k in cases}
    for c in cases.values():
        solvers.warm_up(c)
        solvers.run_case(c)                  # set-up cached
    for _ in range(repeat):
        for k, c in cases.items():
            t = time.perf_counter()
            r = solvers.run_case(c)
            walls[k].append(time.perf_counter() - t)
            walls[k + " std"] = r["pantographs"][0]["std"]
    fe_w, mo_w = np.median(walls["fe"]), np.median(walls["modal"])
    c = cases["modal"]
    st = modal_structure.overhead(convert.catenary_params(c.catenary), c.solver.element_length)
    m = convert.modal_params(c)
    t = time.perf_counter()
    b = modal_basis.compute(st, m.modes, m.cutoff_hz, dropper_modes=m.dropper_modes)
    analysis = time.perf_counter() - t
    print(f"| solver | s per run | std N |\n|---|---|---|\n| FE | {fe_w:.3f} | {walls['fe std']:.2f} |\n"
          f"| modal | {mo_w:.3f} ({fe_w / mo_w:.1f}x) | {walls['modal std']:.2f} |\n"
          f"modal analysis: {analysis:.2f} s ({st.K.shape[0]} DOFs, {b.n_modes} modes)")


def rigid_study(speeds=(20, 40, 60, 80, 100, 120)):
    """metro-rigid + metro-3mass: span frequencies of the preset beam vs the simply supported
    formula, then contact statistics over spans 2-23 at 20-120 km/h."""
    modal.warm_up()
    case = build_case("metro-rigid", "metro-3mass", 60.0, overrides={"solver.kind": "modal"})
    rp, hz = convert.rigid_params(case.catenary)
    one = dataclasses.replace(rp, n_spans=1)
    s = rigid.structure(one, case.solver.element_length)
    w2, _ = modal_eigen.lowest_modes(s.K, s.M, n_modes=5)
    print("single 10 m span: FE-beam vs (i pi/L)^2 sqrt(EI/m)/2pi [Hz]")
    for i, (a, b) in enumerate(zip(np.sqrt(w2) / (2 * np.pi), rigid.span_frequencies(one, 5)), 1):
        print(f"| {i} | {a:.3f} | {b:.3f} |")
    full = rigid.structure(rp, case.solver.element_length)
    w2, _ = modal_eigen.lowest_modes(full.K, full.M, n_modes=3)
    print(f"preset (25 spans, elastic hangers): lowest {np.sqrt(w2) / (2 * np.pi)} Hz")
    print(_head("speed km/h") + " a_max mm | p0_max MPa |\n")
    for v in speeds:
        c = build_case("metro-rigid", "metro-3mass", float(v),
                       overrides={"solver.kind": "modal", "analysis.spans": [2, 23]})
        t = time.perf_counter()
        from workbench.engine import solvers
        st = solvers.run_case(c)["pantographs"][0]
        print(_fmt(f"{v}", st, time.perf_counter() - t,
                   f" {st['hertz_half_width_max_mm']:.3f} | {st['hertz_p0_max_mpa']:.1f} |"))


if __name__ == "__main__":
    {"convergence": convergence, "stitch": stitch, "coupling": coupling, "groups": group_sizes, "seed004": seed004,
     "rigid": rigid_study}[sys.argv[1]]()

"""Modal vs FE on the EN 50318:2002 case (300 km/h, dt 1e-3 s, h 0.5 m), in one process after
compilation (medians of interleaved repeats): wall time per run, real-time factor, the one-time modal analysis, and batched
throughput vs one-at-a-time for 64 pantograph variants; the kernel's cost per mode and step
and its split by part (``split_rows``); a single simulate on a cached basis against FE
(``simulate_rows``). ``run() -> list[dict]``."""
from __future__ import annotations

import dataclasses
import tempfile
import time

import numba as nb
import numpy as np

from solvers.modal import batch, basis as modal_basis, kernel as modal_kernel, structure as modal_structure
from solvers import fe, modal
from solvers.step import vectors
from solvers.params import CatenaryParams, ContactParams, ModalParams, PantographParams, RunParams, WireParams

EN50318 = CatenaryParams(
    n_spans=10, span_length=60.0, encumbrance=1.2,
    contact=WireParams(20000.0, 1.35, 195.0), messenger=WireParams(16000.0, 1.07, 131.7),
    dropper_positions=(5.0, 10.5, 17.0, 23.5, 30.0, 36.5, 43.0, 49.5, 55.0))
PANTO = PantographParams(masses=(7.2, 15.0), stiffness=(4200.0, 50.0), damping=(10.0, 90.0), lift_force=120.0)
RUN = RunParams(speed=300 / 3.6, time_step=1e-3, element_length=0.5, window=(240.0, 360.0))
MODAL = ModalParams()   # the default: 80 Hz, static correction, dropper residual modes


def _median(f, repeat=5):
    """Median wall time of ``repeat`` calls (the box is shared: the median resists a busy spell)."""
    walls, out = [], None
    for _ in range(repeat):
        t = time.perf_counter()
        out = f()
        walls.append(time.perf_counter() - t)
    return float(np.median(walls)), out


def _row(name, wall, simulated, runs=1, **extra):
    return {"name": name, "wall_s": wall / runs, "simulated_s": simulated,
            "real_time_factor": simulated * runs / wall, "runs_per_s": runs / wall, **extra}


def variants(n=64, seed=0):
    """Head mass, head stiffness and frame damping spread +-20 % around the reference set."""
    rng = np.random.default_rng(seed)
    out = []
    for f in rng.uniform(0.8, 1.2, size=(n, 3)):
        out.append(dataclasses.replace(PANTO, masses=(PANTO.masses[0] * f[0], PANTO.masses[1]),
                                       stiffness=(PANTO.stiffness[0] * f[1], PANTO.stiffness[1]),
                                       damping=(PANTO.damping[0], PANTO.damping[1] * f[2])))
    return out


@nb.njit(cache=True)
def _screen_loop(n, Ulo, Uhi, g32, out):
    for _ in range(n):
        modal_kernel._screen(Ulo, Uhi, g32, out)


@nb.njit(cache=True)
def _supports_loop(n, phi_s, q, out):
    for _ in range(n):
        vectors.matvec4(phi_s, q, out, 0.0)


@nb.njit(cache=True)
def _update_loop(n, q, qd, qdd, pr, hv, gv, gv32, fv, ik, c, gn):
    for _ in range(n):
        modal_kernel._advance(q, qd, qdd, pr, hv, gv, gv32, fv, ik, (c, c, c), (1.0, 1.0, 1.0, 1.0, 1.0, 1.0),
                              1e-3, 0.5, 1.0, 1e-4, True, 64, gn)


@nb.njit(cache=True)
def _shape_loop(n, phi_cw, nrow, nw, ik, psi):
    for _ in range(n):
        modal_kernel._shape(phi_cw, nrow, nw, ik, psi)


def _cpu_per_call(f, *args, n=2000):
    """CPU seconds per call of a part, timed over ``n`` calls inside one compiled loop (the
    shared box's other processes do not count), best of 3."""
    f(1, *args)
    best = np.inf
    for _ in range(3):
        t = time.process_time()
        f(n, *args)
        best = min(best, (time.process_time() - t) / n)
    return best


def split_rows(prep: modal.Prepared) -> list[dict]:
    """The kernel's cost per mode and step (CPU time, one thread), alone (B = 1) and stepped
    in groups of ``batch.GROUP_SIZE``, and the split of a step (B = 1) into its parts, each
    timed on the real arrays: the single-precision dropper screen (nd x m), the support uplift
    (ns x m, double), the mode update (the fused Newmark pass) and the contact shape (4 rows of
    the contact-wire block); the rest is the active set, the exact dropper forces, the
    pantographs and the per-step bookkeeping."""
    b = prep.basis
    m, nd, ns = b.n_modes, b.Ud.shape[0], b.phi_s.shape[0]
    rows, per_step = [], {}
    for B in (1, batch.GROUP_SIZE):
        modal.run_variants(prep, [[PANTO]] * B, ContactParams(), RUN)
        cpu = []
        for _ in range(3):
            t = time.process_time()
            r = modal.run_variants(prep, [[PANTO]] * B, ContactParams(), RUN)[0]
            cpu.append(time.process_time() - t)
        steps = r.info["steps"]
        per_step[B] = float(np.median(cpu)) / (B * steps)
        rows.append({"name": f"modal kernel per mode-step, EN 50318 300 km/h, {B} variant{'s' * (B > 1)} stepped together",
                     "ns_per_mode_step": 1e9 * per_step[B] / m, "us_per_step": 1e6 * per_step[B], "modes": m,
                     "droppers": nd, "supports": ns})
    g = np.random.default_rng(0).normal(size=m)
    z = [np.zeros(m) for _ in range(7)]      # a state at rest stays at rest: no overflow, no subnormals
    parts = {"dropper screen (float32 + 16-bit rows, float32 sums, nd x m)":
             _cpu_per_call(_screen_loop, prep.Ulo, prep.Uhi, g[None, :].astype(np.float32), np.zeros((1, nd))),
             "support uplift (ns x m)": _cpu_per_call(_supports_loop, np.ascontiguousarray(b.phi_s), g, np.zeros(ns)),
             "mode update (Newmark pass over m)":
             _cpu_per_call(_update_loop, *z[:6], np.zeros(m, np.float32), z[6], 1.0 / (b.omega2 + 4e6), g, np.zeros(2)),
             "contact shape (4 rows of phi_cw)":
             _cpu_per_call(_shape_loop, b.phi_cw, np.array([10, 11, 12, 13]), np.full(4, 0.25), g, np.zeros(m))}
    parts["rest (active set, exact dropper forces, pantographs, bookkeeping)"] = per_step[1] - sum(parts.values())
    for name, sec in parts.items():
        rows.append({"name": f"modal step split (1 variant): {name}", "us_per_step": 1e6 * sec,
                     "share": sec / per_step[1]})
    return rows


def simulate_rows(repeat: int = 5) -> list[dict]:
    """A single ``simulate`` on EN 50318:2002 at 300 km/h as a run gets it in a fresh process
    (nothing cached in memory): modal with its prepared run in the mode cache against FE
    (assembly, statics and factorisation included), CPU time, medians of interleaved repeats."""
    import os

    from solvers.fe import statics
    from workbench.engine import solvers
    from workbench.config import build_case

    with tempfile.TemporaryDirectory() as d:
        old = os.environ.get("WORKBENCH_MODE_CACHE")
        os.environ["WORKBENCH_MODE_CACHE"] = d
        try:
            cm = build_case("en50318-2002", "en50318-2002", 300, overrides={"solver.kind": "modal"})
            cf = build_case("en50318-2002", "en50318-2002", 300)
            solvers.run_case(cm)                # the analysis, stored
            walls = {"modal": [], "fe": []}
            for _ in range(repeat):
                for kind, c in (("modal", cm), ("fe", cf)):
                    modal.prepare.cache_clear()
                    fe.prepare.cache_clear()
                    statics.built.cache_clear()
                    t = time.process_time()
                    solvers.run_case(c)
                    walls[kind].append(time.process_time() - t)
        finally:
            if old is None:
                del os.environ["WORKBENCH_MODE_CACHE"]
            else:
                os.environ["WORKBENCH_MODE_CACHE"] = old
    ratio = float(np.median(np.array(walls["fe"]) / np.array(walls["modal"])))
    return [{"name": "single simulate EN 50318 300 km/h, modal on a cached basis vs FE (CPU s)",
             "modal_s": float(np.median(walls["modal"])), "fe_s": float(np.median(walls["fe"])),
             "fe_over_modal": ratio}]


def run(n_variants: int = 64) -> list[dict]:
    fe.warm_up()
    modal.warm_up()
    rows = []
    # one-time modal analysis (no disk cache, so it is really computed)
    s = modal_structure.overhead(EN50318, RUN.element_length)
    t = time.perf_counter()
    basis = modal_basis.compute(s, MODAL.modes, MODAL.cutoff_hz, dropper_modes=MODAL.dropper_modes)
    rows.append({"name": "modal analysis (EN 50318, 80 Hz + dropper modes)", "wall_s": time.perf_counter() - t,
                 "modes": basis.n_modes, "dofs": s.K.shape[0]})
    with tempfile.TemporaryDirectory() as cache:
        modal_basis.load_or_compute(s, MODAL.modes, MODAL.cutoff_hz, cache, MODAL.dropper_modes)
        t = time.perf_counter()
        modal_basis.load_or_compute(s, MODAL.modes, MODAL.cutoff_hz, cache, MODAL.dropper_modes)
        rows.append({"name": "modal basis from the disk cache", "wall_s": time.perf_counter() - t})
    fe.simulate(EN50318, [PANTO], ContactParams(), RUN)           # factorisation, cached
    prep = modal.prepare_structure(s, basis, RUN.time_step, RUN.newmark_beta, RUN.newmark_gamma, True)
    exact = modal.prepare_structure(s, basis, RUN.time_step, RUN.newmark_beta, RUN.newmark_gamma, True, screen=False)
    w_fe, w_mo, w_ex = [], [], []
    for _ in range(5):   # interleaved, so a busy spell of the shared box hits all three alike
        w, r_fe = _median(lambda: fe.simulate(EN50318, [PANTO], ContactParams(), RUN), 1)
        w_fe.append(w)
        w, r_mo = _median(lambda: modal.run_prepared(prep, [PANTO], ContactParams(), RUN), 1)
        w_mo.append(w)
        w, r_ex = _median(lambda: modal.run_prepared(exact, [PANTO], ContactParams(), RUN), 1)
        w_ex.append(w)
    w_fe, w_mo, w_ex = (float(np.median(w)) for w in (w_fe, w_mo, w_ex))
    sf, sm = r_fe.stats[0], r_mo.stats[0]
    rows.append(_row("FE per run (EN 50318, 300 km/h)", w_fe, r_fe.simulated_s, std=sf["std"], max=sf["max"]))
    rows.append(_row("modal per run (EN 50318, 300 km/h)", w_mo, r_mo.simulated_s, std=sm["std"], max=sm["max"],
                     speedup_vs_fe=w_fe / w_mo, modes=basis.n_modes,
                     exact_dropper_forces=r_mo.info["exact_dropper_forces"]))
    rows.append(_row("modal per run, double-precision dropper product (no screen)", w_ex, r_ex.simulated_s,
                     std=r_ex.stats[0]["std"], speedup_vs_fe=w_fe / w_ex,
                     same_forces=bool(np.array_equal(r_ex.force, r_mo.force))))
    jobs = [batch.Job((p,), ContactParams(), RUN) for p in variants(n_variants)]
    ones = []
    t = time.perf_counter()
    for j in jobs:
        ones.append(modal.run_prepared(prep, list(j.pantographs), j.contact, j.run))
    w_one = time.perf_counter() - t
    t = time.perf_counter()
    serial = batch.run_batch(prep, jobs, workers=1)
    w_serial = time.perf_counter() - t
    t = time.perf_counter()
    threaded = batch.run_batch(prep, jobs)
    w_batch = time.perf_counter() - t
    same = all(np.array_equal(a.force, b.force) and np.array_equal(a.force, c.force)
               for a, b, c in zip(ones, serial, threaded))
    rows.append(_row(f"modal one at a time ({n_variants} variants)", w_one, r_mo.simulated_s, runs=n_variants))
    rows.append(_row(f"modal batched ({n_variants} variants, groups of {batch.GROUP_SIZE}, 1 thread)", w_serial,
                     r_mo.simulated_s, runs=n_variants, throughput_vs_one_at_a_time=w_one / w_serial,
                     same_forces=same))
    rows.append(_row(f"modal batched ({n_variants} variants, groups of {batch.GROUP_SIZE}, "
                     f"{batch.default_workers()} threads)", w_batch,
                     r_mo.simulated_s, runs=n_variants, throughput_vs_one_at_a_time=w_one / w_batch,
                     same_forces=same))
    return rows + split_rows(prep) + simulate_rows()


if __name__ == "__main__":
    for r in run():
        print({k: (round(v, 4) if isinstance(v, float) else v) for k, v in r.items()})

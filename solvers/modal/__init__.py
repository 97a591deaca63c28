"""Modal-superposition pantograph-catenary simulation: same inputs, statistics and ``Result``
(``solvers.step.results``) as ``solvers.fe``, on the modes of the same FE assembly (``modal_basis``), stepped in modal
coordinates (``modal_kernel``) with the truncated modes added back statically.

``simulate(cat, pantos, contact, run, modal, cache_dir)`` for the overhead catenary (stitch
wire direct, or seed 000's simplification via ``modal.stitch``); ``run_prepared`` for any
prepared ``Structure`` (the rigid catenary and the batches use it). ``cache_dir``: where the
caller keeps computed modes (None: computed in memory only).
"""
from __future__ import annotations

import time
from dataclasses import dataclass, fields, replace

import numpy as np

from ..step import excitation, pantograph, results
from . import cache as modal_cache, kernel as modal_kernel
from ..step.active_set import MAX_ITERATIONS
from ..step.contact import contact_law
from ..step.timestep import Line, Stepping
from ..memo import bounded_lru
from .basis import ARRAYS as BASIS_ARRAYS, ModalBasis, load_or_compute
from .structure import Structure, overhead
from ..params import CatenaryParams, ContactParams, ModalParams, PantographParams, RunParams
from ..step.results import Result, result


@dataclass
class RunStructure:
    """What a run reads of its ``Structure`` besides the basis: droppers, contact wire, supports."""

    dropper_T0: np.ndarray
    dropper_k: np.ndarray
    dropper_ratio: np.ndarray
    cw_x: np.ndarray
    cw_w0: np.ndarray
    cw_t0: np.ndarray
    support_x: np.ndarray
    beta: float
    length: float
    span_length: float

    @classmethod
    def of(cls, s: Structure) -> "RunStructure":
        return cls(**{f.name: getattr(s, f.name) for f in fields(cls)})


@dataclass
class Prepared:
    """Everything a structure costs once per mode selection and time step."""

    structure: RunStructure
    basis: ModalBasis
    Wd: np.ndarray       # (r, r) Woodbury core (I + a1 S Hc)^-1 a1 S of the discrete dampers
    Hc: np.ndarray       # (r, r) Uc Dh^-1 Uc^T
    HUc: np.ndarray      # (r, ncw) Uc Dh^-1 Phi_cw^T
    WHUc: np.ndarray     # (r, ncw) Wd HUc
    HUd: np.ndarray      # (r, nd) Uc Dh^-1 Ud^T
    Ulo: np.ndarray      # (nd, L) float32 copy of Ud's first L modes for the slack screen, ...
    Uhi: np.ndarray      # (nd, m - L) ... and the rest in int16 ((0, .) both: no screen)
    ud_scale: np.ndarray  # (nd,) a power of two: Ud_j = ud_scale[j] (Ulo[j], Uhi[j]) + a remainder
    ud_norm: np.ndarray  # (nd,) |ud_scale_j (Ulo_j, Uhi_j)|, for the screen's rounding bound
    ud_err: np.ndarray   # (nd, 2) the remainder's norms over the first L modes and the rest (rounded up)
    G_cd: np.ndarray     # contact-wire DOFs x droppers: modal Newmark + residual compliance
    Gf_cd: np.ndarray    # the same in a dropper's force equation (residual part k / keff)
    Gf_dd: np.ndarray    # droppers x droppers, force equation
    R_e: np.ndarray
    R_sc: np.ndarray
    R_sd: np.ndarray
    setup_s: float


def prepare_structure(s: Structure, basis: ModalBasis, dt: float, beta: float, gamma: float,
             static_correction: bool, screen: bool = True) -> Prepared:
    """The step blocks of structure ``s`` on ``basis`` (the rigid catenary and the benchmarks
    prepare their own structures). ``screen``: check the droppers for slack on a single-precision copy of the dropper
    block with a rigorous rounding bound, recomputing exactly only the undecided ones (the
    decisions, hence the results, are those of the exact product)."""
    t0 = time.perf_counter()
    a0 = 1.0 / (beta * dt * dt)
    a1 = gamma / (beta * dt)
    ik = 1.0 / (basis.omega2 + a0 + a1 * basis.damping)
    c = 1.0 if static_correction else 0.0
    rho = 1.0 / (1.0 + a1 * s.beta)          # k / keff of every dropper (c_j = beta k_j)
    Uc, Ud = basis.Uc, basis.Ud
    Hc = (Uc * ik) @ Uc.T
    T = a1 * basis.damp_s
    Wd = np.linalg.solve(np.eye(Uc.shape[0]) + T[:, None] * Hc, np.diag(T))
    HUc = (Uc * ik) @ basis.phi_cw.T
    WHUc = Wd @ HUc
    HUd = (Uc * ik) @ Ud.T
    Gm_dc = (Ud * ik) @ basis.phi_cw.T - HUd.T @ WHUc
    Gm_dd = (Ud * ik) @ Ud.T - HUd.T @ Wd @ HUd
    C = np.ascontiguousarray
    parts = screen_rows(Ud) if screen else (np.zeros((0, 0), np.float32), np.zeros((0, Ud.shape[1]), np.int16),
                                            np.zeros(Ud.shape[0]), np.zeros(Ud.shape[0]), np.zeros((Ud.shape[0], 2)))
    return Prepared(RunStructure.of(s), basis, C(Wd), C(Hc), C(HUc), C(WHUc), C(HUd), *parts,
                    C((Gm_dc + c * basis.R_dc).T), C((Gm_dc + c * rho * basis.R_dc).T),
                    C(Gm_dd + c * rho * basis.R_dd),
                    c * basis.R_e, c * basis.R_sc, c * basis.R_sd, time.perf_counter() - t0)


# modes of the dropper rows the screen keeps in float32: g's energy sits in the lowest modes
# (EN 50318:2002 at 300 km/h: 99.2 % in the first 50 of 1549), where a 16-bit row's remainder
# would weigh most; past them the remainder's bound |remainder| |g past L| is small
SCREEN_FLOAT_MODES = 64


def screen_rows(Ud: np.ndarray, n_float: int = SCREEN_FLOAT_MODES):
    """The dropper rows for the slack screen, each divided by a power of two ``scale`` (exact):
    the first ``n_float`` modes in float32 ``Ulo``, the others rounded to 16-bit integers
    ``Uhi``, so that Ud_j ~ scale_j (Ulo_j, Uhi_j). Returns (Ulo, Uhi, scale, the norms of
    scale (Ulo, Uhi), and the remainders' norms (over the first modes, over the others)),
    norms rounded up (their own round-off, a relative 1e-12 on a sum of m squares). The
    screen's bound then holds whatever the rows, subnormal float32 entries included."""
    L = min(n_float, Ud.shape[1])
    lo, hi = Ud[:, :L], Ud[:, L:]
    amax = np.abs(hi).max(axis=1) if hi.size else np.zeros(Ud.shape[0])
    e = np.ceil(np.log2(np.where(amax > 0, amax, 1.0) / 32767.0))
    scale = np.ldexp(1.0, e.astype(int))
    Uhi = np.rint(hi / scale[:, None]).astype(np.int16)
    Ulo = (lo / scale[:, None]).astype(np.float32)
    a_lo, a_hi = scale[:, None] * Ulo.astype(float), scale[:, None] * Uhi
    up = 1.0 + 1e-12
    norm = np.sqrt(np.sum(a_lo ** 2, axis=1) + np.sum(a_hi ** 2, axis=1)) * up
    err = np.stack([np.linalg.norm(lo - a_lo, axis=1), np.linalg.norm(hi - a_hi, axis=1)], axis=1) * up
    return np.ascontiguousarray(Ulo), np.ascontiguousarray(Uhi), scale, norm, err


_SCALARS = ("beta", "length", "span_length")


def _arrays(prep: Prepared) -> tuple[dict[str, np.ndarray], dict]:
    """``prep`` as named arrays and scalars (``modal_cache``)."""
    arrays = {f"basis.{k}": getattr(prep.basis, k) for k in BASIS_ARRAYS}
    arrays |= {f"structure.{f.name}": getattr(prep.structure, f.name) for f in fields(RunStructure)
               if f.name not in _SCALARS}
    arrays |= {f.name: getattr(prep, f.name) for f in fields(Prepared)
               if f.name not in ("structure", "basis", "setup_s")}
    scalars = {k: float(getattr(prep.structure, k)) for k in _SCALARS}
    return arrays, scalars | {"analysis_s": prep.basis.analysis_s, "setup_s": prep.setup_s}


def _from_arrays(arrays: dict[str, np.ndarray], scalars: dict) -> Prepared:
    """``_arrays`` inverted (KeyError, TypeError: an entry of another layout)."""
    def sub(prefix: str) -> dict[str, np.ndarray]:
        return {k[len(prefix):]: v for k, v in arrays.items() if k.startswith(prefix)}

    basis = ModalBasis(**sub("basis."), analysis_s=scalars["analysis_s"], from_cache=True)
    structure = RunStructure(**sub("structure."), **{k: scalars[k] for k in _SCALARS})
    rest = {k: v for k, v in arrays.items() if "." not in k}
    return Prepared(structure, basis, **rest, setup_s=scalars["setup_s"])


# prepared runs a process keeps: a pool worker's memory stays under loky's 300 MB restart bound
PREPARED_CACHE_RUNS = 8
PREPARED_CACHE_BYTES = 192 * 2**20


def _nbytes(prep: Prepared) -> int:
    return sum(a.nbytes for a in _arrays(prep)[0].values())


@bounded_lru(PREPARED_CACHE_RUNS, PREPARED_CACHE_BYTES, _nbytes)
def prepare(cat: CatenaryParams, modal: ModalParams, element_length: float, dt: float,
            beta: float = 0.25, gamma: float = 0.5, cache_dir: str | None = None) -> Prepared:
    """The prepared run; with ``cache_dir``, from its memory-mapped entry there
    (``modal_cache``) when one exists, else built (the basis from the mode cache, or computed)
    and stored."""
    k = modal_cache.key(cat, modal, element_length, dt, beta, gamma) if cache_dir is not None else None
    if k is not None:
        hit = modal_cache.load(cache_dir, k)
        try:
            if hit is not None:
                return _from_arrays(*hit)
        except (KeyError, TypeError):
            pass                          # not this code's layout: rebuilt and replaced below
    s = overhead(cat, element_length, modal.stitch)
    basis = load_or_compute(s, modal.modes, modal.cutoff_hz, cache_dir, modal.dropper_modes)
    prep = prepare_structure(s, basis, dt, beta, gamma, modal.static_correction)
    if k is not None:
        modal_cache.save(cache_dir, k, *_arrays(prep), replace=hit is not None)
        # the stored entry, mapped, in place of the built arrays: the cached prepared run (bounded_lru
        # above) is then file-backed pages the kernel may drop, not the process's heap, so a pool
        # worker's memory stays bounded (loky restarts a worker whose memory grows by 300 MB)
        mapped = modal_cache.load(cache_dir, k)
        if mapped is not None:
            m = _from_arrays(*mapped)
            return replace(m, basis=replace(m.basis, from_cache=prep.basis.from_cache))
    return prep


def run_prepared(prep: Prepared, pantos: list[PantographParams], contact: ContactParams, run: RunParams,
                 end_time: float | None = None, max_iterations: int = MAX_ITERATIONS) -> Result:
    return run_variants(prep, [pantos], contact, run, end_time, max_iterations)[0]


def run_variants(prep: Prepared, variants: list[list[PantographParams]], contact: ContactParams, run: RunParams,
                 end_time: float | None = None, max_iterations: int = MAX_ITERATIONS) -> list[Result]:
    """Several pantograph sets (each a list for the ``run.n_pantographs`` pantographs, or one
    for all) on one prepared structure, at one speed, contact law and time step, stepped
    together in one thread (``modal_kernel.integrate``); each result is the one its variant
    gets alone. Every result's ``wall_s`` is its share of the batch's wall time.
    ``max_iterations``: the cap on a step's active-set / Newton iterations (as ``fe.simulate``;
    ``info`` has ``unconverged_steps`` and ``max_active_set_iterations`` per variant)."""
    t_start = time.perf_counter()
    s, b = prep.structure, prep.basis
    P = run.n_pantographs
    dt = run.time_step
    flat = [p for v in variants for p in (list(v) * P if len(v) == 1 else list(v))]
    if len(flat) != P * len(variants):
        raise ValueError(f"every variant needs 1 or {P} pantograph definitions")
    B = len(variants)
    T = end_time if end_time is not None else results.end_time(s, run)
    nsteps = int(round(T / dt))
    pa = pantograph.pantograph_arrays(flat, len(flat), dt, run.newmark_beta, run.newmark_gamma, nsteps, B)
    x_start = -run.spacing * np.arange(P, dtype=float)
    irr = excitation.contact_irregularity(run.irregularity, x_start, run.speed, dt, nsteps)
    force, height, stages, sup, slack_steps, iters, unconverged, n_exact = modal_kernel.integrate(
        modal_kernel.Modes(b.omega2, b.damping, b.Uc, b.damp_s, prep.Wd, prep.Hc, prep.HUc, prep.WHUc, prep.HUd),
        modal_kernel.DropperModes(b.Ud, prep.Ulo, prep.Uhi, prep.ud_scale, prep.ud_norm, prep.ud_err, s.dropper_T0,
                                  s.dropper_k, s.dropper_ratio, float(s.beta)),
        modal_kernel.WireModes(b.phi_cw, s.cw_x, b.cw_rows, s.cw_w0, s.cw_t0, prep.R_e, prep.G_cd, prep.Gf_cd,
                               prep.Gf_dd),
        modal_kernel.SupportModes(b.phi_s, prep.R_sc, prep.R_sd), pa, Line(x_start, run.speed, s.length, irr),
        contact_law(contact), Stepping(dt, nsteps, run.newmark_beta, run.newmark_gamma, int(max_iterations)))
    out = []
    for v in range(B):
        res = result(force[v], height[v], stages[v], sup[v], x_start, run, s.cw_x, s.cw_w0, s.support_x,
                        s.span_length, t_start,
                        {"modes": b.n_modes, "max_mode_hz": float(b.frequencies_hz[-1]) if b.n_modes else 0.0,
                         "modal_analysis_s": b.analysis_s, "modes_from_cache": bool(b.from_cache),
                         "steps": nsteps, "slack_steps": int(slack_steps[v]),
                         "max_active_set_iterations": int(iters[v]), "unconverged_steps": int(unconverged[v]),
                         "exact_dropper_forces": int(n_exact[v]),
                         "batch_size": B})
        out.append(res)
    wall = (time.perf_counter() - t_start) / B
    for res in out:
        res.wall_s = wall
    return out


def simulate(cat: CatenaryParams, pantos: list[PantographParams], contact: ContactParams, run: RunParams,
             modal: ModalParams = ModalParams(), cache_dir: str | None = None,
             max_iterations: int = MAX_ITERATIONS) -> Result:
    t0 = time.perf_counter()
    prep = prepare(cat, modal, run.element_length, run.time_step, run.newmark_beta, run.newmark_gamma, cache_dir)
    setup = time.perf_counter() - t0
    res = run_prepared(prep, pantos, contact, run, max_iterations=max_iterations)
    res.wall_s += setup
    return res


def warm_up() -> None:
    """Compile (or load) the kernel on a tiny model, so that timings exclude it."""
    from ..params import WireParams

    cat = CatenaryParams(n_spans=2, span_length=20.0, encumbrance=1.0, contact=WireParams(1e4, 1.0, 100.0),
                         messenger=WireParams(1e4, 1.0, 100.0), dropper_positions=(5.0, 15.0))
    pan = PantographParams(masses=(5.0, 10.0), stiffness=(5e3, 50.0), damping=(10.0, 50.0), lift_force=100.0)
    for c in (ContactParams(), ContactParams(law="hunt_crossley", exponent=1.5)):
        simulate(cat, [pan], c, RunParams(speed=20.0, time_step=5e-3, element_length=2.0, window=(10.0, 30.0)),
                 ModalParams(cutoff_hz=50.0), cache_dir=None)
    # a real catenary's modes come from the sliced shift-invert Lanczos (the tiny model's from a
    # dense eigh): its kernels too, on the same tiny model
    from .eigen import lowest_modes

    s = overhead(cat, 2.0)
    lowest_modes(s.K, s.M, n_modes=4, slice_size=2, dense_below=0)
    # the band LU solve runs only inside the Lanczos operator (compiled into it, not cached on
    # its own): one direct call puts it in numba's disk cache, so no later process finds it cold
    from ..fe import banded

    Lm, V, rd, piv, _ = banded.lu_factor(banded.to_general(np.array([[2.0, -1.0], [2.0, -1.0], [2.0, 0.0]])))
    banded.lu_solve(Lm, V, rd, piv, np.ones(3))

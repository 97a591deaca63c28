"""Finite-element pantograph-catenary simulation: the Newmark factorisation of a catenary
(cached), and a run on it (``newmark.integrate``), returned as a ``results.Result``.

The catenary is the FE assembly (stitch wire, if any, modelled directly) or, given
``stitch``, seed 000's simplified stitch (``solvers.fe.stitch_simplified``, the same assembly the
modal solver reduces), whose dampers C'_s are the discrete part C_d of the damping."""
from __future__ import annotations

import time
from dataclasses import dataclass
from functools import lru_cache

import numpy as np
import scipy.sparse as sp
from scipy.sparse.csgraph import reverse_cuthill_mckee

from . import banded, newmark, stitch_simplified, twisted
from ..step import excitation, pantograph
from ..step.active_set import MAX_ITERATIONS
from .assembly import FEAssembly
from ..step.contact import contact_law
from ..params import CatenaryParams, ContactParams, PantographParams, RunParams, StitchSimplificationParams
from ..step.results import Result, end_time, result
from ..step.timestep import Line, Stepping
from .statics import StaticState, built


@dataclass
class Prepared:
    """What a catenary costs to set up once for a given mesh and time step."""

    model: FEAssembly
    static: StaticState
    Mb: np.ndarray      # M by diagonals: Mb[k, i] = M[i, i + k]
    Mk: banded.Diagonals  # which off-diagonals of Mb its product takes, and how (``banded.diagonals``)
    Cb: np.ndarray      # discrete dampers C_d by diagonals ((0, n): none, Rayleigh damping only)
    Lf: np.ndarray      # L of K_eff = L D L^T (``banded.ldl_factor``), from which Z is computed
    df: np.ndarray
    Kf: twisted.Twisted  # the two-chain factor of K_eff, the time loop's substitution
    Z: np.ndarray       # band of K_eff^-1 by rows, Z[i, k] = (i, i + k)
    Zr: np.ndarray      # the same by columns, Zr[j, d] = (j - d, j) (``newmark.integrate``)
    factorisation_s: float = 0.0   # wall time of K_eff, its LDL^T and the band of its inverse
    band: int = 0                  # half-bandwidth of K_eff (in the time loop's order)
    where: np.ndarray | None = None  # the time loop's row of each DOF (None: the DOF's own, ``narrower_order``)

    def rows(self, dofs: np.ndarray) -> np.ndarray:
        """The time loop's rows of ``dofs`` (-1, a fixed point, stays -1)."""
        dofs = np.asarray(dofs, np.int64)
        return dofs if self.where is None else np.where(dofs >= 0, self.where[np.maximum(dofs, 0)], -1)


def narrower_order(A: sp.spmatrix) -> np.ndarray | None:
    """A DOF order with a narrower band than the mesh's (reverse Cuthill-McKee), or None
    where it is not narrower. The mesh numbers the nodes of all wires in order of x, which
    is narrowest for two wires; where a stitch wire runs beside them the reverse
    Cuthill-McKee order can be narrower (the Datong-Xi'an-like line at h 1 m: band 9 -> 8)."""
    order = reverse_cuthill_mckee(sp.csr_matrix(A), symmetric_mode=True).astype(np.int64)
    B = sp.csr_matrix(A)[order][:, order]
    return order if banded.bandwidth(B) < banded.bandwidth(A) else None


@lru_cache(maxsize=8)
def prepare(cat: CatenaryParams, element_length: float, dt: float,
            beta: float = 0.25, gamma: float = 0.5,
            stitch: StitchSimplificationParams | None = None) -> Prepared:
    """``stitch``: seed 000's simplified stitch instead of the stitch wire of ``cat``."""
    if stitch is None:
        m, st = built(cat, element_length)
        dampers = []
    else:
        m, st, dampers = stitch_simplified.assemble_simplified(cat, stitch, element_length)
    t = time.perf_counter()
    alpha_r, beta_r = m.damping
    a0 = 1.0 / (beta * dt * dt)
    a1 = gamma / (beta * dt)
    C = alpha_r * m.M + beta_r * m.K   # classical Rayleigh damping; a slack dropper loses its k and c
    Keff = m.K + a0 * m.M + a1 * C
    if dampers:   # + a1 C_d: the discrete dampers (none: K_eff as it always was, bit for bit)
        Cd = stitch_simplified.damping_matrix(m.n, dampers)
        Keff = Keff + a1 * Cd
    M = m.M
    order = narrower_order(Keff)
    if order is not None:     # the time loop runs on the rows in this order
        Keff, M = Keff[order][:, order], M[order][:, order]
        Cd = Cd[order][:, order] if dampers else None
    p = banded.bandwidth(Keff)
    U = banded.to_band(Keff, p)
    Lf, df = banded.ldl_factor(U)
    Z = banded.local_inverse(Lf, df)
    Zr = np.zeros_like(Z)
    for d in range(1, Z.shape[1]):
        Zr[d:, d] = Z[:-d, d]
    Mb = np.ascontiguousarray(banded.to_band(M, p).T)
    Cb = np.ascontiguousarray(banded.to_band(Cd, p).T) if dampers else np.zeros((0, m.n))
    where = None if order is None else np.argsort(order)
    return Prepared(m, st, Mb, banded.diagonals(Mb), Cb, Lf, df, twisted.twisted_factor(U), Z, Zr,
                    time.perf_counter() - t, p, where)


def simulate(cat: CatenaryParams, pantos: list[PantographParams], contact: ContactParams,
             run: RunParams, max_iterations: int = MAX_ITERATIONS,
             stitch: StitchSimplificationParams | None = None) -> Result:
    """``max_iterations``: cap on the active-set / Newton iterations of a step; ``info``
    counts the steps that reached it unconverged (``unconverged_steps``) and the most
    iterations a step took (``max_active_set_iterations``). ``stitch``: seed 000's simplified
    stitch instead of the stitch wire of ``cat`` (``prepare``)."""
    t_start = time.perf_counter()
    hits, built_hits = prepare.cache_info().hits, built.cache_info().hits
    args = (cat, run.element_length, run.time_step, run.newmark_beta, run.newmark_gamma)
    # without ``stitch`` the cache key is the one it always was (a direct ``prepare`` call's)
    prep = prepare(*args) if stitch is None else prepare(*args, stitch=stitch)
    fresh = prepare.cache_info().hits == hits           # factorised in this call
    # assembled in this call (the simplified stitch is assembled with every factorisation)
    fresh_model = fresh and (stitch is not None or built.cache_info().hits == built_hits)
    m, st = prep.model, prep.static
    P = run.n_pantographs
    dt = run.time_step
    nsteps = int(round(end_time(cat, run) / dt))
    pa = pantograph.pantograph_arrays(pantos, P, dt, run.newmark_beta, run.newmark_gamma, nsteps)
    x_start = -run.spacing * np.arange(P, dtype=float)
    irr = excitation.contact_irregularity(run.irregularity, x_start, run.speed, dt, nsteps)
    cp = cat.dropper_compression_stiffness
    ratio = np.minimum(cp / m.dropper_k, 1.0) if cp > 0 else np.zeros(m.dropper_k.size)
    alpha_r, beta_r = m.damping
    t_loop = time.perf_counter()
    force, height, stages, sup, slack_steps, iters, unconverged = newmark.integrate(
        newmark.Catenary(prep.Mb, prep.Mk, prep.Cb, prep.Kf, prep.Z, prep.Zr, alpha_r, beta_r),
        newmark.ContactWire(m.cw_x, np.stack([prep.rows(m.cw_w), prep.rows(m.cw_t)], 1), st.cw_w, st.cw_t),
        newmark.DropperTable(prep.rows(m.dropper_cw), prep.rows(m.dropper_top), m.dropper_k, beta_r * m.dropper_k,
                             st.dropper_force, ratio),
        prep.rows(m.support_cw), pa, Line(x_start, run.speed, cat.length, irr), contact_law(contact),
        Stepping(dt, nsteps, run.newmark_beta, run.newmark_gamma, int(max_iterations)))
    t_post = time.perf_counter()
    # per-phase wall time of this call [s]: set-up phases are 0 where the cached
    # factorisation (and model) of an earlier call was reused; "other" is the inputs
    # (pantograph arrays, irregularity); post-processing is set when the result is built
    phases = {"assembly": st.phase_s.get("assembly", 0.0) if fresh_model else 0.0,
              "statics": st.phase_s.get("statics", 0.0) if fresh_model else 0.0,
              "factorisation": prep.factorisation_s if fresh else 0.0,
              "time_loop": t_post - t_loop}
    res = result(force, height, stages, sup, x_start, run, m.cw_x, st.cw_w, m.support_x, cat.span_length,
                 t_start, {"dofs": m.n, "band": prep.band,
                            "inverse_band": int(prep.Z.shape[1] - 1), "steps": nsteps,
                            "slack_steps": int(slack_steps), "max_active_set_iterations": int(iters),
                            "unconverged_steps": int(unconverged)})
    phases["post_processing"] = time.perf_counter() - t_post
    phases["other"] = max(res.wall_s - sum(phases.values()), 0.0)
    res.phase_s = phases
    return res


def warm_up() -> None:
    """Load (or compile once) the numba kernels on a tiny model, so timings exclude it."""
    from ..params import WireParams

    cat = CatenaryParams(n_spans=2, span_length=20.0, encumbrance=1.0, contact=WireParams(1e4, 1.0, 100.0),
                         messenger=WireParams(1e4, 1.0, 100.0), dropper_positions=(5.0, 15.0))
    pan = PantographParams(masses=(5.0, 10.0), stiffness=(5e3, 50.0), damping=(10.0, 50.0), lift_force=100.0)
    simulate(cat, [pan], ContactParams(), RunParams(speed=20.0, time_step=5e-3, element_length=2.0,
                                                    window=(10.0, 30.0)))
    simulate(cat, [pan], ContactParams(law="hunt_crossley", exponent=1.5), RunParams(
        speed=20.0, time_step=5e-3, element_length=2.0, window=(10.0, 30.0)))

"""Rigid (conductor-rail) catenary, seed 001: aluminium profile + contact wire as one
Euler-Bernoulli beam on hanging points, solved by modal superposition.

The beam runs over ``n_spans`` spans between hanging points, pinned at both ends; each
interior hanging point is a vertical spring (or a rigid pin) carrying the clamp/arm point
mass. Hermite beam elements (no tension) from ``catenary_fe``, Rayleigh damping, gravity sag as
the static state the pantograph runs along; the contact force then goes through the same
modal time stepping as the overhead catenary. Hertz line contact gives the contact half-width
and peak pressure from the force: a = sqrt(4 F R / (pi E* L)), p0 = 2 F / (pi a L).
"""
from __future__ import annotations

import time
from functools import lru_cache

import numpy as np
import scipy.sparse as sp
import scipy.sparse.linalg as spla

from .. import modal
from ..fe.assembly import beam_triplets, grid
from ..modal.basis import load_or_compute
from ..modal.structure import Structure
from ..params import (GRAVITY, ContactParams, HertzParams, ModalParams, PantographParams, RigidParams, RunParams, WireParams)


def span_frequencies(p: RigidParams, count: int) -> np.ndarray:
    """Simply supported span: f_i = (i pi / L)^2 sqrt(EI / m) / (2 pi) [Hz]."""
    i = np.arange(1, count + 1)
    return (i * np.pi / p.span_length)**2 * np.sqrt(p.bending_stiffness / p.linear_mass) / (2 * np.pi)


def structure(p: RigidParams, h: float) -> Structure:
    hang = np.arange(p.n_spans + 1) * p.span_length
    x = grid(hang, h)
    at_hanger = np.isin(np.round(x, 9), np.round(hang[1:-1], 9))
    fixed_w = np.zeros(x.size, bool)
    fixed_w[[0, -1]] = True
    if p.hanger_stiffness is None:
        fixed_w |= at_hanger
    wdof = -np.ones(x.size, int)
    tdof = np.zeros(x.size, int)
    nd = 0
    for i in range(x.size):       # in order of x: the matrices are banded
        if not fixed_w[i]:
            wdof[i] = nd
            nd += 1
        tdof[i] = nd
        nd += 1
    r, c, kv, mv = beam_triplets(x, wdof, tdof, WireParams(0.0, p.linear_mass, p.bending_stiffness))
    springs = np.zeros(nd)
    lumped = np.zeros(nd)
    sup_dof = wdof[at_hanger]
    if p.hanger_stiffness is not None:
        springs[sup_dof] = p.hanger_stiffness
        lumped[sup_dof] = p.hanger_mass
    K = (sp.coo_matrix((kv, (r, c)), shape=(nd, nd)) + sp.diags(springs)).tocsr()
    M = (sp.coo_matrix((mv, (r, c)), shape=(nd, nd)) + sp.diags(lumped)).tocsr()
    f = -lumped * GRAVITY
    q = -p.linear_mass * GRAVITY
    for e in range(x.size - 1):    # consistent beam weight
        l = x[e + 1] - x[e]
        for a, dof in enumerate((wdof[e], tdof[e], wdof[e + 1], tdof[e + 1])):
            if dof >= 0:
                f[dof] += q * l * (0.5, l / 12, 0.5, -l / 12)[a]
    u = spla.spsolve(K.tocsc(), f)
    none = np.zeros(0, int)
    return Structure(
        K=K, M=M, alpha=p.rayleigh_alpha, beta=p.rayleigh_beta,
        damp_B=sp.csr_matrix((nd, 0)), damp_s=np.zeros(0),
        cw_x=x, cw_w=wdof, cw_t=tdof, cw_w0=np.where(wdof >= 0, u[np.maximum(wdof, 0)], 0.0), cw_t0=u[tdof],
        dropper_x=np.zeros(0), dropper_cw=none, dropper_top=none, dropper_k=np.zeros(0),
        dropper_T0=np.zeros(0), dropper_ratio=np.zeros(0),
        support_x=hang[1:-1], support_cw=sup_dof, length=p.length, span_length=p.span_length)


@lru_cache(maxsize=8)
def prepare(p: RigidParams, m: ModalParams, element_length: float, dt: float, beta: float = 0.25,
            gamma: float = 0.5, cache_dir: str | None = None) -> modal.Prepared:
    s = structure(p, element_length)
    return modal.prepare_structure(s, load_or_compute(s, m.modes, m.cutoff_hz, cache_dir, m.dropper_modes), dt,
                          beta, gamma, m.static_correction)


def hertz(force: np.ndarray, h: HertzParams) -> tuple[np.ndarray, np.ndarray]:
    """(half-width a [m], peak pressure p0 [Pa]) of the wire-strip line contact; zero without force.
    E* combines both bodies: 1/E* = (1 - nu_w^2)/E_w + (1 - nu_s^2)/E_s."""
    E_star = 1.0 / ((1 - h.wire_poisson**2) / h.wire_modulus + (1 - h.strip_poisson**2) / h.strip_modulus)
    F = np.clip(np.asarray(force, float), 0.0, None)
    a = np.sqrt(4 * F * h.wire_radius / (np.pi * E_star * h.contact_length))
    p0 = np.divide(2 * F, np.pi * a * h.contact_length, out=np.zeros_like(F), where=a > 0)
    return a, p0


def simulate(p: RigidParams, hz: HertzParams, pantos: list[PantographParams], contact: ContactParams,
             run: RunParams, m: ModalParams = ModalParams(cutoff_hz=200.0),
             cache_dir: str | None = None):
    """Same ``Result`` as the other solvers; each pantograph's stats add the Hertz contact
    half-width and peak pressure at the mean and at the maximum of the filtered force."""
    t0 = time.perf_counter()
    prep = prepare(p, m, run.element_length, run.time_step, run.newmark_beta, run.newmark_gamma, cache_dir)
    setup = time.perf_counter() - t0
    res = modal.run_prepared(prep, pantos, contact, run)
    res.wall_s += setup
    return add_hertz(res, hz)


def add_hertz(res, hz: HertzParams):
    """Add to each pantograph's stats the Hertz half-width [mm] and peak pressure [MPa] at the
    mean and at the maximum of the filtered contact force."""
    for st in res.stats:
        a, p0 = hertz(np.array([st["mean"], st["max"]]), hz)
        st.update(hertz_half_width_mean_mm=1e3 * a[0], hertz_half_width_max_mm=1e3 * a[1],
                  hertz_p0_mean_mpa=1e-6 * p0[0], hertz_p0_max_mpa=1e-6 * p0[1])
    return res

"""Implicit Newmark time integration of catenary + pantographs (numba, serial, cached).

The catenary is linear about its static state; its Newmark effective stiffness
K_eff = K + a0 M + a1 C is factorised once (banded LDL^T). Each step:

1. predictor u* = K_eff^{-1} r (no nonlinear forces) for the catenary, z* for each pantograph,
   with one band product (``_history``);
2. the nonlinear forces -- contact force at each pantograph, correction of every slack
   dropper -- are the unknowns of a small system built from the local compliance
   G = b^T K_eff^{-1} b, read from the band of K_eff^{-1} (which decays exponentially, so
   the band holds it to round-off); the active set (which contacts are closed, which
   droppers are slack) is iterated until it no longer changes, and Hunt-Crossley contact
   is resolved by Newton iterations inside the same loop (``active_set.settle``);
3. u = u* + sum_j lambda_j K_eff^{-1} b_j, a local update.

The result is the exact implicit Newmark step of the nonlinear system (to round-off).
"""
from __future__ import annotations

from typing import NamedTuple

import numba as nb
import numpy as np

from ..step.active_set import Blocks, Contacts, Droppers, Scratch, contact_force, settle
from .banded import Diagonals, dia_matvec, dia_matvec_add
from .twisted import Twisted, twisted_solve
from ..step.contact import contact_advance, contact_element, static_penetration
from ..step.pantograph import PantographState, contact_point, pantograph_correct, pantograph_predict
from ..step.timestep import newmark_constants


class Catenary(NamedTuple):
    """The catenary's assembled Newmark parts: M by diagonals (``Mb``, which of its
    off-diagonals the product takes ``Mk``; K enters through K_eff only, ``history_coefficients``), the discrete dampers C_d by diagonals (``Cb``; (0, n):
    none), the two-chain factor of K_eff (``Kf``, ``twisted.twisted_factor``), the band of
    K_eff^-1 by rows ``Z`` and by columns ``Zr``, and the Rayleigh coefficients ``alpha``,
    ``beta_r`` (C = alpha M + beta_r K + C_d)."""

    Mb: np.ndarray
    Mk: Diagonals
    Cb: np.ndarray
    Kf: Twisted
    Z: np.ndarray
    Zr: np.ndarray
    alpha: float
    beta_r: float


class ContactWire(NamedTuple):
    """The contact wire's nodes: abscissae ``x``, the DOFs of each node's displacement and
    rotation ``rows`` (n, 2; -1: fixed), and their static values ``w0``, ``t0``
    (``contact.contact_element``)."""

    x: np.ndarray
    rows: np.ndarray
    w0: np.ndarray
    t0: np.ndarray


class DropperTable(NamedTuple):
    """The droppers: contact-wire DOF ``cw`` and top DOF ``top`` (-1: a fixed point) of each,
    stiffness ``k``, damping ``c``, static force ``T0`` and compression/tension stiffness
    ``ratio``."""

    cw: np.ndarray
    top: np.ndarray
    k: np.ndarray
    c: np.ndarray
    T0: np.ndarray
    ratio: np.ndarray


@nb.njit(cache=True, inline="always")
def _z(Z, W, i, j):
    if i > j:
        i, j = j, i
    k = j - i
    if k > W:
        return 0.0
    return Z[i, k]


@nb.njit(cache=True, inline="always")
def _compliance(Z, W, dof_a, w_a, n_a, dof_b, w_b, n_b):
    """b_a^T K_eff^-1 b_b of two elements (their DOFs and weights), summed over a's DOFs
    outside and b's inside: the order decides the last bit, and the FE steps keep the order
    they always had (the upper triangle of the system row-first, a check element-first)."""
    g = 0.0
    for a in range(n_a):
        for b in range(n_b):
            g += w_a[a] * w_b[b] * _z(Z, W, dof_a[a], dof_b[b])
    return g


@nb.njit(cache=True)
def history_coefficients(alpha, beta_r, a0, a1):
    """(c_h, c_g, c_d) of the predictor with one band product. Its right-hand side is
    M x1 + C x2 with x1 = a0 u + a2 v + a3 a, x2 = a1 u + a4 v + a5 a and C = alpha M + beta_r K
    + C_d. K_eff = c_K K + c_M M + a1 C_d (c_K = 1 + a1 beta_r, c_M = a0 + a1 alpha), so
    beta_r K = (beta_r / c_K)(K_eff - c_M M - a1 C_d) and

        u* = K_eff^-1 (M h + c_d C_d x2) + g,  h = x1 + c_h x2,  g = c_g x2,

    c_h = alpha - beta_r c_M / c_K, c_g = beta_r / c_K, c_d = 1 / c_K: the same u* as
    K_eff^-1 (M x1 + C x2) in exact arithmetic, without the product K x2."""
    c_k = 1.0 + a1 * beta_r
    return alpha - beta_r * (a0 + a1 * alpha) / c_k, beta_r / c_k, 1.0 / c_k


@nb.njit(cache=True, inline="always")
def _history(k, u, v, acc, hc, a0, a1, a2, a3, a4, a5, h, g):
    """Entry k of the predictor's history vectors h = x1 + c_h x2, g = c_g x2
    (``history_coefficients`` ``hc``)."""
    x1 = a0 * u[k] + a2 * v[k] + a3 * acc[k]
    x2 = a1 * u[k] + a4 * v[k] + a5 * acc[k]
    h[k] = x1 + hc[0] * x2
    g[k] = hc[1] * x2


@nb.njit(cache=True)
def _dropper_elements(Z, W, dr):
    """Each dropper as (DOFs, weights, count), its extension e_top - e_cw, and the dropper-
    dropper compliances for ``settle``: G symmetric from the upper triangle, H[l, j] = G(l, j)
    element-first."""
    nd = dr.cw.size
    j_dof = np.zeros((nd, 2), np.int64)
    j_w = np.zeros((nd, 2))
    j_n = np.ones(nd, np.int64)
    for j in range(nd):
        j_dof[j, 0] = dr.cw[j]
        j_w[j, 0] = -1.0
        if dr.top[j] >= 0:
            j_dof[j, 1] = dr.top[j]
            j_w[j, 1] = 1.0
            j_n[j] = 2
    Gdd = np.zeros((nd, nd))
    Hdd = np.zeros((nd, nd))
    for l in range(nd):
        for j in range(nd):
            Hdd[l, j] = _compliance(Z, W, j_dof[l], j_w[l], j_n[l], j_dof[j], j_w[j], j_n[j])
    for j in range(nd):
        for l in range(j, nd):
            Gdd[j, l] = Hdd[j, l]
            Gdd[l, j] = Hdd[j, l]
    return j_dof, j_w, j_n, Gdd, Hdd


@nb.njit(cache=True, inline="always")
def _predict(cat, dr, state, ds, us, r1, x2, nc, hc):
    """Catenary predictor u* = K_eff^-1 (M h + c_d C_d x2) + g into ``us``
    (``history_coefficients`` ``hc``); the droppers as Kelvin-Voigt elements
    (k, c): with the Newmark velocity, the force T0 + k e + c e' at the end of the step is
    keff_j e + off_j in the extension e (into ``ds``), with u* at their ends."""
    a0, a1, a2, a3, a4, a5 = nc
    u, v, acc, h, g = state
    n = u.size
    dia_matvec(cat.Mb, cat.Mk, h, r1)
    if cat.Cb.shape[0] > 0:   # + c_d C_d x2, x2 = a1 u + a4 v + a5 a of the state at the start of the step
        c_d = hc[2]
        for k in range(n):
            x2[k] = c_d * (a1 * u[k] + a4 * v[k] + a5 * acc[k])
        dia_matvec_add(cat.Cb, x2, r1)
    twisted_solve(cat.Kf, r1, us)
    for k in range(n):
        us[k] += g[k]
    d_cw, d_top, d_k, d_c, d_T0 = dr.cw, dr.top, dr.k, dr.c, dr.T0
    keff, off, ucw, utop = ds.keff, ds.off, ds.ucw, ds.utop
    for j in range(d_cw.size):
        e0 = -u[d_cw[j]]
        v0 = -v[d_cw[j]]
        acc0 = -acc[d_cw[j]]
        if d_top[j] >= 0:
            e0 += u[d_top[j]]
            v0 += v[d_top[j]]
            acc0 += acc[d_top[j]]
        keff[j] = d_k[j] + a1 * d_c[j]
        off[j] = d_T0[j] - d_c[j] * (a1 * e0 + a4 * v0 + a5 * acc0)
        ucw[j] = us[d_cw[j]]
        utop[j] = us[d_top[j]] if d_top[j] >= 0 else 0.0


@nb.njit(cache=True, inline="always")
def _geometry(step, dt, wire, line, pa, ps, geo, cs, us, delta0, rp, nc):
    """Pantograph predictors and this step's contact geometry: each contact's element, its
    DOFs and weights (fixed DOFs left out) and its predicted penetration ``cs.gstar``."""
    elem, cdof, cw_, z0, c_dof, c_w, c_n = geo
    on, gstar = cs.on, cs.gstar
    t = step * dt
    for i in range(on.size):
        pantograph_predict(0, i, pa, ps, step, rp, nc)
        on[i] = contact_element(i, t, line, wire.x, wire.rows, wire.w0, wire.t0, elem, cw_, cdof, z0)
        if not on[i]:
            continue
        q = 0.0
        c_n[i] = 0
        for a in range(4):
            if cdof[i, a] >= 0:
                q += cw_[i, a] * us[cdof[i, a]]
                c_dof[i, c_n[i]] = cdof[i, a]
                c_w[i, c_n[i]] = cw_[i, a]
                c_n[i] += 1
        gstar[i] = delta0[i] + contact_point(pa.n_stage[0, i], pa.contact[0, i], ps.zs[0, i]) - z0[i] - q
        if line.irr.shape[1] > 0:
            gstar[i] -= line.irr[i, step]
@nb.njit(cache=True, inline="always")
def _contact_blocks(Z, W, n, on, geo, jel, G, H):
    """This step's contact rows of the compliance blocks: contact-contact (G.cc symmetric from
    H.cc) and contact-dropper in both summation orders (G.cd, H.cd)."""
    c_dof, c_w, c_n = geo[4], geo[5], geo[6]
    j_dof, j_w, j_n = jel
    Gcc, Gcd, Hcc, Hcd = G.cc, G.cd, H.cc, H.cd
    P = on.size
    nd = j_n.size
    for i in range(P):
        if not on[i]:
            continue
        for k2 in range(P):
            if on[k2]:
                Hcc[i, k2] = _compliance(Z, W, c_dof[k2], c_w[k2], c_n[k2], c_dof[i], c_w[i], c_n[i])
        lo = n                   # droppers with no DOF within the band of the contact's
        hi = -1                  # see none of it: their compliances are exactly 0.0
        for a in range(c_n[i]):
            lo = min(lo, c_dof[i, a] - W)
            hi = max(hi, c_dof[i, a] + W)
        for j in range(nd):
            near = False
            for a in range(j_n[j]):
                near = near or lo <= j_dof[j, a] <= hi
            if near:
                Gcd[i, j] = _compliance(Z, W, c_dof[i], c_w[i], c_n[i], j_dof[j], j_w[j], j_n[j])
                Hcd[i, j] = _compliance(Z, W, j_dof[j], j_w[j], j_n[j], c_dof[i], c_w[i], c_n[i])
            else:
                Gcd[i, j] = 0.0
                Hcd[i, j] = 0.0
    for i in range(P):
        for k2 in range(i, P):
            if on[i] and on[k2]:
                Gcc[i, k2] = Hcc[k2, i]
                Gcc[k2, i] = Hcc[k2, i]


@nb.njit(cache=True, inline="always")
def _update_band(cat, us, sc, m, geo, jel):
    """u = u* + sum_j lambda_j K_eff^-1 b_j, in place on the predictor u* (not read again)."""
    Z, Zr = cat.Z, cat.Zr
    W = Z.shape[1] - 1
    c_dof, c_w, c_n = geo[4], geo[5], geo[6]
    j_dof, j_w, j_n = jel
    kind, eid, lam = sc.kind, sc.eid, sc.lam
    n = us.size
    for r in range(m):
        lr = lam[r]
        if lr == 0.0:
            continue
        el = eid[r]
        nel = c_n[el] if kind[r] == 0 else j_n[el]
        for a in range(nel):
            col = c_dof[el, a] if kind[r] == 0 else j_dof[el, a]
            wgt = (c_w[el, a] if kind[r] == 0 else j_w[el, a]) * lr
            lo = max(0, col - W)
            hi = min(n - 1, col + W)
            zr = Zr[col]                      # Z[col - d, d]: the column above col, contiguous
            for d in range(1, col - lo + 1):
                us[col - d] += wgt * zr[d]
            for k in range(col, hi + 1):
                us[k] += wgt * Z[col, k - col]


@nb.njit(cache=True, inline="always")
def _advance(state, us, nc, hc, dt, gamma):
    """End of the step u = u*, with the Newmark velocity and acceleration, and the next step's
    history vectors in the same pass."""
    a0, a1, a2, a3, a4, a5 = nc
    u, v, acc, h, g = state
    for k in range(u.size):
        anew = a0 * (us[k] - u[k]) - a2 * v[k] - a3 * acc[k]
        v[k] += dt * ((1.0 - gamma) * acc[k] + gamma * anew)
        acc[k] = anew
        u[k] = us[k]
        _history(k, u, v, acc, hc, a0, a1, a2, a3, a4, a5, h, g)


@nb.njit(cache=True, inline="always")
def _record(step, st, pa, ps, cs, geo, u, sc, m, out, delta0, law, nc):
    """Each pantograph's end of step under its contact force (the lift force where it is not
    on the line: held at rest), and the contact force and height of those on the line."""
    force, height, pan = out[0], out[1], out[2]
    cdof, cw_, z0 = geo[1], geo[2], geo[3]
    kind, eid, lam = sc.kind, sc.eid, sc.lam
    for i in range(cs.on.size):
        # not yet on (or past) the line: held at rest under its lift force
        fc = contact_force(i, kind, eid, lam, m) if cs.on[i] else pa.F_lift[0, i]
        pantograph_correct(pa.n_stage[0, i], fc, pa.Kc[0, i], ps.z[0, i], ps.zd[0, i], ps.zdd[0, i], ps.zs[0, i],
                           pan[i], step, nc, st.dt, st.gamma)
        if cs.on[i]:
            force[i, step] = fc
            hgt = z0[i]
            for a in range(4):
                if cdof[i, a] >= 0:
                    hgt += cw_[i, a] * u[cdof[i, a]]
            height[i, step] = hgt
            contact_advance(i, cs.gap[i], cs.delta_prev, cs.v_imp, cs.dlin, delta0, st.dt, law.v_min)


@nb.njit(cache=True)
def integrate(cat, wire, dr, sup_dof, pa, line, law, st):
    """Returns force, height, pan, sup, slack_steps, max_iter_used and unconverged (steps
    that reached ``st.max_iter`` iterations with the active set or the Newton point still
    moving: accepted as they stand, not the exact implicit step).

    ``cat`` the catenary (``Catenary``), ``wire`` its contact wire (``ContactWire``), ``dr``
    its droppers (``DropperTable``), ``sup_dof`` the DOFs whose uplift is recorded; the
    pantographs as linear forms (``pantograph.PantographArrays``, one variant), ``line`` where
    they run (``timestep.Line``: ``irr`` raises the wire, less penetration), ``law`` the
    contact law (``contact.ContactLaw``), ``st`` the stepping (``timestep.Stepping``).

    ``cat.Cb``: the discrete dampers' matrix C_d by diagonals (seed 000's simplified stitch),
    the non-Rayleigh part of C (K_eff holds a1 C_d already); its predictor term c_d C_d x2 is
    added to the history's product (``history_coefficients``); a (0, n) array: none.

    ``cat.Z``: the band of K_eff^-1 by rows (``Z[i, k]`` = entry (i, i + k)); ``cat.Zr`` the
    same band by columns (``Zr[j, d]`` = entry (j - d, j)), so that the update of the DOFs
    before a force's DOF reads one contiguous row instead of one cache line per DOF. Each u*
    entry receives its terms in the order it always did (the order across entries is free),
    so the result is unchanged bit for bit."""
    Z = cat.Z
    n = cat.Mb.shape[1]
    W = Z.shape[1] - 1
    P = pa.Mp.shape[1]
    S = pa.Mp.shape[2]
    nd = dr.cw.size
    dt, nsteps = st.dt, st.nsteps
    nc = newmark_constants(dt, st.beta, st.gamma)
    a0, a1, a2, a3, a4, a5 = nc

    state = (np.zeros(n), np.zeros(n), np.zeros(n), np.zeros(n), np.zeros(n))   # u, v, a, h, g
    hc = history_coefficients(cat.alpha, cat.beta_r, a0, a1)
    us = np.zeros(n)
    r1 = np.zeros(n)
    x2 = np.zeros(n if cat.Cb.shape[0] > 0 else 0)
    ps = PantographState(np.zeros((1, P, S)), np.zeros((1, P, S)), np.zeros((1, P, S)), np.zeros((1, P, S)))
    rp = np.zeros(S)
    force = np.zeros((P, nsteps + 1))
    height = np.zeros((P, nsteps + 1))
    pan = np.zeros((P, S, nsteps + 1))
    sup = np.zeros((sup_dof.size, nsteps + 1))
    out = (force, height, pan)
    slack_steps = 0
    max_iter_used = 0
    unconverged = 0

    # static penetration so that the contact force equals the lift force at rest
    delta0 = np.zeros(P)
    for i in range(P):
        delta0[i] = static_penetration(law.law, law.kc, law.expo, pa.F_lift[0, i])
        force[i, 0] = pa.F_lift[0, i] if line.x_start[i] >= 0.0 else 0.0
    # Newton linearisation point of each contact: dlin
    cs = Contacts(np.zeros(P, np.bool_), np.ones(P, np.bool_), np.zeros(P), pa.head[0], delta0.copy(),
                  delta0.copy(), np.full(P, law.v_min), np.zeros(P))
    # every predicted dropper force is exact here: no lower bound, no product to evaluate on demand
    d_off = np.zeros(nd)
    ds = Droppers(np.zeros(nd, np.bool_), dr.ratio, np.zeros(nd), d_off, np.zeros(nd), np.zeros(nd),
                  np.ones(nd, np.bool_), d_off, np.zeros((nd, 0)), np.zeros(0), dr.T0, dr.k)
    maxm = P + nd
    sc = Scratch(np.zeros(maxm, np.int64), np.zeros(maxm, np.int64), np.zeros((maxm, maxm)), np.zeros(maxm),
                 np.zeros(maxm), np.zeros(nd), np.zeros(2))
    # each contact as (DOFs, weights, count): this step's contact-wire element, fixed DOFs left out
    geo = (np.zeros(P, np.int64), np.zeros((P, 4), np.int64), np.zeros((P, 4)), np.zeros(P),
           np.zeros((P, 4), np.int64), np.zeros((P, 4)), np.zeros(P, np.int64))
    jel = _dropper_elements(Z, W, dr)
    Gcd = np.zeros((P, nd))     # contact row, dropper column; also the dropper's row
    G = Blocks(np.zeros((P, P)), Gcd, Gcd, jel[3])
    H = Blocks(np.zeros((P, P)), np.zeros((P, nd)), Gcd, jel[4])   # H.cd: contact i under dropper j, G(j, i)
    jel = (jel[0], jel[1], jel[2])

    # the predictor's history vectors h (under M) and g (added to the solve) of the state at
    # the start of the step; each step's update computes the next step's in the same pass
    u, v, acc, h, g = state
    for k in range(n):
        _history(k, u, v, acc, hc, a0, a1, a2, a3, a4, a5, h, g)
    for step in range(1, nsteps + 1):
        _predict(cat, dr, state, ds, us, r1, x2, nc, hc)
        _geometry(step, dt, wire, line, pa, ps, geo, cs, us, delta0, rp, nc)
        _contact_blocks(Z, W, n, cs.on, geo, jel, G, H)
        m, it, unconv, _ = settle(cs, law, dt, ds, G, H, sc, st.max_iter)
        if unconv:
            unconverged += 1
        if it > max_iter_used:
            max_iter_used = it
        _update_band(cat, us, sc, m, geo, jel)
        _advance(state, us, nc, hc, dt, st.gamma)
        nslack = 0
        for j in range(nd):
            if ds.slack[j]:
                nslack += 1
        if nslack > 0:
            slack_steps += 1
        _record(step, st, pa, ps, cs, geo, u, sc, m, out, delta0, law, nc)
        for s in range(sup_dof.size):
            sup[s, step] = u[sup_dof[s]]
    return force, height, pan, sup, slack_steps, max_iter_used, unconverged

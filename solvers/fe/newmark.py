"""Implicit Newmark time integration of catenary + pantographs (numba, serial, cached).

The catenary is linear about its static state; its Newmark effective stiffness
K_eff = K + a0 M + a1 C is factorised once (banded LDL^T). Each step:

1. predictor u* = K_eff^{-1} r (no nonlinear forces) for the catenary, z* for each pantograph;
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

import numba as nb
import numpy as np

from ..step.active_set import MAX_ITERATIONS, settle
from .banded import dia_matvec2, dia_matvec_add, ldl_solve
from ..step.contact import contact_advance, locate, static_penetration
from ..step.pantograph import contact_point, pantograph_correct, pantograph_predict
from ..step.timestep import newmark_constants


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


@nb.njit(cache=True, inline="always")
def _history(k, u, v, acc, alpha, beta_r, a0, a1, a2, a3, a4, a5, t1, t2):
    """Entry k of the predictor's history vectors: t1 = x1 + alpha x2, t2 = beta_r x2 with
    x1 = a0 u + a2 v + a3 a, x2 = a1 u + a4 v + a5 a (Rayleigh C = alpha M + beta_r K)."""
    x1 = a0 * u[k] + a2 * v[k] + a3 * acc[k]
    x2 = a1 * u[k] + a4 * v[k] + a5 * acc[k]
    t1[k] = x1 + alpha * x2
    t2[k] = beta_r * x2


@nb.njit(cache=True)
def integrate(Mb, Kb, Cb, Lf, df, Z, Zr, alpha, beta_r,
              cw_x, cw_w, cw_t, cw_w0, cw_t0,
              d_cw, d_top, d_k, d_c, d_T0, d_ratio,
              sup_dof,
              Mp, Cp, Kinv_p, F_lift, x_start, n_stage,
              cvec, Kc, head, kb, cb, zb, zbd, irr,
              law, kc, expo, restitution, v_min,
              dt, nsteps, speed, nb_beta, nb_gamma, x_end, max_iter=MAX_ITERATIONS):
    """Returns force, height, pan, sup, slack_steps, max_iter_used and unconverged (steps
    that reached ``max_iter`` iterations with the active set or the Newton point still
    moving: accepted as they stand, not the exact implicit step).

    Pantographs as linear forms (``pantograph.NewmarkArrays``): contact vector ``cvec``,
    ``Kc`` = K_eff^-1 c, ``head`` = c . K_eff^-1 c; base motion ``zb``, ``zbd`` (P, nsteps + 1)
    through ``kb``, ``cb``; ``irr`` (P, nsteps + 1) the contact wire's height offset at each
    step's contact point (raises the wire: less penetration). (P, 0) arrays: none.

    ``Cb``: the discrete dampers' matrix C_d by diagonals (seed 000's simplified stitch), the
    non-Rayleigh part of C = alpha M + beta_r K + C_d (K_eff holds a1 C_d already); its
    predictor term C_d x2 is added to the history's product; a (0, n) array: none, and the
    step is the Rayleigh-only one unchanged.

    ``Z``: the band of K_eff^-1 by rows (``Z[i, k]`` = entry (i, i + k)); ``Zr`` the same band
    by columns (``Zr[j, d]`` = entry (j - d, j)), so that the update of the DOFs before a
    force's DOF reads one contiguous row instead of one cache line per DOF. Each u* entry
    receives its terms in the order it always did (the order across entries is free), so the
    result is unchanged bit for bit."""
    n = Mb.shape[1]
    W = Z.shape[1] - 1
    P = Mp.shape[0]
    S = Mp.shape[1]
    nd = d_cw.size
    a0, a1, a2, a3, a4, a5 = newmark_constants(dt, nb_beta, nb_gamma)

    u = np.zeros(n)
    v = np.zeros(n)
    acc = np.zeros(n)
    us = np.zeros(n)
    t1 = np.zeros(n)
    t2 = np.zeros(n)
    r1 = np.zeros(n)
    has_cd = Cb.shape[0] > 0
    x2 = np.zeros(n if has_cd else 0)
    z = np.zeros((P, S))
    zd = np.zeros((P, S))
    zdd = np.zeros((P, S))
    zs = np.zeros((P, S))
    rp = np.zeros(S)

    force = np.zeros((P, nsteps + 1))
    height = np.zeros((P, nsteps + 1))
    pan = np.zeros((P, S, nsteps + 1))
    sup = np.zeros((sup_dof.size, nsteps + 1))
    slack_steps = 0
    max_iter_used = 0
    unconverged = 0

    # static penetration so that the contact force equals the lift force at rest
    delta0 = np.zeros(P)
    for i in range(P):
        delta0[i] = static_penetration(law, kc, expo, F_lift[i])
        force[i, 0] = F_lift[i] if x_start[i] >= 0.0 else 0.0
    delta_prev = delta0.copy()
    v_imp = np.full(P, v_min)
    in_contact = np.ones(P, np.bool_)
    slack = np.zeros(nd, np.bool_)
    d_keff = np.zeros(nd)
    d_off = np.zeros(nd)
    elem = np.zeros(P, np.int64)

    maxm = P + nd
    kind = np.zeros(maxm, np.int64)
    eid = np.zeros(maxm, np.int64)
    A = np.zeros((maxm, maxm))
    rhs = np.zeros(maxm)
    lam = np.zeros(maxm)
    fsum = np.zeros(nd)
    gstar = np.zeros(P)
    z0 = np.zeros(P)
    on = np.zeros(P, np.bool_)
    cdof = np.zeros((P, 4), np.int64)
    cw_ = np.zeros((P, 4))
    damp = np.zeros(2)
    dlin = delta0.copy()        # Newton linearisation point of each contact
    ddel = np.zeros(P)
    # each element as (DOFs, weights, count): contacts (this step's contact-wire element,
    # fixed DOFs left out) and droppers (extension e_top - e_cw)
    c_dof = np.zeros((P, 4), np.int64)
    c_w = np.zeros((P, 4))
    c_n = np.zeros(P, np.int64)
    j_dof = np.zeros((nd, 2), np.int64)
    j_w = np.zeros((nd, 2))
    j_n = np.ones(nd, np.int64)
    for j in range(nd):
        j_dof[j, 0] = d_cw[j]
        j_w[j, 0] = -1.0
        if d_top[j] >= 0:
            j_dof[j, 1] = d_top[j]
            j_w[j, 1] = 1.0
            j_n[j] = 2
    # compliances for ``settle``: droppers with droppers (constant), G symmetric from the
    # upper triangle, H[l, j] = G(l, j) element-first; contacts per step below
    Gdd = np.zeros((nd, nd))
    Hdd = np.zeros((nd, nd))
    for l in range(nd):
        for j in range(nd):
            Hdd[l, j] = _compliance(Z, W, j_dof[l], j_w[l], j_n[l], j_dof[j], j_w[j], j_n[j])
    for j in range(nd):
        for l in range(j, nd):
            Gdd[j, l] = Hdd[j, l]
            Gdd[l, j] = Hdd[j, l]
    Gcc = np.zeros((P, P))
    Hcc = np.zeros((P, P))
    Gcd = np.zeros((P, nd))     # contact row, dropper column; also the dropper's row
    Hcd = np.zeros((P, nd))     # contact i's penetration under dropper j: G(j, i)
    u_top = np.zeros(nd)
    u_cw = np.zeros(nd)
    exact = np.ones(nd, np.bool_)
    no_U = np.zeros((nd, 0))
    no_g = np.zeros(0)

    # the predictor's history vectors t1 (M part) and t2 (K part) of the state at the start
    # of the step; each step's update computes the next step's in the same pass
    for k in range(n):
        _history(k, u, v, acc, alpha, beta_r, a0, a1, a2, a3, a4, a5, t1, t2)
    for step in range(1, nsteps + 1):
        t = step * dt
        # ---------------- catenary predictor
        dia_matvec2(Mb, t1, Kb, t2, r1)
        if has_cd:   # + C_d x2, x2 = a1 u + a4 v + a5 a of the state at the start of the step
            for k in range(n):
                x2[k] = a1 * u[k] + a4 * v[k] + a5 * acc[k]
            dia_matvec_add(Cb, x2, r1)
        ldl_solve(Lf, df, r1, us)
        # droppers as Kelvin-Voigt elements (k, c): with the Newmark velocity, the force
        # T0 + k e + c e' at the end of the step is keff_j e + off_j in the extension e
        for j in range(nd):
            e0 = -u[d_cw[j]]
            v0 = -v[d_cw[j]]
            acc0 = -acc[d_cw[j]]
            if d_top[j] >= 0:
                e0 += u[d_top[j]]
                v0 += v[d_top[j]]
                acc0 += acc[d_top[j]]
            d_keff[j] = d_k[j] + a1 * d_c[j]
            d_off[j] = d_T0[j] - d_c[j] * (a1 * e0 + a4 * v0 + a5 * acc0)
            u_cw[j] = us[d_cw[j]]
            u_top[j] = us[d_top[j]] if d_top[j] >= 0 else 0.0
        # ---------------- pantograph predictors and contact geometry
        for i in range(P):
            pantograph_predict(i, n_stage[i], Mp, Cp, Kinv_p, F_lift, cvec, kb, cb, zb, zbd, step,
                               z, zd, zdd, zs, rp, a0, a1, a2, a3, a4, a5)
            xp = x_start[i] + speed * t
            on[i] = xp >= 0.0 and xp <= x_end
            if not on[i]:
                continue
            e = locate(xp, cw_x, elem[i], cw_[i])
            elem[i] = e
            cdof[i, 0] = cw_w[e]
            cdof[i, 1] = cw_t[e]
            cdof[i, 2] = cw_w[e + 1]
            cdof[i, 3] = cw_t[e + 1]
            z0[i] = cw_[i, 0] * cw_w0[e] + cw_[i, 1] * cw_t0[e] + cw_[i, 2] * cw_w0[e + 1] + cw_[i, 3] * cw_t0[e + 1]
            q = 0.0
            c_n[i] = 0
            for a in range(4):
                if cdof[i, a] >= 0:
                    q += cw_[i, a] * us[cdof[i, a]]
                    c_dof[i, c_n[i]] = cdof[i, a]
                    c_w[i, c_n[i]] = cw_[i, a]
                    c_n[i] += 1
            gstar[i] = delta0[i] + contact_point(i, n_stage[i], cvec, zs) - z0[i] - q
            if irr.shape[1] > 0:
                gstar[i] -= irr[i, step]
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
        # ---------------- active-set / Newton loop (every predicted dropper force is exact
        # here: no lower bound, no product to evaluate on demand)
        m, it, unconv, _ = settle(
            on, in_contact, gstar, head, dlin, delta_prev, v_imp, ddel,
            law, kc, expo, restitution, dt,
            slack, d_ratio, d_keff, d_off, u_top, u_cw, exact, d_off, no_U, no_g, d_T0, d_k,
            Gcc, Gcd, Gcd, Gdd, Hcc, Hcd, Gcd, Hdd,
            kind, eid, A, rhs, lam, fsum, damp, max_iter)
        if unconv:
            unconverged += 1
        if it > max_iter_used:
            max_iter_used = it
        # ---------------- update (in place on the predictor u*, which is not read again)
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
        for k in range(n):
            anew = a0 * (us[k] - u[k]) - a2 * v[k] - a3 * acc[k]
            v[k] += dt * ((1.0 - nb_gamma) * acc[k] + nb_gamma * anew)
            acc[k] = anew
            u[k] = us[k]
            _history(k, u, v, acc, alpha, beta_r, a0, a1, a2, a3, a4, a5, t1, t2)
        nslack = 0
        for j in range(nd):
            if slack[j]:
                nslack += 1
        if nslack > 0:
            slack_steps += 1
        for i in range(P):
            ns = n_stage[i]
            fc = 0.0
            if on[i]:
                for r in range(m):
                    if kind[r] == 0 and eid[r] == i:
                        fc = lam[r]
            else:
                fc = F_lift[i]   # not yet on (or past) the line: held at rest
            pantograph_correct(i, ns, fc, zs, Kc, z, zd, zdd, pan, step, a0, a2, a3, dt, nb_gamma)
            if on[i]:
                force[i, step] = fc
                hgt = z0[i]
                for a in range(4):
                    if cdof[i, a] >= 0:
                        hgt += cw_[i, a] * u[cdof[i, a]]
                height[i, step] = hgt
                contact_advance(i, ddel[i], delta_prev, v_imp, dlin, delta0, dt, v_min)
        for s in range(sup_dof.size):
            sup[s, step] = u[sup_dof[s]]
    return force, height, pan, sup, slack_steps, max_iter_used, unconverged

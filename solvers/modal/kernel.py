"""Newmark time stepping in modal coordinates with quasi-static residual flexibility
(numba, serial, cached, GIL released).

Physical displacement: u = Phi q + R f, f the nonlinear forces of this step (contact at each
pantograph, correction of each slack dropper), R the residual flexibility of the truncated
modes (zero without static correction). The FE damping is classical Rayleigh on the whole
linear catenary, C = alpha M + beta K (each dropper a Kelvin-Voigt element k_j, c_j = beta k_j),
so in modal coordinates

    q'' + (D + Uc^T S Uc) q' + W^2 q = Phi^T f,    D = alpha + beta w^2 (diagonal),

where Uc^T S Uc is only the genuinely discrete dampers (seed 000's stitch simplification; none
on the plain catenary). The Newmark matrix K = Dh + a1 Uc^T S Uc (Dh diagonal) is inverted by
Woodbury on those few rows: Wd = (I + a1 S Hc)^-1 a1 S, Hc = Uc Dh^-1 Uc^T. Without dampers a
step is two passes over the m modal coordinates (update fused with the next predictor, and
the contact shape) plus one pass over the nd x m dropper block for the predicted dropper
forces (which the slack check needs for every dropper). ``integrate`` steps B pantograph
variants at once: that pass then serves all of them (``_screen``), and the contact geometry
of the step is computed once.

Slack droppers (as ``solvers.fe.newmark``): with the Newmark velocity the force of dropper j at
the end of the step is T0 + k e + c e' = keff e + off, keff = k + a1 c; modally
e = U_j q, e' = a1 e - U_j h (h = a1 q_n + a4 q'_n + a5 q''_n), so the predicted force is
F*_j = T0_j + k_j U_j ((1 + a1 beta) q* - beta h), one matrix-vector product for all droppers.
A slack dropper loses its spring and its damper: its correction lambda_j = (1 - r_j) F_j. The
residual flexibility is quasi-static (no damper acts on it), so in a dropper's force equation
the residual compliance enters with k_j / keff_j = 1 / (1 + a1 beta) (``Gf_*``), while the
displacements it causes are the plain ones (``G_*``).

The nonlinear forces are the unknowns of the same small system as the FE integrator: closed
contacts push, slack droppers carry nothing, solved by the same active-set loop
(``active_set.settle``, Newton for Hunt-Crossley), with the local compliance
G = b^T (Phi K^-1 Phi^T + R) b, one number per pair (the loop's G and H blocks are the same):

- contact i with itself: psi.Dh^-1 psi - h.Wd h + N^T R_e N (psi = Phi^T b_i at the moving point,
  h = Uc Dh^-1 psi);
- contact i with contact k: the same modal part (their residual coupling, pantographs tens of
  metres apart, is left out);
- contact i with dropper j: G_dc[j, rows of the element] . N;  dropper with dropper: G_dd.
"""
from __future__ import annotations

import numba as nb
import numpy as np

from ..step.active_set import MAX_ITERATIONS, entry, settle
from ..step.contact import contact_advance, locate, static_penetration
from ..step.pantograph import contact_point, pantograph_correct, pantograph_predict
from ..step.timestep import newmark_constants
from ..step.vectors import FAST, axpy, dot, dot3, matvec, matvec4

# rigorous bound of the single-precision product: inputs rounded (2u), products (u), any
# summation order of m terms (gamma_{m-1}); with |sum a_k x_k| <= |a| |x| and a factor 2 of
# margin for the double-precision arithmetic around it
U32 = 2.0 ** -24


@nb.njit(cache=True, fastmath=FAST)
def _shape(phi_cw, nrow_i, nw_i, ik, psi_i):
    """psi = sum_a N_a phi_cw[row_a] (rows -1: fixed DOF) in one pass, returning psi . Dh^-1 psi."""
    r0, r1, r2, r3 = max(nrow_i[0], 0), max(nrow_i[1], 0), max(nrow_i[2], 0), max(nrow_i[3], 0)
    w0 = nw_i[0] if nrow_i[0] >= 0 else 0.0
    w1 = nw_i[1] if nrow_i[1] >= 0 else 0.0
    w2 = nw_i[2] if nrow_i[2] >= 0 else 0.0
    w3 = nw_i[3] if nrow_i[3] >= 0 else 0.0
    g = 0.0
    for k in range(psi_i.size):
        p = w0 * phi_cw[r0, k] + w1 * phi_cw[r1, k] + w2 * phi_cw[r2, k] + w3 * phi_cw[r3, k]
        psi_i[k] = p
        g += p * p * ik[k]
    return g


@nb.njit(cache=True)
def _cw_combine(A, nrow_i, nw_i, out):
    """out = sum_a N_a A[:, row_a] (a column combination of a (r, ncw) block)."""
    for k in range(A.shape[0]):
        s = 0.0
        for a in range(4):
            if nrow_i[a] >= 0:
                s += nw_i[a] * A[k, nrow_i[a]]
        out[k] = s


@nb.njit(cache=True, fastmath=FAST)
def _screen(U, G, F):
    """F[b, j] = G[b] . U[j] in single precision for every variant b and dropper j.

    Blocks of 4 variants x 4 droppers keep 16 sums in registers, so each row loaded from
    memory feeds four products (the product is then compute-bound, not bandwidth-bound);
    left-over variants go one at a time through ``matvec4`` in single precision."""
    nd, m = U.shape
    B = G.shape[0]
    B4 = B - B % 4
    nd4 = nd - nd % 4
    for b in range(0, B4, 4):
        for j in range(0, nd4, 4):
            s00 = np.float32(0.0)
            s01 = np.float32(0.0)
            s02 = np.float32(0.0)
            s03 = np.float32(0.0)
            s10 = np.float32(0.0)
            s11 = np.float32(0.0)
            s12 = np.float32(0.0)
            s13 = np.float32(0.0)
            s20 = np.float32(0.0)
            s21 = np.float32(0.0)
            s22 = np.float32(0.0)
            s23 = np.float32(0.0)
            s30 = np.float32(0.0)
            s31 = np.float32(0.0)
            s32 = np.float32(0.0)
            s33 = np.float32(0.0)
            for k in range(m):
                g0 = G[b, k]
                g1 = G[b + 1, k]
                g2 = G[b + 2, k]
                g3 = G[b + 3, k]
                u0 = U[j, k]
                u1 = U[j + 1, k]
                u2 = U[j + 2, k]
                u3 = U[j + 3, k]
                s00 += g0 * u0
                s01 += g0 * u1
                s02 += g0 * u2
                s03 += g0 * u3
                s10 += g1 * u0
                s11 += g1 * u1
                s12 += g1 * u2
                s13 += g1 * u3
                s20 += g2 * u0
                s21 += g2 * u1
                s22 += g2 * u2
                s23 += g2 * u3
                s30 += g3 * u0
                s31 += g3 * u1
                s32 += g3 * u2
                s33 += g3 * u3
            F[b, j], F[b, j + 1], F[b, j + 2], F[b, j + 3] = s00, s01, s02, s03
            F[b + 1, j], F[b + 1, j + 1], F[b + 1, j + 2], F[b + 1, j + 3] = s10, s11, s12, s13
            F[b + 2, j], F[b + 2, j + 1], F[b + 2, j + 2], F[b + 2, j + 3] = s20, s21, s22, s23
            F[b + 3, j], F[b + 3, j + 1], F[b + 3, j + 2], F[b + 3, j + 3] = s30, s31, s32, s33
        for j in range(nd4, nd):
            for bb in range(b, b + 4):
                s = np.float32(0.0)
                for k in range(m):
                    s += G[bb, k] * U[j, k]
                F[bb, j] = s
    for b in range(B4, B):
        matvec4(U, G[b], F[b], np.float32(0.0))


@nb.njit(cache=True, fastmath=FAST)
def _dropper_vector(pr, hv, kfac, beta_d, gv, gv32):
    """gv = (1 + a1 beta) q* - beta h (dropper force per unit k, and its float32 copy); |gv|."""
    gn2 = 0.0
    for k in range(pr.size):
        gk = kfac * pr[k] - beta_d * hv[k]
        gv[k] = gk
        gv32[k] = gk
        gn2 += gk * gk
    return np.sqrt(gn2)


@nb.njit(cache=True, fastmath=FAST)
def _advance(q, qd, qdd, pr, hv, gv, gv32, fv, ik, c_q, c_v, c_a, a0, a1, a2, a3, a4, a5, dt, gamma,
             kfac, beta_d):
    """End of the step, q = q* + Dh^-1 F, and in the same pass the next step's diagonal
    predictor q* and history h, with its dropper vector gv; returns |gv|."""
    gn2 = 0.0
    for k in range(q.size):
        qn = pr[k] + ik[k] * fv[k]
        anew = a0 * (qn - q[k]) - a2 * qd[k] - a3 * qdd[k]
        vn = qd[k] + dt * ((1.0 - gamma) * qdd[k] + gamma * anew)
        q[k] = qn
        qd[k] = vn
        qdd[k] = anew
        h = a1 * qn + a4 * vn + a5 * anew
        hv[k] = h
        p = c_q[k] * qn + c_v[k] * vn + c_a[k] * anew
        pr[k] = p
        gk = kfac * p - beta_d * h
        gv[k] = gk
        gv32[k] = gk
        gn2 += gk * gk
    return np.sqrt(gn2)


@nb.njit(cache=True, nogil=True)
def integrate(w2, delta, Ud, Ud32, ud_norm, d_T0, d_k, d_ratio, beta_d,
              Uc, damp_s, Wd, Hc, HUc, WHUc, HUd,
              phi_cw, cw_x, cw_rows, cw_w0, cw_t0, R_e, G_cd, Gf_cd, Gf_dd,
              phi_s, R_sc, R_sd,
              Mp, Cp, Kinv_p, F_lift, x_start, n_stage,
              cvec, Kc, head, kb, cb, zb, zbd, irr,
              law, kc, expo, restitution, v_min,
              dt, nsteps, speed, nb_beta, nb_gamma, x_end, max_iter=MAX_ITERATIONS):
    """B variants -- pantograph sets Mp[b], Cp[b], Kinv_p[b], F_lift[b], n_stage[b] (each
    (P, ...)) on the same structure, speed, contact law and time step -- stepped together.
    The variants share the contact geometry of each step (same positions) and the dropper
    screen is one blocked product for all of them; everything else is each variant's own,
    so every variant's result is the one it gets alone (B = 1), to round-off of the product
    order inside the screen, whose decisions are exact anyway. Per variant, as
    ``newmark.integrate``: slack steps, the most iterations of a step, and the steps that
    reached ``max_iter`` unconverged. Each variant's pantographs as linear forms (``cvec``,
    ``Kc``, ``head``, ``kb``, ``cb`` (B, P, ...), base motion ``zb``, ``zbd`` (B, P, n)) and the
    contact wire's height offset ``irr`` (P, n) at each step's contact points, as
    ``newmark.integrate``."""
    nm = w2.size
    nr = Uc.shape[0]
    B = Mp.shape[0]
    P = Mp.shape[1]
    S = Mp.shape[2]
    nd = d_T0.size
    ns = phi_s.shape[0]
    a0, a1, a2, a3, a4, a5 = newmark_constants(dt, nb_beta, nb_gamma)
    ik = 1.0 / (w2 + a0 + a1 * delta)
    kfac = 1.0 + a1 * beta_d          # keff_j = kfac k_j
    eps_fac = 2.0 * (nm + 2) * U32 / (1.0 - (nm + 2) * U32)
    c_q = ik * (a0 + a1 * delta)      # diagonal predictor: q* = c_q q + c_v q' + c_a q''
    c_v = ik * (a2 + a4 * delta)
    c_a = ik * (a3 + a5 * delta)

    # ---- state of each variant
    q = np.zeros((B, nm))
    qd = np.zeros((B, nm))
    qdd = np.zeros((B, nm))
    pr = np.zeros((B, nm))         # predictor q* of the coming step (zero state: zero)
    hv = np.zeros((B, nm))         # Newmark history h = a1 q + a4 q' + a5 q''
    gv = np.zeros((B, nm))         # (1 + a1 beta) q* - beta h: dropper force per unit k
    gv32 = np.zeros((B, nm), np.float32)
    gnorm = np.zeros(B)
    fstar = np.zeros((B, nd))      # predicted dropper forces F*_j (exact where fex)
    flow = np.zeros((B, nd))       # lower bound of F*_j from the single-precision screen
    fex = np.zeros((B, nd), np.bool_)
    screen = Ud32.shape[0] == nd and nd > 0
    n_exact = np.zeros(B, np.int64)
    z = np.zeros((B, P, S))
    zd = np.zeros((B, P, S))
    zdd = np.zeros((B, P, S))
    zs = np.zeros((B, P, S))
    force = np.zeros((B, P, nsteps + 1))
    height = np.zeros((B, P, nsteps + 1))
    pan = np.zeros((B, P, S, nsteps + 1))
    sup = np.zeros((B, ns, nsteps + 1))
    slack_steps = np.zeros(B, np.int64)
    max_iter_used = np.zeros(B, np.int64)
    unconverged = np.zeros(B, np.int64)
    delta0 = np.zeros((B, P))
    for b in range(B):
        for i in range(P):
            delta0[b, i] = static_penetration(law, kc, expo, F_lift[b, i])
            force[b, i, 0] = F_lift[b, i] if x_start[i] >= 0.0 else 0.0
    delta_prev = delta0.copy()
    v_imp = np.full((B, P), v_min)
    in_contact = np.ones((B, P), np.bool_)
    slack = np.zeros((B, nd), np.bool_)
    dlin = delta0.copy()
    ddel = np.zeros((B, P))
    gstar = np.zeros((B, P))
    ystar = np.zeros((B, P))

    # ---- contact geometry of the step, shared by the variants
    elem = np.zeros(P, np.int64)
    z0 = np.zeros(P)
    on = np.zeros(P, np.bool_)
    nrow = np.zeros((P, 4), np.int64)
    nw = np.zeros((P, 4))
    psi = np.zeros((P, nm))
    hc = np.zeros((P, nr))
    whc = np.zeros((P, nr))
    gcc = np.zeros((P, P))         # contact-contact compliance
    gdc = np.zeros((P, nd))
    gdcf = np.zeros((P, nd))

    # ---- scratch, reused by one variant after the other
    fv = np.zeros(nm)              # modal force of this step's corrections
    y1 = np.zeros(nr)
    tt = np.zeros(nr)
    sst = np.zeros(nr)
    tmp = np.zeros(nr)
    acc = np.zeros(nr)
    coef = np.zeros(nr)
    rp = np.zeros(S)
    maxm = P + nd
    kind = np.zeros(maxm, np.int64)
    eid = np.zeros(maxm, np.int64)
    A = np.zeros((maxm, maxm))
    rhs = np.zeros(maxm)
    lam = np.zeros(maxm)
    fcol = np.zeros(nd)
    damp = np.zeros(2)
    keff_d = kfac * d_k            # effective stiffness of each dropper
    no_ext = np.zeros(nd)          # the predicted extension is inside F*_j

    for step in range(1, nsteps + 1):
        t = step * dt
        # ---------------- contact geometry (positions are the same for every variant)
        for i in range(P):
            xp = x_start[i] + speed * t
            on[i] = xp >= 0.0 and xp <= x_end
            if not on[i]:
                continue
            e = locate(xp, cw_x, elem[i], nw[i])
            elem[i] = e
            nrow[i, 0] = cw_rows[e, 0]
            nrow[i, 1] = cw_rows[e, 1]
            nrow[i, 2] = cw_rows[e + 1, 0]
            nrow[i, 3] = cw_rows[e + 1, 1]
            z0[i] = nw[i, 0] * cw_w0[e] + nw[i, 1] * cw_t0[e] + nw[i, 2] * cw_w0[e + 1] + nw[i, 3] * cw_t0[e + 1]
            g = _shape(phi_cw, nrow[i], nw[i], ik, psi[i])
            for j in range(nd):
                gdc[i, j] = 0.0
                gdcf[i, j] = 0.0
            for a in range(4):
                ra = nrow[i, a]
                if ra >= 0:
                    wa = nw[i, a]
                    for j in range(nd):
                        gdc[i, j] += wa * G_cd[ra, j]
                        gdcf[i, j] += wa * Gf_cd[ra, j]
            if nr > 0:
                _cw_combine(HUc, nrow[i], nw[i], hc[i])
                _cw_combine(WHUc, nrow[i], nw[i], whc[i])
                g -= dot(hc[i], whc[i])
            for a in range(4):
                for c in range(4):
                    g += nw[i, a] * nw[i, c] * R_e[e, a, c]
            gcc[i, i] = g
        for i in range(P):
            for k2 in range(i + 1, P):
                if on[i] and on[k2]:
                    gcc[i, k2] = dot3(psi[i], psi[k2], ik)
                    if nr > 0:
                        gcc[i, k2] -= dot(hc[i], whc[k2])
                    gcc[k2, i] = gcc[i, k2]
        # ---------------- modal predictor q* = K^-1 r: its diagonal part came with the last
        # update (``_advance``); the discrete dampers add their Woodbury part here
        if nr > 0:
            for b in range(B):
                prb, hvb = pr[b], hv[b]
                for j in range(nr):
                    y1[j] = dot(Uc[j], prb)
                    tmp[j] = damp_s[j] * dot(Uc[j], hvb)       # S Uc h
                matvec(Hc, tmp, tt)
                for j in range(nr):
                    tt[j] += y1[j]
                matvec(Wd, tt, sst)
                for j in range(nr):
                    sst[j] = tmp[j] - sst[j]      # q* = pr + Dh^-1 Uc^T sst
                    if sst[j] != 0.0:
                        for k in range(nm):
                            prb[k] += ik[k] * sst[j] * Uc[j, k]
                gnorm[b] = _dropper_vector(prb, hvb, kfac, beta_d, gv[b], gv32[b])
        # ---------------- predicted dropper forces of every variant
        if screen:
            # screen every dropper in single precision; a dropper whose force the bound
            # cannot place on one side of zero gets its exact F*_j (``settle``)
            _screen(Ud32, gv32, flow)
            for b in range(B):
                eps = eps_fac * gnorm[b]
                for j in range(nd):
                    flow[b, j] = (d_T0[j] + d_k[j] * flow[b, j]) - (d_k[j] * (eps * ud_norm[j] + 1e-30)
                                                                     + 1e-12 * abs(d_T0[j]))
                    fex[b, j] = False
        elif nd > 0:
            for b in range(B):
                matvec4(Ud, gv[b], fstar[b], 0.0)
                for j in range(nd):
                    fstar[b, j] = d_T0[j] + d_k[j] * fstar[b, j]
                    fex[b, j] = True
        for b in range(B):
            gvb, fsb, feb, slb = gv[b], fstar[b], fex[b], slack[b]
            for j in range(nd):
                if slb[j] and not feb[j]:
                    fsb[j] = d_T0[j] + d_k[j] * dot(Ud[j], gvb)
                    feb[j] = True
                    n_exact[b] += 1
            # ------------ pantograph predictors and the contact gaps
            for i in range(P):
                pantograph_predict(i, n_stage[b, i], Mp[b], Cp[b], Kinv_p[b], F_lift[b], cvec[b], kb[b], cb[b],
                                   zb[b], zbd[b], step, z[b], zd[b], zdd[b], zs[b], rp, a0, a1, a2, a3, a4, a5)
                if on[i]:
                    ystar[b, i] = dot(psi[i], pr[b])
                    gstar[b, i] = delta0[b, i] + contact_point(i, n_stage[b, i], cvec[b], zs[b]) - z0[i] - ystar[b, i]
                    if irr.shape[1] > 0:
                        gstar[b, i] -= irr[i, step]
            for j in range(nd):
                if d_ratio[j] >= 1.0:
                    slb[j] = False
            # ------------ active set / Newton
            m, it, unconv, n_ex = settle(
                on, in_contact[b], gstar[b], head[b], dlin[b], delta_prev[b], v_imp[b], ddel[b],
                law, kc, expo, restitution, dt,
                slb, d_ratio, keff_d, fsb, no_ext, no_ext, feb, flow[b], Ud, gvb, d_T0, d_k,
                gcc, gdc, gdcf, Gf_dd, gcc, gdc, gdcf, Gf_dd,
                kind, eid, A, rhs, lam, fcol, damp, max_iter)
            n_exact[b] += n_ex
            if unconv:
                unconverged[b] += 1
            if it > max_iter_used[b]:
                max_iter_used[b] = it
            # ------------ update: q = q* + Dh^-1 (F + Uc^T coef), F = sum lam Phi^T b
            for k in range(nm):
                fv[k] = 0.0
            for r in range(m):
                if kind[r] == 0:
                    axpy(lam[r], psi[eid[r]], fv)
                else:
                    axpy(lam[r], Ud[eid[r]], fv)
            if nr > 0:
                for j in range(nr):
                    acc[j] = 0.0                   # Uc Dh^-1 F
                for r in range(m):
                    if kind[r] == 0:
                        axpy(lam[r], hc[eid[r]], acc)
                    else:
                        for j in range(nr):
                            acc[j] += lam[r] * HUd[j, eid[r]]
                matvec(Wd, acc, coef)
                for j in range(nr):
                    if coef[j] != 0.0:
                        axpy(-coef[j], Uc[j], fv)
            qb = q[b]
            gnorm[b] = _advance(qb, qd[b], qdd[b], pr[b], hv[b], gv[b], gv32[b], fv, ik, c_q, c_v, c_a,
                                a0, a1, a2, a3, a4, a5, dt, nb_gamma, kfac, beta_d)
            for j in range(nd):
                if slb[j]:
                    slack_steps[b] += 1
                    break
            for i in range(P):
                fc = 0.0
                if on[i]:
                    for r in range(m):
                        if kind[r] == 0 and eid[r] == i:
                            fc = lam[r]
                else:
                    fc = F_lift[b, i]
                pantograph_correct(i, n_stage[b, i], fc, zs[b], Kc[b], z[b], zd[b], zdd[b], pan[b], step,
                                   a0, a2, a3, dt, nb_gamma)
                if on[i]:
                    force[b, i, step] = fc
                    hgt = z0[i] + ystar[b, i]
                    for r in range(m):
                        hgt += entry(0, i, kind[r], eid[r], gcc, gdc, gdcf, Gf_dd) * lam[r]
                    height[b, i, step] = hgt
                    contact_advance(i, ddel[b, i], delta_prev[b], v_imp[b], dlin[b], delta0[b], dt, v_min)
            if ns > 0:
                matvec4(phi_s, qb, sup[b, :, step], 0.0)
            for s_ in range(ns):   # support uplift: modes + residual of this step's forces
                u = 0.0
                for r in range(m):
                    if kind[r] == 0:
                        i = eid[r]
                        for a in range(4):
                            if nrow[i, a] >= 0:
                                u += lam[r] * nw[i, a] * R_sc[s_, nrow[i, a]]
                    else:
                        u += lam[r] * R_sd[s_, eid[r]]
                sup[b, s_, step] += u
    return force, height, pan, sup, slack_steps, max_iter_used, unconverged, n_exact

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

from typing import NamedTuple

import numba as nb
import numpy as np

from ..step.active_set import Blocks, Contacts, Droppers, Scratch, contact_force, entry, settle
from ..step.contact import contact_advance, contact_element, static_penetration
from ..step.pantograph import PantographState, contact_point, pantograph_correct, pantograph_predict
from ..step.timestep import newmark_constants
from ..step.vectors import FAST, axpy, dot, dot3, matvec, matvec4


class Modes(NamedTuple):
    """The modal structure: squared frequencies ``w2`` and modal damping ``delta`` (D diagonal),
    the discrete dampers' rows ``Uc`` (nr, m) with their dampings ``damp_s`` and the Woodbury
    blocks ``Wd``, ``Hc`` = Uc Dh^-1 Uc^T, ``HUc``, ``WHUc`` (nr, ncw) and ``HUd`` (nr, nd)
    (nr = 0: none)."""

    w2: np.ndarray
    delta: np.ndarray
    Uc: np.ndarray
    damp_s: np.ndarray
    Wd: np.ndarray
    Hc: np.ndarray
    HUc: np.ndarray
    WHUc: np.ndarray
    HUd: np.ndarray


class DropperModes(NamedTuple):
    """The droppers in modal coordinates: extension rows ``Ud`` (nd, m) and, for the screen,
    their copy divided by ``ud_scale`` in two parts (none: (0, .)): the first ``Ulo.shape[1]``
    modes in float32 ``Ulo``, the others in 16-bit integers ``Uhi``, with the norms
    ``ud_norm`` of the copy (times the scale) and of the remainders ``ud_err`` (nd, 2), over
    the first modes and over the others; static
    forces ``T0``, stiffnesses ``k``, compression/tension stiffness ``ratio`` and the Rayleigh
    ``beta``."""

    Ud: np.ndarray
    Ulo: np.ndarray
    Uhi: np.ndarray
    ud_scale: np.ndarray
    ud_norm: np.ndarray
    ud_err: np.ndarray
    T0: np.ndarray
    k: np.ndarray
    ratio: np.ndarray
    beta: float


class WireModes(NamedTuple):
    """The contact wire: mode shapes at its DOFs ``phi_cw`` (ncw, m), node abscissae ``x``,
    each node's (displacement, rotation) row of phi_cw ``rows`` (-1: fixed), static values
    ``w0``, ``t0``, the residual flexibility per element ``R_e`` and the residual compliances
    to the droppers ``G_cd``, ``Gf_cd`` (ncw, nd) and between droppers ``Gf_dd``."""

    phi_cw: np.ndarray
    x: np.ndarray
    rows: np.ndarray
    w0: np.ndarray
    t0: np.ndarray
    R_e: np.ndarray
    G_cd: np.ndarray
    Gf_cd: np.ndarray
    Gf_dd: np.ndarray


class SupportModes(NamedTuple):
    """The supports whose uplift is recorded: mode shapes ``phi_s`` (ns, m) and residual
    flexibility to the contact wire ``R_sc`` (ns, ncw) and to the droppers ``R_sd`` (ns, nd)."""

    phi_s: np.ndarray
    R_sc: np.ndarray
    R_sd: np.ndarray


class Geometry(NamedTuple):
    """This step's contact geometry, shared by the variants (P each): element ``elem``, static
    height ``z0``, ``on`` the line, rows ``nrow`` and Hermite weights ``nw`` (P, 4), shape
    ``psi`` (P, m), damper rows ``hc``, ``whc`` (P, nr) and the compliances ``gcc`` (P, P),
    ``gdc``, ``gdcf`` (P, nd)."""

    elem: np.ndarray
    z0: np.ndarray
    on: np.ndarray
    nrow: np.ndarray
    nw: np.ndarray
    psi: np.ndarray
    hc: np.ndarray
    whc: np.ndarray
    gcc: np.ndarray
    gdc: np.ndarray
    gdcf: np.ndarray


class Variants(NamedTuple):
    """The state of the B variants: modal q, q', q'', predictor ``pr``, history ``hv``, dropper
    vector ``gv`` (and float32 ``gv32``, norms ``gnorm``: of gv, and of its part past the
    screen's float32 modes), predicted dropper forces ``fstar``
    (exact where ``fex``) and their lower bound ``flow``; per contact the static penetration
    ``delta0``, ``delta_prev``, ``v_imp``, ``closed``, ``dlin``, ``gap``, ``gstar``, ``ystar``;
    ``slack`` droppers; counters ``n_exact``, ``slack_steps``, ``max_iter``, ``unconverged``."""

    q: np.ndarray
    qd: np.ndarray
    qdd: np.ndarray
    pr: np.ndarray
    hv: np.ndarray
    gv: np.ndarray
    gv32: np.ndarray
    gnorm: np.ndarray
    fstar: np.ndarray
    flow: np.ndarray
    fex: np.ndarray
    delta0: np.ndarray
    delta_prev: np.ndarray
    v_imp: np.ndarray
    closed: np.ndarray
    dlin: np.ndarray
    gap: np.ndarray
    gstar: np.ndarray
    ystar: np.ndarray
    slack: np.ndarray
    n_exact: np.ndarray
    slack_steps: np.ndarray
    max_iter: np.ndarray
    unconverged: np.ndarray


# rigorous bound of the single-precision product of the 16-bit rows (exact in float32) with
# the float32 vector: the vector rounded (u), products (u), any summation order of m terms
# (gamma_{m-1}); with |sum a_k x_k| <= |a| |x| and a factor 2 of margin for the
# double-precision arithmetic around it. The rows' own remainder (``ud_err``) is added apart.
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
def _screen(Ulo, Uhi, G, F):
    """F[b, j] = G[b] . U[j] in single precision for every variant b and dropper j, U the rows
    in two parts: the first modes ``Ulo`` in float32, the rest ``Uhi`` in 16-bit integers
    (converted to float32 in registers: half the bytes, so the product streams fewer from
    the cache each step), summed into the same sums.

    Blocks of 4 variants x 4 droppers keep 16 sums in registers, so each row loaded from
    memory feeds four products (the product is then compute-bound, not bandwidth-bound);
    left-over variants go one at a time through ``_screen_one``."""
    nd, L = Ulo.shape
    B = G.shape[0]
    B4 = B - B % 4
    nd4 = nd - nd % 4
    for b in range(0, B4, 4):
        for j in range(0, nd4, 4):
            z = np.float32(0.0)
            acc = (z, z, z, z, z, z, z, z, z, z, z, z, z, z, z, z)
            g0, g1, g2, g3 = G[b], G[b + 1], G[b + 2], G[b + 3]
            acc = _sums(Ulo[j], Ulo[j + 1], Ulo[j + 2], Ulo[j + 3], g0[:L], g1[:L], g2[:L], g3[:L], acc)
            acc = _sums(Uhi[j], Uhi[j + 1], Uhi[j + 2], Uhi[j + 3], g0[L:], g1[L:], g2[L:], g3[L:], acc)
            s00, s01, s02, s03, s10, s11, s12, s13, s20, s21, s22, s23, s30, s31, s32, s33 = acc
            F[b, j], F[b, j + 1], F[b, j + 2], F[b, j + 3] = s00, s01, s02, s03
            F[b + 1, j], F[b + 1, j + 1], F[b + 1, j + 2], F[b + 1, j + 3] = s10, s11, s12, s13
            F[b + 2, j], F[b + 2, j + 1], F[b + 2, j + 2], F[b + 2, j + 3] = s20, s21, s22, s23
            F[b + 3, j], F[b + 3, j + 1], F[b + 3, j + 2], F[b + 3, j + 3] = s30, s31, s32, s33
        for j in range(nd4, nd):
            for bb in range(b, b + 4):
                F[bb, j] = _row(Ulo, Uhi, j, G[bb])
    for b in range(B4, B):
        _screen_one(Ulo, Uhi, G[b], F[b])


@nb.njit(cache=True, fastmath=FAST, inline="always")
def _sums(u0, u1, u2, u3, g0, g1, g2, g3, acc):
    """One part of a ``_screen`` block: the 4 x 4 sums ``acc`` (variant-major) plus
    g_v . u_r over the part's modes (rows ``u`` float32 or 16-bit, converted in registers);
    the sums live in registers through the loop, so each loaded row feeds four products."""
    s00, s01, s02, s03, s10, s11, s12, s13, s20, s21, s22, s23, s30, s31, s32, s33 = acc
    for k in range(u0.size):
        x0, x1, x2, x3 = g0[k], g1[k], g2[k], g3[k]
        a0, a1, a2, a3 = np.float32(u0[k]), np.float32(u1[k]), np.float32(u2[k]), np.float32(u3[k])
        s00 += x0 * a0
        s01 += x0 * a1
        s02 += x0 * a2
        s03 += x0 * a3
        s10 += x1 * a0
        s11 += x1 * a1
        s12 += x1 * a2
        s13 += x1 * a3
        s20 += x2 * a0
        s21 += x2 * a1
        s22 += x2 * a2
        s23 += x2 * a3
        s30 += x3 * a0
        s31 += x3 * a1
        s32 += x3 * a2
        s33 += x3 * a3
    return (s00, s01, s02, s03, s10, s11, s12, s13, s20, s21, s22, s23, s30, s31, s32, s33)


@nb.njit(cache=True, fastmath=FAST, inline="always")
def _row(Ulo, Uhi, j, g):
    """g . U[j] in single precision (the rows of ``_screen``)."""
    L = Ulo.shape[1]
    gh = g[L:]
    s = np.float32(0.0)
    for k in range(L):
        s += Ulo[j, k] * g[k]
    for k in range(Uhi.shape[1]):
        s += np.float32(Uhi[j, k]) * gh[k]
    return s


@nb.njit(cache=True, fastmath=FAST, inline="always")
def _sums4(u0, u1, u2, u3, g, acc):
    """One part of a ``_screen_one`` pass: the 4 sums ``acc`` plus g . u_r over the part's
    modes (rows ``u`` float32 or 16-bit, converted in registers), four rows a pass over g."""
    s0, s1, s2, s3 = acc
    for k in range(g.size):
        x = g[k]
        s0 += np.float32(u0[k]) * x
        s1 += np.float32(u1[k]) * x
        s2 += np.float32(u2[k]) * x
        s3 += np.float32(u3[k]) * x
    return (s0, s1, s2, s3)


@nb.njit(cache=True, fastmath=FAST)
def _screen_one(Ulo, Uhi, g, f):
    """f[j] = g . U[j] in single precision for one variant, four rows a pass over g."""
    nd, L = Ulo.shape
    nd4 = nd - nd % 4
    z = np.float32(0.0)
    for j in range(0, nd4, 4):
        acc = _sums4(Ulo[j], Ulo[j + 1], Ulo[j + 2], Ulo[j + 3], g[:L], (z, z, z, z))
        acc = _sums4(Uhi[j], Uhi[j + 1], Uhi[j + 2], Uhi[j + 3], g[L:], acc)
        f[j], f[j + 1], f[j + 2], f[j + 3] = acc
    for j in range(nd4, nd):
        f[j] = _row(Ulo, Uhi, j, g)


@nb.njit(cache=True, fastmath=FAST)
def _dropper_vector(pr, hv, kfac, beta_d, gv, gv32, L, gnorm):
    """gv = (1 + a1 beta) q* - beta h (dropper force per unit k, and its float32 copy); into
    ``gnorm`` |gv| and the norm of its modes from ``L`` on."""
    for k in range(pr.size):
        gk = kfac * pr[k] - beta_d * hv[k]
        gv[k] = gk
        gv32[k] = gk
    _norms(gv, L, gnorm)


@nb.njit(cache=True, fastmath=FAST, inline="always")
def _norms(gv, L, gnorm):
    """|gv| and the norm of its modes from L on into ``gnorm`` (a second short pass over gv,
    which the pass before has just written: an accumulator split inside that pass by a branch
    on k would keep it from vectorising)."""
    lo, hi = gv[:L], gv[L:]
    lo2 = 0.0
    for k in range(lo.size):
        lo2 += lo[k] * lo[k]
    hi2 = 0.0
    for k in range(hi.size):
        hi2 += hi[k] * hi[k]
    gnorm[0] = np.sqrt(lo2 + hi2)
    gnorm[1] = np.sqrt(hi2)


@nb.njit(cache=True, fastmath=FAST)
def _advance(q, qd, qdd, pr, hv, gv, gv32, fv, ik, diag, nc, dt, gamma, kfac, beta_d, keep_h, L, gnorm):
    """End of the step, q = q* + Dh^-1 F, and in the same pass the next step's diagonal
    predictor q* = c_q q + c_v q' + c_a q'' (``diag`` = (c_q, c_v, c_a)) and history h, with its
    dropper vector gv, and its norms into ``gnorm`` (``_dropper_vector``). h is stored only where ``keep_h`` (the discrete dampers'
    predictor reads it; without dampers it lives only inside gv, and the pass writes one array
    less)."""
    a0, a1, a2, a3, a4, a5 = nc
    c_q, c_v, c_a = diag
    for k in range(q.size):
        qn = pr[k] + ik[k] * fv[k]
        anew = a0 * (qn - q[k]) - a2 * qd[k] - a3 * qdd[k]
        vn = qd[k] + dt * ((1.0 - gamma) * qdd[k] + gamma * anew)
        q[k] = qn
        qd[k] = vn
        qdd[k] = anew
        h = a1 * qn + a4 * vn + a5 * anew
        if keep_h:
            hv[k] = h
        p = c_q[k] * qn + c_v[k] * vn + c_a[k] * anew
        pr[k] = p
        gk = kfac * p - beta_d * h
        gv[k] = gk
        gv32[k] = gk
    _norms(gv, L, gnorm)


@nb.njit(cache=True)
def _variants(B, P, S, nm, nd, ns, nsteps, pa, line, law):
    """Every variant at rest in its reference state, and its output histories."""
    delta0 = np.zeros((B, P))
    force = np.zeros((B, P, nsteps + 1))
    for b in range(B):
        for i in range(P):
            delta0[b, i] = static_penetration(law.law, law.kc, law.expo, pa.F_lift[b, i])
            force[b, i, 0] = pa.F_lift[b, i] if line.x_start[i] >= 0.0 else 0.0
    vs = Variants(np.zeros((B, nm)), np.zeros((B, nm)), np.zeros((B, nm)), np.zeros((B, nm)), np.zeros((B, nm)),
                  np.zeros((B, nm)), np.zeros((B, nm), np.float32), np.zeros((B, 2)), np.zeros((B, nd)), np.zeros((B, nd)),
                  np.zeros((B, nd), np.bool_), delta0, delta0.copy(), np.full((B, P), law.v_min),
                  np.ones((B, P), np.bool_), delta0.copy(), np.zeros((B, P)), np.zeros((B, P)), np.zeros((B, P)),
                  np.zeros((B, nd), np.bool_), np.zeros(B, np.int64), np.zeros(B, np.int64), np.zeros(B, np.int64),
                  np.zeros(B, np.int64))
    ps = PantographState(np.zeros((B, P, S)), np.zeros((B, P, S)), np.zeros((B, P, S)), np.zeros((B, P, S)))
    out = (force, np.zeros((B, P, nsteps + 1)), np.zeros((B, P, S, nsteps + 1)), np.zeros((B, ns, nsteps + 1)))
    return vs, ps, out


@nb.njit(cache=True, inline="always")
def _geometry(step, dt, line, cw, HUc, WHUc, ik, geo):
    """The contact geometry of the step (positions are the same for every variant): each
    contact's element, rows, weights and shape psi, and the compliances of the contacts with
    themselves, each other and the droppers (``cw``: the contact wire's x, rows, w0, t0, phi_cw,
    R_e, G_cd, Gf_cd; ``HUc``, ``WHUc``: the dampers' Woodbury rows).

    (Helpers take the arrays they use, not the kernel's tuples: every array a call or an
    inlined body copies out of a tuple costs an atomic reference count, and a step is short.)"""
    elem, z0, on, nrow, nw, psi, hc, whc, gcc, gdc, gdcf = geo
    x, rows, w0, t0, phi_cw, R_e, G_cd, Gf_cd = cw
    nr = HUc.shape[0]
    nd = gdc.shape[1]
    P = on.size
    t = step * dt
    for i in range(P):
        on[i] = contact_element(i, t, line, x, rows, w0, t0, elem, nw, nrow, z0)
        if not on[i]:
            continue
        e = elem[i]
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


@nb.njit(cache=True)
def _damper_predictor(md, ik, kfac, beta_d, pr, hv, gv, gv32, gnorm, L, wb):
    """Modal predictor q* = K^-1 r: its diagonal part came with the last update (``_advance``);
    the discrete dampers add their Woodbury part here, for every variant."""
    Uc, damp_s, Hc, Wd = md.Uc, md.damp_s, md.Hc, md.Wd
    y1, tt, sst, tmp = wb[0], wb[1], wb[2], wb[3]
    nr = Uc.shape[0]
    nm = ik.size
    for b in range(pr.shape[0]):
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
        _dropper_vector(prb, hvb, kfac, beta_d, gv[b], gv32[b], L, gnorm[b])


@nb.njit(cache=True, inline="always")
def _dropper_forces(dm, eps_fac, gv, gv32, gnorm, flow, fstar, fex):
    """Predicted dropper forces of every variant: screened in single precision (a dropper whose
    force the bound cannot place on one side of zero gets its exact F*_j in ``settle``), or
    exact in double precision without the screen."""
    d_T0, d_k, ud_scale, ud_norm, ud_err = dm.T0, dm.k, dm.ud_scale, dm.ud_norm, dm.ud_err
    nd = d_T0.size
    B = gv.shape[0]
    if dm.Ulo.shape[0] == nd and nd > 0:
        _screen(dm.Ulo, dm.Uhi, gv32, flow)
        for b in range(B):
            gn, gn_hi = gnorm[b, 0], gnorm[b, 1]
            for j in range(nd):
                # the float32 product's round-off, and the copy's remainders (first modes, the others)
                bound = gn * (eps_fac * ud_norm[j] + ud_err[j, 0]) + gn_hi * ud_err[j, 1] + 1e-30
                flow[b, j] = (d_T0[j] + d_k[j] * (ud_scale[j] * flow[b, j])) - (d_k[j] * bound
                                                                                 + 1e-12 * abs(d_T0[j]))
                fex[b, j] = False
    elif nd > 0:
        Ud = dm.Ud
        for b in range(B):
            matvec4(Ud, gv[b], fstar[b], 0.0)
            for j in range(nd):
                fstar[b, j] = d_T0[j] + d_k[j] * fstar[b, j]
                fex[b, j] = True


@nb.njit(cache=True, inline="always")
def _exact_slack(T0, k, Ud, ratio, gvb, fsb, feb, slb):
    """The exact predicted force of each slack dropper the screen left bounded; droppers that
    never go slack (ratio >= 1) cleared. Returns the exact forces evaluated."""
    n_ex = 0
    for j in range(slb.size):
        if slb[j] and not feb[j]:
            fsb[j] = T0[j] + k[j] * dot(Ud[j], gvb)
            feb[j] = True
            n_ex += 1
    for j in range(slb.size):
        if ratio[j] >= 1.0:
            slb[j] = False
    return n_ex


@nb.njit(cache=True, inline="always")
def _modal_force(kind, eid, lam, m, psi, Ud, md, hc, fv, acc, coef):
    """fv = F + Uc^T coef, F = sum lam Phi^T b: the modal force of this step's corrections
    (the discrete dampers' Woodbury part in ``coef``; ``acc``, ``coef`` scratch (nr))."""
    for k in range(fv.size):
        fv[k] = 0.0
    for r in range(m):
        if kind[r] == 0:
            axpy(lam[r], psi[eid[r]], fv)
        else:
            axpy(lam[r], Ud[eid[r]], fv)
    nr = acc.size
    if nr > 0:
        Uc, HUd = md.Uc, md.HUd
        for j in range(nr):
            acc[j] = 0.0                   # Uc Dh^-1 F
        for r in range(m):
            if kind[r] == 0:
                axpy(lam[r], hc[eid[r]], acc)
            else:
                for j in range(nr):
                    acc[j] += lam[r] * HUd[j, eid[r]]
        matvec(md.Wd, acc, coef)
        for j in range(nr):
            if coef[j] != 0.0:
                axpy(-coef[j], Uc[j], fv)


@nb.njit(cache=True, inline="always")
def _supports(kind, eid, lam, m, phi_s, R_sc, R_sd, nrow, nw, qb, sup_step):
    """Support uplift of a variant at this step: modes + residual of this step's forces."""
    ns = phi_s.shape[0]
    if ns > 0:
        matvec4(phi_s, qb, sup_step, 0.0)
    for s_ in range(ns):
        u = 0.0
        for r in range(m):
            if kind[r] == 0:
                i = eid[r]
                for a in range(4):
                    if nrow[i, a] >= 0:
                        u += lam[r] * nw[i, a] * R_sc[s_, nrow[i, a]]
            else:
                u += lam[r] * R_sd[s_, eid[r]]
        sup_step[s_] += u


@nb.njit(cache=True, nogil=True)
def integrate(md, dm, wire, sm, pa, line, law, st):
    """B variants -- pantograph sets ``pa`` (``pantograph.PantographArrays``, (B, P, ...)) on
    the same structure, speed, contact law and time step -- stepped together. The variants
    share the contact geometry of each step (same positions) and the dropper screen is one
    blocked product for all of them; everything else is each variant's own, so every
    variant's result is the one it gets alone (B = 1), to round-off of the product order
    inside the screen, whose decisions are exact anyway. Per variant, as
    ``newmark.integrate``: slack steps, the most iterations of a step, and the steps that
    reached ``st.max_iter`` unconverged; and the exact dropper forces evaluated.

    The structure as its assembled parts: ``md`` the modes and discrete dampers (``Modes``),
    ``dm`` the droppers (``DropperModes``), ``wire`` the contact wire (``WireModes``), ``sm``
    the recorded supports (``SupportModes``); ``line`` where the pantographs run and the
    contact wire's height offset (``timestep.Line``), ``law`` the contact law
    (``contact.ContactLaw``), ``st`` the stepping (``timestep.Stepping``)."""
    nm = md.w2.size
    nr = md.Uc.shape[0]
    B, P, S = pa.Mp.shape[0], pa.Mp.shape[1], pa.Mp.shape[2]
    T0, k, Ud, ratio, beta_d = dm.T0, dm.k, dm.Ud, dm.ratio, dm.beta
    nd = T0.size
    dt, nsteps, gamma = st.dt, st.nsteps, st.gamma
    nc = newmark_constants(dt, st.beta, gamma)
    a0, a1, a2, a3, a4, a5 = nc
    w2, delta = md.w2, md.delta
    ik = 1.0 / (w2 + a0 + a1 * delta)
    kfac = 1.0 + a1 * beta_d          # keff_j = kfac k_j
    eps_fac = 2.0 * (nm + 2) * U32 / (1.0 - (nm + 2) * U32)
    L = dm.Ulo.shape[1]                # the screen's float32 modes
    diag = (ik * (a0 + a1 * delta), ik * (a2 + a4 * delta), ik * (a3 + a5 * delta))   # c_q, c_v, c_a
    vs, ps, out = _variants(B, P, S, nm, nd, sm.phi_s.shape[0], nsteps, pa, line, law)
    q, qd, qdd, pr, hv, gv, gv32, gnorm, fstar, flow, fex = vs[:11]
    delta0, delta_prev, v_imp, closed, dlin, gap, gstar, ystar, slack = vs[11:20]
    n_exact, slack_steps, max_iter_used, unconverged = vs[20:]
    force, height, pan, sup = out
    geo = Geometry(np.zeros(P, np.int64), np.zeros(P), np.zeros(P, np.bool_), np.zeros((P, 4), np.int64),
                   np.zeros((P, 4)), np.zeros((P, nm)), np.zeros((P, nr)), np.zeros((P, nr)), np.zeros((P, P)),
                   np.zeros((P, nd)), np.zeros((P, nd)))
    on, z0, psi, hc = geo.on, geo.z0, geo.psi, geo.hc
    G = Blocks(geo.gcc, geo.gdc, geo.gdcf, wire.Gf_dd)     # one number per pair: the same blocks for H
    # scratch, reused by one variant after the other: y1, tt, sst, tmp, acc, coef (nr) of the
    # Woodbury parts; the modal force fv; the settle scratch
    wb = (np.zeros(nr), np.zeros(nr), np.zeros(nr), np.zeros(nr), np.zeros(nr), np.zeros(nr))
    maxm = P + nd
    sc = Scratch(np.zeros(maxm, np.int64), np.zeros(maxm, np.int64), np.zeros((maxm, maxm)), np.zeros(maxm),
                 np.zeros(maxm), np.zeros(nd), np.zeros(2))
    kind, eid, lam = sc.kind, sc.eid, sc.lam
    keff_d = kfac * k                  # effective stiffness of each dropper
    no_ext = np.zeros(nd)              # the predicted extension is inside F*_j
    rp = np.zeros(S)
    fv = np.zeros(nm)
    cw = (wire.x, wire.rows, wire.w0, wire.t0, wire.phi_cw, wire.R_e, wire.G_cd, wire.Gf_cd)
    for step in range(1, nsteps + 1):
        _geometry(step, dt, line, cw, md.HUc, md.WHUc, ik, geo)
        if nr > 0:
            _damper_predictor(md, ik, kfac, beta_d, pr, hv, gv, gv32, gnorm, L, wb)
        _dropper_forces(dm, eps_fac, gv, gv32, gnorm, flow, fstar, fex)
        for b in range(B):
            # ------------ exact forces of the slack droppers, pantograph predictors, gaps
            gvb, fsb, feb, slb = gv[b], fstar[b], fex[b], slack[b]
            n_exact[b] += _exact_slack(T0, k, Ud, ratio, gvb, fsb, feb, slb)
            for i in range(P):
                pantograph_predict(b, i, pa, ps, step, rp, nc)
                if on[i]:
                    ystar[b, i] = dot(psi[i], pr[b])
                    gstar[b, i] = delta0[b, i] + contact_point(pa.n_stage[b, i], pa.contact[b, i], ps.zs[b, i]) \
                        - z0[i] - ystar[b, i]
                    if line.irr.shape[1] > 0:
                        gstar[b, i] -= line.irr[i, step]
            # ------------ active set / Newton
            cs = Contacts(on, closed[b], gstar[b], pa.head[b], dlin[b], delta_prev[b], v_imp[b], gap[b])
            ds = Droppers(slb, ratio, keff_d, fsb, no_ext, no_ext, feb, flow[b], Ud, gvb, T0, k)
            m, it, unconv, n_ex = settle(cs, law, dt, ds, G, G, sc, st.max_iter)
            n_exact[b] += n_ex
            if unconv:
                unconverged[b] += 1
            if it > max_iter_used[b]:
                max_iter_used[b] = it
            # ------------ update: q = q* + Dh^-1 (F + Uc^T coef), F = sum lam Phi^T b
            _modal_force(kind, eid, lam, m, psi, Ud, md, hc, fv, wb[4], wb[5])
            qb = q[b]
            _advance(qb, qd[b], qdd[b], pr[b], hv[b], gvb, gv32[b], fv, ik, diag, nc, dt, gamma, kfac, beta_d, nr > 0,
                     L, gnorm[b])
            for j in range(nd):
                if slb[j]:
                    slack_steps[b] += 1
                    break
            # ------------ pantographs, contact force and height, support uplift
            for i in range(P):
                fc = contact_force(i, kind, eid, lam, m) if on[i] else pa.F_lift[b, i]
                pantograph_correct(pa.n_stage[b, i], fc, pa.Kc[b, i], ps.z[b, i], ps.zd[b, i], ps.zdd[b, i],
                                   ps.zs[b, i], pan[b, i], step, nc, dt, gamma)
                if on[i]:
                    force[b, i, step] = fc
                    hgt = z0[i] + ystar[b, i]
                    for r in range(m):
                        hgt += entry(0, i, kind[r], eid[r], G.cc, G.cd, G.dc, G.dd) * lam[r]
                    height[b, i, step] = hgt
                    contact_advance(i, gap[b, i], delta_prev[b], v_imp[b], dlin[b], delta0[b], dt, law.v_min)
            _supports(kind, eid, lam, m, sm.phi_s, sm.R_sc, sm.R_sd, geo.nrow, geo.nw, qb, sup[b, :, step])
    return force, height, pan, sup, slack_steps, max_iter_used, unconverged, n_exact

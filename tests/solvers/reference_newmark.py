"""A deliberately plain reference: Newmark on the whole coupled system with scipy sparse
direct solves, contact and slack droppers put into the matrix for each trial active set.

It shares nothing with ``solvers.fe.newmark`` except the assembled catenary, so agreement
checks the banded factor, the local inverse, the small active-set system and the update.
Penalty contact only.
"""
from __future__ import annotations

import numpy as np
import scipy.sparse as sp
import scipy.sparse.linalg as spla

from solvers.step import pantograph
from solvers.fe.assembly import hermite


def run(m, st, pan, kc, speed, dt, nsteps):
    n = m.n
    s = pan.n
    N = n + s
    Mp, Cp, Kp = pantograph.matrices(pan)
    alpha, beta_r = m.damping
    M = sp.block_diag([m.M, sp.csr_matrix(Mp)]).tocsr()
    C = sp.block_diag([alpha * m.M + beta_r * m.K, sp.csr_matrix(Cp)]).tocsr()
    K = sp.block_diag([m.K, sp.csr_matrix(Kp)]).tocsr()
    a0, a1, a2, a3 = 4 / dt**2, 2 / dt, 4 / dt, 1.0
    a4, a5 = 1.0, 0.0
    Keff = (K + a0 * M + a1 * C).tolil()
    u, v, a = np.zeros(N), np.zeros(N), np.zeros(N)
    head = n
    delta0 = pan.lift_force / kc
    slack = np.zeros(m.dropper_cw.size, bool)
    contact = True
    forces = [pan.lift_force]
    for step in range(1, nsteps + 1):
        xp = speed * step * dt
        e = int(np.clip(np.searchsorted(m.cw_x, xp, side="right") - 1, 0, m.cw_x.size - 2))
        le = m.cw_x[e + 1] - m.cw_x[e]
        Nv = hermite((xp - m.cw_x[e]) / le, le)
        dofs = [m.cw_w[e], m.cw_t[e], m.cw_w[e + 1], m.cw_t[e + 1]]
        z0 = Nv @ np.array([st.cw_w[e], st.cw_t[e], st.cw_w[e + 1], st.cw_t[e + 1]])
        g = np.zeros(N)
        for d_, w_ in zip(dofs, Nv):
            if d_ >= 0:
                g[d_] -= w_
        g[head] += 1.0                      # gap = delta0 - z0 + g . u
        hist = a1 * u + a4 * v + a5 * a          # Newmark: C v_{n+1} = a1 C u_{n+1} - C hist
        r = M @ (a0 * u + a2 * v + a3 * a) + C @ hist
        r[head] += pan.lift_force
        for _ in range(100):
            A = Keff.copy()
            rhs = r.copy()
            if contact:
                A += kc * sp.lil_matrix(np.outer(g, g))
                rhs -= kc * (delta0 - z0) * g
            for j in np.flatnonzero(slack):      # a slack dropper loses its spring k and damper beta k
                c, t = m.dropper_cw[j], m.dropper_top[j]
                k = m.dropper_k[j]
                kd = k + a1 * beta_r * k
                d = np.zeros(N)
                d[c] = -1.0
                if t >= 0:
                    d[t] = 1.0
                A -= kd * sp.lil_matrix(np.outer(d, d))
                rhs -= beta_r * k * d * (d @ hist)
                rhs += st.dropper_force[j] * d
            un = spla.spsolve(A.tocsc(), rhs)
            gap = delta0 - z0 + g @ un
            def ext(x):
                return np.where(m.dropper_top >= 0, x[np.maximum(m.dropper_top, 0)], 0.0) - x[m.dropper_cw]
            rate = a1 * ext(un) - ext(hist)      # extension rate at the end of the step
            new_slack = st.dropper_force + m.dropper_k * (ext(un) + beta_r * rate) < 0
            new_contact = gap > 0
            if new_contact == contact and np.array_equal(new_slack, slack):
                break
            contact, slack = new_contact, new_slack
        an = a0 * (un - u) - a2 * v - a3 * a
        v = v + dt * 0.5 * (a + an)
        a, u = an, un
        forces.append(kc * gap if contact else 0.0)
    return np.array(forces)

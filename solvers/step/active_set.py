"""The nonlinear forces of one implicit step, shared by the FE and modal kernels (numba,
serial, cached): the contact force of each pantograph and the correction of each slack
dropper solve a small dense system, and the active set (which contacts are closed, which
droppers are slack) is iterated until it no longer changes, with Newton on Hunt-Crossley
contact inside the same loop (docs/PHYSICS.md, "Time integration")."""
from __future__ import annotations

from typing import NamedTuple

import numba as nb
import numpy as np

from .contact import contact_check, contact_pushes, contact_row, hc_damping
from .vectors import dot

# cap on the active-set / Newton iterations of one step; a step that reaches it with the
# active set still changing is accepted as it stands and counted as unconverged
MAX_ITERATIONS = 60


@nb.njit(cache=True)
def _gauss(A, b, m):
    """Solve the m x m system in place (partial pivoting); returns False if singular."""
    for c in range(m):
        piv = c
        best = abs(A[c, c])
        for r in range(c + 1, m):
            if abs(A[r, c]) > best:
                best = abs(A[r, c])
                piv = r
        if best == 0.0:
            return False
        if piv != c:
            for k in range(m):
                A[c, k], A[piv, k] = A[piv, k], A[c, k]
            b[c], b[piv] = b[piv], b[c]
        for r in range(c + 1, m):
            f = A[r, c] / A[c, c]
            if f != 0.0:
                for k in range(c, m):
                    A[r, k] -= f * A[c, k]
                b[r] -= f * b[c]
    for c in range(m - 1, -1, -1):
        s = b[c]
        for k in range(c + 1, m):
            s -= A[c, k] * b[k]
        b[c] = s / A[c, c]
    return True


@nb.njit(cache=True)
def solve_forces(A, rhs, lam, m):
    """lam = A^-1 rhs for the m active elements (A is overwritten)."""
    for r in range(m):
        lam[r] = rhs[r]
    if m > 0 and not _gauss(A, lam, m):
        raise RuntimeError("singular contact/dropper system")


class Contacts(NamedTuple):
    """The contacts of one step (P each): ``on`` the line, ``closed`` (updated), predicted
    penetration ``gstar`` without any force, ``head`` the pantograph head's own compliance,
    the law's linearisation point ``dlin`` (updated), last step's penetration ``delta_prev``
    and impact velocity ``v_imp``; ``gap`` receives the penetration each leaves."""

    on: np.ndarray
    closed: np.ndarray
    gstar: np.ndarray
    head: np.ndarray
    dlin: np.ndarray
    delta_prev: np.ndarray
    v_imp: np.ndarray
    gap: np.ndarray


class Droppers(NamedTuple):
    """The droppers of one step (nd each): ``slack`` (updated), compression/tension stiffness
    ``ratio`` (>= 1: never slack), effective stiffness ``keff``; the predicted force is
    off + keff (utop - ucw) (``utop``, ``ucw``: predicted displacements of its ends, where a
    kernel keeps the predicted extension apart). Where ``exact[j]`` is False only a lower
    bound ``lower[j]`` of ``off[j]`` is known; the test that cannot decide on it sets the
    exact value T0 + kd Ud[j] . gv."""

    slack: np.ndarray
    ratio: np.ndarray
    keff: np.ndarray
    off: np.ndarray
    utop: np.ndarray
    ucw: np.ndarray
    exact: np.ndarray
    lower: np.ndarray
    Ud: np.ndarray
    gv: np.ndarray
    T0: np.ndarray
    kd: np.ndarray


class Blocks(NamedTuple):
    """Compliance blocks (``entry``): cc[i, k] contact rows and columns, cd[i, j] contact row
    i and dropper column j, dc[i, j] dropper row j and contact column i, dd[j, l] dropper
    rows and columns."""

    cc: np.ndarray
    cd: np.ndarray
    dc: np.ndarray
    dd: np.ndarray


class Scratch(NamedTuple):
    """Work arrays of ``settle``: kind, eid, A, rhs, lam (P + nd), acc (nd), damp (2)."""

    kind: np.ndarray
    eid: np.ndarray
    A: np.ndarray
    rhs: np.ndarray
    lam: np.ndarray
    acc: np.ndarray
    damp: np.ndarray


def scratch(P: int, nd: int) -> Scratch:
    m = P + nd
    return Scratch(np.zeros(m, np.int64), np.zeros(m, np.int64), np.zeros((m, m)), np.zeros(m), np.zeros(m),
                   np.zeros(nd), np.zeros(2))


@nb.njit(cache=True, inline="always")
def entry(kr, ir, kc, ic, G):
    """Compliance in the row of element ``(kr, ir)`` to the force of element ``(kc, ic)``
    (kind 0: contact ir, 1: dropper ir) from the four blocks ``G`` (``Blocks``). A dropper
    row is its force equation divided by its effective stiffness."""
    if kr == 0:
        if kc == 0:
            return G.cc[ir, ic]
        return G.cd[ir, ic]
    if kc == 0:
        return G.dc[ic, ir]
    return G.dd[ir, ic]


@nb.njit(cache=True)
def _add_row(a, x, y):
    for k in range(x.size):
        y[k] += a * x[k]


@nb.njit(cache=True)
def _system(cs, law, dt, ds, G, sc):
    """The active elements into sc.kind, sc.eid and their system into sc.A, sc.rhs; returns m."""
    kind, eid, A, rhs = sc.kind, sc.eid, sc.A, sc.rhs
    m = 0
    for i in range(cs.on.size):
        if cs.on[i] and cs.closed[i]:
            kind[m] = 0
            eid[m] = i
            m += 1
    for j in range(ds.slack.size):
        if ds.slack[j]:
            kind[m] = 1
            eid[m] = j
            m += 1
    for r in range(m):
        for c in range(m):
            A[r, c] = entry(kind[r], eid[r], kind[c], eid[c], G)
        if kind[r] == 0:
            i = eid[r]
            dg, rr = contact_row(law.law, law.kc, law.expo, law.restitution, cs.v_imp[i], dt, cs.dlin[i],
                                 cs.delta_prev[i], sc.damp)
            A[r, r] += dg + cs.head[i]
            rhs[r] = cs.gstar[i] + rr
        else:
            j = eid[r]
            A[r, r] -= 1.0 / (ds.keff[j] * (1.0 - ds.ratio[j]))
            rhs[r] = -(ds.off[j] / ds.keff[j] + ds.utop[j] - ds.ucw[j])
    return m


@nb.njit(cache=True)
def _check_contacts(cs, law, dt, H, sc, m):
    """Closed contacts must push, open ones must leave a penetration the law does not push
    at; returns whether any changed."""
    kind, eid, lam = sc.kind, sc.eid, sc.lam
    changed = False
    for i in range(cs.on.size):
        if not cs.on[i]:
            continue
        dl = cs.gstar[i]
        own = 0.0
        for r in range(m):
            if kind[r] == 0 and eid[r] == i:
                own = lam[r]
            dl -= entry(0, i, kind[r], eid[r], H) * lam[r]
        dl -= cs.head[i] * own
        cs.gap[i] = dl
        push = contact_pushes(law.law, dl, cs.delta_prev[i], dt, hc_damping(law.restitution, cs.v_imp[i]))
        cs.closed[i], cs.dlin[i], ch = contact_check(law.law, cs.closed[i], own, dl, cs.dlin[i], push)
        changed = changed or ch
    return changed


@nb.njit(cache=True)
def _check_droppers(ds, H, sc, m):
    """Taut droppers must stay in tension, slack ones must carry no tension; returns
    (changed, exact dropper forces evaluated)."""
    kind, eid, lam, acc = sc.kind, sc.eid, sc.lam, sc.acc
    slack, ratio, keff, off, exact = ds.slack, ds.ratio, ds.keff, ds.off, ds.exact
    nd = slack.size
    n_exact = 0
    changed = False
    for j in range(nd):
        acc[j] = ds.utop[j] - ds.ucw[j]
    for r in range(m):
        if kind[r] == 0:
            _add_row(lam[r], H.dc[eid[r]], acc)
        else:
            _add_row(lam[r], H.dd[eid[r]], acc)
    for j in range(nd):
        if slack[j] or ratio[j] >= 1.0:
            continue
        fj = keff[j] * acc[j]
        if not exact[j]:
            if ds.lower[j] + fj >= 0.0:
                continue                  # in tension whatever the rounding
            off[j] = ds.T0[j] + ds.kd[j] * dot(ds.Ud[j], ds.gv)
            exact[j] = True
            n_exact += 1
        if off[j] + fj < 0.0:
            slack[j] = True
            changed = True
    for r in range(m):
        if kind[r] == 1 and lam[r] > 0.0:   # would be in tension again
            slack[eid[r]] = False
            changed = True
    return changed, n_exact


@nb.njit(cache=True)
def settle(cs, law, dt, ds, G, H, sc, max_iter):
    """The contact forces and slack-dropper corrections of one step, iterated over the active
    set until it no longer changes (Newton for Hunt-Crossley inside the same loop).

    ``cs`` the contacts (``Contacts``), ``law`` the contact law (``contact.ContactLaw``),
    ``ds`` the droppers (``Droppers``; an exact dropper force evaluated on demand is counted
    in the returned ``n_exact``).

    Compliances (``entry``): G builds the system of the active elements, H gives the
    penetration of contact i (its row in H.cc, H.cd) and the force of dropper j (column j of
    H.dc, H.dd) under the active forces. A kernel passes the same blocks for both where its
    compliance is one number per pair; the FE kernel keeps the two summation orders its
    band lookup gives.

    Returns (m, iterations, unconverged, n_exact): the active elements are sc.kind[:m],
    sc.eid[:m] with forces sc.lam[:m]; unconverged: the cap ``max_iter`` was reached with the
    active set or the Newton point still moving (the step is accepted as it stands)."""
    n_exact = 0
    it = 0
    while True:
        it += 1
        m = _system(cs, law, dt, ds, G, sc)
        solve_forces(sc.A, sc.rhs, sc.lam, m)
        changed = _check_contacts(cs, law, dt, H, sc, m)
        ch, n_ex = _check_droppers(ds, H, sc, m)
        n_exact += n_ex
        changed = changed or ch
        if not changed:
            return m, it, False, n_exact
        if it >= max_iter:
            return m, it, True, n_exact

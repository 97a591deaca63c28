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
    """Compliance blocks (``entry``, unpacked): cc[i, k] contact rows and columns, cd[i, j] contact row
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


@nb.njit(cache=True, inline="always")
def entry(kr, ir, kc, ic, Gcc, Gcd, Gdc, Gdd):
    """Compliance in the row of element ``(kr, ir)`` to the force of element ``(kc, ic)``
    (kind 0: contact ir, 1: dropper ir) from the four blocks of a ``Blocks``: Gcc[i, k]
    contact rows and columns, Gcd[i, j] contact row i and dropper column j, Gdc[i, j] dropper
    row j and contact column i, Gdd[j, l] dropper rows and columns. A dropper row is its
    force equation divided by its effective stiffness."""
    if kr == 0:
        if kc == 0:
            return Gcc[ir, ic]
        return Gcd[ir, ic]
    if kc == 0:
        return Gdc[ic, ir]
    return Gdd[ir, ic]


@nb.njit(cache=True, inline="always")
def contact_force(i, kind, eid, lam, m):
    """The force of contact i among the ``m`` active elements of a solve (0: open)."""
    fc = 0.0
    for r in range(m):
        if kind[r] == 0 and eid[r] == i:
            fc = lam[r]
    return fc


@nb.njit(cache=True)
def _add_row(a, x, y):
    for k in range(x.size):
        y[k] += a * x[k]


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
    # the tuples unpacked once, outside the loop (an array taken from a tuple costs a reference
    # count each time, which the loop would pay on every iteration)
    on, closed, gstar, head, dlin, delta_prev, v_imp, gap = cs
    slack, ratio, keff, off, utop, ucw, exact, lower, Ud, gv, T0, kd = ds
    Gcc, Gcd, Gdc, Gdd = G
    Hcc, Hcd, Hdc, Hdd = H
    kind, eid, A, rhs, lam, acc, damp = sc
    P = on.size
    nd = slack.size
    n_exact = 0
    it = 0
    while True:
        it += 1
        m = 0
        for i in range(P):
            if on[i] and closed[i]:
                kind[m] = 0
                eid[m] = i
                m += 1
        for j in range(nd):
            if slack[j]:
                kind[m] = 1
                eid[m] = j
                m += 1
        for r in range(m):
            for c in range(m):
                A[r, c] = entry(kind[r], eid[r], kind[c], eid[c], Gcc, Gcd, Gdc, Gdd)
            if kind[r] == 0:
                i = eid[r]
                dg, rr = contact_row(law.law, law.kc, law.expo, law.restitution, v_imp[i], dt, dlin[i],
                                     delta_prev[i], damp)
                A[r, r] += dg + head[i]
                rhs[r] = gstar[i] + rr
            else:
                j = eid[r]
                A[r, r] -= 1.0 / (keff[j] * (1.0 - ratio[j]))
                rhs[r] = -(off[j] / keff[j] + utop[j] - ucw[j])
        solve_forces(A, rhs, lam, m)
        changed = False
        # contacts: closed ones must push, open ones must leave a penetration the law does not push at
        for i in range(P):
            if not on[i]:
                continue
            dl = gstar[i]
            own = 0.0
            for r in range(m):
                if kind[r] == 0 and eid[r] == i:
                    own = lam[r]
                dl -= entry(0, i, kind[r], eid[r], Hcc, Hcd, Hdc, Hdd) * lam[r]
            dl -= head[i] * own
            gap[i] = dl
            push = contact_pushes(law.law, dl, delta_prev[i], dt, hc_damping(law.restitution, v_imp[i]))
            closed[i], dlin[i], ch = contact_check(law.law, closed[i], own, dl, dlin[i], push)
            changed = changed or ch
        # droppers: taut ones must stay in tension, slack ones must carry no tension
        for j in range(nd):
            acc[j] = utop[j] - ucw[j]
        for r in range(m):
            if kind[r] == 0:
                _add_row(lam[r], Hdc[eid[r]], acc)
            else:
                _add_row(lam[r], Hdd[eid[r]], acc)
        for j in range(nd):
            if slack[j] or ratio[j] >= 1.0:
                continue
            fj = keff[j] * acc[j]
            if not exact[j]:
                if lower[j] + fj >= 0.0:
                    continue                  # in tension whatever the rounding
                off[j] = T0[j] + kd[j] * dot(Ud[j], gv)
                exact[j] = True
                n_exact += 1
            if off[j] + fj < 0.0:
                slack[j] = True
                changed = True
        for r in range(m):
            if kind[r] == 1 and lam[r] > 0.0:   # would be in tension again
                slack[eid[r]] = False
                changed = True
        if not changed:
            return m, it, False, n_exact
        if it >= max_iter:
            return m, it, True, n_exact
